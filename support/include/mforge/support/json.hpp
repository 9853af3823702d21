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

// Where the value at `path` starts in the JSON document `text`, so that a reader's content error
// ("tables[2].q[3]: expected finite numbers") points at the value it is about. `path` is the form
// the readers print: members joined by '.', array elements as [i] (`cases[0].features.regions`,
// `transition[1][4][2]`); "" or "(root)" is the document itself. When the path leaves the document
// (a missing member, an index past the end, a value of another type), the location is that of the
// deepest value the path reaches: for a "missing x" error, the object that lacks it. A repeated
// member resolves to its last occurrence, the one nlohmann keeps. Never fails: text that is not
// JSON, or a path it cannot follow, gives the deepest location reached (at worst 1:1).
SourceLocation locationOfJsonPath(std::string_view text, std::string_view path, const std::string& file);

}  // namespace mforge
