// Contact forces over the neighbour list, with the virial stress when sampling (spec/model.md
// "Contact forces", "Stress"). Summation order is canonical (rows, then partners ascending), so
// results do not depend on the thread count or on when the list was rebuilt.
#pragma once
#include <cstdint>
#include <vector>

#include "common/dem/box.hpp"
#include "common/dem/contact_params.hpp"
#include "common/dem/neighbor_list.hpp"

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
};

// What the frictional kernel adds (storage order; per listed pair arrays aligned with
// list.partner). The dashpots see omega predicted like the velocities. The trial spring is the
// history advanced by the trapezoid dt (vt_in + v_t)/2 (contact_law.hpp); dt = 0 evaluates at the
// history as it is (no time step). ut_out and vt_out receive the history after the stick rule and
// this evaluation's slip velocity (0 for pairs out of contact); the caller decides whether they
// become the state's (a time step) or are discarded.
struct FrictionInput {
  const double* omega;
  const double* ut_in;
  const double* vt_in;
  double* ut_out;
  double* vt_out;
  double dt;
};

// Sums over contacts, filled on sampling calls. s_ab = sum_{i<j} r_ij,a f_ij,b (not yet / L^2).
struct ContactSums {
  double sxx = 0, sxy = 0, syx = 0, syy = 0;
  int64_t contacts = 0;           // pairs with delta > 0
  double max_overlap_ratio = 0;   // max delta / sigma_ij
  int64_t max_overlap_i = -1, max_overlap_j = -1;
};

// Scratch space for the threaded path (per-pair forces, per-chunk partial sums).
struct ForceWorkspace {
  std::vector<double> pair_fx, pair_fy, pair_ft;
  std::vector<ContactSums> chunk_sums;
};

// Rows per chunk of the stress sum: fixed, so the sum's order is the same for any thread count.
inline constexpr int64_t kRowChunk = 256;

template <bool kSample>
void frictionless_forces(const ForceInput& in, const NeighborList& list, const LeesEdwardsBox& box,
                         const ContactParams& p, double gamma_dot, ForceOutput& out,
                         ContactSums* sums, int threads, ForceWorkspace& ws);

// Normal plus tangential spring-dashpot with the Coulomb cap, and torques (model.md signs).
template <bool kSample>
void frictional_forces(const ForceInput& in, const FrictionInput& fr, const NeighborList& list,
                       const LeesEdwardsBox& box, const ContactParams& p, double gamma_dot,
                       ForceOutput& out, ContactSums* sums, int threads, ForceWorkspace& ws);

}  // namespace sj::dem
