// Builds an HDF5 file at PATH.tmp and renames it over PATH only once it is complete and closed,
// so readers and crashes never see half a result, and an old file survives a failed write.
#pragma once
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <string>

#include "common/h5/h5_handle.hpp"

namespace sj::h5 {

template <typename Fill>
void write_atomically(const std::string& path, Fill&& fill) {
  const std::string tmp = path + ".tmp";
  try {
    {
      File f = File::create(tmp);
      fill(f);
      f.flush();
    }  // closed here: rename only a complete file
    if (std::rename(tmp.c_str(), path.c_str()) != 0)
      throw H5Error("cannot rename " + tmp + " to " + path + ": " + std::strerror(errno));
  } catch (...) {
    std::remove(tmp.c_str());
    throw;
  }
}

}  // namespace sj::h5
