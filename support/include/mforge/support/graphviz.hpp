// Rendering Graphviz text: `.dot` is written as is; `.svg` runs Graphviz's `dot -Tsvg`.
#pragma once

#include <string>

#include "mforge/support/error.hpp"

namespace mforge {

// Writes `dot_text` to `path`: verbatim for a `.dot` path, rendered by `dot -Tsvg` for `.svg`.
// Errors when the extension is neither or Graphviz is not installed.
Expected<void> writeGraph(const std::string& dot_text, const std::string& path);

// Quotes a string for use as a Graphviz ID or label.
std::string dotQuote(const std::string& s);

}  // namespace mforge
