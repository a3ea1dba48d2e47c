// One line per endpoint, no logic: handlers live in server/handlers/.
#include "server/routes.hpp"

#include "common/spec/job_spec.hpp"
#include "common/util/build_info.hpp"
#include "server/fit_service.hpp"
#include "server/handlers/analysis_handlers.hpp"
#include "server/handlers/jobs_handlers.hpp"
#include "server/handlers/worker_handlers.hpp"
#include "server/http_json.hpp"

namespace sj::server {

void register_routes(RouteTable& svr, ServiceContext& ctx) {
  using nlohmann::json;
  using H = void (*)(ServiceContext&, const httplib::Request&, httplib::Response&);
  auto bind = [&ctx](H h) {
    return [&ctx, h](const httplib::Request& req, httplib::Response& res) { h(ctx, req, res); };
  };
  svr.Get("/api/health", [&ctx](const httplib::Request&, httplib::Response& res) {
    reply_json(res, 200,
               {{"ok", true},
                {"engine_version", spec::engine_version()},
                {"build", {{"git_revision", build::kGitRevision},
                           {"build_type", build::kBuildType},
                           {"compiler", build::kCompiler},
                           {"engine_version", build::kEngineVersion}}},
                {"fit_rounds", ctx.fits ? json(ctx.fits->rounds()) : json(nullptr)}});
  });
  svr.Post("/api/jobs", bind(post_jobs));
  svr.Get("/api/jobs", bind(get_jobs));
  svr.Get(R"(/api/jobs/(\d+))", bind(get_job));
  svr.Post(R"(/api/jobs/(\d+)/cancel)", bind(cancel_job));
  svr.Post(R"(/api/jobs/(\d+)/requeue)", bind(requeue_job));
  svr.Get(R"(/api/jobs/(\d+)/series)", bind(get_series));
  svr.Get(R"(/api/jobs/(\d+)/result\.h5)", bind(get_result_h5));
  svr.Get("/api/points", bind(get_points));
  svr.Get("/api/fits", bind(get_fits));
  svr.Post("/api/fits", bind(post_fits));
  svr.Get(R"(/api/fit-tasks/(\d+))", bind(get_fit_task));
  svr.Get("/api/fit-models", bind(get_fit_models));

  svr.Post("/api/worker/claim", bind(worker_claim));
  svr.Post(R"(/api/worker/jobs/(\d+)/heartbeat)", bind(worker_heartbeat));
  svr.Put(R"(/api/worker/jobs/(\d+)/checkpoint)", bind(worker_put_checkpoint));
  svr.Get(R"(/api/worker/jobs/(\d+)/checkpoint)", bind(worker_get_checkpoint));
  svr.Put(R"(/api/worker/jobs/(\d+)/result)", bind(worker_put_result));
  svr.Post(R"(/api/worker/jobs/(\d+)/complete)", bind(worker_complete));
  svr.Post(R"(/api/worker/jobs/(\d+)/fail)", bind(worker_fail));
  svr.Post(R"(/api/worker/jobs/(\d+)/release)", bind(worker_release));
}

}  // namespace sj::server
