// CaseLibrary: defaults, validation, file dispatch and the runtime's plain-array view.
#include <cmath>
#include <set>
#include <string_view>

#include <fmt/format.h>

#include "mforge/casebase/case_library.hpp"
#include "mforge/support/files.hpp"

namespace mforge::casebase {

namespace rt = mforge::runtime;

Case defaultCase(int id, int regions) {
  Case c;
  c.id = id;
  c.name = fmt::format("DEFAULT*{}", id);
  c.regions.resize(static_cast<std::size_t>(regions < 0 ? 0 : regions));
  for (int k = 0; k < rt::kCbrOutputs; ++k) {
    const rt::CbrOutputSpec& s = rt::cbrOutputSpec(k);
    c.outputs[static_cast<std::size_t>(k)] = Output{s.def, s.adapt, false, 0.0};
  }
  return c;
}

Expected<void> validate(const CaseLibrary& lib, const std::string& file,
                        const std::function<SourceLocation(std::size_t)>& case_at) {
  auto bad = [&](std::string m) { return badInput(SourceLocation{file, 0, 0}, std::move(m)); };
  if (lib.cases.size() > static_cast<std::size_t>(kMaxCases))
    return bad(fmt::format("more than {} cases", kMaxCases));
  std::set<int> ids;
  auto finite = [](const Feature& f) {
    return std::isfinite(f.value) && std::isfinite(f.prob) && std::isfinite(f.importance) && std::isfinite(f.membership);
  };
  for (std::size_t i = 0; i < lib.cases.size(); ++i) {
    const Case& c = lib.cases[i];
    std::string where = fmt::format("case {} (ID {})", i + 1, c.id);
    auto bad_case = [&](std::string m) {
      return badInput(case_at ? case_at(i) : SourceLocation{file, 0, 0}, std::move(m));
    };
    if (!ids.insert(c.id).second) return bad_case(fmt::format("{}: the ID is used twice", where));
    if (c.id < 0) return bad_case(where + ": the ID must not be negative");
    if (c.name.empty() || c.name.find_first_of(" \t\r\n") != std::string::npos)
      return bad_case(where + ": the name must be one token without whitespace");
    if (c.regions.empty() || c.regions.size() > static_cast<std::size_t>(kMaxRegions))
      return bad_case(fmt::format("{}: {} regions; between 1 and {} expected", where, c.regions.size(), kMaxRegions));
    if (c.regions.size() != lib.cases.front().regions.size())
      return bad_case(fmt::format("{}: {} regions, case 1 has {}", where, c.regions.size(), lib.cases.front().regions.size()));
    bool ok = finite(c.goal_distance) && finite(c.short_term) && finite(c.long_term) && finite(c.case_time) &&
              std::isfinite(c.success) && std::isfinite(c.heur_thresh) && std::isfinite(c.improvement) &&
              std::isfinite(c.activation) && c.uses >= 0;
    for (const Region& g : c.regions) ok = ok && finite(g.density) && finite(g.distance);
    for (const Output& o : c.outputs) ok = ok && std::isfinite(o.value) && std::isfinite(o.adaptation);
    if (!ok) return bad_case(where + ": a value is not finite");
    for (int k = 0; k < rt::kCbrOutputs; ++k) {
      const Output& o = c.outputs[static_cast<std::size_t>(k)];
      if (rt::cbrOutputSpec(k).is_int &&
          (std::floor(o.value) != o.value || std::floor(o.adaptation) != o.adaptation || std::fabs(o.value) > 1e9 ||
           std::fabs(o.adaptation) > 1e9))
        return bad_case(fmt::format("{}: {} must be a whole number", where, rt::cbrOutputSpec(k).name));
    }
  }
  return {};
}

namespace {
bool endsWith(const std::string& path, std::string_view ext) {
  return path.size() >= ext.size() && path.compare(path.size() - ext.size(), ext.size(), ext) == 0;
}
}  // namespace

Expected<CaseLibrary> readCaseLibraryFile(const std::string& path) {
  auto text = readFile(path, std::size_t{256} << 20);
  if (!text) return text.error();
  bool json = endsWith(path, ".json");
  if (!json && !endsWith(path, ".cases")) {
    std::size_t b = text->find_first_not_of(" \t\r\n");
    json = b != std::string::npos && (*text)[b] == '{';
  }
  return json ? readCasesJson(*text, path) : readCasesText(*text, path);
}

Expected<std::string> caseLibraryFileText(const CaseLibrary& lib, const std::string& path) {
  if (endsWith(path, ".cases")) return writeCasesText(lib);
  return writeCasesJson(lib);
}

std::vector<rt::CbrCase> toRuntimeCases(const CaseLibrary& lib) {
  std::vector<rt::CbrCase> out;
  out.reserve(lib.cases.size());
  for (const Case& c : lib.cases) {
    rt::CbrCase r;
    r.id = c.id;
    r.features.spatial.goal_distance = c.goal_distance.value;
    int n = static_cast<int>(c.regions.size() > static_cast<std::size_t>(rt::kCbrMaxRegions) ? rt::kCbrMaxRegions
                                                                                            : c.regions.size());
    r.features.spatial.num_regions = n;
    for (int j = 0; j < n; ++j) {
      r.features.spatial.density[j] = c.regions[static_cast<std::size_t>(j)].density.value;
      r.features.spatial.distance[j] = c.regions[static_cast<std::size_t>(j)].distance.value;
    }
    r.features.short_term = c.short_term.value;
    r.features.long_term = c.long_term.value;
    r.features.case_time = c.case_time.value;
    bool has_adaptation = false;
    for (int k = 0; k < rt::kCbrOutputs; ++k) {
      const Output& o = c.outputs[static_cast<std::size_t>(k)];
      r.out[k] = o.value;
      r.adapt[k] = o.adapt;
      r.adaptation[k] = o.has_adaptation ? o.adaptation : 0.0;
      has_adaptation = has_adaptation || o.has_adaptation;
    }
    r.has_adaptation = has_adaptation;
    r.success = c.success;
    r.heur_thresh = c.heur_thresh;
    r.improvement = c.improvement;
    r.uses = c.uses;
    r.activation = c.activation;
    out.push_back(r);
  }
  return out;
}

std::vector<std::string> caseNames(const CaseLibrary& lib) {
  std::vector<std::string> names;
  names.reserve(lib.cases.size());
  for (const Case& c : lib.cases) names.push_back(c.name);
  return names;
}

CaseLibrary fromRuntimeCases(const std::vector<rt::CbrCase>& cases, bool modifiable, const std::vector<std::string>& names) {
  CaseLibrary lib;
  lib.modifiable = modifiable;
  for (std::size_t k = 0; k < cases.size(); ++k) {
    const rt::CbrCase& r = cases[k];
    int n = r.features.spatial.num_regions;
    if (n < 0) n = 0;
    if (n > rt::kCbrMaxRegions) n = rt::kCbrMaxRegions;
    Case c = defaultCase(r.id, n);
    c.goal_distance.value = r.features.spatial.goal_distance;
    for (int j = 0; j < n; ++j) {
      c.regions[static_cast<std::size_t>(j)].density.value = r.features.spatial.density[j];
      c.regions[static_cast<std::size_t>(j)].distance.value = r.features.spatial.distance[j];
    }
    c.short_term.value = r.features.short_term;
    c.long_term.value = r.features.long_term;
    c.case_time.value = r.features.case_time;
    for (int o = 0; o < rt::kCbrOutputs; ++o)
      c.outputs[static_cast<std::size_t>(o)] = Output{r.out[o], r.adapt[o], r.has_adaptation, r.adaptation[o]};
    c.success = r.success;
    c.heur_thresh = r.heur_thresh;
    c.improvement = r.improvement;
    c.uses = r.uses;
    c.activation = r.activation;
    if (k < names.size() && !names[k].empty()) c.name = names[k];
    lib.cases.push_back(std::move(c));
  }
  return lib;
}

}  // namespace mforge::casebase
