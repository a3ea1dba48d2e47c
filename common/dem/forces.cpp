// The force loop, written once for both contact laws (kFric chooses at compile time, so a mu = 0
// run compiles to the frictionless loop with no tangential work), in three stages per block of
// rows (docs/engine.md "Force kernel"):
//   gather   per listed pair: minimum image, squared distance, relative velocity (scalar, the
//            loads are indexed);
//   math     per pair, from structure-of-arrays buffers: sqrt, 1/r, the contact law, masked to 0
//            out of contact. No loads by index and no branches, so it vectorizes; the square root
//            and the division are the cost of a pair, and their vector forms do 2, 4 or 8 pairs
//            at the price of one. Compiled for SSE2, AVX2 and AVX-512, chosen at run time; IEEE
//            sqrt, division, products and sums give the same bits in every width (no FMA).
//   scatter  in the canonical order (rows ascending, partners ascending): row sums, third-law
//            scatter, history, stress, and the fused half kick once a disk's force is final.
// Threads own contiguous ranges of rows (row_partition.hpp). A pair whose partner lies in a later
// range is evaluated twice, by its row's thread (for the row sum) and by the partner's owner
// before its own rows (for the scatter), so every force is summed by one thread in the serial
// order and the bits do not depend on the thread count. Pairs out of contact add +0.0, which
// leaves a sum that starts at +0.0 unchanged bit for bit (a torque formed from a sum of +0.0 is
// -0.0: finish_torques).
#include "common/dem/forces.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "common/dem/contact_law.hpp"
#include "common/dem/vector_width.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

