// SHA-256 digest (FIPS 180-4), used for the job dedupe key. Own implementation, no dependencies.
#pragma once
#include <string>
#include <string_view>

namespace sj {
// Lower-case hex digest of the bytes of `data`.
std::string sha256_hex(std::string_view data);
}  // namespace sj
