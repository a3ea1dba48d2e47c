// POINTS.csv as `shearjam fit` reads it (and as a user may hand-edit it): any bytes. A refusal
// names a column or line; an accepted file gives points that pass check_point, the same range
// rules fit() applies.
#include <string>

#include "common/fit/fit.hpp"
#include "tests/fuzz/fuzz_check.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  auto points = sj::fit::parse_points_csv(text);
  if (!points.ok()) {
    sj::fuzz::require(!points.error().message.empty(), "error without a message");
    return 0;
  }
  for (const auto& p : points.value()) {
    auto e = sj::fit::check_point(p);
    sj::fuzz::require(!e, "accepted point fails check_point: " + (e ? e->to_string() : ""));
  }
  return 0;
}
