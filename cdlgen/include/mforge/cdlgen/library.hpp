// CDL library loading. A mission is parsed after the libraries of the architecture it binds
// (MISSIONLAB.md §2, §5): `default.gen`, then `default.<arch>`, then the architecture's agents file
// `agents.<arch>` (`agents.gen` only when no architecture is bound, or when the library set has no
// agents file for it). By default the libraries are mforge's own (cdlgen/lib/, embedded into the
// binary at build time); LibraryOptions::dirs replaces them with the files found in those
// directories (e.g. MissionLab's lib/), searched in order.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "mforge/cdlgen/parser.hpp"
#include "mforge/cdlgen/symbols.hpp"

namespace mforge::cdl {

struct LibraryOptions {
  std::vector<std::string> dirs;  // empty: use the embedded standard library
};

// The embedded standard library: (file name, contents) pairs, e.g. ("default.gen", "...").
const std::vector<std::pair<std::string, std::string>>& embeddedLibrary();

// The library files to load for `arch`, in order, among those that exist in the library set.
// Fails when `arch` is bound but the set has no `default.<arch>` and `arch` is not a known
// architecture (AuRA, AuRA.urban, AuRA.naval, UGV).
Expected<std::vector<std::string>> libraryFilesFor(const LibraryOptions& options, const std::string& arch);

// Parses the libraries for `arch` into a fresh symbol table (builtins first). `loaded` receives
// the file names (paths for directory libraries) in load order.
Expected<SymbolTable> loadLibraries(const LibraryOptions& options, const std::string& arch,
                                    std::vector<Warning>* warnings = nullptr,
                                    std::vector<std::string>* loaded = nullptr);

}  // namespace mforge::cdl
