// Cell binning with Lees-Edwards stencils for the seam rows, then sorted half rows.
#include "common/dem/neighbor_list.hpp"

#include <algorithm>
#include <cmath>

#include "common/dem/row_partition.hpp"

namespace sj::dem {
namespace {

struct CellGrid {
  int nc = 0;  // cells per side (square box)
  double width = 0;
  std::vector<int32_t> cell_start;  // nc*nc + 1
  std::vector<int32_t> cell_items;  // disk indices, ascending within a cell

  int cell_of(double v) const {
    int c = int(v / width);
    return c < 0 ? 0 : (c >= nc ? nc - 1 : c);
  }
};

void bin(const double* x, const double* y, int64_t n, CellGrid& g) {
  const int ncell = g.nc * g.nc;
  g.cell_start.assign(ncell + 1, 0);
  std::vector<int32_t> cell(n);
  for (int64_t i = 0; i < n; ++i) {
    cell[i] = g.cell_of(y[i]) * g.nc + g.cell_of(x[i]);
    ++g.cell_start[cell[i] + 1];
  }
  for (int c = 0; c < ncell; ++c) g.cell_start[c + 1] += g.cell_start[c];
  g.cell_items.resize(n);
  std::vector<int32_t> fill(g.cell_start.begin(), g.cell_start.end() - 1);
  for (int64_t i = 0; i < n; ++i) g.cell_items[fill[cell[i]]++] = int32_t(i);
}

// The cells whose disks can be within reach of any disk in cell (cx, cy), as runs of cell_items:
// cells of one grid row are adjacent there, so each of the three rows is one run, or two where it
// wraps round x. Across the y seam the image row is shifted by -/+ offset, so it needs four cells
// of x instead of three. No modulo: the two per cell of a cell-by-cell stencil, redone at
// almost every disk (a cell holds about 1.6), was a large part of the build. A run's largest
// disk index: in a cell-sorted order (each block's start) the row below holds no partner of a
// later disk (a row lists j > i), and skipping it saves a third of the tests.
struct StencilRuns {
  int32_t begin[6], end[6], last[6];
  int count = 0;
  int32_t items = 0;  // disks in all runs
};

void stencil_runs(const CellGrid& g, int cx, int cy, double offset, StencilRuns& out) {
  out.count = 0;
  out.items = 0;
  const int nc = g.nc;
  const double shift = offset / g.width;  // in cell widths
  auto add = [&](int first_cell, int end_cell) {
    out.begin[out.count] = g.cell_start[first_cell];
    out.end[out.count] = g.cell_start[end_cell];
    int32_t last = -1;  // indices ascend within a cell: its last is its largest
    for (int c = first_cell; c < end_cell; ++c)
      if (g.cell_start[c + 1] > g.cell_start[c])
        last = std::max(last, g.cell_items[g.cell_start[c + 1] - 1]);
    out.last[out.count] = last;
    out.items += out.end[out.count] - out.begin[out.count];
    ++out.count;
  };
  for (int dyc = -1; dyc <= 1; ++dyc) {
    int ry = cy + dyc;
    int lo = cx - 1, count = 3;
    if (ry >= nc) {  // image row above is the bottom row, shifted by +offset: x_j = x_i - offset
      ry -= nc;
      lo = int(std::floor(cx - shift)) - 1;
      count = 4;
    } else if (ry < 0) {  // image row below is the top row, shifted by -offset
      ry += nc;
      lo = int(std::floor(cx + shift)) - 1;
      count = 4;
    }
    // Into [0, nc) (shift < nc, so lo lies in [-nc - 1, 2 nc)); count <= 4 <= nc: the run
    // wraps at most once.
    while (lo < 0) lo += nc;
    while (lo >= nc) lo -= nc;
    const int row = ry * nc;
    add(row + lo, row + std::min(lo + count, nc));
    if (lo + count > nc) add(row, row + lo + count - nc);
  }
}

// For each part, the near pairs from earlier rows into its rows (NeighborList::cross_pair).
void build_cross_pairs(NeighborList& list) {
  const int parts = list.partitions;
  std::vector<std::vector<int32_t>> q_of(parts), row_of(parts);
  // A row's partners lie after it, so a pair crosses only when its partner is past the row's
  // range; only then is the partner's part looked up. Partners ascend in a row: a row whose last
  // partner is in range has none to look at.
  for (int ti = 0; ti < parts; ++ti) {
    const RowRange r = list.part(ti);
    for (int64_t i = r.begin; i < r.end; ++i) {
      const int32_t q0 = list.near_start[i], q1 = list.near_start[i + 1];
      if (q0 == q1 || list.near_partner[q1 - 1] < r.end) continue;
      for (int32_t q = q0; q < q1; ++q) {
        const int32_t j = list.near_partner[q];
        if (j < r.end) continue;
        const int t = part_of(list.part_bounds, j);
        q_of[t].push_back(q);
        row_of[t].push_back(int32_t(i));
      }
    }
  }
  list.cross_start.assign(parts + 1, 0);
  list.cross_pair.clear();
  list.cross_row.clear();
  for (int t = 0; t < parts; ++t) {
    list.cross_pair.insert(list.cross_pair.end(), q_of[t].begin(), q_of[t].end());
    list.cross_row.insert(list.cross_row.end(), row_of[t].begin(), row_of[t].end());
    list.cross_start[t + 1] = int32_t(list.cross_pair.size());
  }
}

// Rows are short (a dozen partners): insertion sort beats std::sort's set-up.
void sort_row(int32_t* first, int32_t* last) {
  if (last - first < 2) return;  // also an empty list, whose data() may be null
  for (int32_t* a = first + 1; a < last; ++a) {
    const int32_t v = *a;
    int32_t* b = a;
    while (b > first && b[-1] > v) {
      *b = b[-1];
      --b;
    }
    *b = v;
  }
}

// The bounds in use, or the even split when they are not for this list's parts and rows.
void ensure_part_bounds(NeighborList& list, int64_t n) {
  if (int(list.part_bounds.size()) != list.partitions + 1 || list.part_bounds.back() != n)
    list.part_bounds = even_bounds(n, list.partitions);
}

// Whether disks i and j are within sigma_ij + skin (minimum image).
// The full image rule only where a component exceeds half the box, where it changes anything.
struct PairTest {
  const double *x, *y, *diameter;
  LeesEdwardsBox box;
  double skin;
  bool operator()(int64_t i, int64_t j) const {
    double dx = x[i] - x[j], dy = y[i] - y[j];
    if (std::max(std::abs(dx), std::abs(dy)) > box.half_L) [[unlikely]]
      box.minimum_image(dx, dy);
    const double reach = 0.5 * (diameter[i] + diameter[j]) + skin;
    return dx * dx + dy * dy < reach * reach;
  }
};

// The outer rows r, appended to `out` (rows as they are found: no per-row vectors, so the build's
// peak memory is about the list itself); row_start[i + 1] counts within `out`. The stencil is
// recomputed only when the cell changes. Each candidate is tested without a branch (whether it
// passes is a coin toss for the predictor) into a buffer the row is sorted in.
void list_rows(const PairTest& near, const CellGrid& g, RowRange r, std::vector<int32_t>& out,
               int32_t* row_start) {
  const int32_t* items = g.cell_items.data();
  std::vector<int32_t> row;
  StencilRuns runs;
  int last_cell = -1;
  for (int64_t i = r.begin; i < r.end; ++i) {
    const int cx = g.cell_of(near.x[i]), cy = g.cell_of(near.y[i]);
    if (cy * g.nc + cx != last_cell) {
      stencil_runs(g, cx, cy, near.box.offset, runs);
      last_cell = cy * g.nc + cx;
      if (row.size() < size_t(runs.items)) row.resize(size_t(runs.items));
    }
    int32_t* kept = row.data();
    int32_t count = 0;
    for (int k = 0; k < runs.count; ++k) {
      if (runs.last[k] <= i) continue;
      for (int32_t b = runs.begin[k]; b < runs.end[k]; ++b) {
        const int32_t j = items[b];
        kept[count] = j;
        count += int32_t(j > i) & int32_t(near(i, j));
      }
    }
    sort_row(kept, kept + count);
    out.insert(out.end(), kept, kept + count);
    row_start[i + 1] = int32_t(out.size());
  }
}

// The near pairs of rows r into the near arrays from the range's first outer pair on (the near
// list is a subsequence of the outer list, so no earlier row's near pairs reach past there);
// near_start of the rows counts from there too. Returns the end of the range's near pairs.
int32_t prune_rows(const double* x, const double* y, const double* diameter,
                   const LeesEdwardsBox& box, NeighborList& list, const double* keep, RowRange r) {
  const int32_t* start = list.row_start.data();
  const int32_t* partner = list.partner.data();
  int32_t* out_partner = list.near_partner.data();
  int32_t* out_slot = list.slots ? list.near_slot.data() : nullptr;
  int32_t* out_row = list.near_row.data();
  double* out_sigma = list.near_sigma.empty() ? nullptr : list.near_sigma.data();
  int32_t* near_start = list.near_start.data();
  const double near = list.near_skin;
  int32_t q = start[r.begin];
  for (int64_t i = r.begin; i < r.end; ++i) {
    const double xi = x[i], yi = y[i], di = diameter[i];
    for (int32_t k = start[i]; k < start[i + 1]; ++k) {
      const int32_t j = partner[k];
      double dx = xi - x[j], dy = yi - y[j];
      box.minimum_image(dx, dy);
      const double sigma = 0.5 * (di + diameter[j]), reach = sigma + near;
      // Branch-free append: the slot is written always and kept when the pair is near.
      out_partner[q] = j;
      if (out_slot) out_slot[q] = k;
      out_row[q] = int32_t(i);
      if (out_sigma) out_sigma[q] = sigma;
      q += (dx * dx + dy * dy < reach * reach) || (keep && keep[k] != 0.0);
    }
    near_start[i + 1] = q;
  }
  return q;
}

// Moves rows r's near pairs, compacted by prune_rows at their first outer pair [from, end), to
// `to` (the previous part's end).
void move_part_down(NeighborList& list, RowRange r, int32_t to, int32_t end) {
  const int32_t from = list.row_start[r.begin];
  if (from == to) return;
  for (auto* v : {&list.near_partner, &list.near_slot, &list.near_row})
    if (!v->empty()) std::copy(v->begin() + from, v->begin() + end, v->begin() + to);  // forward
  if (!list.near_sigma.empty())
    std::copy(list.near_sigma.begin() + from, list.near_sigma.begin() + end,
              list.near_sigma.begin() + to);
  for (int64_t i = r.begin; i < r.end; ++i) list.near_start[i + 1] -= from - to;
}

}  // namespace

void prune_near_list(const double* x, const double* y, const double* diameter, int64_t n,
                     const LeesEdwardsBox& box, double strain, NeighborList& list,
                     const double* keep, ThreadTeam* team) {
  ensure_part_bounds(list, n);
  const int parts = list.partitions;
  list.near_start.resize(n + 1);
  list.near_partner.resize(list.partner.size());
  list.near_slot.resize(list.slots ? list.partner.size() : 0);
  list.near_row.resize(list.partner.size());
  const bool with_sigma = n <= kListedSigmaMaxDisks;
  list.near_sigma.resize(with_sigma ? list.partner.size() : 0);
  list.near_start[0] = 0;
  // Each part compacts its rows' near pairs from its first outer pair on (no earlier part's
  // pairs reach there), on the team; then the parts move down into place, each by its own thread,
  // so that the lines it reads in the force loop are in its own core's cache (moved by another
  // core, they cost a transfer each: docs/performance.md "Kernel", sj_bench_engine). Part t's
  // place can overlap only the pairs of parts before it, and only if one of those moves too far
  // to vacate it first: then the parts move in order on one thread. Same list for any part count.
  std::vector<int32_t> end_of(parts), to(parts);
  run_parts(team, parts,
            [&](int t) { end_of[t] = prune_rows(x, y, diameter, box, list, keep, list.part(t)); });
  bool apart = true;  // no part's place overlaps an earlier part's pairs before they move
  for (int t = 0; t < parts; ++t) {
    to[t] = t == 0 ? 0 : to[t - 1] + (end_of[t - 1] - list.row_start[list.part(t - 1).begin]);
    if (t > 0 && to[t] < end_of[t - 1]) apart = false;
  }
  auto move = [&](int t) { move_part_down(list, list.part(t), to[t], end_of[t]); };
  if (apart) {
    run_parts(team, parts, move);
  } else {
    for (int t = 1; t < parts; ++t) move(t);
  }
  const int32_t q =
      parts > 0 ? to[parts - 1] + (end_of[parts - 1] - list.row_start[list.part(parts - 1).begin])
                : 0;
  list.near_partner.resize(q);
  list.near_slot.resize(list.slots ? q : 0);
  list.near_row.resize(q);
  list.near_sigma.resize(with_sigma ? q : 0);
  if (parts > 1) build_cross_pairs(list);
  list.near_drift_bound = 0;
  list.strain_at_prune = strain;
  ++list.prunes;
}

Status build_neighbor_list(const double* x, const double* y, const double* diameter, int64_t n,
                           const LeesEdwardsBox& box, double strain, NeighborList& list,
                           const double* keep, ThreadTeam* team) {
  double d_max = 0;
  for (int64_t i = 0; i < n; ++i) d_max = std::max(d_max, diameter[i]);
  list.r_list_max = d_max + list.skin;
  list.near_skin = kNearSkinFraction * list.skin;
  list.r_near_max = d_max + list.near_skin;
  if (box.L < 2.0 * list.r_list_max) {
    return Error{"L", "box side " + std::to_string(box.L) +
                          " is below 2*(largest diameter + skin) = " +
                          std::to_string(2.0 * list.r_list_max) + ": minimum image is not unique"};
  }
  ensure_part_bounds(list, n);
  const int parts = list.partitions;
  // Room for the list and for the ranges after the first, from the list being replaced (the same
  // rows a build ago, so within a few percent): no growth by doubling in the build's peak memory.
  std::vector<std::vector<int32_t>> later(parts - 1);
  if (list.row_start.size() == size_t(n + 1)) {
    auto room = [&](int64_t begin, int64_t end) {
      return size_t(1.05 * double(list.row_start[end] - list.row_start[begin])) + 64;
    };
    list.partner.reserve(room(0, n));
    for (int t = 1; t < parts; ++t)
      later[t - 1].reserve(room(list.part(t).begin, list.part(t).end));
  }
  // The near list is pruned anew from the new outer list below: its arrays go first, so the
  // build's peak memory does not hold both lists.
  for (auto* v : {&list.near_partner, &list.near_slot, &list.near_row})
    std::vector<int32_t>().swap(*v);
  std::vector<double>().swap(list.near_sigma);
  list.row_start.assign(n + 1, 0);
  list.partner.clear();
  const int nc = int(box.L / list.r_list_max);
  list.brute_force = nc < 4;
  if (list.brute_force) {
    const PairTest near{x, y, diameter, box, list.skin};
    for (int64_t i = 0; i < n; ++i) {
      for (int64_t j = i + 1; j < n; ++j)
        if (near(i, j)) list.partner.push_back(int32_t(j));
      list.row_start[i + 1] = int32_t(list.partner.size());
    }
  } else {
    CellGrid g;
    g.nc = nc;
    g.width = box.L / nc;
    bin(x, y, n, g);
    // Each part lists its rows on its own thread (the first into the list, the others into
    // their own arrays, appended in part order after), so the list is the same for any count.
    const PairTest near{x, y, diameter, box, list.skin};
    run_parts(team, parts, [&](int t) {
      list_rows(near, g, list.part(t), t == 0 ? list.partner : later[t - 1], list.row_start.data());
    });
    for (int t = 1; t < parts; ++t) {
      const RowRange r = list.part(t);
      const auto base = int32_t(list.partner.size());
      for (int64_t i = r.begin; i < r.end; ++i) list.row_start[i + 1] += base;
      list.partner.insert(list.partner.end(), later[t - 1].begin(), later[t - 1].end());
      std::vector<int32_t>().swap(later[t - 1]);  // freed at once: peak memory
    }
  }
  list.drift_bound = 0;
  list.strain_at_build = strain;
  ++list.builds;
  prune_near_list(x, y, diameter, n, box, strain, list, keep, team);
  return Ok{};
}

std::vector<int64_t> spatial_order(const double* x, const double* y, int64_t n, double L,
                                   double cell_size) {
  CellGrid g;
  g.nc = std::max(1, int(L / cell_size));
  g.width = L / g.nc;
  bin(x, y, n, g);
  return std::vector<int64_t>(g.cell_items.begin(), g.cell_items.end());
}

}  // namespace sj::dem
