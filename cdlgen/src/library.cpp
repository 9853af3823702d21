// CDL library loading: see library.hpp.
#include "mforge/cdlgen/library.hpp"

#include <filesystem>

#include "mforge/support/files.hpp"

namespace mforge::cdl {
namespace {

bool knownArch(const std::string& arch) {
  return arch == "AuRA" || arch == "AuRA.urban" || arch == "AuRA.naval" || arch == "UGV";
}

// Finds `name` in the library set: a path (directories) or the embedded entry. Empty when absent.
std::string locate(const LibraryOptions& options, const std::string& name) {
  if (options.dirs.empty()) {
    for (const auto& [file, text] : embeddedLibrary())
      if (file == name) return name;
    return "";
  }
  for (const std::string& dir : options.dirs) {
    std::filesystem::path p = std::filesystem::path(dir) / name;
    std::error_code ec;
    if (std::filesystem::is_regular_file(p, ec)) return p.string();
  }
  return "";
}

Expected<std::string> contents(const LibraryOptions& options, const std::string& located) {
  if (options.dirs.empty()) {
    for (const auto& [file, text] : embeddedLibrary())
      if (file == located) return text;
    return Error{ErrorCode::kInternal, "embedded library file missing: " + located, {}};
  }
  return readFile(located, std::size_t{64} << 20);
}

}  // namespace

Expected<std::vector<std::string>> libraryFilesFor(const LibraryOptions& options, const std::string& arch) {
  std::vector<std::string> files;
  std::string where = options.dirs.empty() ? "the built-in library" : "the library directories";
  std::string gen = locate(options, "default.gen");
  if (gen.empty()) return Error{ErrorCode::kIo, "default.gen not found in " + where, {}};
  files.push_back(gen);
  std::string agents;
  if (!arch.empty()) {
    std::string def = locate(options, "default." + arch);
    if (def.empty() && !knownArch(arch))
      return badInput({}, "unknown architecture '" + arch + "' (no default." + arch + " in " + where + ")");
    if (!def.empty()) files.push_back(def);
    agents = locate(options, "agents." + arch);
  }
  if (agents.empty()) agents = locate(options, "agents.gen");
  if (!agents.empty()) files.push_back(agents);
  return files;
}

Expected<SymbolTable> loadLibraries(const LibraryOptions& options, const std::string& arch,
                                    std::vector<Warning>* warnings, std::vector<std::string>* loaded) {
  auto files = libraryFilesFor(options, arch);
  if (!files) return files.error();
  SymbolTable symbols;
  addBuiltins(symbols);
  for (const std::string& f : files.value()) {
    auto text = contents(options, f);
    if (!text) return text.error();
    symbols.setArch("");
    symbols.setLibrary(std::filesystem::path(f).filename().string());
    std::string shown = options.dirs.empty() ? "<builtin>/" + f : f;
    auto parsed = parseFile(text.value(), shown, symbols, warnings);
    if (!parsed) return parsed.error();
    if (loaded) loaded->push_back(shown);
  }
  symbols.setArch(arch);
  symbols.setLibrary("mission");
  return symbols;
}

}  // namespace mforge::cdl
