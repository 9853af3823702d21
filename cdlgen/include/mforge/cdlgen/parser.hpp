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

// The architecture a mission binds (its first `bindArch X;`): the name, "" when it binds none, and
// where the name starts (line and column; the file is left to the caller). Used to pick the libraries
// to load before the mission is parsed, and to place an unknown architecture's error.
struct BoundArch {
  std::string name;
  SourceLocation where;
};
BoundArch findBoundArch(std::string_view text);

// `error` from loading the libraries of `arch`, placed at the mission's `bindArch` name in `path`
// when it has no place of its own (an unknown architecture).
Error placeLibraryError(Error error, const BoundArch& arch, const std::string& path);

}  // namespace mforge::cdl
