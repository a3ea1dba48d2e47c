// Contact forces over the neighbour list, with the virial stress when sampling (spec/model.md
// "Contact forces", "Stress"). Summation order is canonical (rows, then partners ascending), so
// results do not depend on the thread count or on when the list was rebuilt.
#pragma once
#include <cstdint>
#include <vector>

#include "common/dem/box.hpp"
#include "common/dem/contact_params.hpp"
#include "common/dem/drift.hpp"
#include "common/dem/neighbor_list.hpp"
#include "common/dem/row_partition.hpp"
#include "common/dem/thread_team.hpp"

namespace sj::dem {

// Read-only particle data the kernels need (storage order). v* are the velocities the dashpot
// sees: peculiar momenta (m = 1), predicted to the force's time by the integrator.
struct ForceInput {
  const double* x;
  const double* y;
  const double* vx;
  const double* vy;
  const double* diameter;
  int64_t n;
};

struct ForceOutput {
  std::vector<double> fx, fy;
  std::vector<double> torque;  // counter-clockwise; only the frictional kernel touches it
  // Every entry is +0.0 (the drift consumed them, drift.hpp): the kernel then skips zeroing.
  bool zeroed = false;
};

// What the frictional kernel adds (storage order; per-pair arrays aligned with the near list,
// list.near_partner). The dashpots see omega predicted like the velocities, given per disk as
// d_omega = diameter * omega (the slip's spin part is (d_i omega_i + d_j omega_j) / 2, and the
// product per disk saves the gather two loads by index and two products a pair, same bits). The
// trial spring is the history advanced by the trapezoid dt (vt_in + v_t)/2 (contact_law.hpp);
// dt = 0 evaluates at the history as it is (no time step). ut_out and vt_out receive the history
// after the stick rule and this evaluation's slip velocity (0 for pairs out of contact); the caller
// decides whether they become the state's (a time step) or are discarded.
struct FrictionInput {
  const double* d_omega;
  const double* ut_in;
  const double* vt_in;
  double* ut_out;
  double* vt_out;
  double dt;
};

// Sums over contacts, filled on sampling calls. s_ab = sum_{i<j} r_ij,a f_ij,b (not yet / L^2).
struct ContactSums {
  double sxx = 0, sxy = 0, syx = 0, syy = 0;
  int64_t contacts = 0;          // pairs with delta > 0
  double max_overlap_ratio = 0;  // max delta / sigma_ij
  int64_t max_overlap_i = -1, max_overlap_j = -1;
};

// The second half kick of velocity Verlet, applied to each disk as soon as its force is final
// (integrator.cpp): p_y += dt/2 F_y, then p_x += dt/2 (F_x - gamma_dot p_y), and on the
// frictional path omega += dt/2 tau / I. Fusing it into the force loop saves a pass over the disks.
struct HalfKick {
  double* px;
  double* py;
  double* omega;              // frictional path only
  const double* inv_inertia;  // frictional path only
  double half_dt;
  double gamma_dot;
};

// Per-pair inputs and results of one block of pairs between the gather and the scatter, as
// structure of arrays so the arithmetic in between vectorizes. The history the math reads and
// writes is a view: the block's own stretch of the near-ordered history arrays for a block of
// rows, the ut/vt/u_next/v_t buffers for the gathered cross pairs. So is sigma_ij: the block's
// stretch of the list's near_sigma, or the sigma buffer the gather fills (cross pairs, and
// systems whose list keeps none).
// Each part's block starts a cache line of its own: the parts set their block's views at every
// block (sigma_src on both laws since the listed sigma), and two blocks side by side shared a
// line, which then crossed between the cores a block at a time. 2 threads, 2026-12-18: N = 4000
// step loop 1.12x, jobs (ab.py) N = 4000 1.00x, 16000 1.13x, 64000 1.03x, mu = 0.4 1.03-1.09x.
// (Tried before sigma_src existed: 0.99x.)
struct alignas(64) PairBlock {
  std::vector<double> dx, dy, sigma, rvx, rvy, spin, ut, vt;
  std::vector<double> fx, fy, ft, u_next, v_t, ratio;
  const double* sigma_src = nullptr;
  const double* ut_src = nullptr;
  const double* vt_src = nullptr;
  double* u_dst = nullptr;
  double* v_dst = nullptr;
  // A sampled block's pairs in contact and their largest delta / sigma_ij (pair math).
  int64_t contacts = 0;
  double max_ratio = 0;
  void reserve(size_t m);
};

// Disks from which the force loop runs as one loop over each block's pairs instead of loops per
// row: the per-row loops are faster while the data (about 70 bytes a row) fits in a 1 MB L2 and
// slower beyond, by up to 1.6x (docs/performance.md "Large N"). It counts the whole system: a
// thread's range instead (N = 16000 on 2 threads, ranges of 8000 rows, bench/engine_throughput/
// ab.py, 2026-12-18) gave 0.96-0.99x frictionless and 1.03-1.04x at mu = 0.4, no clear gain.
// Same bits either way.
inline constexpr int64_t kPairLoopRows = 8192;

// Scratch space: one pair block per part, the stress partials per row chunk, the wall time each
// part spent in the kernel (what balanced_bounds reads), the loop form's threshold (tests set it
// to run either form on any system), and the team that runs the parts (null: the caller runs
// them in order).
// next_half (set by the integrator for one kicked evaluation with one part): the next step's
// first half, done on each block's disks right after their kick (no later block reads them), so
// the disks make one trip through the caches a step instead of two (integrator.hpp
// sllod_steps); next_peaks: the peaks it left.
struct ForceWorkspace {
  std::vector<PairBlock> blocks;
  std::vector<ContactSums> chunk_sums;
  std::vector<double> part_seconds;
  int64_t pair_loop_rows = kPairLoopRows;
  ThreadTeam* team = nullptr;
  const FirstHalf* next_half = nullptr;
  DriftPeaks next_peaks;
};

template <bool kSample>
void frictionless_forces(const ForceInput& in, const NeighborList& list, const LeesEdwardsBox& box,
                         const ContactParams& p, double gamma_dot, ForceOutput& out,
                         ContactSums* sums, const HalfKick* kick, ForceWorkspace& ws);

// Normal plus tangential spring-dashpot with the Coulomb cap, and torques (model.md signs).
template <bool kSample>
void frictional_forces(const ForceInput& in, const FrictionInput& fr, const NeighborList& list,
                       const LeesEdwardsBox& box, const ContactParams& p, double gamma_dot,
                       ForceOutput& out, ContactSums* sums, const HalfKick* kick,
                       ForceWorkspace& ws);

}  // namespace sj::dem
