#include "mforge/support/error.hpp"

#include <fmt/format.h>

namespace mforge {

std::string SourceLocation::str() const {
  if (file.empty()) return {};
  if (line <= 0) return file;
  if (col <= 0) return fmt::format("{}:{}", file, line);
  return fmt::format("{}:{}:{}", file, line, col);
}

const char* toString(ErrorCode code) {
  switch (code) {
    case ErrorCode::kBadInput: return "bad-input";
    case ErrorCode::kIo: return "io";
    case ErrorCode::kUsage: return "usage";
    case ErrorCode::kInternal: return "internal";
  }
  return "unknown";
}

std::string Error::str() const {
  std::string place = where.str();
  if (place.empty()) return fmt::format("error: {}", message);
  return fmt::format("{}: error: {}", place, message);
}

}  // namespace mforge
