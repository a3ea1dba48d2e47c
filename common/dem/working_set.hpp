// The working system of a run: the state in cache-friendly storage order, its box, neighbour
// list, forces and the per-pair tangential history (docs/engine.md "Integrator"). The time step
// that advances it lives in integrator.hpp; this part loads, exports, re-sorts and evaluates.
#pragma once
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "common/dem/box.hpp"
#include "common/dem/contact_params.hpp"
#include "common/dem/forces.hpp"
#include "common/dem/neighbor_list.hpp"
#include "common/dem/observables.hpp"
#include "common/dem/state.hpp"
#include "common/dem/thread_team.hpp"
#include "common/util/result.hpp"

namespace sj::dem {

struct Dynamics {
  SystemState s;            // storage order; s.contacts unused (the history lives in ut)
  std::vector<int64_t> id;  // storage index -> original disk index
  LeesEdwardsBox box;
  NeighborList list;
  ForceOutput f;  // forces at the current positions and predicted velocities
  std::vector<double> vx_pred, vy_pred;
  // Frictional path only (chosen once at load: params.mu > 0). ut is the tangential history and
  // vt the slip velocity of the last evaluation, per near pair, aligned with list.near_partner;
  // *_next receive each evaluation's results and become the state's only in a time step.
  bool frictional = false;
  std::vector<double> ut, ut_next, vt, vt_next;
  std::vector<double> d_omega_pred;  // diameter times predicted spin (drift.hpp)
  std::vector<double> inv_inertia;   // 1 / I per disk, storage order (I = m sigma^2 / 8)
  ForceWorkspace ws;
  ContactParams params;
  double gamma_dot = 0;  // 0 gives plain damped dynamics (QS relaxation)
  double dt = 0.05;
  int threads = 1;
  // The threads that run the parts (null on one thread). Shared, so a copy of a Dynamics runs on
  // the same team; the team takes one job at a time.
  std::shared_ptr<ThreadTeam> team;
  int64_t steps = 0;
  // Inside sllod_steps only: the next step's first half is done but for the list's shared runs
  // (integrator.hpp).
  bool drifted_ahead = false;
  std::string failure;  // set by a step that found the run untrustworthy
};

// What one evaluation measured when asked to sample.
struct StepSample {
  ContactSums contacts;
  KineticSums kinetic;
};

// Takes a public-order state in; the skin is chosen for the run (docs/engine.md "Neighbour list").
Status load_dynamics(Dynamics& d, const SystemState& state, const ContactParams& params,
                     double gamma_dot, double dt, int threads, double skin);

// The state back in original disk order.
SystemState export_state(const Dynamics& d);

// Block boundary: re-sort disks by cell, rebuild the list and evaluate forces from (r, p, omega,
// u_t) alone. A run and its resumption from a checkpoint therefore see the same numbers from here.
Status begin_block(Dynamics& d);

// Forces at the current positions with velocities = momenta and spins as they are (used after
// external moves and at block starts), with the history as it is. Never advances the history;
// the slip velocities it measured become the reference of the next step's trapezoid.
Status refresh_forces(Dynamics& d, StepSample* sample);

// The kernels' read-only view of the working system: positions, predicted velocities, diameters.
ForceInput force_input(const Dynamics& d);

// One force evaluation at the current positions and predicted velocities (the integrator's),
// with the history stepped by d.dt; contact sums when asked. With kick, each disk also takes the
// time step's second half kick (momentum and spin) as soon as its force is final.
void compute_forces(Dynamics& d, ContactSums* sums, bool kick);

// Kinetic sums of the current momenta and spins (the rotational part on the frictional path).
KineticSums kinetic_of(const Dynamics& d);

// Prunes the near list at the current positions, carrying the history over (it is aligned with
// the near list: prune the list of a Dynamics only through here).
void prune_list(Dynamics& d);

// Rebuilds the list in the current storage order, carrying the per-pair history over.
Status rebuild_list(Dynamics& d);

// After an external move: rebuild the list if the move may have broken it, then refresh forces.
Status forces_after_move(Dynamics& d);

// Kinetic energy, translational plus rotational (I = m sigma^2 / 8), total.
double kinetic_energy(const Dynamics& d);

// Largest net force |F_i| and (frictional path) largest torque |tau_i| over the disks, from the
// last evaluation: how far a configuration is from mechanical equilibrium. A NaN counts as
// infinite (force_peaks).
struct Residual {
  double force = 0, torque = 0;
  double worst() const { return force > torque ? force : torque; }
};
Residual residual(const Dynamics& d);

// First disk with a non-finite position, momentum or spin, or -1 (original index).
int64_t first_non_finite(const Dynamics& d);

}  // namespace sj::dem
