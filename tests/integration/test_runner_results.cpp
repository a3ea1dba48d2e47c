// `shearjam-worker run` results: the summary line, the HDF5 layout, bitwise determinism (same
// spec and seed -> same file content, any thread count), and continuing from a result's /config.
#include <gtest/gtest.h>

#include <cstdio>
#include <nlohmann/json.hpp>

#include "common/h5/h5_handle.hpp"
#include "common/h5/h5_layout.hpp"
#include "tests/integration/runner_h5_util.hpp"
#include "tests/integration/runner_test_util.hpp"

namespace sj::runner_test {
namespace {

ProcResult run_job(const Scratch& s,
                   const std::string& job_text,
                   const std::string& out,
                   const std::string& extra = "") {
  write_text(s.file(out + ".json"), job_text);
  return s.worker("run " + quote(s.file(out + ".json")) + " --out " + quote(s.file(out)) + " " +
                  extra);
}

// Every object of two result files, except the wall-clock time and provenance, must match bit
// for bit.
void expect_same_content(const std::string& a, const std::string& b) {
  auto fa = flatten_h5(a), fb = flatten_h5(b);
  erase_run_context(fa);
  erase_run_context(fb);
  ASSERT_GT(fa.size(), 20u);
  for (const auto& [name, bytes] : fa) {
    auto it = fb.find(name);
    ASSERT_NE(it, fb.end()) << name << " missing in " << b;
    EXPECT_TRUE(it->second == bytes) << name << " differs between " << a << " and " << b;
  }
  EXPECT_EQ(fa.size(), fb.size());
}

TEST(RunnerResult, SummaryLineMatchesTheFile) {
  Scratch s;
  auto r = run_job(s, tiny_sllod_job(), "r.h5");
  ASSERT_EQ(r.status, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  for (const char* key :
       {"S", "S_err", "P", "P_err", "S_kin", "P_kin", "z", "steps", "wall_seconds"})
    EXPECT_TRUE(j.contains(key)) << key << " missing in " << r.out;
  EXPECT_FALSE(j.contains("jammed_fraction"));
  EXPECT_EQ(j["out"], s.file("r.h5"));
  h5::File f = h5::File::open_read(s.file("r.h5"));
  h5::Group res = f.open_group("result");
  EXPECT_EQ(j["S"].get<double>(), res.attr_f64("S"));
  EXPECT_EQ(j["P_err"].get<double>(), res.attr_f64("P_err"));
  EXPECT_EQ(j["steps"].get<int64_t>(), res.attr_i64("steps"));
  EXPECT_GT(res.attr_i64("steps"), 0);
  auto spec = nlohmann::json::parse(res.attr_string("job_spec"));
  EXPECT_EQ(spec["N"], 16);
  EXPECT_EQ(spec["method"], "sllod");
  EXPECT_EQ(res.attr_f64("strain_transient"), 0.02);
  // 8 measured blocks plus the transient's blocks of the same length.
  auto series = h5::read_series(s.file("r.h5"));
  EXPECT_GE(series.size(), 8u);
  auto state = h5::read_config(s.file("r.h5"));
  EXPECT_EQ(state.size(), 16u);
  EXPECT_NEAR(state.strain, 0.06, 1e-9);
}

TEST(RunnerResult, SameSpecAndSeedGiveBitwiseIdenticalResults) {
  Scratch s;
  ASSERT_EQ(run_job(s, tiny_sllod_job(7), "a.h5").status, 0);
  ASSERT_EQ(run_job(s, tiny_sllod_job(7), "b.h5").status, 0);
  expect_same_content(s.file("a.h5"), s.file("b.h5"));
  // And the comparison can fail: another seed gives another configuration.
  ASSERT_EQ(run_job(s, tiny_sllod_job(8), "c.h5").status, 0);
  EXPECT_NE(flatten_h5(s.file("a.h5"))["/config/position"],
            flatten_h5(s.file("c.h5"))["/config/position"]);
}

TEST(RunnerResult, ThreadCountDoesNotChangeTheResult) {
  Scratch s;
  // Short (200 steps): threads on a busy 2-core machine wait on each other at every step.
  const std::string job = R"({"phi": 0.85, "gamma_dot": 1e-3, "N": 16, "seed": 3,
      "strain_transient": 0.002, "strain_measure": 0.008, "series_blocks": 4})";
  ASSERT_EQ(run_job(s, job, "t1.h5", "--threads 1").status, 0);
  ASSERT_EQ(run_job(s, job, "t2.h5", "--threads 2").status, 0);
  expect_same_content(s.file("t1.h5"), s.file("t2.h5"));
}

TEST(RunnerResult, QuasiStaticResultHasAJammedFraction) {
  Scratch s;
  const std::string job = R"({"phi": 0.86, "N": 16, "method": "qs", "seed": 2,
      "strain_transient": 0.002, "strain_measure": 0.004, "series_blocks": 4,
      "qs": {"dgamma": 1e-3, "e_th": 1e-6}})";
  auto r = run_job(s, job, "q.h5");
  ASSERT_EQ(r.status, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  ASSERT_TRUE(j.contains("jammed_fraction")) << r.out;
  h5::File f = h5::File::open_read(s.file("q.h5"));
  h5::Group res = f.open_group("result");
  EXPECT_EQ(res.attr_f64("jammed_fraction"), j["jammed_fraction"].get<double>());
  EXPECT_GE(res.attr_f64("jammed_fraction"), 0.0);
  EXPECT_LE(res.attr_f64("jammed_fraction"), 1.0);
  EXPECT_GT(res.attr_i64("jammed_samples"), 0);
}

