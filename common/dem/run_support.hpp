// Pieces shared by the SLLOD and quasi-static drivers of run_simulation: configuration checks,
// the block plan, health checks, progress reports and the final summary.
#pragma once
#include <chrono>
#include <cstdint>

#include "common/dem/dynamics.hpp"
#include "common/dem/run.hpp"
#include "common/util/result.hpp"

namespace sj::dem {

// Verlet skin in sigma_0 (bench/engine_throughput measures the choice).
inline constexpr double kDefaultSkin = 0.2;
// Skin of the preparation's neighbour list (prepare.cpp loads FIRE's working set with it).
inline constexpr double kPreparationSkin = 0.3;
// Stress, contacts and kinetic sums are sampled every this many MD steps.
inline constexpr int64_t kSampleEvery = 10;
// Beyond this overlap (fraction of sigma_ij) the soft-disk model no longer describes grains.
inline constexpr double kMaxOverlapRatio = 0.3;
// Kinetic energy per disk beyond this (k_n sigma_0^2, times k / k_n0 for stiffer springs) is a
// blown-up run.
inline constexpr double kMaxKineticPerDisk = 10.0;

struct BlockPlan {
  double block_strain = 0;
  int64_t steps_per_block = 1;  // MD steps (SL) or QS shear steps per output block
  int64_t transient_blocks = 0;
  int64_t measure_blocks = 0;
  int64_t total_blocks = 0;
};

Status validate_run_config(const RunConfig& c);
// The neighbour list needs a unique minimum image, L >= 2 (largest diameter + skin), with the
// larger of the run's and the preparation's skins for a seeded start. smallest_seeded_N is the
// fewest disks (a multiple of 4) whose seeded box at phi is that large; check_seeded_box refuses
// smaller N naming field "N", why, and that N.
double smallest_box_side(double largest_diameter, bool seeded);
int64_t smallest_seeded_N(double phi);
Status check_seeded_box(int64_t N, double phi);
// Shapes, finiteness, positions inside the box, diameters > 0, contact pairs in range.
Status validate_state(const SystemState& s);
BlockPlan plan_blocks(const RunConfig& c);

// Loud failure for a block that cannot be trusted (indices reported in original order).
Status check_health(const Dynamics& d, double max_overlap_ratio, int64_t storage_i, int64_t storage_j,
                    double kinetic_energy_total);

// Calls on_block with progress and running averages; returns false when should_stop says stop.
bool report_block(const RunConfig& c, const RunHooks& hooks, const Dynamics& d, const RunOutcome& out,
                  const BlockPlan& plan, std::chrono::steady_clock::time_point t0,
                  int64_t steps_at_start);

// Means and blocking errors over the measured rows, the S-P covariance, the strain measured and
// whether the target error was reached; steps and wall time.
void finish_summary(const RunConfig& c, const BlockPlan& plan, int64_t steps,
                    std::chrono::steady_clock::time_point t0, RunOutcome& out);

}  // namespace sj::dem
