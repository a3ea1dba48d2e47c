// Frictional runs through `shearjam-worker run`: /config carries the tangential history
// (contact_pair, contact_ut), --init reads it back so a continued run keeps it, and `forces --mu`
// evaluates with it.
#include <gtest/gtest.h>

#include "common/h5/h5_handle.hpp"
#include "common/h5/h5_layout.hpp"
#include "tests/integration/runner_h5_util.hpp"
#include "tests/integration/runner_test_util.hpp"

namespace sj::runner_test {
namespace {

const std::string kFirst = R"({"phi": 0.85, "gamma_dot": 1e-3, "N": 16, "seed": 1, "mu": 0.5,
    "strain_transient": 0.02, "strain_measure": 0.04, "series_blocks": 8})";
const std::string kMore = R"({"phi": 0.85, "gamma_dot": 1e-3, "N": 16, "seed": 1, "mu": 0.5,
    "strain_transient": 0, "strain_measure": 0.01, "series_blocks": 4})";

class RunnerFriction : public ::testing::Test {
 protected:
  void SetUp() override {
    write_text(s.file("first.json"), kFirst);
    auto r = s.worker("run " + quote(s.file("first.json")) + " --out " + quote(s.file("first.h5")));
    ASSERT_EQ(r.status, 0) << r.err;
    write_text(s.file("more.json"), kMore);
  }
  ProcResult continue_from(const std::string& init,
                           const std::string& out,
                           const std::string& extra = "") {
    return s.worker("run " + quote(s.file("more.json")) + " --out " + quote(s.file(out)) +
                    " --init " + quote(s.file(init)) + " " + extra);
  }
  Scratch s;
};

TEST_F(RunnerFriction, ResultConfigHoldsTheTangentialHistory) {
  const auto st = h5::read_config(s.file("first.h5"));
  ASSERT_FALSE(st.contacts.empty());
  bool any_nonzero = false;
  for (const auto& c : st.contacts) any_nonzero |= c.u_t != 0.0;
  EXPECT_TRUE(any_nonzero);
}

TEST_F(RunnerFriction, ContinuedRunUsesTheHistoryFromInit) {
  // Same configuration without its history: if --init dropped contact_ut, both would agree.
  auto stripped = h5::read_config(s.file("first.h5"));
  stripped.contacts.clear();
  h5::write_result(s.file("stripped.h5"), stripped, {}, {}, "{}", 0.0);

  ASSERT_EQ(continue_from("first.h5", "with.h5").status, 0);
  ASSERT_EQ(continue_from("stripped.h5", "without.h5").status, 0);
  EXPECT_NE(flatten_h5(s.file("with.h5"))["/config/position"],
            flatten_h5(s.file("without.h5"))["/config/position"]);
  // And continuing with the history is reproducible, on any thread count.
  ASSERT_EQ(continue_from("first.h5", "with_t2.h5", "--threads 2").status, 0);
  auto a = flatten_h5(s.file("with.h5")), b = flatten_h5(s.file("with_t2.h5"));
  erase_run_context(a);
  erase_run_context(b);
  EXPECT_TRUE(a == b);
}

TEST_F(RunnerFriction, ForcesWithMuUseTheStoredHistory) {
  auto r = s.worker("forces " + quote(s.file("first.h5")) + " --out " + quote(s.file("f.h5")) +
                    " --mu 0.5 --gamma-dot 1e-3");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto st = h5::read_config(s.file("first.h5"));
  dem::ContactParams p;
  p.mu = 0.5;
  auto direct = dem::evaluate_forces(st, p, 1e-3);
  ASSERT_TRUE(direct.ok()) << direct.error().to_string();
  h5::File f = h5::File::open_read(s.file("f.h5"));
  h5::Group g = f.open_group("forces");
  EXPECT_EQ(g.read_f64("torque", 1).data, direct.value().torque);
  EXPECT_EQ(g.attr_f64("S"), direct.value().S);
  bool any_torque = false;
  for (double t : direct.value().torque) any_torque |= t != 0.0;
  EXPECT_TRUE(any_torque);
}

}  // namespace
}  // namespace sj::runner_test
