// What a page fault costs on this machine, and what the worker's allocator setting saves.
//   first touch:  a fresh anonymous mapping written one byte a page, with 4 KiB pages and with
//                 MADV_HUGEPAGE (transparent huge pages, where the kernel allows them);
//   block cycle:  the shape of a block start: free arrays of the system's size and allocate them
//                 again, writing them whole, with glibc's defaults and after
//                 util::retain_freed_memory (memory_policy.hpp). Minor faults from getrusage.
// The two allocator cases run in separate processes (glibc's settings cannot be undone), so
// `--policy` chooses one; bench/page_faults/run.py runs both. Prints the machine, then one JSON
// line per case.
#include <sys/mman.h>
#include <sys/resource.h>

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <vector>

#include "bench/common/machine_info.hpp"
#include "common/util/memory_policy.hpp"
#include "worker/cli/cli.hpp"

namespace {

double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

long minor_faults() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_minflt;
}

void first_touch(size_t mib, bool huge) {
  const size_t bytes = mib << 20, align = size_t(2) << 20;
  char* raw = static_cast<char*>(
      mmap(nullptr, bytes + align, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0));
  if (raw == MAP_FAILED) {
    std::perror("mmap");
    return;
  }
  char* a = reinterpret_cast<char*>((uintptr_t(raw) + align - 1) & ~(uintptr_t(align) - 1));
  // Both ways asked for, so a host whose huge pages are "always" still times 4 KiB pages.
  madvise(a, bytes, huge ? MADV_HUGEPAGE : MADV_NOHUGEPAGE);
  const long f0 = minor_faults();
  const double t0 = now();
  for (size_t i = 0; i < bytes; i += 4096) a[i] = 1;
  const double t1 = now();
  const long faults = minor_faults() - f0;
  std::printf(
      "{\"case\":\"first_touch\",\"pages\":\"%s\",\"MiB\":%zu,\"ms\":%.2f,\"faults\":%ld,"
      "\"us_per_4KiB\":%.3f}\n",
      huge ? "huge" : "4KiB", mib, (t1 - t0) * 1e3, faults, (t1 - t0) * 1e6 / double(bytes / 4096));
  munmap(raw, bytes + align);
}

void block_cycle(size_t disks, int arrays, int cycles, bool retained) {
  std::vector<std::vector<double>> held(arrays);
  double total = 0;
  long faults = 0;
  for (int c = 0; c <= cycles; ++c) {
    const long f0 = minor_faults();
    const double t0 = now();
    for (auto& v : held) {
      std::vector<double>().swap(v);   // freed, as a block start frees the arrays it replaces
      v.assign(disks, double(c) + 1);  // and allocated and written again
    }
    if (c > 0) {  // the first cycle allocates for the first time in both cases
      total += now() - t0;
      faults += minor_faults() - f0;
    }
  }
  std::printf(
      "{\"case\":\"block_cycle\",\"policy\":\"%s\",\"disks\":%zu,\"arrays\":%d,\"cycles\":%d,"
      "\"ms_per_cycle\":%.3f,\"faults_per_cycle\":%.1f}\n",
      retained ? "retained" : "glibc default", disks, arrays, cycles, total * 1e3 / cycles,
      double(faults) / cycles);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app("Page-fault cost and the worker's allocator setting; one JSON line per case.");
  sj::worker::cli::configure(app);
  size_t mib = 256, disks = 64000;
  int arrays = 8, cycles = 20;
  std::string policy = "default";
  app.add_option("--mib", mib, "size of the first-touch region")->check(CLI::Range(1, 16384));
  app.add_option("--disks", disks, "per-disk array length of the block cycle")
      ->check(CLI::Range(1, 1 << 26));
  app.add_option("--arrays", arrays, "arrays freed and allocated per cycle")
      ->check(CLI::Range(1, 64));
  app.add_option("--cycles", cycles, "cycles timed")->check(CLI::Range(1, 10000));
  app.add_option("--policy", policy, "allocator: default (glibc's) or retained")
      ->check(CLI::IsMember({"default", "retained"}));
  CLI11_PARSE(app, argc, argv);
  sj::bench::print_machine(argc, argv);
  const bool retained = policy == "retained";
  if (retained && !sj::util::retain_freed_memory()) {
    std::fprintf(stderr, "sj_bench_page_faults: the allocator did not take the setting\n");
    return 1;
  }
  first_touch(mib, false);
  first_touch(mib, true);
  block_cycle(disks, arrays, cycles, retained);
  return 0;
}
