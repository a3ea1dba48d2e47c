// Cell binning with Lees-Edwards stencils for the seam rows, then sorted half rows.
#include "common/dem/neighbor_list.hpp"

#include <algorithm>
#include <cmath>

namespace sj::dem {
namespace {

struct CellGrid {
  int nc = 0;          // cells per side (square box)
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

// Cells whose disks can be within reach of any disk in cell (cx, cy). Across the y seam the image
// row is shifted by -/+ offset, so it needs four cells of x instead of three.
void stencil(const CellGrid& g, int cx, int cy, double offset, std::vector<int>& out) {
  out.clear();
  const int nc = g.nc;
  const double shift = offset / g.width;  // in cell widths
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
    for (int k = 0; k < count; ++k) {
      int rx = ((lo + k) % nc + nc) % nc;
      out.push_back(ry * nc + rx);
    }
  }
}

void build_transpose(int64_t n, NeighborList& list) {
  list.in_start.assign(n + 1, 0);
  for (int32_t j : list.partner) ++list.in_start[j + 1];
  for (int64_t i = 0; i < n; ++i) list.in_start[i + 1] += list.in_start[i];
  list.in_pair.resize(list.partner.size());
  std::vector<int32_t> fill(list.in_start.begin(), list.in_start.end() - 1);
  for (int32_t k = 0; k < int32_t(list.partner.size()); ++k) list.in_pair[fill[list.partner[k]]++] = k;
}

}  // namespace

Status build_neighbor_list(const double* x, const double* y, const double* diameter, int64_t n,
                           const LeesEdwardsBox& box, double strain, NeighborList& list) {
  double d_max = 0;
  for (int64_t i = 0; i < n; ++i) d_max = std::max(d_max, diameter[i]);
  list.r_list_max = d_max + list.skin;
  if (box.L < 2.0 * list.r_list_max) {
    return Error{"L", "box side " + std::to_string(box.L) + " is below 2*(largest diameter + skin) = " +
                          std::to_string(2.0 * list.r_list_max) + ": minimum image is not unique"};
  }
  list.row_start.assign(n + 1, 0);
  list.partner.clear();
  std::vector<int32_t> row;
  auto consider = [&](int64_t i, int64_t j) {
    double dx = x[i] - x[j], dy = y[i] - y[j];
    box.minimum_image(dx, dy);
    const double reach = 0.5 * (diameter[i] + diameter[j]) + list.skin;
    if (dx * dx + dy * dy < reach * reach) row.push_back(int32_t(j));
  };
  const int nc = int(box.L / list.r_list_max);
  list.brute_force = nc < 4;
  if (list.brute_force) {
    for (int64_t i = 0; i < n; ++i) {
      row.clear();
      for (int64_t j = i + 1; j < n; ++j) consider(i, j);
      list.partner.insert(list.partner.end(), row.begin(), row.end());
      list.row_start[i + 1] = int32_t(list.partner.size());
    }
  } else {
    CellGrid g;
    g.nc = nc;
    g.width = box.L / nc;
    bin(x, y, n, g);
    std::vector<int> cells;
    std::vector<int32_t> counts(n, 0);
    std::vector<std::vector<int32_t>> rows(n);
    for (int cy = 0; cy < nc; ++cy) {
      for (int cx = 0; cx < nc; ++cx) {
        stencil(g, cx, cy, box.offset, cells);
        const int c = cy * nc + cx;
        for (int32_t a = g.cell_start[c]; a < g.cell_start[c + 1]; ++a) {
          const int64_t i = g.cell_items[a];
          row.clear();
          for (int nb : cells) {
            for (int32_t b = g.cell_start[nb]; b < g.cell_start[nb + 1]; ++b) {
              const int64_t j = g.cell_items[b];
              if (j > i) consider(i, j);
            }
          }
          std::sort(row.begin(), row.end());
          rows[i] = row;
        }
      }
    }
    for (int64_t i = 0; i < n; ++i) {
      list.partner.insert(list.partner.end(), rows[i].begin(), rows[i].end());
      list.row_start[i + 1] = int32_t(list.partner.size());
    }
  }
  build_transpose(n, list);
  list.drift_bound = 0;
  list.strain_at_build = strain;
  ++list.builds;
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
