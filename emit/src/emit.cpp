// `mforge runtime emit`: the files of an emitted project (emit.hpp, docs/emit.md).
#include "mforge/emit/emit.hpp"

#include <filesystem>
#include <system_error>

#include <fmt/format.h>

#include "embedded.hpp"
#include "mforge/support/files.hpp"

namespace mforge::emit {

namespace {

constexpr const char* kTemplatePrefix = "template/";

// Replaces every `key` in `text` by `value`.
std::string substitute(std::string text, const std::string& key, const std::string& value) {
  for (std::size_t at = text.find(key); at != std::string::npos; at = text.find(key, at + value.size()))
    text.replace(at, key.size(), value);
  return text;
}

}  // namespace

std::string robotName(const runtime::Mission& mission, int index) {
  const std::string& name = mission.robots[static_cast<std::size_t>(index)].name;
  return name.empty() ? fmt::format("robot{}", index + 1) : name;
}

std::string robotDirName(const std::string& name) {
  std::string out;
  for (char c : name) {
    bool plain = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-' ||
                 c == '.';
    out += plain ? c : '_';
  }
  if (out.empty() || out == "." || out == "..") out = "robot" + out;
  return out;
}

std::vector<EmittedFile> emitProject(const runtime::Program& program, const EmitInfo& info) {
  std::vector<EmittedFile> files;
  // Templates first (their names without the prefix), then the runtime under runtime/.
  for (const EmbeddedFile& f : embeddedFiles()) {
    if (f.path.rfind(kTemplatePrefix, 0) != 0) continue;
    std::string name = f.path.substr(std::string(kTemplatePrefix).size());
    std::string content = f.content;
    if (name == "README.md") {
      content = substitute(content, "@ROBOT@", info.robot_name);
      content = substitute(content, "@MISSION@", info.mission_path);
    }
    files.push_back({name, content});
  }
  files.push_back({"mission_tables.cpp", writeTables(program, info)});
  for (const EmbeddedFile& f : embeddedFiles())
    if (f.path.rfind(kTemplatePrefix, 0) != 0) files.push_back({f.path, f.content});
  return files;
}

Expected<std::vector<std::string>> writeProject(const std::string& dir, const std::vector<EmittedFile>& files) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec))
    return Error{ErrorCode::kIo, fmt::format("'{}' exists and is not a directory", dir), {dir, 0, 0}};
  std::vector<std::string> written;
  for (const EmittedFile& f : files) {
    fs::path path = fs::path(dir) / f.path;
    fs::create_directories(path.parent_path(), ec);
    if (ec)
      return Error{ErrorCode::kIo, fmt::format("cannot create directory '{}': {}", path.parent_path().string(), ec.message()),
                   {}};
    if (auto w = writeFileAtomic(path.string(), f.content); !w) return w.error();
    written.push_back(path.string());
  }
  return written;
}

}  // namespace mforge::emit
