// CDL parser (MISSIONLAB.md §3): one file at a time, against a symbol table that it also extends
// with what the file declares. Syntax errors and references to undeclared names come back as
// `file:line:col: error: ...` (ErrorCode::kBadInput); recoverable oddities become warnings.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "mforge/cdlgen/ast.hpp"
#include "mforge/cdlgen/symbols.hpp"

namespace mforge::cdl {

struct Warning {
  SourceLocation where;
  std::string message;
  std::string str() const;  // "file:line:col: warning: message"
};

struct ParseOptions {
  // Check names against the symbol table (agent classes, named agents, parameter names). Off only
  // for syntax-only tests.
  bool resolve_names = true;
};

// Parses `text` (the contents of `path`). Declarations are added to `symbols` as they are read, so
// a library parsed first makes its names visible to the files parsed after it.
Expected<File> parseFile(std::string_view text, const std::string& path, SymbolTable& symbols,
                         std::vector<Warning>* warnings = nullptr, const ParseOptions& options = {});

// The architecture a mission binds (its first `bindArch X;`), or "" when it binds none. Used to pick
// the libraries to load before the mission is parsed.
std::string findBoundArch(std::string_view text);

}  // namespace mforge::cdl
