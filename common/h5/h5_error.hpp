// H5Error: the one exception type of the HDF5 layer; its text names the file or object and
// carries HDF5's own error description.
#pragma once
#include <stdexcept>

namespace sj::h5 {

struct H5Error : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace sj::h5
