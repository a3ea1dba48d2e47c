// StoreError: a broken resource in the store (SQLite, files). Caught only at the process edge
// (App's exception handler -> JSON 500, main -> exit 1).
#pragma once
#include <stdexcept>

namespace sj::server {
struct StoreError : std::runtime_error {
  using std::runtime_error::runtime_error;
};
}  // namespace sj::server
