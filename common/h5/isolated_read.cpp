// The child read of isolated_read.hpp: fork, read, exit code; the parent watches the child's
// resident memory and time, and names what went wrong. The price is a second read and a fork:
// about 11 ms for a 4000-disk --init file on the development VM (bench/startup).
#include "common/h5/isolated_read.hpp"

#include <poll.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <thread>

#if defined(__GLIBC__)  // <cstdlib> above defines it where the C library is glibc
#include <malloc.h>
#endif

#include "common/util/memory_policy.hpp"

namespace sj::h5 {
namespace {

// The child's exit code past 0 (read, or refused with an H5Error).
constexpr int kOtherException = 3;

// Resident bytes of a process (/proc/PID/statm, second field); 0 once it is gone.
uint64_t resident_bytes(pid_t pid) {
  const std::string path = pid ? "/proc/" + std::to_string(pid) + "/statm" : "/proc/self/statm";
  std::FILE* f = std::fopen(path.c_str(), "r");
  if (!f) return 0;
  unsigned long long size = 0, resident = 0;
  const int got = std::fscanf(f, "%llu %llu", &size, &resident);
  std::fclose(f);
  return got == 2 ? uint64_t(resident) * uint64_t(sysconf(_SC_PAGESIZE)) : 0;
}

// What a read of the file allocates, about: its arrays and libhdf5's buffers.
std::size_t read_room(const std::string& path) {
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  return (ec ? 0 : 2 * std::size_t(size)) + (std::size_t(8) << 20);
}

[[noreturn]] void child(const std::string& path,
                        const std::function<void(const std::string&)>& read, double seconds) {
  // A fault ends the child as a plain signal, which the parent reports; handlers inherited from
  // the parent (a crash reporter, a fuzzer's) are the parent's business.
  for (int sig : {SIGSEGV, SIGBUS, SIGFPE, SIGILL}) std::signal(sig, SIG_DFL);
  // The parent's watch is the limit; this is the backstop should the parent die.
  const auto cpu = rlim_t(std::ceil(seconds)) + 1;
  const rlimit r{cpu, cpu + 1};
  setrlimit(RLIMIT_CPU, &r);
  util::reserve_heap(read_room(path));  // its first touch in huge pages, as the parent's
  int code = 0;
  try {
    read(path);
  } catch (const H5Error&) {
    // The parent's own read refuses it again, with the same message.
  } catch (...) {
    code = kOtherException;
  }
  // _exit: the parent's stdio buffers and atexit handlers are the parent's.
  _exit(code);
}

// Free heap this process keeps resident (util::retain_freed_memory) would count in the child's
// start, and the child could allocate into it without its resident count growing; handed back
// to the kernel first, the child's use of it shows.
void hand_back_kept_memory() {
#if defined(__GLIBC__)
  malloc_trim(0);
#endif
}

std::string mib(uint64_t bytes) { return std::to_string(bytes >> 20) + " MiB"; }

}  // namespace

ReadLimits default_read_limits(const std::string& path) {
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  return ReadLimits{(uint64_t(512) << 20) + (ec ? 0 : 4 * uint64_t(size)), 60.0};
}

void probe_read(const std::string& path, const std::function<void(const std::string&)>& read,
                ReadLimits limits) {
  using Cause = IsolatedReadError::Cause;
  const ReadLimits d = default_read_limits(path);
  if (limits.memory_bytes == 0) limits.memory_bytes = d.memory_bytes;
  if (limits.seconds <= 0) limits.seconds = d.seconds;
  // The child starts with this process's pages (shared until written): the budget is on top.
  hand_back_kept_memory();
  const uint64_t limit_bytes = resident_bytes(0) + limits.memory_bytes;
  const std::string what = "cannot read HDF5 file " + path + " safely: ";
  const pid_t pid = fork();
  if (pid < 0) {
    const int err = errno;  // before the string work below can touch it
    throw IsolatedReadError(Cause::kSystem, err, what + "fork failed (" + std::strerror(err) + ")");
  }
  if (pid == 0) child(path, read, limits.seconds);

  using clock = std::chrono::steady_clock;
  const auto start = clock::now();
  // Woken the moment the child ends (a pidfd is readable then), and every 10 ms to look at it.
  const int pidfd = int(syscall(SYS_pidfd_open, pid, 0));
  std::string killed;  // why this process killed the child
  Cause kill_cause = Cause::kMemory;
  int status = 0;
  for (;;) {
    const pid_t got = waitpid(pid, &status, WNOHANG);
    if (got == pid) break;
    if (got < 0 && errno != EINTR) {
      const int err = errno;
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      if (pidfd >= 0) close(pidfd);
      throw IsolatedReadError(Cause::kSystem, err,
                              what + "waitpid failed (" + std::strerror(err) + ")");
    }
    if (killed.empty()) {
      if (resident_bytes(pid) > limit_bytes) {
        killed = "reading it needed more than " + mib(limits.memory_bytes) +
                 " of memory (libhdf5 on a corrupt file)";
      } else if (std::chrono::duration<double>(clock::now() - start).count() > limits.seconds) {
        char secs[32];
        std::snprintf(secs, sizeof secs, "%g", limits.seconds);
        killed =
            std::string("reading it took more than ") + secs + " s (libhdf5 on a corrupt file)";
        kill_cause = Cause::kTime;
      }
      if (!killed.empty()) kill(pid, SIGKILL);
    }
    if (pidfd >= 0) {
      pollfd p{pidfd, POLLIN, 0};
      poll(&p, 1, 10);
    } else {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));  // kernels before 5.3
    }
  }
  if (pidfd >= 0) close(pidfd);
  if (!killed.empty()) throw IsolatedReadError(kill_cause, SIGKILL, what + killed);
  if (WIFEXITED(status)) {
    const int code = WEXITSTATUS(status);
    if (code == 0) return;
    if (code == kOtherException)
      throw IsolatedReadError(Cause::kException, code,
                              what + "the reader failed with an unexpected error");
    throw IsolatedReadError(
        Cause::kExitStatus, code,
        what + "the reading process exited with status " + std::to_string(code));
  }
  const int sig = WIFSIGNALED(status) ? WTERMSIG(status) : 0;
  if (sig == SIGXCPU)
    throw IsolatedReadError(Cause::kTime, sig,
                            what +
                                "reading it took more than its CPU limit (libhdf5 on a corrupt "
                                "file)");
  throw IsolatedReadError(Cause::kSignal, sig,
                          what + "the reader crashed on it (signal " + std::to_string(sig) + ", " +
                              strsignal(sig) + "; a corrupt file)");
}

dem::SystemState read_config_isolated(const std::string& path, ReadLimits limits) {
  probe_read(
      path, [](const std::string& p) { (void)read_config(p); }, limits);
  util::reserve_heap(read_room(path));  // after the probe: it handed the heap's top back
  return read_config(path);
}

Checkpoint read_checkpoint_isolated(const std::string& path, ReadLimits limits) {
  probe_read(
      path, [](const std::string& p) { (void)read_checkpoint(p); }, limits);
  util::reserve_heap(read_room(path));
  return read_checkpoint(path);
}

}  // namespace sj::h5
