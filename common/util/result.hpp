// Result<T>: a value or a validation Error naming the offending field (architecture rule 6:
// expected failures are values; broken resources throw).
#pragma once
#include <optional>
#include <string>
#include <utility>
#include <variant>

namespace sj {

struct Error {
  std::string field;    // dotted path of the offending input field ("qs.dgamma"), empty if none
  std::string message;  // one line, says what was wrong and what is allowed
  std::string to_string() const { return field.empty() ? message : field + ": " + message; }
};

template <typename T>
class Result {
 public:
  Result(T value) : v_(std::move(value)) {}  // NOLINT: implicit by design
  Result(Error error) : v_(std::move(error)) {}  // NOLINT
  bool ok() const { return std::holds_alternative<T>(v_); }
  explicit operator bool() const { return ok(); }
  const T& value() const& { return std::get<T>(v_); }
  T& value() & { return std::get<T>(v_); }
  T&& value() && { return std::get<T>(std::move(v_)); }
  const Error& error() const { return std::get<Error>(v_); }

 private:
  std::variant<T, Error> v_;
};

// For operations that return nothing on success.
struct Ok {};
using Status = Result<Ok>;

}  // namespace sj
