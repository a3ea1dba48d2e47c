// The working system of a run: the state in cache-friendly storage order, its box, neighbour
// list, forces and the velocity-Verlet SLLOD step (docs/engine.md "Integrator").
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "common/dem/box.hpp"
#include "common/dem/contact_params.hpp"
#include "common/dem/forces.hpp"
#include "common/dem/neighbor_list.hpp"
#include "common/dem/observables.hpp"
#include "common/dem/state.hpp"
#include "common/util/result.hpp"

namespace sj::dem {

struct Dynamics {
  SystemState s;              // storage order; s.contacts unused (the history lives in ut)
  std::vector<int64_t> id;    // storage index -> original disk index
  LeesEdwardsBox box;
  NeighborList list;
  ForceOutput f;              // forces at the current positions and predicted velocities
  std::vector<double> vx_pred, vy_pred;
  // Frictional path only (chosen once at load: params.mu > 0). ut is the tangential history per
  // listed pair, aligned with list.partner; ut_next receives each evaluation's updated history
  // and becomes ut only in a time step.
  bool frictional = false;
  std::vector<double> ut, ut_next;
  std::vector<double> omega_pred;
  std::vector<double> inv_inertia;  // 1 / I per disk, storage order (I = m sigma^2 / 8)
  ForceWorkspace ws;
  ContactParams params;
  double gamma_dot = 0;       // 0 gives plain damped dynamics (QS relaxation)
  double dt = 0.05;
  int threads = 1;
  int64_t steps = 0;
  std::string failure;        // set by a step that found the run untrustworthy
};

// What one step measured when asked to sample.
struct StepSample {
  ContactSums contacts;
  KineticSums kinetic;
};

// Takes a public-order state in; the skin is chosen for the run (docs/engine.md "Neighbour list").
Status load_dynamics(Dynamics& d, const SystemState& state, const ContactParams& params,
                     double gamma_dot, double dt, int threads, double skin);

// The state back in original disk order.
SystemState export_state(const Dynamics& d);

// Block boundary: re-sort disks by cell, rebuild the list and evaluate forces from (r, p) alone.
// A run and its resumption from a checkpoint therefore see the same numbers from here on.
Status begin_block(Dynamics& d);

// One velocity-Verlet step of the SLLOD equations. Returns false (and sets d.failure) when a disk
// runs away. With a sample, fills the contact and kinetic sums of the step's end state.
bool sllod_step(Dynamics& d, StepSample* sample);

// Forces at the current positions with velocities = momenta and spins as they are (used after
// external moves). Never advances the history (the stick rule's result lands in ut_next only).
Status refresh_forces(Dynamics& d, StepSample* sample);

// Applies an affine shear step x += dgamma * y (QS) and advances the strain; on the frictional
// path the contacts' history takes the affine slip first (contact_history.hpp).
void affine_shear(Dynamics& d, double dgamma);

// After an external move: rebuild the list if the move may have broken it, then refresh forces.
Status forces_after_move(Dynamics& d);

// Kinetic energy, translational plus rotational (I = m sigma^2 / 8), total.
double kinetic_energy(const Dynamics& d);

// First disk with a non-finite position or momentum, or -1 (original index).
int64_t first_non_finite(const Dynamics& d);

}  // namespace sj::dem
