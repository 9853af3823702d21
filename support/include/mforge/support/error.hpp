// Error values shared by every mforge library.
//
// Bad input is not a bug: readers report it as an Error carrying a code, a one-line message and the
// `file:line:col` it was found at, returned inside Expected<T>. Broken invariants (bugs) are asserts.
// Libraries never print and never exit; the front end maps ErrorCode to the process exit code.
#pragma once

#include <cassert>
#include <optional>
#include <string>
#include <utility>
#include <variant>

namespace mforge {

// A place in a text input. line and col are 1-based; 0 means "unknown" and is not printed.
struct SourceLocation {
  std::string file;
  int line = 0;
  int col = 0;

  // "file:line:col", omitting the parts that are unknown.
  std::string str() const;
  friend bool operator==(const SourceLocation&, const SourceLocation&) = default;
};

enum class ErrorCode {
  kBadInput,   // parse or validation error in an input file (exit 3)
  kIo,         // cannot read or write a file (exit 3)
  kUsage,      // inconsistent options (exit 2)
  kInternal,   // a bug surfaced as an error value (exit 4)
};

const char* toString(ErrorCode code);

struct Error {
  ErrorCode code = ErrorCode::kBadInput;
  std::string message;
  SourceLocation where;

  // Compiler style: "file:line:col: error: message" (location omitted when unknown).
  std::string str() const;
};

inline Error badInput(SourceLocation where, std::string message) {
  return Error{ErrorCode::kBadInput, std::move(message), std::move(where)};
}

// Either a value or an Error. Small by design: value(), error(), operator bool.
template <typename T>
class [[nodiscard]] Expected {
 public:
  Expected(T value) : data_(std::move(value)) {}          // NOLINT(google-explicit-constructor)
  Expected(Error error) : data_(std::move(error)) {}      // NOLINT(google-explicit-constructor)

  bool ok() const { return data_.index() == 0; }
  explicit operator bool() const { return ok(); }

  T& value() & { assert(ok()); return std::get<0>(data_); }
  const T& value() const& { assert(ok()); return std::get<0>(data_); }
  T&& value() && { assert(ok()); return std::get<0>(std::move(data_)); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }

  const Error& error() const { assert(!ok()); return std::get<1>(data_); }

 private:
  std::variant<T, Error> data_;
};

// Expected<void>: success or an Error.
template <>
class [[nodiscard]] Expected<void> {
 public:
  Expected() = default;
  Expected(Error error) : error_(std::move(error)) {}     // NOLINT(google-explicit-constructor)
  bool ok() const { return !error_.has_value(); }
  explicit operator bool() const { return ok(); }
  const Error& error() const { assert(!ok()); return *error_; }

 private:
  std::optional<Error> error_;
};

// Thrown only inside a reader's implementation to unwind to its entry point, which converts it to an
// Error value. Never crosses a library's public API.
struct InputError {
  Error error;
};

}  // namespace mforge
