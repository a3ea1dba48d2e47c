// The one orchestrator of a job: preparation, shear (SLLOD or quasi-static), block averages,
// loud failure. No I/O: progress and checkpoints go out through RunHooks.
#pragma once
#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "common/dem/contact_params.hpp"
#include "common/dem/state.hpp"

namespace sj::dem {

enum class Method { kSllod, kQuasiStatic };
enum class Relaxation { kDamped, kFire };

struct QuasiStaticParams {
  double dgamma = 1e-6;   // affine strain step
  // A relaxation ends in mechanical equilibrium: kinetic energy per disk < e_th (the paper's
  // criterion) AND the largest net force (and, with friction, torque) on any disk < f_tol, both in
  // units of k_n sigma_0 (docs/quasi_static.md "Relaxation").
  double e_th = 1e-7;
  double f_tol = 1e-9;
  Relaxation relax = Relaxation::kDamped;
  double s_th = 1e-6;     // a relaxed state counts as jammed when S > s_th
  int64_t max_relax_steps = 2000000;  // one relaxation longer than this fails the job loudly
};

// One row of /series: averages over one output block of strain.
struct SeriesRow {
  double strain = 0, time = 0;  // at the block's end (accumulated strain)
  double S = 0, P = 0;          // virial shear stress and pressure (model.md "Stress")
  double S_kin = 0, P_kin = 0;  // kinetic parts
  double kinetic_energy = 0;    // peculiar, total
  double z = 0;                 // mean contact number
  double S_end = 0;             // S of the block's last sample (QS: its last relaxed state)
  double z_nr = 0;              // contact number without rattlers (QS: mean over the relaxed
                                // states; SL: of the block's last sample)
  // QS only (0 for SL): MD steps per QS step (mean, largest) and the largest residual net force
  // (or torque) of the block's relaxed states.
  double relax_steps = 0, relax_steps_max = 0, residual_force = 0;
};

// Mean with an error bar that accounts for time correlation (see block_average.hpp).
struct Estimate {
  double mean = 0, err = 0;
  int64_t samples = 0;      // number of block values it rests on
  bool err_reliable = false;  // false when too few blocks to see a plateau
  int level = 0;            // blocking level (halvings) the error was taken at
};

// How the seeded start was prepared (FIRE on the elastic energy, prepare.hpp); stored in /config.
struct PreparationReport {
  int64_t fire_iterations = 0;
  double fire_max_force = 0;  // largest net force on a disk at the end (k_n sigma_0)
  bool fire_converged = false;
};

// QS only: what the relaxations of the whole job took.
struct RelaxationStats {
  double steps_mean = 0;       // MD steps per QS step
  int64_t steps_max = 0;
  double residual_max = 0;     // largest residual net force (or torque) of a relaxed state
};

struct RunSummary {
  Estimate S, P, S_kin, P_kin, z, z_nr;
  double S_P_cov = 0;                     // covariance of the S and P means (same blocking)
  std::optional<double> jammed_fraction;  // QS only
  int64_t jammed_samples = 0;             // measured blocks behind jammed_fraction (one state each)
  double jammed_samples_effective = 0;    // the same, corrected for their autocorrelation
  std::optional<RelaxationStats> relaxation;  // QS only
  double strain_measured = 0;             // strain of the measured blocks
  std::optional<bool> target_reached;     // only with RunConfig::target_rel_error
  std::optional<PreparationReport> preparation;  // seeded starts only
  int64_t steps = 0;                      // MD steps (SL) or relaxation steps (QS) in total
  double wall_seconds = 0;
  int threads = 1;                        // engine threads the run used (engine_threads)
};

// Where an interrupted job continues: the configuration of its last checkpoint plus the
// series rows recorded up to it. A resumed run ends bitwise equal to an uninterrupted one.
struct ResumePoint {
  std::vector<SeriesRow> series;
  int64_t steps = 0;
  double strain_origin = 0;  // accumulated strain at which the job started
  std::optional<PreparationReport> preparation;  // of the job's original start
};

struct RunConfig {
  Method method = Method::kSllod;
  int64_t N = 0;
  double phi = 0;
  double gamma_dot = 0;        // SL only
  uint64_t seed = 0;
  ContactParams contact;
  double strain_transient = 1.0;
  double strain_measure = 2.0;
  double dt = 0.05;
  QuasiStaticParams qs;
  int series_blocks = 100;     // output blocks over strain_measure (same block length in the transient)
  // Stop measuring once the blocking error of S, relative to S, is at most this and the blocking
  // found a plateau (at least kMinTargetBlocks measured blocks); strain_measure is then the most
  // strain measured. Unset: measure all of strain_measure.
  std::optional<double> target_rel_error;
  int threads = 1;              // at most; the engine uses engine_threads(N, threads)
  bool exact_threads = false;   // use exactly `threads` (tests of the threaded path on small N)
  std::optional<SystemState> init;      // start here instead of the seeded packing
  std::optional<ResumePoint> resume;    // with init: continue an interrupted job
};

struct RunProgress {
  double fraction = 0;          // of the total strain (transient + measure), 0..1
  double strain_done = 0;       // since the job's origin
  double steps_per_second = 0;
  bool measuring = false;
  Estimate S, P;                // running averages over the measured blocks so far
};

// What on_block sees at each block boundary (the state is consistent and safe to checkpoint).
struct BlockReport {
  const SeriesRow& row;
  const RunProgress& progress;
  const SystemState& state;
  const std::vector<SeriesRow>& series;
  int64_t steps;
  double strain_origin;
  const std::optional<PreparationReport>& preparation;  // to be kept in checkpoints
};

struct RunHooks {
  std::function<void(const BlockReport&)> on_block;  // optional
  std::function<bool()> should_stop;                  // optional; polled once per block
};

struct RunOutcome {
  enum class Status { kDone, kCancelled, kFailed };
  Status status = Status::kFailed;
  std::string error;  // for kFailed: one line, says what went wrong where
  SystemState final_state;
  std::vector<SeriesRow> series;
  RunSummary summary;
  double strain_origin = 0;
};

// Fewest measured blocks before target_rel_error may stop a run: the blocking analysis needs four
// levels with at least 4 blocks to find a plateau.
inline constexpr int64_t kMinTargetBlocks = 16;

RunOutcome run_simulation(const RunConfig& config, const RunHooks& hooks = {});

// About the heap a run of n disks uses at its peak, with room: 256-290 bytes a disk were measured
// at a million disks (docs/performance.md), and a small system's buffers are a few MiB. For a
// caller that prepares the heap (util::reserve_heap) before the run.
inline std::size_t run_heap_bytes(int64_t n) {
  return std::size_t(n > 0 ? n : 0) * 320 + (std::size_t(8) << 20);
}

}  // namespace sj::dem
