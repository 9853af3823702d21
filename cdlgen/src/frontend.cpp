// Front-end convenience: see frontend.hpp.
#include "mforge/cdlgen/frontend.hpp"

#include "mforge/cdlgen/lower.hpp"
#include "mforge/support/files.hpp"

namespace mforge::cdl {
namespace {

Expected<File> parseWith(std::string_view text, const std::string& path, const LibraryOptions& libraries,
                         SymbolTable& symbols, std::vector<Warning>* warnings, std::vector<std::string>* loaded) {
  const BoundArch arch = findBoundArch(text);
  auto libs = loadLibraries(libraries, arch.name, warnings, loaded);
  if (!libs) return placeLibraryError(libs.error(), arch, path);
  symbols = std::move(libs.value());
  symbols.setArch("");
  symbols.setLibrary("mission");
  return parseFile(text, path, symbols, warnings);
}

}  // namespace

Expected<File> parseMissionText(std::string_view text, const std::string& path, const LibraryOptions& libraries,
                                std::vector<Warning>* warnings) {
  SymbolTable symbols;
  return parseWith(text, path, libraries, symbols, warnings, nullptr);
}

Expected<LoadedMission> loadMissionText(std::string_view text, const std::string& path,
                                        const LibraryOptions& libraries) {
  LoadedMission out;
  SymbolTable symbols;
  auto file = parseWith(text, path, libraries, symbols, &out.warnings, &out.libraries);
  if (!file) return file.error();
  out.ast = std::move(file.value());
  auto mission = lowerMission(out.ast, symbols, &out.warnings);
  if (!mission) return mission.error();
  out.mission = std::move(mission.value());
  return out;
}

Expected<LoadedMission> loadMissionFile(const std::string& path, const LibraryOptions& libraries) {
  auto text = readFile(path, std::size_t{64} << 20);
  if (!text) return text.error();
  return loadMissionText(text.value(), path, libraries);
}

}  // namespace mforge::cdl
