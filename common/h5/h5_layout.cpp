// The public HDF5 layout: result, checkpoint and forces files assembled from the /config and
// /series writers, and read back with validation (docs/hdf5.md).
#include "common/h5/h5_layout.hpp"

#include <cmath>
#include <mutex>
#include <utility>

#include "common/h5/atomic_write.hpp"
#include "common/h5/config_io.hpp"
#include "common/h5/h5_handle.hpp"
#include "common/h5/series_io.hpp"

#ifndef SJ_ENGINE_VERSION
#define SJ_ENGINE_VERSION "dev"
#endif

namespace sj::h5 {
namespace {

// Debian's libhdf5 is the serial build, which is not thread-safe: one layout call at a time per
// process (a worker may checkpoint from a hook while another thread reads).
std::unique_lock<std::mutex> hdf5_lock() {
  static std::mutex m;
  return std::unique_lock<std::mutex>(m);
}

// How the error bars in /result were computed; stored with them so a reader need not guess.
constexpr const char* kErrorMethod =
    "Flyvbjerg-Petersen blocking over the measured series blocks: the series of block means is "
    "halved by averaging neighbours until the standard error of the mean plateaus; *_err_reliable "
    "= 0 means no plateau was seen and *_err is the largest error over levels with >= 4 blocks";

void write_estimate(Group& g, const std::string& key, const dem::Estimate& e) {
  g.set_attr(key, e.mean);
  g.set_attr(key + "_err", e.err);
  g.set_attr(key + "_err_reliable", int64_t(e.err_reliable ? 1 : 0));
  g.set_attr(key + "_samples", e.samples);
}

void write_preparation(Group& root, const std::optional<dem::PreparationReport>& prep) {
  if (!prep) return;
  Group g = root.open_group("config");
  g.set_attr("fire_iterations", prep->fire_iterations);
  g.set_attr("fire_max_force", prep->fire_max_force);
  g.set_attr("fire_converged", int64_t(prep->fire_converged ? 1 : 0));
}

std::optional<dem::PreparationReport> read_preparation(const Group& root) {
  Group g = root.open_group("config");
  if (!g.has_attr("fire_iterations")) return std::nullopt;
  dem::PreparationReport p;
  p.fire_iterations = g.attr_i64("fire_iterations");
  p.fire_max_force = g.attr_f64("fire_max_force");
  p.fire_converged = g.attr_i64("fire_converged") != 0;
  if (p.fire_iterations < 0 || !std::isfinite(p.fire_max_force))
    throw H5Error("attributes " + g.name() + "@fire_* must be >= 0 and finite");
  return p;
}

void write_result_group(Group& root,
                        const dem::RunSummary& sm,
                        const std::string& job_spec_json,
                        double strain_transient) {
  Group g = root.create_group("result");
  write_estimate(g, "S", sm.S);
  write_estimate(g, "P", sm.P);
  write_estimate(g, "S_kin", sm.S_kin);
  write_estimate(g, "P_kin", sm.P_kin);
  write_estimate(g, "z", sm.z);
  write_estimate(g, "z_nr", sm.z_nr);
  g.set_attr("S_P_cov", sm.S_P_cov);
  g.set_attr("strain_measured", sm.strain_measured);
  if (sm.target_reached) g.set_attr("target_reached", int64_t(*sm.target_reached ? 1 : 0));
  // QS only; absent rather than NaN so a reader can tell "not measured" from a value.
  if (sm.jammed_fraction) {
    g.set_attr("jammed_fraction", *sm.jammed_fraction);
    g.set_attr("jammed_samples", sm.jammed_samples);
    g.set_attr("jammed_samples_effective", sm.jammed_samples_effective);
  }
  if (sm.relaxation) {
    g.set_attr("relax_steps_mean", sm.relaxation->steps_mean);
    g.set_attr("relax_steps_max", sm.relaxation->steps_max);
    g.set_attr("residual_force_max", sm.relaxation->residual_max);
  }
  g.set_attr("steps", sm.steps);
  g.set_attr("wall_seconds", sm.wall_seconds);
  g.set_attr("strain_transient", strain_transient);
  g.set_attr("engine_version", std::string(SJ_ENGINE_VERSION));
  g.set_attr("error_method", std::string(kErrorMethod));
  g.set_attr("job_spec", job_spec_json);
}

void write_provenance_group(Group& root, const Provenance& p) {
  Group g = root.create_group("provenance");
  for (const auto& [key, value] :
       {std::pair<const char*, const std::string*>{"git_revision", &p.git_revision},
        {"build_type", &p.build_type}, {"build_flags", &p.build_flags},
        {"compiler", &p.compiler}, {"host", &p.host}, {"worker", &p.worker},
        {"started", &p.started}, {"finished", &p.finished}})
    g.set_attr(key, *value);
  g.set_attr("threads", p.threads);
  g.set_attr("resumes", p.resumes);
}

}  // namespace

void write_result(const std::string& path,
                  const dem::SystemState& final_state,
                  const std::vector<dem::SeriesRow>& series,
                  const dem::RunSummary& summary,
                  const std::string& job_spec_json,
                  double strain_transient,
                  const std::optional<Provenance>& provenance) {
  auto lock = hdf5_lock();
  write_atomically(path, [&](File& f) {
    write_config_group(f, final_state);
    write_preparation(f, summary.preparation);
    write_series_group(f, series);
    write_result_group(f, summary, job_spec_json, strain_transient);
    if (provenance) write_provenance_group(f, *provenance);
  });
}

std::optional<Provenance> read_provenance(const std::string& path) {
  auto lock = hdf5_lock();
  File f = File::open_read(path);
  if (!f.has("provenance")) return std::nullopt;
  Group g = f.open_group("provenance");
  Provenance p;
  p.git_revision = g.attr_string("git_revision");
  p.build_type = g.attr_string("build_type");
  p.build_flags = g.attr_string("build_flags");
  p.compiler = g.attr_string("compiler");
  p.host = g.attr_string("host");
  p.worker = g.attr_string("worker");
  p.started = g.attr_string("started");
  p.finished = g.attr_string("finished");
  p.threads = g.attr_i64("threads");
  p.resumes = g.attr_i64("resumes");
  return p;
}

dem::SystemState read_config(const std::string& path) {
  auto lock = hdf5_lock();
  return read_config_group(File::open_read(path));
}

std::vector<dem::SeriesRow> read_series(const std::string& path) {
  auto lock = hdf5_lock();
  return read_series_group(File::open_read(path));
}

void write_checkpoint(const std::string& path,
                      const dem::SystemState& state,
                      const std::vector<dem::SeriesRow>& series,
                      int64_t steps,
                      double strain_origin,
                      const std::optional<dem::PreparationReport>& preparation,
                      const std::string& job_spec_json,
                      const CheckpointHistory& history) {
  auto lock = hdf5_lock();
  write_atomically(path, [&](File& f) {
    write_config_group(f, state);
    write_preparation(f, preparation);
    write_series_group(f, series);
    Group g = f.create_group("checkpoint");
    g.set_attr("steps", steps);
    g.set_attr("strain_origin", strain_origin);
    g.set_attr("engine_version", std::string(SJ_ENGINE_VERSION));
    g.set_attr("job_spec", job_spec_json);
    g.set_attr("resumes", history.resumes);
    g.set_attr("started", history.started);
  });
}

Checkpoint read_checkpoint(const std::string& path) {
  auto lock = hdf5_lock();
  File f = File::open_read(path);
  Checkpoint c;
  c.state = read_config_group(f);
  c.resume.series = read_series_group(f);
  c.resume.preparation = read_preparation(f);
  Group g = f.open_group("checkpoint");
  c.resume.steps = g.attr_i64("steps");
  if (c.resume.steps < 0) throw H5Error("attribute " + g.name() + "@steps must be >= 0");
  c.resume.strain_origin = g.attr_f64("strain_origin");
  if (!std::isfinite(c.resume.strain_origin))
    throw H5Error("attribute " + g.name() + "@strain_origin must be finite");
  c.job_spec_json = g.attr_string("job_spec");
  if (g.has_attr("resumes")) {
    c.history.resumes = g.attr_i64("resumes");
    if (c.history.resumes < 0) throw H5Error("attribute " + g.name() + "@resumes must be >= 0");
  }
  if (g.has_attr("started")) c.history.started = g.attr_string("started");
  return c;
}

void write_forces(const std::string& path,
                  const dem::SystemState& state,
                  const dem::ForceReport& r) {
  auto lock = hdf5_lock();
  const uint64_t n = state.size();
  if (r.fx.size() != n || r.fy.size() != n || r.torque.size() != n)
    throw H5Error("internal: force report for " + path +
                  " does not match N = " + std::to_string(n));
  write_atomically(path, [&](File& f) {
    write_config_group(f, state);
    Group g = f.create_group("forces");
    std::vector<double> force(2 * n);
    for (uint64_t i = 0; i < n; ++i) {
      force[2 * i] = r.fx[i];
      force[2 * i + 1] = r.fy[i];
    }
    g.write_f64("force", force, {n, 2});
    g.write_f64("torque", r.torque, {n});
    for (auto [key, v] : {std::pair{"S", r.S},
                          {"P", r.P},
                          {"sxx", r.sxx},
                          {"sxy", r.sxy},
                          {"syx", r.syx},
                          {"syy", r.syy},
                          {"z", r.z}})
      g.set_attr(key, v);
    // The history after this evaluation's stick rule, for comparing friction kernels.
    write_contacts(g, r.contacts_after, "_after");
  });
}

}  // namespace sj::h5
