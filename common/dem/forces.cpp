// The force loop, written once for both contact laws (kFric chooses at compile time, so a mu = 0
// run compiles to the frictionless loop with no tangential work). Serial: fused pair evaluation
// with third-law scatter. Threaded: pair results into per-pair buffers, then a gather in exactly
// the serial summation order, so both give bitwise the same forces, torques and stresses.
#include "common/dem/forces.hpp"

#include <cmath>

#include "common/dem/contact_law.hpp"

namespace sj::dem {
namespace {

// One listed pair: returns false when not in contact. f* is the force on i, ft its tangential
// scalar along t_ij (frictional kernel only).
struct PairResult {
  double fx, fy, ft, delta_ratio, dx, dy;
};

struct NoFriction {};

template <bool kFric, class Fric>
inline bool evaluate_pair(const ForceInput& in, const Fric& fr, const LeesEdwardsBox& box,
                          const ContactParams& p, double gamma_dot, int64_t k, int64_t j, double xi,
                          double yi, double vxi, double vyi, double di, double wi, PairResult& r) {
  double dx = xi - in.x[j], dy = yi - in.y[j];
  box.minimum_image(dx, dy);
  const double sigma_ij = 0.5 * (di + in.diameter[j]);
  const double r2 = dx * dx + dy * dy;
  if (r2 >= sigma_ij * sigma_ij) {
    if constexpr (kFric) {  // the contact broke (or never was): history dropped
      fr.ut_out[k] = 0.0;
      fr.vt_out[k] = 0.0;
    }
    return false;
  }
  const double dist = std::sqrt(r2);
  const double inv = 1.0 / dist;
  const double nx = dx * inv, ny = dy * inv;
  // Lab-frame relative velocity: peculiar difference plus the streaming difference gamma_dot*y_ij
  // (continuous across the seam because y_ij is the minimum image).
  const double vx = vxi - in.vx[j] + gamma_dot * dy;
  const double vy = vyi - in.vy[j];
  const double fn = normal_force(sigma_ij - dist, vx * nx + vy * ny, p.k_n, p.eta_n);
  if constexpr (kFric) {
    // t_ij = (-n_y, n_x); slip of the contact point with counter-clockwise spins (model.md).
    const double v_t = -vx * ny + vy * nx - 0.5 * (di * wi + in.diameter[j] * fr.omega[j]);
    const double du = 0.5 * fr.dt * (fr.vt_in[k] + v_t);
    const TangentialResult t = tangential_force(fr.ut_in[k], du, v_t, fn, p.k_t, p.eta_t, p.mu);
    fr.ut_out[k] = t.u_next;
    fr.vt_out[k] = v_t;
    r.ft = t.f_t;
    r.fx = fn * nx - t.f_t * ny;
    r.fy = fn * ny + t.f_t * nx;
  } else {
    (void)k;
    (void)wi;
    r.fx = fn * nx;
    r.fy = fn * ny;
  }
  r.delta_ratio = (sigma_ij - dist) / sigma_ij;
  r.dx = dx;
  r.dy = dy;
  return true;
}

inline void add_sample(ContactSums& s, const PairResult& r, int64_t i, int64_t j) {
  s.sxx += r.dx * r.fx;
  s.sxy += r.dx * r.fy;
  s.syx += r.dy * r.fx;
  s.syy += r.dy * r.fy;
  ++s.contacts;
  if (r.delta_ratio > s.max_overlap_ratio) {
    s.max_overlap_ratio = r.delta_ratio;
    s.max_overlap_i = i;
    s.max_overlap_j = j;
  }
}

// Folds chunk partials in chunk order; strict '>' keeps the first maximum, as the serial loop.
inline void fold(ContactSums& total, const ContactSums& c) {
  total.sxx += c.sxx;
  total.sxy += c.sxy;
  total.syx += c.syx;
  total.syy += c.syy;
  total.contacts += c.contacts;
  if (c.max_overlap_ratio > total.max_overlap_ratio) {
    total.max_overlap_ratio = c.max_overlap_ratio;
    total.max_overlap_i = c.max_overlap_i;
    total.max_overlap_j = c.max_overlap_j;
  }
}

// Torque on a disk of diameter d from tangential scalar ft: -(d/2) ft for both disks of the pair
// (model.md). One expression, used by the scatter and the gather alike.
inline double torque_of(double d, double ft) { return -(0.5 * d) * ft; }

template <bool kFric, bool kSample, class Fric>
void serial_forces(const ForceInput& in, const Fric& fr, const NeighborList& list,
                   const LeesEdwardsBox& box, const ContactParams& p, double gamma_dot,
                   ForceOutput& out, ContactSums* sums) {
  double* fx = out.fx.data();
  double* fy = out.fy.data();
  double* tq = kFric ? out.torque.data() : nullptr;
  const int32_t* start = list.near_start.data();
  const int32_t* partner = list.near_partner.data();
  const int32_t* slot = list.near_slot.data();
  ContactSums total, chunk;
  PairResult r;
  for (int64_t i = 0; i < in.n; ++i) {
    const double xi = in.x[i], yi = in.y[i], vxi = in.vx[i], vyi = in.vy[i], di = in.diameter[i];
    double wi = 0.0;
    if constexpr (kFric) wi = fr.omega[i];
    double fxi = 0.0, fyi = 0.0, ti = 0.0;
    for (int32_t q = start[i]; q < start[i + 1]; ++q) {
      const int64_t j = partner[q];
      const int64_t k = kFric ? slot[q] : 0;
      if (!evaluate_pair<kFric>(in, fr, box, p, gamma_dot, k, j, xi, yi, vxi, vyi, di, wi, r)) continue;
      if constexpr (kSample) add_sample(chunk, r, i, j);
      fxi += r.fx;
      fyi += r.fy;
      fx[j] -= r.fx;
      fy[j] -= r.fy;
      if constexpr (kFric) {
        ti += torque_of(di, r.ft);
        tq[j] += torque_of(in.diameter[j], r.ft);
      }
    }
    fx[i] += fxi;
    fy[i] += fyi;
    if constexpr (kFric) tq[i] += ti;
    if constexpr (kSample) {
      if ((i + 1) % kRowChunk == 0 || i + 1 == in.n) {
        fold(total, chunk);
        chunk = ContactSums{};
      }
    }
  }
  if constexpr (kSample) *sums = total;
}

template <bool kFric, bool kSample, class Fric>
void threaded_forces(const ForceInput& in, const Fric& fr, const NeighborList& list,
                     const LeesEdwardsBox& box, const ContactParams& p, double gamma_dot,
                     ForceOutput& out, ContactSums* sums, int threads, ForceWorkspace& ws) {
  const int64_t npairs = int64_t(list.near_pairs());
  ws.pair_fx.resize(npairs);
  ws.pair_fy.resize(npairs);
  if constexpr (kFric) ws.pair_ft.resize(npairs);
  const int64_t nchunks = (in.n + kRowChunk - 1) / kRowChunk;
  if constexpr (kSample) ws.chunk_sums.assign(nchunks, ContactSums{});
  const int32_t* start = list.near_start.data();
  const int32_t* partner = list.near_partner.data();
  const int32_t* slot = list.near_slot.data();

#pragma omp parallel for schedule(static) num_threads(threads)
  for (int64_t c = 0; c < nchunks; ++c) {
    PairResult r;
    const int64_t end = std::min(in.n, (c + 1) * kRowChunk);
    for (int64_t i = c * kRowChunk; i < end; ++i) {
      const double xi = in.x[i], yi = in.y[i], vxi = in.vx[i], vyi = in.vy[i], di = in.diameter[i];
      double wi = 0.0;
      if constexpr (kFric) wi = fr.omega[i];
      for (int32_t k = start[i]; k < start[i + 1]; ++k) {
        const int64_t j = partner[k];
        const int64_t h = kFric ? slot[k] : 0;
        const bool on = evaluate_pair<kFric>(in, fr, box, p, gamma_dot, h, j, xi, yi, vxi, vyi, di, wi, r);
        if (!on) {
          // +0.0 for a pair out of contact lets the gather add it without a branch (a
          // mispredicted branch per pair cost more than the whole pair pass). Adding +0.0 or
          // -0.0 never changes a sum that starts at +0.0, so the bits equal the serial path's.
          ws.pair_fx[k] = 0.0;
          ws.pair_fy[k] = 0.0;
          if constexpr (kFric) ws.pair_ft[k] = 0.0;
          continue;
        }
        ws.pair_fx[k] = r.fx;
        ws.pair_fy[k] = r.fy;
        if constexpr (kFric) ws.pair_ft[k] = r.ft;
        if constexpr (kSample) add_sample(ws.chunk_sums[c], r, i, j);
      }
    }
  }

  // Gather in the serial order: first the scatters from earlier rows (ascending), then the own row.
  double* fx = out.fx.data();
  double* fy = out.fy.data();
  double* tq = kFric ? out.torque.data() : nullptr;
  const int32_t* in_start = list.in_start.data();
  const int32_t* in_pair = list.in_pair.data();
#pragma omp parallel for schedule(static) num_threads(threads)
  for (int64_t i = 0; i < in.n; ++i) {
    const double di = in.diameter[i];
    double ax = 0.0, ay = 0.0, at = 0.0;
    for (int32_t a = in_start[i]; a < in_start[i + 1]; ++a) {
      const int32_t k = in_pair[a];
      ax -= ws.pair_fx[k];
      ay -= ws.pair_fy[k];
      if constexpr (kFric) at += torque_of(di, ws.pair_ft[k]);
    }
    double bx = 0.0, by = 0.0, bt = 0.0;
    for (int32_t k = start[i]; k < start[i + 1]; ++k) {
      bx += ws.pair_fx[k];
      by += ws.pair_fy[k];
      if constexpr (kFric) bt += torque_of(di, ws.pair_ft[k]);
    }
    fx[i] = ax + bx;
    fy[i] = ay + by;
    if constexpr (kFric) tq[i] = at + bt;
  }
  if constexpr (kSample) {
    ContactSums total;
    for (const auto& c : ws.chunk_sums) fold(total, c);
    *sums = total;
  }
}

}  // namespace

template <bool kSample>
void frictionless_forces(const ForceInput& in, const NeighborList& list, const LeesEdwardsBox& box,
                         const ContactParams& p, double gamma_dot, ForceOutput& out,
                         ContactSums* sums, int threads, ForceWorkspace& ws) {
  out.fx.assign(in.n, 0.0);
  out.fy.assign(in.n, 0.0);
  const NoFriction none;
  if (threads <= 1) {
    serial_forces<false, kSample>(in, none, list, box, p, gamma_dot, out, sums);
  } else {
    threaded_forces<false, kSample>(in, none, list, box, p, gamma_dot, out, sums, threads, ws);
  }
}

template <bool kSample>
void frictional_forces(const ForceInput& in, const FrictionInput& fr, const NeighborList& list,
                       const LeesEdwardsBox& box, const ContactParams& p, double gamma_dot,
                       ForceOutput& out, ContactSums* sums, int threads, ForceWorkspace& ws) {
  out.fx.assign(in.n, 0.0);
  out.fy.assign(in.n, 0.0);
  out.torque.assign(in.n, 0.0);
  if (threads <= 1) {
    serial_forces<true, kSample>(in, fr, list, box, p, gamma_dot, out, sums);
  } else {
    threaded_forces<true, kSample>(in, fr, list, box, p, gamma_dot, out, sums, threads, ws);
  }
}

#define SJ_INSTANTIATE(kS)                                                                          \
  template void frictionless_forces<kS>(const ForceInput&, const NeighborList&, const LeesEdwardsBox&, \
                                        const ContactParams&, double, ForceOutput&, ContactSums*, int, \
                                        ForceWorkspace&);                                             \
  template void frictional_forces<kS>(const ForceInput&, const FrictionInput&, const NeighborList&,  \
                                      const LeesEdwardsBox&, const ContactParams&, double,           \
                                      ForceOutput&, ContactSums*, int, ForceWorkspace&);
SJ_INSTANTIATE(true)
SJ_INSTANTIATE(false)
#undef SJ_INSTANTIATE

}  // namespace sj::dem
