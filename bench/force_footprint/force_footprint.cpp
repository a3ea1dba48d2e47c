// Time per row of the force pass alone against how many rows it covers, on one prepared state
// (docs/performance.md "Large N"): repeated force evaluations (no drift, no kick, no list work)
// over rows [0, R) of the state, for each R, in both loop forms (forces.hpp kPairLoopRows). Beside
// it, with --synthetic, the kernel's shape in plain code with loops per row, over as many per-disk
// arrays, partners a cell row ahead as the kernel has, and rows of 2 pairs each or of 0 to 4 at
// random: the second shows the kernel's cliff past L2. Prints the machine header and a Markdown
// table. docs/performance.md "Large N" has a run. usage: sj_bench_force_footprint DATA_FILE [--rows
// 2000,4000,...] [--work 4e6] [--synthetic]
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "bench/common/machine_info.hpp"
#include "bench/engine_throughput/lammps_data.hpp"
#include "common/dem/dynamics.hpp"
#include "common/dem/run_support.hpp"
#include "common/dem/working_set.hpp"
#include "worker/cli/cli.hpp"

using namespace sj::dem;

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// ns per row of force passes over rows [0, rows) (the scatter skips partners at or past `rows`).
double force_pass_ns(Dynamics& d, int64_t rows, double work, int64_t pair_loop_rows) {
  d.ws.pair_loop_rows = pair_loop_rows;
  d.list.part_bounds = {0, rows};
  compute_forces(d, nullptr, false);
  const long passes = std::max(3L, long(work / double(rows)));
  const auto t0 = std::chrono::steady_clock::now();
  for (long k = 0; k < passes; ++k) compute_forces(d, nullptr, false);
  return seconds_since(t0) / double(passes) / double(rows) * 1e9;
}

// The kernel's shape in plain code, with loops per row: per block of 64 rows, a gather of
// differences into structure-of-arrays buffers, the arithmetic over the buffers, and a scatter
// of row sums and third-law terms; seven per-disk arrays (positions, velocities, diameters,
// forces). Each row has 2 pairs (varied: 0 to 4 at random, also 2 on average), the last one
// `ahead` rows on and the others beside it.
double synthetic_ns(int64_t n, int64_t ahead, double work, bool varied) {
  const int64_t size = n + ahead + 8;
  std::vector<std::vector<double>> a(7, std::vector<double>(size_t(size), 1.0));
  for (size_t k = 0; k < a.size(); ++k)
    for (int64_t i = 0; i < size; ++i) a[k][size_t(i)] = 1.0 + 1e-3 * double(i) + double(k);
  std::vector<int32_t> start(size_t(n + 1)), partner;
  std::mt19937 rng(5);
  for (int64_t i = 0; i < n; ++i) {
    start[size_t(i)] = int32_t(partner.size());
    const int count = varied ? int(rng() % 5) : 2;
    for (int k = 0; k < count; ++k)
      partner.push_back(int32_t(k == count - 1 ? i + ahead : i + 1 + k));
  }
  start[size_t(n)] = int32_t(partner.size());
  std::vector<std::vector<double>> buf(7, std::vector<double>(4 * 64));
  double *x = a[0].data(), *y = a[1].data(), *vx = a[2].data(), *vy = a[3].data(),
         *dia = a[4].data(), *fx = a[5].data(), *fy = a[6].data();
  double *bdx = buf[0].data(), *bdy = buf[1].data(), *bvx = buf[2].data(), *bvy = buf[3].data(),
         *bs = buf[4].data(), *bfx = buf[5].data(), *bfy = buf[6].data();
  const long passes = std::max(3L, long(work / double(n)));
  const auto t0 = std::chrono::steady_clock::now();
  for (long k = 0; k < passes; ++k) {
    for (int64_t r0 = 0; r0 < n; r0 += 64) {
      const int64_t r1 = std::min(n, r0 + 64);
      int64_t c = 0;
      for (int64_t i = r0; i < r1; ++i) {
        for (int32_t q = start[size_t(i)]; q < start[size_t(i + 1)]; ++q, ++c) {
          const int32_t j = partner[size_t(q)];
          bdx[c] = x[i] - x[j];
          bdy[c] = y[i] - y[j];
          bvx[c] = vx[i] - vx[j];
          bvy[c] = vy[i] - vy[j];
          bs[c] = dia[i] + dia[j];
        }
      }
      for (int64_t e = 0; e < c; ++e) {
        const double f = (bdx[e] * bvx[e] + bdy[e] * bvy[e]) * bs[e] * 1e-9;
        bfx[e] = f * bdx[e];
        bfy[e] = f * bdy[e];
      }
      c = 0;
      for (int64_t i = r0; i < r1; ++i) {
        double sx = 0, sy = 0;
        for (int32_t q = start[size_t(i)]; q < start[size_t(i + 1)]; ++q, ++c) {
          const int32_t j = partner[size_t(q)];
          sx += bfx[c];
          sy += bfy[c];
          fx[j] -= bfx[c];
          fy[j] -= bfy[c];
        }
        fx[i] += sx;
        fy[i] += sy;
      }
    }
  }
  const double ns = seconds_since(t0) / double(passes) / double(n) * 1e9;
  if (!(fx[n / 2] == fx[n / 2])) std::printf("(non-finite synthetic sum)\n");  // keeps the work
  return ns;
}

