// mforge cdl check|fmt|dot: parse and lower a CDL mission (MissionLab's libraries with --lib, else
// mforge's built-in library), print a summary, canonical CDL, or a picture of its FSAs.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "cli.hpp"
#include "mforge/cdlgen/dot.hpp"
#include "mforge/cdlgen/frontend.hpp"
#include "mforge/cdlgen/writer.hpp"

namespace mforge::cli {

void preferHugePageHeap();  // verify_commands.cpp: the heap set up for a large front-end run

namespace {

struct CdlArgs {
  std::string file;
  std::vector<std::string> libs;
  bool json = false;
  std::string out;
};

void addLibOption(CLI::App* cmd, CdlArgs& a) {
  cmd->add_option("--lib", a.libs,
                  "Directory of CDL libraries (default.gen, default.<arch>, agents.<arch>) replacing the "
                  "built-in library; repeatable, searched in order. Default: $MFORGE_CDL_LIB if set.");
}

nlohmann::ordered_json fsaJson(const runtime::Fsa& f) {
  nlohmann::ordered_json j;
  j["name"] = f.name;
  j["label"] = f.label;
  nlohmann::ordered_json states = nlohmann::ordered_json::array();
  for (const runtime::State& s : f.states) {
    nlohmann::ordered_json st;
    st["name"] = s.name;
    st["label"] = s.label;
    st["assemblage"] = s.assemblage;
    st["defined_in"] = s.defined_in;
    st["where"] = s.where.file + ":" + std::to_string(s.where.line) + ":" + std::to_string(s.where.col);
    nlohmann::ordered_json params = nlohmann::ordered_json::object();
    for (const runtime::Parameter& p : s.parameters) params[p.name] = p.value.raw;
    st["parameters"] = params;
    if (!s.sub_fsa.empty()) st["sub_fsa"] = fsaJson(s.sub_fsa[0]);
    states.push_back(st);
  }
  j["states"] = states;
  nlohmann::ordered_json rules = nlohmann::ordered_json::array();
  for (const runtime::Rule& r : f.rules) {
    nlohmann::ordered_json rj;
    rj["from"] = r.from;
    rj["to"] = r.to;
    rj["trigger"] = r.trigger;
    nlohmann::ordered_json params = nlohmann::ordered_json::object();
    for (const runtime::Parameter& p : r.parameters) params[p.name] = p.value.raw;
    rj["parameters"] = params;
    rules.push_back(rj);
  }
  j["rules"] = rules;
  return j;
}

int countStates(const runtime::Fsa& f) {
  int n = static_cast<int>(f.states.size());
  for (const runtime::State& s : f.states)
    for (const runtime::Fsa& sub : s.sub_fsa) n += countStates(sub);
  return n;
}

int runCheck(const CdlArgs& a) {
  preferHugePageHeap();
  auto loaded = loadMission(a.file, a.libs);
  if (!loaded) return fail(loaded.error());
  const runtime::Mission& m = loaded->mission;
  std::vector<const runtime::Fsa*> fsas = m.allFsas();
  int states = 0, rules = 0;
  for (const runtime::Fsa* f : fsas) {
    states += static_cast<int>(f->states.size());
    rules += static_cast<int>(f->rules.size());
  }
  if (a.json) {
    nlohmann::ordered_json j;
    j["file"] = a.file;
    j["arch"] = m.arch;
    j["libraries"] = loaded->libraries;
    j["robots_total"] = m.robots.size();
    j["fsas_total"] = fsas.size();
    j["states_total"] = states;
    j["rules_total"] = rules;
    nlohmann::ordered_json robots = nlohmann::ordered_json::array();
    for (const runtime::Robot& r : m.robots) {
      nlohmann::ordered_json rj;
      rj["name"] = r.name;
      rj["class"] = r.robot_class;
      rj["defined_in"] = r.defined_in;
      nlohmann::ordered_json outs = nlohmann::ordered_json::array();
      for (const runtime::Output& o : r.outputs) {
        nlohmann::ordered_json oj;
        oj["binding_point"] = o.bp_class;
        oj["actuator"] = o.actuator;
        if (o.bp_class == "movement") {
          oj["max_vel"] = o.drive.max_vel;
          oj["base_vel"] = o.drive.base_vel;
          oj["cautious_vel"] = o.drive.cautious_vel;
          oj["cautious_mode"] = o.drive.cautious_mode;
        }
        if (!o.controller.fsa.empty()) oj["fsa"] = fsaJson(o.controller.fsa[0]);
        else if (!o.controller.coordinator.empty()) oj["coordinator"] = o.controller.coordinator[0].kind;
        else if (!o.controller.agent.empty()) oj["agent"] = o.controller.agent;
        outs.push_back(oj);
      }
      rj["outputs"] = outs;
      robots.push_back(rj);
    }
    j["robots"] = robots;
    nlohmann::ordered_json free = nlohmann::ordered_json::array();
    for (const runtime::Fsa& f : m.fsas) free.push_back(fsaJson(f));
    j["fsas"] = free;
    j["warnings"] = static_cast<int>(loaded->warnings.size());
    printJson(j);
    return kExitOk;
  }
  std::printf("%s: arch %s, %zu robot(s), %zu FSA(s), %d state(s), %d rule(s)\n", a.file.c_str(),
              m.arch.empty() ? "(none)" : m.arch.c_str(), m.robots.size(), fsas.size(), states, rules);
  for (const runtime::Robot& r : m.robots) {
    std::printf("  robot %s (%s)\n", r.name.empty() ? "(anonymous)" : r.name.c_str(), r.robot_class.c_str());
    for (const runtime::Output& o : r.outputs) {
      std::printf("    %s -> %s", o.bp_class.c_str(), o.actuator.c_str());
      if (o.bp_class == "movement")
        std::printf(" (max_vel %g, base_vel %g)", o.drive.max_vel, o.drive.base_vel);
      if (!o.controller.fsa.empty())
        std::printf(": FSA with %d state(s)", countStates(o.controller.fsa[0]));
      else if (!o.controller.coordinator.empty())
        std::printf(": %s", o.controller.coordinator[0].kind.c_str());
      else if (!o.controller.agent.empty())
        std::printf(": %s", o.controller.agent.c_str());
      std::printf("\n");
    }
  }
  for (const runtime::Fsa& f : m.fsas)
    std::printf("  FSA %s: %d state(s)\n", f.name.empty() ? "(anonymous)" : f.name.c_str(), countStates(f));
  return kExitOk;
}

int runFmt(const CdlArgs& a) {
  auto loaded = loadMission(a.file, a.libs);
  if (!loaded) return fail(loaded.error());
  cdl::WriteOptions wo;
  wo.header_name = std::filesystem::path(a.file).filename().string();
  std::string text = cdl::writeCdl(loaded->mission, wo);
  std::fwrite(text.data(), 1, text.size(), stdout);
  return kExitOk;
}

int runDot(const CdlArgs& a) {
  auto loaded = loadMission(a.file, a.libs);
  if (!loaded) return fail(loaded.error());
  std::string dot = cdl::toDot(loaded->mission);
  std::string ext = std::filesystem::path(a.out).extension().string();
  if (ext == ".dot") {
    auto w = writeArtifact(a.out, dot, {a.file});
    return w ? kExitOk : fail(w.error());
  }
  if (ext != ".svg") return fail(Error{ErrorCode::kUsage, "-o must end in .dot or .svg: " + a.out, {}});
  // Render with Graphviz: write the .dot next to the output, run `dot -Tsvg`, then move the result
  // into place atomically.
  std::string tmp_dot = a.out + ".tmp.dot";
  std::string tmp_svg = a.out + ".tmp.svg";
  auto w = writeArtifact(tmp_dot, dot, {a.file});
  if (!w) return fail(w.error());
  std::string cmd = "dot -Tsvg -o '" + tmp_svg + "' '" + tmp_dot + "'";
  int rc = std::system(cmd.c_str());
  std::error_code ec;
  std::filesystem::remove(tmp_dot, ec);
  if (rc != 0) {
    std::filesystem::remove(tmp_svg, ec);
    return fail(Error{ErrorCode::kIo, "running Graphviz `dot -Tsvg` failed (is graphviz installed?); use -o X.dot", {}});
  }
  std::filesystem::rename(tmp_svg, a.out, ec);
  if (ec) return fail(Error{ErrorCode::kIo, "cannot write " + a.out + ": " + ec.message(), {}});
  return kExitOk;
}

}  // namespace

cdl::LibraryOptions cdlLibraries(const std::vector<std::string>& lib_dirs) {
  cdl::LibraryOptions o;
  o.dirs = lib_dirs;
  if (o.dirs.empty())
    if (const char* env = std::getenv("MFORGE_CDL_LIB"); env && *env) o.dirs.push_back(env);
  return o;
}

Expected<cdl::LoadedMission> loadMission(const std::string& path, const std::vector<std::string>& lib_dirs) {
  auto loaded = cdl::loadMissionFile(path, cdlLibraries(lib_dirs));
  if (loaded)
    for (const cdl::Warning& w : loaded->warnings)
      if (w.where.file == path) std::fprintf(stderr, "%s\n", w.str().c_str());
  return loaded;
}

void registerCdlCommands(CLI::App& app, Dispatcher& dispatcher) {
  CLI::App* cdl = app.add_subcommand("cdl", "CDL missions: check, format, draw");
  cdl->require_subcommand(1);

  auto args = std::make_shared<CdlArgs>();

  CLI::App* check = cdl->add_subcommand("check", "Parse and lower a mission; print a summary of robots/FSAs/states");
  check->add_option("FILE", args->file, "Mission .cdl file")->required();
  addLibOption(check, *args);
  check->add_flag("--json", args->json, "Print one JSON object on stdout");
  dispatcher.bind(check, [args] { return runCheck(*args); });

  CLI::App* fmt = cdl->add_subcommand("fmt", "Print the mission as canonical CDL (cfgedit's layout) on stdout");
  fmt->add_option("FILE", args->file, "Mission .cdl file")->required();
  addLibOption(fmt, *args);
  dispatcher.bind(fmt, [args] { return runFmt(*args); });

  CLI::App* dot = cdl->add_subcommand("dot", "Draw the mission's FSAs (Graphviz .dot, or .svg via `dot`)");
  dot->add_option("FILE", args->file, "Mission .cdl file")->required();
  addLibOption(dot, *args);
  dot->add_option("-o,--output", args->out, "Output file, .dot or .svg")->required();
  dispatcher.bind(dot, [args] { return runDot(*args); });
}

}  // namespace mforge::cli
