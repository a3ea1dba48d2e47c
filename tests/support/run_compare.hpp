// Helpers for determinism tests of run_simulation: bitwise comparison of two outcomes, and a hook
// that captures the checkpoint (state + resume point) a worker would save after block k.
#pragma once
#include <gtest/gtest.h>

#include <optional>

#include "common/dem/run.hpp"

namespace sj::test {

inline void expect_same_outcome(const dem::RunOutcome& a, const dem::RunOutcome& b) {
  ASSERT_EQ(a.series.size(), b.series.size());
  for (size_t k = 0; k < a.series.size(); ++k) {
    EXPECT_EQ(a.series[k].S, b.series[k].S) << k;
    EXPECT_EQ(a.series[k].P, b.series[k].P) << k;
    EXPECT_EQ(a.series[k].z, b.series[k].z) << k;
    EXPECT_EQ(a.series[k].kinetic_energy, b.series[k].kinetic_energy) << k;
    EXPECT_EQ(a.series[k].strain, b.series[k].strain) << k;
  }
  EXPECT_EQ(a.final_state.x, b.final_state.x);
  EXPECT_EQ(a.final_state.y, b.final_state.y);
  EXPECT_EQ(a.final_state.px, b.final_state.px);
  EXPECT_EQ(a.final_state.py, b.final_state.py);
  EXPECT_EQ(a.final_state.omega, b.final_state.omega);
  ASSERT_EQ(a.final_state.contacts.size(), b.final_state.contacts.size());
  for (size_t k = 0; k < a.final_state.contacts.size(); ++k) {
    EXPECT_EQ(a.final_state.contacts[k].i, b.final_state.contacts[k].i);
    EXPECT_EQ(a.final_state.contacts[k].j, b.final_state.contacts[k].j);
    EXPECT_EQ(a.final_state.contacts[k].u_t, b.final_state.contacts[k].u_t);
  }
  EXPECT_EQ(a.summary.S.mean, b.summary.S.mean);
  EXPECT_EQ(a.summary.S.err, b.summary.S.err);
  EXPECT_EQ(a.summary.jammed_fraction, b.summary.jammed_fraction);
}

// Captures what a checkpoint after `block` blocks holds; resume_config() continues from it.
struct CheckpointCapture {
  explicit CheckpointCapture(size_t block) : block_(block) {}
  dem::RunHooks hooks() {
    dem::RunHooks h;
    h.on_block = [this](const dem::BlockReport& r) {
      if (r.series.size() != block_) return;
      state = r.state;
      point.series = r.series;
      point.steps = r.steps;
      point.strain_origin = r.strain_origin;
      point.preparation = r.preparation;
    };
    return h;
  }
  dem::RunConfig resume_config(dem::RunConfig c) const {
    c.init = state;
    c.resume = point;
    return c;
  }
  std::optional<dem::SystemState> state;
  dem::ResumePoint point;

 private:
  size_t block_;
};

}  // namespace sj::test
