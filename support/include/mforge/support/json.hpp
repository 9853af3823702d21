// Parsing a JSON document for mforge's own file formats (Q-tables, case libraries, POMDP and policy
// JSON) with nlohmann::json: every failure becomes kBadInput at file:line:col, never an exception.
// nlohmann reports a syntax error with its byte offset, but a number too large for a double
// (`1e99999`) as out_of_range without one; the position is then that of the number's text.
#pragma once

#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "mforge/support/error.hpp"

namespace mforge {

Expected<nlohmann::json> parseJsonDocument(std::string_view text, const std::string& file);

// 1-based line and column of byte `offset` of `text` (clamped to its end).
SourceLocation locationOfOffset(std::string_view text, std::size_t offset, const std::string& file);

}  // namespace mforge