// Median distance in storage order from a row to its furthest near partner: how far ahead the
// kernel reads (about one cell row).
int64_t median_reach(const NeighborList& list, int64_t n) {
  std::vector<int64_t> reach;
  for (int64_t i = 0; i < n; ++i) {
    const int32_t e = list.near_start[size_t(i + 1)];
    if (e > list.near_start[size_t(i)]) reach.push_back(list.near_partner[size_t(e - 1)] - i);
  }
  if (reach.empty()) return 1;
  std::nth_element(reach.begin(), reach.begin() + long(reach.size() / 2), reach.end());
  return std::max<int64_t>(1, reach[reach.size() / 2]);
}

}  // namespace

int main(int argc, char** argv) {
  namespace cli = sj::worker::cli;
  CLI::App app("Force pass time per row against the rows it covers; optionally a synthetic stream.",
               "sj_bench_force_footprint");
  cli::configure(app);
  std::string data_file;
  std::vector<int64_t> rows{2000, 4000, 6000, 8000, 10000, 12000, 14000, 16000};
  double work = 4e6;
  bool synthetic = false;
  app.add_option("DATA_FILE", data_file, "LAMMPS data file of the prepared state")->required();
  app.add_option("--rows", rows, "row counts to time (each at most the state's N)")
      ->delimiter(',')
      ->check(CLI::PositiveNumber);
  app.add_option("--work", work, "rows x passes per measurement")->check(CLI::PositiveNumber);
  app.add_flag("--synthetic", synthetic, "also time the synthetic stream at each row count");
  if (const auto rc = cli::parse(app, argc, argv)) return *rc;
  SystemState s = sj::bench::read_lammps_data(data_file);
  Dynamics d;
  if (auto st = load_dynamics(d, s, ContactParams{}, 1e-4, 0.05, 1, kDefaultSkin); !st.ok()) {
    std::fprintf(stderr, "%s\n", st.error().to_string().c_str());
    return 1;
  }
  for (int k = 0; k < 200; ++k) sllod_step(d, nullptr);  // a sheared state, as in a run
  // Bytes per row the pass streams: x, y, v_x, v_y, diameter, f_x, f_y, and the near list.
  const double row_bytes = 7 * 8.0 + 4.0 + 4.0 * double(d.list.near_pairs()) / double(s.size());
  sj::bench::print_machine(argc, argv);
  const int64_t ahead = median_reach(d.list, int64_t(s.size()));
  std::printf(
      "state: %zu disks; force pass over rows [0, R), 1 thread; %.0f bytes a row; partners reach "
      "%lld rows ahead (median)\n\n",
      s.size(), row_bytes, (long long)ahead);
  std::printf(
      "| R | footprint [KiB] | force pass, loops per row [ns/row] | force pass, loop over pairs "
      "[ns/row] |%s\n",
      synthetic ? " plain code, 2 pairs every row [ns/row] | plain code, 0-4 pairs a row "
                  "[ns/row] |"
                : "");
  std::printf("|---|---|---|---|%s\n", synthetic ? "---|---|" : "");
  for (const int64_t r : rows) {
    if (r > int64_t(s.size())) {
      std::fprintf(stderr, "--rows: %lld is more than the state's %zu disks\n", (long long)r,
                   s.size());
      return 2;
    }
    std::printf("| %lld | %.0f | %.2f | %.2f |", (long long)r, double(r) * row_bytes / 1024.0,
                force_pass_ns(d, r, work, INT64_MAX), force_pass_ns(d, r, work, 0));
    if (synthetic) {
      std::printf(" %.2f | %.2f |", synthetic_ns(r, ahead, work, false),
                  synthetic_ns(r, ahead, work, true));
    }
    std::printf("\n");
    std::fflush(stdout);
  }
  return 0;
}
