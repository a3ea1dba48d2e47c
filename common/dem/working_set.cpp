// Loading, exporting, re-sorting and force evaluation of the working system (working_set.hpp).
#include "common/dem/working_set.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <initializer_list>

#include "common/dem/contact_history.hpp"
#include "common/dem/observables.hpp"

namespace sj::dem {
namespace {

void permute(SystemState& s, std::vector<int64_t>& id, const std::vector<int64_t>& perm) {
  auto apply = [&](std::vector<double>& v) {
    std::vector<double> out(v.size());
    for (size_t k = 0; k < perm.size(); ++k) out[k] = v[perm[k]];
    v.swap(out);
  };
  for (auto* v : {&s.x, &s.y, &s.px, &s.py, &s.omega, &s.diameter}) apply(*v);
  std::vector<int64_t> new_id(perm.size());
  for (size_t k = 0; k < perm.size(); ++k) new_id[k] = id[perm[k]];
  id.swap(new_id);
}

// Moment of inertia of a uniform disk of mass 1 (model.md default).
inline double inv_inertia(double diameter) { return 8.0 / (diameter * diameter); }

// Spare capacity after each per-disk array that the parts write every step, with two parts or
// more. A core streaming to the end of its range prefetches past it; past an array's end lies the
// next allocation, whose head is part 0's range, the other core's, and every line it loses there
// costs that core a miss. bench/shared_stream: two cores streaming adjacent ranges ran 1.2x
// slower than on arrays of their own, and spacing mended the core whose range no longer followed
// the other's. N = 4000 on 2 threads, whole job: 1.04-1.06x (mu = 0 and 0.4, ab.py, 2026-12-18);
// N = 16000 unchanged; the same for the tangential history arrays gave nothing (0.98-0.99x).
// Only up to kRoomMaxDisks: each block start reallocates the arrays (export_state makes them
// anew), and at 1,024,000 disks on 2 threads those copies raised peak RSS from 271 to 295 MB;
// at 64000 the room changed nothing (ab.py, 2 threads, 1.00x).
// The ranges' shared bound inside each array remains. Capacity only: no index, size or result
// changes.
constexpr size_t kArrayRoom = 512;  // doubles: 4 KB
constexpr size_t kRoomMaxDisks = 16384;

void leave_room_after_arrays(Dynamics& d) {
  if (d.list.partitions < 2 || d.s.size() > kRoomMaxDisks) return;
  for (std::vector<double>* v : {&d.s.x, &d.s.y, &d.s.px, &d.s.py, &d.s.omega, &d.vx_pred,
                                 &d.vy_pred, &d.d_omega_pred, &d.f.fx, &d.f.fy, &d.f.torque}) {
    if (!v->empty()) v->reserve(v->size() + kArrayRoom);
  }
}

// After list work done in outer order: the history (outer order, pairs with history kept in the
// near list) becomes the state's in near order; pairs that left the near list lose theirs, which
// is exact since they are out of contact (no history, no slip). The next evaluation writes every
// near pair's outputs.
void adopt_history(Dynamics& d, const std::vector<double>& ut, const std::vector<double>& vt) {
  d.ut = outer_to_near(d.list, ut);
  d.vt = outer_to_near(d.list, vt);
  d.ut_next.assign(d.ut.size(), 0.0);
  d.vt_next.assign(d.vt.size(), 0.0);
}

// Before the cross lists are rebuilt (at each prune), the thread ranges follow the speed each
// part showed since the last prune. Where they lie changes no result bit.
void rebalance_parts(Dynamics& d) {
  if (d.list.partitions < 2 || int(d.ws.part_seconds.size()) != d.list.partitions) return;
  d.list.part_bounds = balanced_bounds(d.list.part_bounds, d.ws.part_seconds);
  d.ws.part_seconds.assign(d.list.partitions, 0.0);
}

// The near list is pruned when the displacement bound says it may miss a contact.
void prune_if_needed(Dynamics& d) {
  if (!needs_prune(d.list, d.s.strain)) return;
  rebalance_parts(d);
  prune_list(d);
}

// The history must match the near list it is aligned with, or the kernel reads past its end.
void check_history_alignment(const Dynamics& d) {
  if (d.ut.size() == d.list.near_pairs() && d.vt.size() == d.list.near_pairs()) return;
  std::fprintf(stderr,
               "shearjam engine bug: tangential history of %zu pairs for a near list of %zu "
               "(the list was pruned without prune_list)\n",
               d.ut.size(), d.list.near_pairs());
  std::abort();
}

// One force evaluation; history step dt_history (0: no time step). On the frictional path the
// stick rule's history goes to ut_next and the slip velocities to vt_next. kick: the time step's
// second half kick, fused into the force loop (may be null).
void evaluate(Dynamics& d, ContactSums* sums, double dt_history, const HalfKick* kick) {
  if (d.frictional) {
    d.ut_next.resize(d.ut.size());
    d.vt_next.resize(d.vt.size());
  }
  prune_if_needed(d);
  if (d.frictional) {
    check_history_alignment(d);
    const FrictionInput fr{d.d_omega_pred.data(), d.ut.data(),      d.vt.data(),
                           d.ut_next.data(),      d.vt_next.data(), dt_history};
    if (sums) {
      frictional_forces<true>(force_input(d), fr, d.list, d.box, d.params, d.gamma_dot, d.f, sums,
                              kick, d.ws);
    } else {
      frictional_forces<false>(force_input(d), fr, d.list, d.box, d.params, d.gamma_dot, d.f,
                               nullptr, kick, d.ws);
    }
  } else if (sums) {
    frictionless_forces<true>(force_input(d), d.list, d.box, d.params, d.gamma_dot, d.f, sums, kick,
                              d.ws);
  } else {
    frictionless_forces<false>(force_input(d), d.list, d.box, d.params, d.gamma_dot, d.f, nullptr,
                               kick, d.ws);
  }
}

// A state in original order becomes the working system: sorted by cell, listed, history imported,
// forces from (r, p, omega, history) alone.
Status start_from(Dynamics& d, SystemState canonical) {
  const int64_t n = int64_t(canonical.size());
  double d_max = 0;
  for (double v : canonical.diameter) d_max = std::max(d_max, v);
  std::vector<TangentialContact> contacts;
  contacts.swap(canonical.contacts);
  d.s = std::move(canonical);
  d.id.resize(n);
  for (int64_t i = 0; i < n; ++i) d.id[i] = i;
  permute(d.s, d.id, spatial_order(d.s.x.data(), d.s.y.data(), n, d.s.L, d_max + d.list.skin));
  d.box.set_strain(d.s.strain);
  if (auto st = build_neighbor_list(d.s.x.data(), d.s.y.data(), d.s.diameter.data(), n, d.box,
                                    d.s.strain, d.list, nullptr, d.team.get());
      !st.ok())
    return st;
  if (d.frictional) {
    std::vector<double> ut;  // outer order
    import_contacts(contacts, d.id, d.list, ut);
    // The build pruned before the history was known: prune again so contacts keep their slots.
    prune_near_list(d.s.x.data(), d.s.y.data(), d.s.diameter.data(), n, d.box, d.s.strain, d.list,
                    ut.data(), d.team.get());
    adopt_history(d, ut, std::vector<double>(ut.size(), 0.0));
    d.inv_inertia.resize(n);
    for (int64_t i = 0; i < n; ++i) d.inv_inertia[i] = inv_inertia(d.s.diameter[i]);
  }
  const Status st = refresh_forces(d, nullptr);
  leave_room_after_arrays(d);
  return st;
}

}  // namespace

ForceInput force_input(const Dynamics& d) {
  return ForceInput{d.s.x.data(),     d.s.y.data(),        d.vx_pred.data(),
                    d.vy_pred.data(), d.s.diameter.data(), int64_t(d.s.size())};
}

void prune_list(Dynamics& d) {
  const int64_t n = int64_t(d.s.size());
  if (!d.frictional) {
    prune_near_list(d.s.x.data(), d.s.y.data(), d.s.diameter.data(), n, d.box, d.s.strain, d.list,
                    nullptr, d.team.get());
    return;
  }
  const std::vector<double> ut = near_to_outer(d.list, d.ut), vt = near_to_outer(d.list, d.vt);
  prune_near_list(d.s.x.data(), d.s.y.data(), d.s.diameter.data(), n, d.box, d.s.strain, d.list,
                  ut.data(), d.team.get());
  adopt_history(d, ut, vt);
}

Status rebuild_list(Dynamics& d) {
  const int64_t n = int64_t(d.s.size());
  rebalance_parts(d);
  std::vector<int32_t> old_start, old_partner;
  std::vector<double> ut, vt;  // outer order of the list being replaced
  if (d.frictional) {
    old_start = d.list.row_start;
    old_partner = d.list.partner;
    ut = near_to_outer(d.list, d.ut);
    vt = near_to_outer(d.list, d.vt);
  }
  if (auto st = build_neighbor_list(d.s.x.data(), d.s.y.data(), d.s.diameter.data(), n, d.box,
                                    d.s.strain, d.list, nullptr, d.team.get());
      !st.ok())
    return st;
  if (d.frictional) {
    carry_pair_values(old_start, old_partner, d.list, {&ut, &vt});
    prune_near_list(d.s.x.data(), d.s.y.data(), d.s.diameter.data(), n, d.box, d.s.strain, d.list,
                    ut.data(), d.team.get());
    adopt_history(d, ut, vt);
  }
  return Ok{};
}

Status load_dynamics(Dynamics& d, const SystemState& state, const ContactParams& params,
                     double gamma_dot, double dt, int threads, double skin) {
  // One copy of the input (start_from sorts it into d.s): at a million disks each extra copy of
  // the state is 48 bytes per disk of peak memory.
  SystemState canonical = state;
  const size_t n = state.size();
  if (canonical.omega.size() != n) canonical.omega.assign(n, 0.0);
  d.s = SystemState{};
  d.params = params;
  d.gamma_dot = gamma_dot;
  d.dt = dt;
  d.threads = std::max(1, threads);
  d.list = NeighborList{};
  d.list.skin = skin;
  d.list.partitions = d.threads;
  if (d.threads == 1) {
    d.team.reset();
  } else if (!d.team || d.team->size() != d.threads) {
    d.team = std::make_shared<ThreadTeam>(d.threads);
  }
  d.ws.team = d.team.get();
  d.box = LeesEdwardsBox(state.L, state.strain);
  d.frictional = params.mu > 0;
  d.list.slots = d.frictional;  // only the tangential history lives in outer slots
  d.ut.clear();
  d.vt.clear();
  d.failure.clear();
  return start_from(d, std::move(canonical));
}

SystemState export_state(const Dynamics& d) {
  SystemState out;
  const size_t n = d.s.size();
  resize_state(out, n);
  for (size_t k = 0; k < n; ++k) {
    const int64_t i = d.id[k];
    out.x[i] = d.s.x[k];
    out.y[i] = d.s.y[k];
    out.px[i] = d.s.px[k];
    out.py[i] = d.s.py[k];
    out.omega[i] = d.s.omega[k];
    out.diameter[i] = d.s.diameter[k];
  }
  out.L = d.s.L;
  out.strain = d.s.strain;
  out.time = d.s.time;
  if (d.frictional) out.contacts = export_contacts(near_to_outer(d.list, d.ut), d.id, d.list);
  return out;
}

// Sorting from the original order makes the storage order a function of positions only.
Status begin_block(Dynamics& d) { return start_from(d, export_state(d)); }

void compute_forces(Dynamics& d, ContactSums* sums, bool kick) {
  if (!kick) return evaluate(d, sums, d.dt, nullptr);
  const HalfKick k{d.s.px.data(),        d.s.py.data(), d.s.omega.data(),
                   d.inv_inertia.data(), 0.5 * d.dt,    d.gamma_dot};
  evaluate(d, sums, d.dt, &k);
}

KineticSums kinetic_of(const Dynamics& d) {
  const int64_t n = int64_t(d.s.size());
  return kinetic_sums(d.s.px.data(), d.s.py.data(), d.frictional ? d.s.omega.data() : nullptr,
                      d.s.diameter.data(), n, d.team.get());
}

Status refresh_forces(Dynamics& d, StepSample* sample) {
  d.vx_pred = d.s.px;
  d.vy_pred = d.s.py;
  if (d.frictional) {
    d.d_omega_pred.resize(d.s.size());
    for (size_t i = 0; i < d.s.size(); ++i) d.d_omega_pred[i] = d.s.diameter[i] * d.s.omega[i];
  }
  evaluate(d, sample ? &sample->contacts : nullptr, 0.0, nullptr);
  if (d.frictional) d.vt.swap(d.vt_next);
  if (sample) sample->kinetic = kinetic_of(d);
  return Ok{};
}

Status forces_after_move(Dynamics& d) {
  if (needs_rebuild(d.list, d.s.strain)) {
    if (auto st = rebuild_list(d); !st.ok()) return st;
  }
  return refresh_forces(d, nullptr);
}

double kinetic_energy(const Dynamics& d) {
  double ke = 0;
  for (size_t i = 0; i < d.s.size(); ++i) ke += d.s.px[i] * d.s.px[i] + d.s.py[i] * d.s.py[i];
  if (d.frictional) {
    for (size_t i = 0; i < d.s.size(); ++i)
      ke += d.s.omega[i] * d.s.omega[i] / inv_inertia(d.s.diameter[i]);
  }
  return 0.5 * ke;
}

Residual residual(const Dynamics& d) {
  const ForcePeaks p = force_peaks(d.f.fx.data(), d.f.fy.data(),
                                   d.frictional ? d.f.torque.data() : nullptr, int64_t(d.s.size()));
  return Residual{std::sqrt(p.f2), p.torque};
}

int64_t first_non_finite(const Dynamics& d) {
  int64_t worst = -1;
  for (size_t k = 0; k < d.s.size(); ++k) {
    if (!std::isfinite(d.s.x[k]) || !std::isfinite(d.s.y[k]) || !std::isfinite(d.s.px[k]) ||
        !std::isfinite(d.s.py[k]) || !std::isfinite(d.s.omega[k])) {
      if (worst < 0 || d.id[k] < worst) worst = d.id[k];
    }
  }
  return worst;
}

}  // namespace sj::dem