TEST(RunnerResult, ContinuingFromAResultStartsFromItsFinalConfig) {
  Scratch s;
  ASSERT_EQ(run_job(s, tiny_sllod_job(4), "first.h5").status, 0);
  const auto first = h5::read_config(s.file("first.h5"));
  const std::string more = R"({"phi": 0.85, "gamma_dot": 1e-3, "N": 16, "seed": 4,
      "strain_transient": 0, "strain_measure": 0.02, "series_blocks": 4})";
  auto r = run_job(s, more, "second.h5", "--init " + quote(s.file("first.h5")));
  ASSERT_EQ(r.status, 0) << r.err;
  const auto second = h5::read_config(s.file("second.h5"));
  // The strain and time carry on from the first file's /config.
  EXPECT_NEAR(second.strain, first.strain + 0.02, 1e-9);
  EXPECT_GT(second.time, first.time);
  EXPECT_EQ(second.diameter, first.diameter);
  EXPECT_EQ(second.L, first.L);
  EXPECT_NE(second.x, first.x);
  // Continuing is itself deterministic.
  auto r2 = run_job(s, more, "second_again.h5", "--init " + quote(s.file("first.h5")));
  ASSERT_EQ(r2.status, 0) << r2.err;
  expect_same_content(s.file("second.h5"), s.file("second_again.h5"));
}

TEST(RunnerResult, InitFileWithAnyNAndDiametersRuns) {
  // Seven disks of five sizes on a loose lattice: a validation configuration, not a packing the
  // seeded generator could make (N is not a multiple of 4).
  Scratch s;
  dem::SystemState st;
  dem::resize_state(st, 7);
  st.L = 7.0;
  const double d[] = {1.0, 0.6, 0.75, 1.2, 0.9, 0.6, 1.1};
  double area = 0;
  for (int i = 0; i < 7; ++i) {
    st.x[i] = 0.5 + i;
    st.y[i] = 0.5 + (3 * i) % 7;
    st.diameter[i] = d[i];
    area += 3.14159265358979323846 * d[i] * d[i] / 4.0;
  }
  h5::write_result(s.file("seven.h5"), st, {}, {}, "{}", 0.0);
  char job[256];
  std::snprintf(job, sizeof job,
                R"({"phi": %.17g, "gamma_dot": 1e-3, "N": 7, "strain_transient": 0,
                    "strain_measure": 0.01, "series_blocks": 4})",
                area / 49.0);
  auto r = run_job(s, job, "r.h5", "--init " + quote(s.file("seven.h5")));
  ASSERT_EQ(r.status, 0) << r.err;
  const auto out = h5::read_config(s.file("r.h5"));
  EXPECT_EQ(out.size(), 7u);
  EXPECT_EQ(out.diameter, st.diameter);
  EXPECT_NEAR(out.strain, 0.01, 1e-12);
  auto spec = nlohmann::json::parse(
      h5::File::open_read(s.file("r.h5")).open_group("result").attr_string("job_spec"));
  EXPECT_EQ(spec["N"], 7);
}

}  // namespace
}  // namespace sj::runner_test
