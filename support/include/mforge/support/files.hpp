// File helpers: whole-file reads with size checks, and atomic writes (temp file + rename) so an
// interrupted run never leaves a half-written artifact and never truncates an input.
#pragma once

#include <cstddef>
#include <string>

#include "mforge/support/error.hpp"

namespace mforge {

// Reads a whole file. Files larger than max_bytes are rejected before any allocation.
Expected<std::string> readFile(const std::string& path, std::size_t max_bytes = std::size_t{1} << 31);

// Writes content to path atomically: writes path.tmp.<pid> then renames it over path.
Expected<void> writeFileAtomic(const std::string& path, const std::string& content);

// True when a and b name the same existing file (used to refuse writing over an input).
bool sameFile(const std::string& a, const std::string& b);

}  // namespace mforge
