// Our JSON case-library format, version 1 (docs/formats/cases.md).
#include <cmath>
#include <set>
#include <string>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "mforge/support/json.hpp"

#include "mforge/casebase/case_library.hpp"

namespace mforge::casebase {
namespace {

namespace rt = mforge::runtime;
using json = nlohmann::json;
using ojson = nlohmann::ordered_json;

constexpr const char* kFormat = "mforge-cases";
constexpr int kVersion = 1;

struct Ctx {
  std::string file;
  std::string_view text;
  [[noreturn]] void fail(const std::string& path, const std::string& message) const {
    throw InputError{badInput(locationOfJsonPath(text, path, file), path + ": " + message)};
  }
};

const json& member(const Ctx& ctx, const json& j, const std::string& path, const char* key) {
  auto it = j.find(key);
  if (it == j.end()) ctx.fail(path, fmt::format("missing \"{}\"", key));
  return *it;
}

double real(const Ctx& ctx, const json& j, const std::string& path) {
  if (!j.is_number()) ctx.fail(path, "expected a number");
  double v = j.get<double>();
  if (!std::isfinite(v)) ctx.fail(path, "expected a finite number");
  return v;
}

long whole(const Ctx& ctx, const json& j, const std::string& path, long lo, long hi) {
  if (!j.is_number_integer()) ctx.fail(path, "expected a whole number");
  long long v = j.get<long long>();
  if (v < lo || v > hi) ctx.fail(path, fmt::format("{} is outside [{}, {}]", v, lo, hi));
  return static_cast<long>(v);
}

bool boolean(const Ctx& ctx, const json& j, const std::string& path) {
  if (!j.is_boolean()) ctx.fail(path, "expected true or false");
  return j.get<bool>();
}

// A number, or {"value", "prob", "importance", "membership"} (the last three default to 1).
Feature feature(const Ctx& ctx, const json& j, const std::string& path) {
  Feature f;
  if (j.is_number()) {
    f.value = real(ctx, j, path);
    return f;
  }
  if (!j.is_object()) ctx.fail(path, "expected a number or an object with \"value\"");
  for (auto it = j.begin(); it != j.end(); ++it)
    if (it.key() != "value" && it.key() != "prob" && it.key() != "importance" && it.key() != "membership")
      ctx.fail(path, fmt::format("unknown key \"{}\"", it.key()));
  f.value = real(ctx, member(ctx, j, path, "value"), path + ".value");
  if (j.contains("prob")) f.prob = real(ctx, j["prob"], path + ".prob");
  if (j.contains("importance")) f.importance = real(ctx, j["importance"], path + ".importance");
  if (j.contains("membership")) f.membership = real(ctx, j["membership"], path + ".membership");
  return f;
}

ojson featureJson(const Feature& f) {
  if (f.prob == 1.0 && f.importance == 1.0 && f.membership == 1.0) return f.value;
  return ojson{{"value", f.value}, {"prob", f.prob}, {"importance", f.importance}, {"membership", f.membership}};
}

Case readCase(const Ctx& ctx, const json& j, const std::string& path) {
  if (!j.is_object()) ctx.fail(path, "expected an object");
  Case c;
  c.id = static_cast<int>(whole(ctx, member(ctx, j, path, "id"), path + ".id", 0, 1000000000));
  const json& name = member(ctx, j, path, "name");
  if (!name.is_string()) ctx.fail(path + ".name", "expected a string");
  c.name = name.get<std::string>();
  if (j.contains("type")) c.type = static_cast<int>(whole(ctx, j["type"], path + ".type", -1000000, 1000000));
  const json& fs = member(ctx, j, path, "features");
  std::string fp = path + ".features";
  if (!fs.is_object()) ctx.fail(fp, "expected an object");
  c.goal_distance = feature(ctx, member(ctx, fs, fp, "goal_distance"), fp + ".goal_distance");
  const json& regions = member(ctx, fs, fp, "regions");
  if (!regions.is_array() || regions.empty() || regions.size() > static_cast<std::size_t>(kMaxRegions))
    ctx.fail(fp + ".regions", fmt::format("expected a list of 1 to {} regions", kMaxRegions));
  for (std::size_t r = 0; r < regions.size(); ++r) {
    std::string rp = fmt::format("{}.regions[{}]", fp, r);
    if (!regions[r].is_object()) ctx.fail(rp, "expected {\"density\", \"distance\"}");
    Region g;
    g.density = feature(ctx, member(ctx, regions[r], rp, "density"), rp + ".density");
    g.distance = feature(ctx, member(ctx, regions[r], rp, "distance"), rp + ".distance");
    c.regions.push_back(g);
  }
  c.short_term = feature(ctx, member(ctx, fs, fp, "short_term"), fp + ".short_term");
  c.long_term = feature(ctx, member(ctx, fs, fp, "long_term"), fp + ".long_term");
  if (fs.contains("case_time")) c.case_time = feature(ctx, fs["case_time"], fp + ".case_time");
  // Outputs by name; one left out keeps MissionLab's default.
  Case d = defaultCase(c.id, 0);
  c.outputs = d.outputs;
  if (j.contains("outputs")) {
    const json& os = j["outputs"];
    std::string op = path + ".outputs";
    if (!os.is_object()) ctx.fail(op, "expected an object keyed by output name");
    for (auto it = os.begin(); it != os.end(); ++it) {
      std::string p = op + "." + it.key();
      int k = rt::cbrOutputIndex(it.key().c_str());
      if (k < 0) ctx.fail(p, "unknown case output");
      const rt::CbrOutputSpec& spec = rt::cbrOutputSpec(k);
      Output& o = c.outputs[static_cast<std::size_t>(k)];
      const json& v = it.value();
      if (v.is_number()) {
        o.value = spec.is_int ? static_cast<double>(whole(ctx, v, p, -1000000000, 1000000000)) : real(ctx, v, p);
        continue;
      }
      if (!v.is_object()) ctx.fail(p, "expected a number or {\"value\", \"adapt\", \"adaptation\"}");
      for (auto m = v.begin(); m != v.end(); ++m)
        if (m.key() != "value" && m.key() != "adapt" && m.key() != "adaptation")
          ctx.fail(p, fmt::format("unknown key \"{}\"", m.key()));
      const json& value = member(ctx, v, p, "value");
      o.value = spec.is_int ? static_cast<double>(whole(ctx, value, p + ".value", -1000000000, 1000000000))
                            : real(ctx, value, p + ".value");
      if (v.contains("adapt")) o.adapt = boolean(ctx, v["adapt"], p + ".adapt");
      if (v.contains("adaptation")) {
        o.has_adaptation = true;
        o.adaptation = spec.is_int ? static_cast<double>(whole(ctx, v["adaptation"], p + ".adaptation", -1000000000,
                                                               1000000000))
                                   : real(ctx, v["adaptation"], p + ".adaptation");
      }
    }
  }
  if (j.contains("success")) c.success = real(ctx, j["success"], path + ".success");
  if (j.contains("heuristic_threshold"))
    c.heur_thresh = real(ctx, j["heuristic_threshold"], path + ".heuristic_threshold");
  if (j.contains("improvement")) c.improvement = real(ctx, j["improvement"], path + ".improvement");
  if (j.contains("uses")) c.uses = whole(ctx, j["uses"], path + ".uses", 0, 1000000000000000L);
  if (j.contains("activation")) c.activation = real(ctx, j["activation"], path + ".activation");
  return c;
}

}  // namespace

Expected<CaseLibrary> readCasesJson(std::string_view text, const std::string& file) {
  auto parsed = parseJsonDocument(text, file);
  if (!parsed) return parsed.error();
  const json& j = *parsed;
  try {
    Ctx ctx{file, text};
    if (!j.is_object()) ctx.fail("(root)", "expected an object");
    const json& format = member(ctx, j, "(root)", "format");
    if (!format.is_string() || format.get<std::string>() != kFormat)
      ctx.fail("format", fmt::format("expected \"{}\"", kFormat));
    long version = whole(ctx, member(ctx, j, "(root)", "version"), "version", 0, 1000000);
    if (version != kVersion) ctx.fail("version", fmt::format("version {} is not supported (1 expected)", version));
    CaseLibrary lib;
    if (j.contains("modifiable")) lib.modifiable = boolean(ctx, j["modifiable"], "modifiable");
    const json& cases = member(ctx, j, "(root)", "cases");
    if (!cases.is_array()) ctx.fail("cases", "expected a list");
    if (cases.size() > static_cast<std::size_t>(kMaxCases)) ctx.fail("cases", fmt::format("more than {} cases", kMaxCases));
    for (std::size_t i = 0; i < cases.size(); ++i) lib.cases.push_back(readCase(ctx, cases[i], fmt::format("cases[{}]", i)));
    if (j.contains("regions")) {
      long n = whole(ctx, j["regions"], "regions", 1, kMaxRegions);
      for (std::size_t i = 0; i < lib.cases.size(); ++i)
        if (static_cast<long>(lib.cases[i].regions.size()) != n)
          ctx.fail(fmt::format("cases[{}].features.regions", i),
                   fmt::format("{} regions, the library says {}", lib.cases[i].regions.size(), n));
    }
    auto case_at = [&](std::size_t i) { return locationOfJsonPath(text, fmt::format("cases[{}]", i), file); };
    if (auto v = validate(lib, file, case_at); !v) {
      Error e = v.error();
      if (e.where.line == 0) e.where = locationOfJsonPath(text, "", file);
      return e;
    }
    return lib;
  } catch (const InputError& e) {
    return e.error;
  }
}

std::string writeCasesJson(const CaseLibrary& lib) {
  ojson j;
  j["format"] = kFormat;
  j["version"] = kVersion;
  j["modifiable"] = lib.modifiable;
  j["regions"] = lib.numRegions();
  ojson cases = ojson::array();
  for (const Case& c : lib.cases) {
    ojson jc;
    jc["id"] = c.id;
    jc["name"] = c.name;
    jc["type"] = c.type;
    ojson fs;
    fs["goal_distance"] = featureJson(c.goal_distance);
    ojson regions = ojson::array();
    for (const Region& g : c.regions) regions.push_back(ojson{{"density", featureJson(g.density)}, {"distance", featureJson(g.distance)}});
    fs["regions"] = regions;
    fs["short_term"] = featureJson(c.short_term);
    fs["long_term"] = featureJson(c.long_term);
    fs["case_time"] = featureJson(c.case_time);
    jc["features"] = fs;
    ojson os;
    for (int k = 0; k < rt::kCbrOutputs; ++k) {
      const rt::CbrOutputSpec& spec = rt::cbrOutputSpec(k);
      const Output& o = c.outputs[static_cast<std::size_t>(k)];
      ojson jo;
      if (spec.is_int) jo["value"] = static_cast<long long>(o.value);
      else jo["value"] = o.value;
      jo["adapt"] = o.adapt;
      if (o.has_adaptation) {
        if (spec.is_int) jo["adaptation"] = static_cast<long long>(o.adaptation);
        else jo["adaptation"] = o.adaptation;
      }
      os[spec.name] = jo;
    }
    jc["outputs"] = os;
    jc["success"] = c.success;
    jc["heuristic_threshold"] = c.heur_thresh;
    jc["improvement"] = c.improvement;
    if (c.uses != 0 || c.activation != 0.0) {  // training statistics (casebase train)
      jc["uses"] = c.uses;
      jc["activation"] = c.activation;
    }
    cases.push_back(jc);
  }
  j["cases"] = cases;
  return j.dump(2) + "\n";
}

}  // namespace mforge::casebase
