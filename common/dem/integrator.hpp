// The time step: velocity-Verlet SLLOD with the dashpot velocity predicted (docs/engine.md
// "Integrator", "Time step"), and the affine move of quasi-static shear.
#pragma once
#include "common/dem/working_set.hpp"

namespace sj::dem {

// A peculiar speed (or a contact point's speed from spin, |omega| sigma / 2) above this, in
// sigma_0 per time unit and times sqrt(k / k_n0) for stiffer springs (stability.hpp
// stiffest_spring), is a blown-up integration, not physics.
inline constexpr double kRunawaySpeed = 50.0;

// One velocity-Verlet step of the SLLOD equations. Returns false (and sets d.failure) when a disk
// runs away. With a sample, fills the contact and kinetic sums of the step's end state.
bool sllod_step(Dynamics& d, StepSample* sample);

// `count` steps, with the sample (if any) of the last one: the same bits as `count` calls of
// sllod_step. On one thread each step but the last also does the next step's first half inside
// its force loop, behind the kick, saving a pass over the disks; between such steps the state is
// half a step on, which is why only this loop, and not its caller, may run them.
bool sllod_steps(Dynamics& d, int64_t count, StepSample* sample);

// Applies an affine shear step x += dgamma * y (QS) and advances the strain; on the frictional
// path the contacts' history takes the affine slip first (contact_history.hpp).
void affine_shear(Dynamics& d, double dgamma);

}  // namespace sj::dem
