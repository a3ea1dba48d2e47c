// `shearjam-worker run` and the records of issue 9: target_reached and strain_measured in the
// summary line and /result (items 3), the preparation's FIRE record in /config (item 5), kept
// through a checkpoint, and a blown-up job that prints nothing (no NaN reaches a result).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "common/dem/prepare.hpp"
#include "common/dem/run.hpp"
#include "common/h5/h5_handle.hpp"
#include "common/h5/h5_layout.hpp"
#include "tests/integration/runner_test_util.hpp"

namespace sj::runner_test {
namespace {

ProcResult run_job(const Scratch& s, const std::string& job_text, const std::string& out,
                   const std::string& extra = "") {
  write_text(s.file(out + ".json"), job_text);
  return s.worker("run " + quote(s.file(out + ".json")) + " --out " + quote(s.file(out)) + " " +
                  extra);
}

// The inertial flow of tests/unit/dem/test_target_error.cpp: S's relative error reaches 4.5% in
// about two dozen blocks of the 128.
const char* kTargetJob = R"({"phi": 0.5, "gamma_dot": 0.1, "N": 256, "seed": 3,
    "strain_transient": 1.0, "strain_measure": 8.0, "series_blocks": 128, "dt": 0.05,
    "target_rel_error": TARGET})";

std::string target_job(const std::string& target) {
  std::string j = kTargetJob;
  j.replace(j.find("TARGET"), 6, target);
  return j;
}

TEST(RunnerTargets, SummaryLineAndResultCarryTargetReachedAndStrainMeasured) {
  Scratch s;
  auto r = run_job(s, target_job("0.045"), "t.h5");
  ASSERT_EQ(r.status, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  ASSERT_TRUE(j.contains("target_reached")) << r.out;
  EXPECT_EQ(j["target_reached"], true);
  const double measured = j["strain_measured"].get<double>();
  EXPECT_LT(measured, 8.0);
  EXPECT_GE(measured, double(sj::dem::kMinTargetBlocks) * 8.0 / 128 - 1e-9);
  EXPECT_LE(j["S_err"].get<double>(), 0.045 * std::abs(j["S"].get<double>()));
  h5::File f = h5::File::open_read(s.file("t.h5"));
  h5::Group res = f.open_group("result");
  EXPECT_EQ(res.attr_i64("target_reached"), 1);
  EXPECT_EQ(res.attr_f64("strain_measured"), measured);
  // The series holds the transient and the measured blocks, no more.
  EXPECT_EQ(h5::read_series(s.file("t.h5")).size(), size_t(16 + std::llround(measured * 16)));
  // An impossible target measures everything and says so.
  auto all = run_job(s, target_job("1e-6"), "all.h5");
  ASSERT_EQ(all.status, 0) << all.err;
  auto ja = nlohmann::json::parse(all.out);
  EXPECT_EQ(ja["target_reached"], false);
  EXPECT_DOUBLE_EQ(ja["strain_measured"].get<double>(), 8.0);
  EXPECT_EQ(h5::File::open_read(s.file("all.h5")).open_group("result").attr_i64("target_reached"),
            0);
  // Without a target there is no verdict at all.
  auto none = run_job(s, tiny_sllod_job(), "none.h5");
  ASSERT_EQ(none.status, 0) << none.err;
  EXPECT_FALSE(nlohmann::json::parse(none.out).contains("target_reached"));
  EXPECT_FALSE(
      h5::File::open_read(s.file("none.h5")).open_group("result").has_attr("target_reached"));
}

TEST(RunnerTargets, ConfigHoldsTheFireRecordOfASeededStartAndACheckpointKeepsIt) {
  Scratch s;
  auto r = run_job(s, tiny_sllod_job(6), "r.h5");
  ASSERT_EQ(r.status, 0) << r.err;
  h5::File f = h5::File::open_read(s.file("r.h5"));
  h5::Group config = f.open_group("config");
  ASSERT_TRUE(config.has_attr("fire_iterations"));
  const int64_t iterations = config.attr_i64("fire_iterations");
  const double max_force = config.attr_f64("fire_max_force");
  const int64_t converged = config.attr_i64("fire_converged");
  // The engine's own preparation of the same job gives the same record.
  auto prepared = dem::prepared_configuration(16, 0.85, 6, dem::ContactParams{}, 1);
  ASSERT_TRUE(prepared.ok());
  EXPECT_EQ(iterations, prepared.value().report.fire_iterations);
  EXPECT_EQ(max_force, prepared.value().report.fire_max_force);
  EXPECT_EQ(converged, prepared.value().report.fire_converged ? 1 : 0);
  EXPECT_GT(iterations, 0);
  // A checkpoint written with the record reads it back for the resumed run, which writes it into
  // its result again.
  const auto state = h5::read_config(s.file("r.h5"));
  const dem::PreparationReport rec{iterations, max_force, converged != 0};
  h5::write_checkpoint(s.file("ck.h5"), state, h5::read_series(s.file("r.h5")), 123, 0.0, rec,
                       "{}");
  const auto ck = h5::read_checkpoint(s.file("ck.h5"));
  ASSERT_TRUE(ck.resume.preparation.has_value());
  EXPECT_EQ(ck.resume.preparation->fire_iterations, iterations);
  EXPECT_EQ(ck.resume.preparation->fire_max_force, max_force);
  EXPECT_EQ(ck.resume.preparation->fire_converged, converged != 0);
  dem::RunSummary summary;
  summary.preparation = ck.resume.preparation;
  h5::write_result(s.file("resumed.h5"), ck.state, ck.resume.series, summary, "{}", 0.0);
  h5::Group again = h5::File::open_read(s.file("resumed.h5")).open_group("config");
  EXPECT_EQ(again.attr_i64("fire_iterations"), iterations);
  EXPECT_EQ(again.attr_f64("fire_max_force"), max_force);
  // A run continued from a result's /config was not prepared: no record.
  auto cont = run_job(s, R"({"phi": 0.85, "gamma_dot": 1e-3, "N": 16, "strain_transient": 0,
      "strain_measure": 0.01, "series_blocks": 4})",
                      "cont.h5", "--init " + quote(s.file("r.h5")));
  ASSERT_EQ(cont.status, 0) << cont.err;
  EXPECT_FALSE(
      h5::File::open_read(s.file("cont.h5")).open_group("config").has_attr("fire_iterations"));
}

TEST(RunnerTargets, ABlownUpJobPrintsNoNumbersAndWritesNoResult) {
  // A disk thrown at speed 1e3 into a dense packing: the runaway check stops the job at once.
  Scratch s;
  ASSERT_EQ(run_job(s, tiny_sllod_job(2), "start.h5").status, 0);
  auto state = h5::read_config(s.file("start.h5"));
  state.px[3] = 1e3;
  h5::write_result(s.file("thrown.h5"), state, {}, {}, "{}", 0.0);
  auto r = run_job(s, R"({"phi": 0.85, "gamma_dot": 1e-3, "N": 16, "strain_transient": 0,
      "strain_measure": 0.01, "series_blocks": 4})",
                   "out.h5", "--init " + quote(s.file("thrown.h5")));
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
  EXPECT_NE(r.err.find("runaway"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("nan"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(s.file("out.h5")));
}

}  // namespace
}  // namespace sj::runner_test
