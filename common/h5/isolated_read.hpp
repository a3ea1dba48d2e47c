// Reading HDF5 files that come from outside the process (an --init file, a checkpoint downloaded
// from the server) in a way that a corrupt file cannot take the process down.
//
// The readers of h5_layout.hpp check every shape, class and size they are given, but some corrupt
// files break libhdf5 itself before any of that: a local heap whose free list loops makes it
// allocate without bound (12 GB in a minute, tests/fuzz/README.md), a wild global-heap reference
// makes it fault on a read. Neither shows in anything the public API lets us look at first. So
// the file is read once in a forked child, which this process watches and kills past a memory or
// time limit; only if libhdf5 comes through there (with the data, or with its own refusal) does
// this process read it. A child that dies or is killed turns into an IsolatedReadError (an
// H5Error) that says what happened to which file. The limit is on resident memory, read from
// /proc: an address-space limit (RLIMIT_AS) does not hold a sanitizer's allocator, which maps
// memory it reserved at start.
#pragma once
#include <cstdint>
#include <functional>
#include <string>

#include "common/h5/h5_layout.hpp"

namespace sj::h5 {

// What the child may use: resident memory beyond what the process holds when it forks, and
// time. Zero fields: default_read_limits.
struct ReadLimits {
  uint64_t memory_bytes = 0;
  double seconds = 0;
};

// 512 MiB plus four times the file's size (a reader allocates about the file's datasets; an
// uncompressed file holds them whole), and a minute (reading 1 GB takes a few seconds).
ReadLimits default_read_limits(const std::string& path);

// How a child read ended when it did not come through (the text says the same in words).
struct IsolatedReadError : H5Error {
  enum class Cause {
    kMemory,      // killed past its memory limit
    kTime,        // killed past its time limit
    kSignal,      // died of a signal (a fault: in libhdf5, on a corrupt file)
    kException,   // the reader threw something other than an H5Error
    kExitStatus,  // exited with a status the child does not use (a sanitizer's report)
    kSystem,      // fork or waitpid failed
  };
  IsolatedReadError(Cause c, int d, const std::string& what) : H5Error(what), cause(c), detail(d) {}
  Cause cause;
  int detail;  // the signal or the exit status
};

// Runs read(path) in a child process under `limits`; returns normally if the child came through
// (whether read accepted the file or refused it with an H5Error), throws H5Error otherwise.
void probe_read(const std::string& path, const std::function<void(const std::string&)>& read,
                ReadLimits limits = {});

// read_config and read_checkpoint behind probe_read: the files a worker takes from outside.
dem::SystemState read_config_isolated(const std::string& path, ReadLimits limits = {});
Checkpoint read_checkpoint_isolated(const std::string& path, ReadLimits limits = {});

}  // namespace sj::h5