namespace sj::dem {

void PairBlock::reserve(size_t m) {
  if (dx.size() >= m) return;
  for (auto* v :
       {&dx, &dy, &sigma, &rvx, &rvy, &spin, &ut, &vt, &fx, &fy, &ft, &u_next, &v_t, &ratio})
    v->resize(m);
}

namespace {

// Rows per block: the buffers of one block (about 150 pairs) stay in L1.
constexpr int64_t kBlockRows = 64;

struct NoFriction {
  const double* d_omega = nullptr;
  const double* ut_in = nullptr;
  const double* vt_in = nullptr;
  double* ut_out = nullptr;
  double* vt_out = nullptr;
  double dt = 0;
};

// Stage 1: m pairs (rows row[c], partners partner[c]) into buffer positions 0..m-1, in one loop
// over pairs. A loop per row would end on a branch that depends on the row's pair count (0 to 6,
// 2.3 on average), mispredicted about once a row; each misprediction discards the loads in flight
// (a few percent while the disks are in L2, up to double a row's cost once they come from L3:
// bench/force_footprint). The row's values are loaded per pair instead (L1 hits).
// kSigma: sigma_ij into the buffer too (systems whose list does not keep it, neighbor_list.hpp).
template <bool kFric, bool kSigma, class Fric>
inline void gather_pairs(const ForceInput& in, const Fric& fr, const LeesEdwardsBox box,
                         double gamma_dot, const int32_t* __restrict row,
                         const int32_t* __restrict partner, int64_t m, PairBlock& b) {
  const double* __restrict x = in.x;
  const double* __restrict y = in.y;
  const double* __restrict vx = in.vx;
  const double* __restrict vy = in.vy;
  const double* __restrict dia = in.diameter;
  double* __restrict bdx = b.dx.data();
  double* __restrict bdy = b.dy.data();
  double* __restrict bsig = b.sigma.data();
  double* __restrict bvx = b.rvx.data();
  double* __restrict bvy = b.rvy.data();
  double* __restrict bspin = b.spin.data();
  for (int64_t c = 0; c < m; ++c) {
    const int32_t i = row[c], j = partner[c];
    double dx = x[i] - x[j], dy = y[i] - y[j];
    // Most pairs are far from the seams: one test for both components, the full rule otherwise
    // (it leaves such a pair unchanged, so skipping it changes no bit).
    if (std::max(std::abs(dx), std::abs(dy)) > box.half_L) [[unlikely]]
      box.minimum_image(dx, dy);
    bdx[c] = dx;
    bdy[c] = dy;
    if constexpr (kSigma) bsig[c] = 0.5 * (dia[i] + dia[j]);
    // Lab-frame relative velocity: peculiar difference plus the streaming difference
    // gamma_dot*y_ij (continuous across the seam because y_ij is the minimum image).
    bvx[c] = vx[i] - vx[j] + gamma_dot * dy;
    bvy[c] = vy[i] - vy[j];
    // Slip of the contact point with counter-clockwise spins (model.md): the spin part.
    if constexpr (kFric) bspin[c] = 0.5 * (fr.d_omega[i] + fr.d_omega[j]);
  }
}

// The gather of buffer positions 0..m-1 (list pairs q0.. when the pairs are a stretch of the near
// list, q0 < 0 otherwise), and where the math finds their sigma_ij: the list's stretch where it
// keeps one, else computed here (the prune's expression, the same bits).
template <bool kFric, class Fric>
inline void gather_block(const ForceInput& in, const Fric& fr, const LeesEdwardsBox& box,
                         double gamma_dot, const NeighborList& list, const int32_t* row,
                         const int32_t* partner, int64_t m, int32_t q0, PairBlock& b) {
  if (q0 >= 0 && !list.near_sigma.empty()) {
    gather_pairs<kFric, false>(in, fr, box, gamma_dot, row, partner, m, b);
    b.sigma_src = list.near_sigma.data() + q0;
  } else {
    gather_pairs<kFric, true>(in, fr, box, gamma_dot, row, partner, m, b);
    b.sigma_src = b.sigma.data();
  }
}

inline bool in_contact(double r2, double sigma) { return !(r2 >= sigma * sigma); }

// Stage 2. f* is the force on i, ft its tangential scalar along t_ij = (-n_y, n_x); ratio is
// delta / sigma_ij. Out of contact: zero force, and no history or slip (the contact broke).
template <bool kFric, bool kSample>
[[gnu::always_inline]] inline void pair_math(PairBlock& b, int64_t m, const ContactParams& p,
                                             double dt) {
  double* __restrict fxo = b.fx.data();
  double* __restrict fyo = b.fy.data();
  double* __restrict fto = b.ft.data();
  double* __restrict uo = b.u_dst;
  double* __restrict vo = b.v_dst;
  double* __restrict ro = b.ratio.data();
  const double* __restrict dxs = b.dx.data();
  const double* __restrict dys = b.dy.data();
  const double* __restrict sig = b.sigma_src;
  const double* __restrict rvx = b.rvx.data();
  const double* __restrict rvy = b.rvy.data();
  const double* __restrict spin = b.spin.data();
  const double* __restrict ut = b.ut_src;
  const double* __restrict vt = b.vt_src;
  // No pair depends on another (the vectorizer's own analysis fails to see it through the
  // buffers, hence the pragma).
#pragma omp simd
  for (int64_t c = 0; c < m; ++c) {
    const double s = sig[c];
    const double r2 = dxs[c] * dxs[c] + dys[c] * dys[c];
    const bool on = in_contact(r2, s);
    const double dist = std::sqrt(r2);
    const double inv = 1.0 / dist;
    const double nx = dxs[c] * inv, ny = dys[c] * inv;
    const double vx = rvx[c], vy = rvy[c];
    const double fn = normal_force(s - dist, vx * nx + vy * ny, p.k_n, p.eta_n);
    if constexpr (kFric) {
      const double v_t = -vx * ny + vy * nx - spin[c];
      const double du = 0.5 * dt * (vt[c] + v_t);
      const TangentialResult t = tangential_force(ut[c], du, v_t, fn, p.k_t, p.eta_t, p.mu);
      fxo[c] = on ? fn * nx - t.f_t * ny : 0.0;
      fyo[c] = on ? fn * ny + t.f_t * nx : 0.0;
      fto[c] = on ? t.f_t : 0.0;
      uo[c] = on ? t.u_next : 0.0;
      vo[c] = on ? v_t : 0.0;
    } else {
      fxo[c] = on ? fn * nx : 0.0;
      fyo[c] = on ? fn * ny : 0.0;
    }
    if constexpr (kSample) ro[c] = (s - dist) / s;
  }
  if constexpr (kSample) {
    // A sampled step's contact count and largest overlap ratio: a count and a maximum do not
    // depend on the order they are taken in, so they are reduced here, in vector form, and not
    // in the ordered scatter, where they cost more than the stress sums (docs/performance.md).
    // A loop of their own: as reductions of the loop above they kept the frictional law from
    // vectorizing. A pair in contact has ratio >= +0.0: the maximum starts at +0.0, and a NaN
    // never enters it (the comparison is false), as in the serial rule.
    int64_t contacts = 0;
    double max_ratio = 0.0;
#pragma omp simd reduction(+ : contacts) reduction(max : max_ratio)
    for (int64_t c = 0; c < m; ++c) {
      const bool on = in_contact(dxs[c] * dxs[c] + dys[c] * dys[c], sig[c]);
      contacts += on;
      max_ratio = on && ro[c] > max_ratio ? ro[c] : max_ratio;
    }
    b.contacts = contacts;
    b.max_ratio = max_ratio;
  }
}

[[gnu::always_inline]] inline void math_normal_body(PairBlock& b, int64_t m,
                                                    const ContactParams& p) {
  pair_math<false, false>(b, m, p, 0.0);
}
[[gnu::always_inline]] inline void math_normal_sampled_body(PairBlock& b, int64_t m,
                                                            const ContactParams& p) {
  pair_math<false, true>(b, m, p, 0.0);
}
[[gnu::always_inline]] inline void math_frictional_body(PairBlock& b, int64_t m,
                                                        const ContactParams& p, double dt) {
  pair_math<true, false>(b, m, p, dt);
}
[[gnu::always_inline]] inline void math_frictional_sampled_body(PairBlock& b, int64_t m,
                                                                const ContactParams& p, double dt) {
  pair_math<true, true>(b, m, p, dt);
}
SJ_VECTOR_VARIANTS(void, math_normal, (PairBlock & b, int64_t m, const ContactParams& p), (b, m, p))
SJ_VECTOR_VARIANTS(void, math_normal_sampled, (PairBlock & b, int64_t m, const ContactParams& p),
                   (b, m, p))
SJ_VECTOR_VARIANTS(void, math_frictional,
                   (PairBlock & b, int64_t m, const ContactParams& p, double dt), (b, m, p, dt))
SJ_VECTOR_VARIANTS(void, math_frictional_sampled,
                   (PairBlock & b, int64_t m, const ContactParams& p, double dt), (b, m, p, dt))

template <bool kFric, bool kSample>
inline void run_math(PairBlock& b, int64_t m, const ContactParams& p, double dt) {
  if (m == 0) return;
  if constexpr (kFric) {
    kSample ? math_frictional_sampled(b, m, p, dt) : math_frictional(b, m, p, dt);
  } else {
    kSample ? math_normal_sampled(b, m, p) : math_normal(b, m, p);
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

// Torque on a disk of diameter d from the sum of the tangential scalars ft of its pairs:
// -(d/2) sum ft (model.md: -(d/2) ft from each pair, for both disks of the pair). The scatters add
// ft and each disk's sum becomes its torque once it is final (finish_torques): one product a disk
// instead of one a pair end, and no diameter load in the scatter. Since engine 0.3.0; before, each
// pair's -(d/2) ft was summed (other rounding). The step loop at mu = 0.4 runs 1.07x faster so
// (bench/friction_throughput/results.md, 2026-12-25).
inline double torque_of(double d, double ft_sum) { return -(0.5 * d) * ft_sum; }

// Rows [r0, r1), whose tangential sums are final: their torques.
[[gnu::always_inline]] inline void finish_torques(double* __restrict tq,
                                                  const double* __restrict dia, int64_t r0,
                                                  int64_t r1) {
#pragma omp simd
  for (int64_t i = r0; i < r1; ++i) tq[i] = torque_of(dia[i], tq[i]);
}

// The half kick of disks [begin, end), whose forces are final (element-wise, so vectorized).
[[gnu::always_inline]] inline void kick_range_body(const HalfKick& k, const double* fx_in,
                                                   const double* fy_in, const double* tq_in,
                                                   int64_t begin, int64_t end) {
  double* __restrict px = k.px;
  double* __restrict py = k.py;
  const double* __restrict fx = fx_in;
  const double* __restrict fy = fy_in;
  const double h = k.half_dt, g = k.gamma_dot;
#pragma omp simd
  for (int64_t i = begin; i < end; ++i) {
    const double pyn = py[i] + h * fy[i];
    px[i] = px[i] + h * (fx[i] - g * pyn);
    py[i] = pyn;
  }
  if (tq_in) {
    double* __restrict w = k.omega;
    const double* __restrict tq = tq_in;
    const double* __restrict inv_i = k.inv_inertia;
#pragma omp simd
    for (int64_t i = begin; i < end; ++i) w[i] += h * tq[i] * inv_i[i];
  }
}
SJ_VECTOR_VARIANTS(void, kick_range,
                   (const HalfKick& k, const double* fx, const double* fy, const double* tq,
                    int64_t begin, int64_t end),
                   (k, fx, fy, tq, begin, end))

struct Outputs {
  double* fx;
  double* fy;
  double* tq;
};

// The pairs from earlier ranges into range r: only their scatter onto the partners, which come
// first in each partner's serial sum. Their rows' threads write the history.
template <bool kFric, class Fric>
void incoming_pairs(const ForceInput& in, const Fric& fr, const NeighborList& list,
                    const LeesEdwardsBox& box, const ContactParams& p, double gamma_dot, int t,
                    PairBlock& b, const Outputs& o) {
  const int32_t begin = list.cross_start[t], end = list.cross_start[t + 1];
  for (int32_t a0 = begin; a0 < end; a0 += int32_t(kBlockRows)) {
    const int32_t a1 = std::min(end, a0 + int32_t(kBlockRows));
    b.reserve(size_t(a1 - a0));
    int32_t partner[kBlockRows];
    for (int32_t a = a0; a < a1; ++a) partner[a - a0] = list.near_partner[list.cross_pair[a]];
    gather_block<kFric>(in, fr, box, gamma_dot, list, &list.cross_row[a0], partner, a1 - a0, -1, b);
    if constexpr (kFric) {
      for (int32_t a = a0; a < a1; ++a) {
        b.ut[a - a0] = fr.ut_in[list.cross_pair[a]];
        b.vt[a - a0] = fr.vt_in[list.cross_pair[a]];
      }
    }
    // The history these pairs produce is their rows' thread's to write: into the buffers here.
    b.ut_src = b.ut.data();
    b.vt_src = b.vt.data();
    b.u_dst = b.u_next.data();
    b.v_dst = b.v_t.data();
    run_math<kFric, false>(b, a1 - a0, p, fr.dt);
    for (int32_t a = a0; a < a1; ++a) {
      const int64_t c = a - a0, j = list.near_partner[list.cross_pair[a]];
      o.fx[j] -= b.fx[c];
      o.fy[j] -= b.fy[c];
      if constexpr (kFric) o.tq[j] += b.ft[c];
    }
  }
}

// Pair c's part of a sampled step's stress partials, in the canonical order the caller keeps. A
// pair out of contact has zero force and adds +-0.0, which leaves these sums (they start at
// +0.0) unchanged bit for bit: no branch on contact.
[[gnu::always_inline]] inline void add_pair_stress(ContactSums& acc, const double* __restrict dx,
                                                   const double* __restrict dy,
                                                   const double* __restrict fx,
                                                   const double* __restrict fy, int64_t c) {
  acc.sxx += dx[c] * fx[c];
  acc.sxy += dx[c] * fy[c];
  acc.syx += dy[c] * fx[c];
  acc.syy += dy[c] * fy[c];
}

// A sampled block's contact count and largest overlap into the chunk's partial. The serial rule
// (a pair replaces the maximum only if strictly larger, so the first largest pair is kept) picks,
// within a block whose maximum beats the partial's, the block's first pair in contact with that
// ratio: the same pair. Rows and partners are those of buffer positions 0..m-1.
inline void add_block_overlaps(ContactSums& acc, const PairBlock& b, int64_t m, const int32_t* row,
                               const int32_t* partner) {
  if (m == 0) return;  // the pair math did not run: b's counts are an earlier block's
  acc.contacts += b.contacts;
  if (!(b.max_ratio > acc.max_overlap_ratio)) return;
  for (int64_t c = 0; c < m; ++c) {
    if (b.ratio[c] == b.max_ratio &&
        in_contact(b.dx[c] * b.dx[c] + b.dy[c] * b.dy[c], b.sigma_src[c])) {
      acc.max_overlap_ratio = b.max_ratio;
      acc.max_overlap_i = row[c];
      acc.max_overlap_j = partner[c];
      return;
    }
  }
}

// The pairs of a block from near pair q0 on are one stretch of the near-ordered history: the
// pair math reads and writes it in place.
inline void view_block_history(PairBlock& b, const FrictionInput& fr, int32_t q0) {
  b.ut_src = fr.ut_in + q0;
  b.vt_src = fr.vt_in + q0;
  b.u_dst = fr.ut_out + q0;
  b.v_dst = fr.vt_out + q0;
}

// Rows [begin, end) of one thread: their pair forces, the scatter onto partners below `end`,
// history, stress partials per chunk, and the kick of each block once its forces are final.
// The scatter loops per row (the row's sums in registers): the faster form while the system fits
// in L2 (own_pairs beyond; same bits). The gather is one loop over the block's pairs in both.
template <bool kFric, bool kSample, class Fric>
void own_rows(const ForceInput& in, const Fric& fr, const NeighborList& list,
              const LeesEdwardsBox& box_ref, const ContactParams& p, double gamma_dot, RowRange r,
              PairBlock& b, const Outputs& o, ContactSums* chunks, const HalfKick* kick_ptr,
              const FirstHalf* next, DriftPeaks& next_peaks) {
  // Local copies: a store to a force could alias a double in these structs as far as the
  // compiler knows, and it would reload them for every pair.
  const LeesEdwardsBox box = box_ref;
  const HalfKick kick = kick_ptr ? *kick_ptr : HalfKick{};
  const bool has_kick = kick_ptr != nullptr;
  const int32_t* __restrict start = list.near_start.data();
  const int32_t* __restrict partner = list.near_partner.data();
  const double* __restrict dia = in.diameter;
  double* __restrict fx = o.fx;
  double* __restrict fy = o.fy;
  double* __restrict tq = o.tq;
  const int64_t end = r.end;
  ContactSums acc;  // the current chunk's partial, in registers (a chunk is in one range)
  for (int64_t r0 = r.begin, r1; r0 < end; r0 = r1) {
    // A block ends at a stress chunk's end at the latest (as in own_pairs).
    r1 = std::min({end, r0 + kBlockRows, (r0 / kRowChunk + 1) * kRowChunk});
    const int32_t q0 = start[r0];
    const int64_t m = start[r1] - q0;
    b.reserve(size_t(m));
    gather_block<kFric>(in, fr, box, gamma_dot, list, list.near_row.data() + q0, partner + q0, m,
                        q0, b);
    if constexpr (kFric) view_block_history(b, fr, q0);
    run_math<kFric, kSample>(b, m, p, fr.dt);
    const double* __restrict bfx = b.fx.data();  // indexed by q - q0 from here
    const double* __restrict bfy = b.fy.data();
    const double* __restrict bft = b.ft.data();
    const double* __restrict bdx = b.dx.data();
    const double* __restrict bdy = b.dy.data();
    for (int64_t i = r0; i < r1; ++i) {
      double fxi = 0.0, fyi = 0.0, ti = 0.0;
      for (int32_t q = start[i]; q < start[i + 1]; ++q) {
        const int64_t j = partner[q], c = q - q0;
        fxi += bfx[c];
        fyi += bfy[c];
        if (j < end) {  // else the partner's owner scatters it (incoming_pairs)
          fx[j] -= bfx[c];
          fy[j] -= bfy[c];
          if constexpr (kFric) tq[j] += bft[c];
        }
        if constexpr (kFric) ti += bft[c];
        if constexpr (kSample) add_pair_stress(acc, bdx, bdy, bfx, bfy, c);
      }
      fx[i] += fxi;
      fy[i] += fyi;
      if constexpr (kFric) tq[i] += ti;
    }
    if constexpr (kSample) {
      add_block_overlaps(acc, b, m, list.near_row.data() + q0, partner + q0);
      if (r1 % kRowChunk == 0 || r1 == end) {
        chunks[(r1 - 1) / kRowChunk] = acc;
        acc = ContactSums{};
      }
    }
    // Later blocks reach only partners beyond r1: the forces of [r0, r1) are final.
    if constexpr (kFric) finish_torques(tq, dia, r0, r1);
    if (has_kick) kick_range(kick, fx, fy, kFric ? tq : nullptr, r0, r1);
    // Nothing reads [r0, r1) later in this pass: the next step's first half (one part only).
    if (next) first_half_range(*next, r0, r1, next_peaks);
  }
}

// own_rows with the scatter as one loop over each block's pairs too, for systems too large for L2:
// each row's sum builds up in a small per-block array from +0.0, term by term as a loop per row
// forms it, and the block's row sums are added to the forces after the block, in the same order as
// a loop per row would (nothing else writes a row's force between its last pair and the end of its
// block).
template <bool kFric, bool kSample, class Fric>
void own_pairs(const ForceInput& in, const Fric& fr, const NeighborList& list,
               const LeesEdwardsBox& box_ref, const ContactParams& p, double gamma_dot, RowRange r,
               PairBlock& b, const Outputs& o, ContactSums* chunks, const HalfKick* kick_ptr,
               const FirstHalf* next, DriftPeaks& next_peaks) {
  // Local copies: a store to a force could alias a double in these structs as far as the
  // compiler knows, and it would reload them for every pair.
  const LeesEdwardsBox box = box_ref;
  const HalfKick kick = kick_ptr ? *kick_ptr : HalfKick{};
  const bool has_kick = kick_ptr != nullptr;
  const int32_t* __restrict start = list.near_start.data();
  const int32_t* __restrict partner = list.near_partner.data();
  const int32_t* __restrict row = list.near_row.data();
  const double* __restrict dia = in.diameter;
  double* __restrict fx = o.fx;
  double* __restrict fy = o.fy;
  double* __restrict tq = o.tq;
  const int64_t end = r.end;
  double sum_x[kBlockRows], sum_y[kBlockRows], sum_t[kBlockRows];
  ContactSums acc;  // the current chunk's partial, in registers (a chunk is in one range)
  for (int64_t r0 = r.begin, r1; r0 < end; r0 = r1) {
    // A block ends at a stress chunk's end at the latest (ranges start at chunk bounds and a
    // chunk is a whole number of blocks, so in practice every block is kBlockRows long).
    r1 = std::min({end, r0 + kBlockRows, (r0 / kRowChunk + 1) * kRowChunk});
    const int32_t q0 = start[r0];
    const int64_t m = start[r1] - q0;
    b.reserve(size_t(m));
    gather_block<kFric>(in, fr, box, gamma_dot, list, row + q0, partner + q0, m, q0, b);
    if constexpr (kFric) view_block_history(b, fr, q0);
    run_math<kFric, kSample>(b, m, p, fr.dt);
    const double* __restrict bfx = b.fx.data();  // indexed by q - q0 from here
    const double* __restrict bfy = b.fy.data();
    const double* __restrict bft = b.ft.data();
    const double* __restrict bdx = b.dx.data();
    const double* __restrict bdy = b.dy.data();
    const int64_t rows = r1 - r0;
    for (int64_t k = 0; k < rows; ++k) {
      sum_x[k] = 0.0;
      sum_y[k] = 0.0;
      if constexpr (kFric) sum_t[k] = 0.0;
    }
    for (int64_t c = 0; c < m; ++c) {
      const int32_t i = row[q0 + c];
      const int64_t j = partner[q0 + c];
      sum_x[i - r0] += bfx[c];
      sum_y[i - r0] += bfy[c];
      if (j < end) {  // else the partner's owner scatters it (incoming_pairs)
        fx[j] -= bfx[c];
        fy[j] -= bfy[c];
        if constexpr (kFric) tq[j] += bft[c];
      }
      if constexpr (kFric) sum_t[i - r0] += bft[c];
      if constexpr (kSample) add_pair_stress(acc, bdx, bdy, bfx, bfy, c);
    }
    for (int64_t k = 0; k < rows; ++k) {
      fx[r0 + k] += sum_x[k];
      fy[r0 + k] += sum_y[k];
      if constexpr (kFric) tq[r0 + k] += sum_t[k];
    }
    if constexpr (kSample) {
      add_block_overlaps(acc, b, m, row + q0, partner + q0);
      if (r1 % kRowChunk == 0 || r1 == end) {
        chunks[(r1 - 1) / kRowChunk] = acc;
        acc = ContactSums{};
      }
    }
    // Later blocks reach only partners beyond r1: the forces of [r0, r1) are final.
    if constexpr (kFric) finish_torques(tq, dia, r0, r1);
    if (has_kick) kick_range(kick, fx, fy, kFric ? tq : nullptr, r0, r1);
    // Nothing reads [r0, r1) later in this pass: the next step's first half (one part only).
    if (next) first_half_range(*next, r0, r1, next_peaks);
  }
}

template <bool kFric, bool kSample, class Fric>
void contact_forces(const ForceInput& in, const Fric& fr, const NeighborList& list,
                    const LeesEdwardsBox& box, const ContactParams& p, double gamma_dot,
                    ForceOutput& out, ContactSums* sums, const HalfKick* kick, ForceWorkspace& ws) {
  const int parts = list.partitions;
  out.fx.resize(in.n);
  out.fy.resize(in.n);
  if constexpr (kFric) out.torque.resize(in.n);
  const Outputs o{out.fx.data(), out.fy.data(), kFric ? out.torque.data() : nullptr};
  // Entries resize adds are +0.0 too.
  const bool zeroed = out.zeroed;
  out.zeroed = false;
  if (ws.blocks.size() < size_t(parts)) ws.blocks.resize(parts);
  if constexpr (kSample) ws.chunk_sums.assign((in.n + kRowChunk - 1) / kRowChunk, ContactSums{});
  ContactSums* chunks = kSample ? ws.chunk_sums.data() : nullptr;
  // One range per part. A part's work reads positions and history only and writes only its own
  // disks, so parts may run in any order and on however many threads the team has.
  if (ws.part_seconds.size() != size_t(parts)) ws.part_seconds.assign(parts, 0.0);
  // The next step's first half behind the kicks (ForceWorkspace::next_half). The integrator asks
  // for it with one part only, and takes the step as half done once asked: doing less would
  // leave disks unmoved, so a request it cannot honour stops here.
  const FirstHalf* next = kick ? ws.next_half : nullptr;
  if (next && parts != 1) {
    std::fprintf(stderr, "shearjam engine bug: the next step's first half asked of %d parts\n",
                 parts);
    std::abort();
  }
  ws.next_peaks = DriftPeaks{};
  // Part times feed the balance between parts (rebalance_parts); one part has nothing to balance.
  const bool timed = parts > 1;
  auto run_part = [&](int t) {
    const double t0 = timed ? omp_get_wtime() : 0.0;
    const RowRange r = list.part(t);
    if (!zeroed) {
      for (int64_t i = r.begin; i < r.end; ++i) {
        o.fx[i] = 0.0;
        o.fy[i] = 0.0;
        if constexpr (kFric) o.tq[i] = 0.0;
      }
    }
    PairBlock& b = ws.blocks[t];
    if (t > 0) incoming_pairs<kFric>(in, fr, list, box, p, gamma_dot, t, b, o);
    if (in.n >= ws.pair_loop_rows) {
      own_pairs<kFric, kSample>(in, fr, list, box, p, gamma_dot, r, b, o, chunks, kick, next,
                                ws.next_peaks);
    } else {
      own_rows<kFric, kSample>(in, fr, list, box, p, gamma_dot, r, b, o, chunks, kick, next,
                               ws.next_peaks);
    }
    if (timed) ws.part_seconds[t] += omp_get_wtime() - t0;
  };
  run_parts(ws.team, parts, run_part);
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
                         ContactSums* sums, const HalfKick* kick, ForceWorkspace& ws) {
  contact_forces<false, kSample>(in, NoFriction{}, list, box, p, gamma_dot, out, sums, kick, ws);
}

template <bool kSample>
void frictional_forces(const ForceInput& in, const FrictionInput& fr, const NeighborList& list,
                       const LeesEdwardsBox& box, const ContactParams& p, double gamma_dot,
                       ForceOutput& out, ContactSums* sums, const HalfKick* kick,
                       ForceWorkspace& ws) {
  contact_forces<true, kSample>(in, fr, list, box, p, gamma_dot, out, sums, kick, ws);
}

#define SJ_INSTANTIATE(kS)                                                                         \
  template void frictionless_forces<kS>(                                                           \
      const ForceInput&, const NeighborList&, const LeesEdwardsBox&, const ContactParams&, double, \
      ForceOutput&, ContactSums*, const HalfKick*, ForceWorkspace&);                               \
  template void frictional_forces<kS>(                                                             \
      const ForceInput&, const FrictionInput&, const NeighborList&, const LeesEdwardsBox&,         \
      const ContactParams&, double, ForceOutput&, ContactSums*, const HalfKick*, ForceWorkspace&);
SJ_INSTANTIATE(true)
SJ_INSTANTIATE(false)
#undef SJ_INSTANTIATE

}  // namespace sj::dem
