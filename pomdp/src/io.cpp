// Format selection for the model readers and writers: names and extensions to ModelFormat, whole
// files to the right reader (content sniffing when the extension says nothing).
#include "mforge/pomdp/io.hpp"

#include <algorithm>
#include <cctype>
#include <string>

#include <fmt/format.h>

#include "mforge/support/files.hpp"

namespace mforge::pomdp {
namespace {

std::string lower(std::string_view s) {
  std::string out(s);
  std::transform(out.begin(), out.end(), out.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return out;
}

// The extension after the last '.' of the last path component, lower-cased; empty when none.
std::string extension(std::string_view path) {
  auto slash = path.find_last_of('/');
  std::string_view base = slash == std::string_view::npos ? path : path.substr(slash + 1);
  auto dot = base.find_last_of('.');
  if (dot == std::string_view::npos || dot == 0) return {};
  return lower(base.substr(dot + 1));
}

// First non-blank character decides: '<' is XML, '{' is JSON, anything else Cassandra.
ModelFormat sniff(std::string_view text) {
  for (char c : text) {
    if (c == ' ' || c == '\t' || c == '\n' || c == '\r') continue;
    if (c == '<') return ModelFormat::kPomdpx;
    if (c == '{') return ModelFormat::kJson;
    break;
  }
  return ModelFormat::kCassandra;
}

}  // namespace

Expected<ModelFormat> formatFromName(std::string_view name_or_path) {
  const std::string name = lower(name_or_path);
  if (name == "pomdp" || name == "cassandra") return ModelFormat::kCassandra;
  if (name == "pomdpx") return ModelFormat::kPomdpx;
  if (name == "json") return ModelFormat::kJson;
  const std::string ext = extension(name_or_path);
  if (ext == "pomdp") return ModelFormat::kCassandra;
  if (ext == "pomdpx" || ext == "xml") return ModelFormat::kPomdpx;
  if (ext == "json") return ModelFormat::kJson;
  return Error{ErrorCode::kUsage,
               fmt::format("unknown model format '{}' (expected pomdp, cassandra, pomdpx or json, or a path ending "
                           "in .pomdp, .pomdpx, .xml or .json)",
                           name_or_path),
               {}};
}

Expected<Model> readModelFile(const std::string& path, ReadNotes* notes) {
  auto text = readFile(path);
  if (!text) return text.error();
  auto format = formatFromName(path);
  const ModelFormat f = format ? *format : sniff(*text);
  switch (f) {
    case ModelFormat::kCassandra: return readCassandra(*text, path, notes);
    case ModelFormat::kPomdpx: return readPomdpx(*text, path, notes);
    case ModelFormat::kJson: return readModelJson(*text, path, notes);
  }
  return Error{ErrorCode::kInternal, "unhandled model format", SourceLocation{path, 0, 0}};
}

std::string writeModel(const Model& model, ModelFormat format) {
  switch (format) {
    case ModelFormat::kCassandra: return writeCassandra(model);
    case ModelFormat::kPomdpx: return writePomdpx(model);
    case ModelFormat::kJson: return writeModelJson(model);
  }
  return {};
}

}  // namespace mforge::pomdp
