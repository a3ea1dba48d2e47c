// The quasi-static driver's parts for the block loop (quasi_static.cpp).
#pragma once
#include "common/dem/block_loop.hpp"

namespace sj::dem {

// One QS block: steps_per_block affine steps, each relaxed to mechanical equilibrium and sampled
// at rest (stress, z_nr, the relaxation's MD steps and residual force).
BlockAdvance quasi_static_block(const RunConfig& c, const BlockPlan& plan);

// Jammed fraction with its effective sample count, and the relaxation statistics of the job.
void finish_quasi_static_summary(const RunConfig& c, const BlockPlan& plan, RunOutcome& out);

}  // namespace sj::dem
