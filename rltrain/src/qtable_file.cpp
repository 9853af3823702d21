// The mforge-qtable v1 reader and writer (qtable_file.hpp, docs/formats/qtable.md).
#include "mforge/rltrain/qtable_file.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <system_error>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "mforge/support/json.hpp"

namespace mforge::rltrain {

namespace {
constexpr long kMaxQEntries = 1L << 20;  // the runtime's limit per coordinator (qlearn.hpp)
}  // namespace

// Reads a Q-table file; a file that does not exist is an empty set (the run starts fresh).
Expected<std::vector<sim::QTable>> readQTableFile(const std::string& path) {
  std::vector<sim::QTable> out;
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    return Error{ErrorCode::kBadInput, "the Q-table path is a directory", SourceLocation{path, 0, 0}};
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return out;
  std::string text;
  char buf[65536];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, f)) > 0;) {
    text.append(buf, n);
    if (text.size() > (std::size_t{1} << 30)) {
      std::fclose(f);
      return Error{ErrorCode::kBadInput, "Q-table file is larger than 1 GiB", SourceLocation{path, 1, 1}};
    }
  }
  std::fclose(f);
  auto parsed = parseJsonDocument(text, path);
  if (!parsed) return parsed.error();
  const nlohmann::json& j = *parsed;
  // An error about the value at `at` (a path as locationOfJsonPath reads it; "" is the document).
  auto bad = [&](const std::string& at, const std::string& m) {
    return Error{ErrorCode::kBadInput, at.empty() ? m : at + ": " + m, locationOfJsonPath(text, at, path)};
  };
  // Types are checked before values are read: nlohmann's value()/get() throw on a mismatch.
  if (!j.is_object() || !j.contains("format") || !j["format"].is_string() || j["format"].get<std::string>() != "mforge-qtable")
    return bad("", "not an mforge Q-table (\"format\": \"mforge-qtable\" expected)");
  if (!j.contains("version") || !j["version"].is_number_integer() || j["version"].get<long long>() != 1)
    return bad("version", "unsupported Q-table version (1 expected)");
  if (!j.contains("tables") || !j["tables"].is_array()) return bad("", "Q-table file has no \"tables\" list");
  const auto& tables = j["tables"];
  if (tables.size() > 4096) return bad("tables", "more than 4096 tables");
  for (std::size_t i = 0; i < tables.size(); ++i) {
    const auto& t = tables[i];
    std::string where = fmt::format("tables[{}]", i);
    if (!t.is_object()) return bad(where, "expected an object");
    sim::QTable q;
    auto integer = [&](const char* key, long lo, long hi, long& v) -> bool {
      if (!t.contains(key) || !t[key].is_number_integer()) return false;
      long long x = t[key].get<long long>();
      if (x < lo || x > hi) return false;
      v = static_cast<long>(x);
      return true;
    };
    auto number = [&](const char* key, double lo, double hi, double& v) -> bool {
      if (!t.contains(key) || !t[key].is_number()) return false;
      v = t[key].get<double>();
      return std::isfinite(v) && v >= lo && v <= hi;
    };
    long learner = 0, states = 0, actions = 0, runs = 0;
    if (!t.contains("robot") || !t["robot"].is_string()) return bad(where + ".robot", "expected a string");
    q.robot = t["robot"].get<std::string>();
    if (!integer("learner", 0, 1000000, learner)) return bad(where + ".learner", "expected an integer >= 0");
    if (!integer("states", 1, kMaxQEntries, states)) return bad(where + ".states", fmt::format("expected an integer in [1, {}]", kMaxQEntries));
    if (!integer("actions", 1, kMaxQEntries, actions)) return bad(where + ".actions", fmt::format("expected an integer in [1, {}]", kMaxQEntries));
    if (states * actions > kMaxQEntries) return bad(where, fmt::format("states x actions exceeds {}", kMaxQEntries));
    if (!integer("runs", 0, 1L << 40, runs)) return bad(where + ".runs", "expected an integer >= 0");
    if (!number("alpha", 0.0, 1.0, q.alpha)) return bad(where + ".alpha", "expected a number in [0, 1]");
    if (!number("epsilon", 0.0, 1.0, q.epsilon)) return bad(where + ".epsilon", "expected a number in [0, 1]");
    if (t.contains("gamma") && !number("gamma", 0.0, 1.0, q.gamma)) return bad(where + ".gamma", "expected a number in [0, 1]");
    for (const char* key : {"triggers", "assemblages"}) {
      if (!t.contains(key)) continue;
      if (!t[key].is_array() || t[key].size() > 64) return bad(where + "." + key, "expected a list of names");
      for (const auto& n : t[key]) {
        if (!n.is_string()) return bad(where + "." + key, "expected a list of names");
        (std::string(key) == "triggers" ? q.triggers : q.assemblages).push_back(n.get<std::string>());
      }
    }
    if (!t.contains("q") || !t["q"].is_array() || static_cast<long>(t["q"].size()) != states)
      return bad(where + ".q", fmt::format("expected {} rows", states));
    q.q.reserve(static_cast<std::size_t>(states * actions));
    for (std::size_t r = 0; r < t["q"].size(); ++r) {
      const auto& row = t["q"][r];
      if (!row.is_array() || static_cast<long>(row.size()) != actions)
        return bad(where + fmt::format(".q[{}]", r), fmt::format("expected {} numbers", actions));
      for (std::size_t k = 0; k < row.size(); ++k) {
        const auto& v = row[k];
        if (!v.is_number() || !std::isfinite(v.get<double>()))
          return bad(where + fmt::format(".q[{}][{}]", r, k), "expected a finite number");
        q.q.push_back(v.get<double>());
      }
    }
    q.learner = static_cast<int>(learner);
    q.states = static_cast<int>(states);
    q.actions = static_cast<int>(actions);
    q.runs = runs;
    out.push_back(std::move(q));
  }
  return out;
}

std::string qTableFileJson(const std::vector<sim::QTable>& tables, const std::string& mission) {
  nlohmann::ordered_json j;
  j["format"] = "mforge-qtable";
  j["version"] = 1;
  j["mission"] = mission;
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  for (const sim::QTable& t : tables) {
    nlohmann::ordered_json e;
    e["robot"] = t.robot;
    e["learner"] = t.learner;
    e["states"] = t.states;
    e["actions"] = t.actions;
    e["triggers"] = t.triggers;
    e["assemblages"] = t.assemblages;
    e["alpha"] = t.alpha;
    e["epsilon"] = t.epsilon;
    e["gamma"] = t.gamma;
    e["runs"] = t.runs;
    nlohmann::ordered_json rows = nlohmann::ordered_json::array();
    for (int s = 0; s < t.states; ++s) {
      nlohmann::ordered_json row = nlohmann::ordered_json::array();
      for (int a = 0; a < t.actions; ++a) row.push_back(t.q[static_cast<std::size_t>(s) * t.actions + a]);
      rows.push_back(row);
    }
    e["q"] = rows;
    list.push_back(e);
  }
  j["tables"] = list;
  return j.dump(1) + "\n";
}

}  // namespace mforge::rltrain
