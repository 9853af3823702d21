#include "mforge/support/graphviz.hpp"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>

#include <fmt/format.h>

#include "mforge/support/files.hpp"

namespace mforge {

std::string dotQuote(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (c == '\n') {
      out += "\\n";
      continue;
    }
    out += c;
  }
  return out + "\"";
}

Expected<void> writeGraph(const std::string& dot_text, const std::string& path) {
  auto ends = [&](const char* suf) {
    std::string s(suf);
    return path.size() >= s.size() && path.compare(path.size() - s.size(), s.size(), s) == 0;
  };
  if (ends(".dot") || ends(".gv")) return writeFileAtomic(path, dot_text);
  if (!ends(".svg")) return Error{ErrorCode::kUsage, fmt::format("'{}': output must end in .dot or .svg", path), {}};
  std::string dot_path = fmt::format("{}.tmp.{}.dot", path, ::getpid());
  if (auto w = writeFileAtomic(dot_path, dot_text); !w) return w;
  std::string tmp_svg = fmt::format("{}.tmp.{}", path, ::getpid());
  std::string cmd = fmt::format("dot -Tsvg '{}' -o '{}' 2>/dev/null", dot_path, tmp_svg);
  int rc = std::system(cmd.c_str());
  std::remove(dot_path.c_str());
  if (rc != 0) {
    std::remove(tmp_svg.c_str());
    return Error{ErrorCode::kIo, "Graphviz 'dot' failed or is not installed (apt-get install graphviz)", {}};
  }
  if (std::rename(tmp_svg.c_str(), path.c_str()) != 0) {
    return Error{ErrorCode::kIo, fmt::format("cannot write '{}'", path), {}};
  }
  return {};
}

}  // namespace mforge
