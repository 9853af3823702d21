// mforge run: run every robot of a CDL mission in a simulated world (docs/sim.md "mforge run"):
// the run log (docs/formats/runlog.md), an SVG of the world and trajectories, a JSON summary.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "cli.hpp"
#include "mforge/casebase/case_library.hpp"
#include "mforge/cdlgen/frontend.hpp"
#include "mforge/emit/record_io.hpp"
#include "mforge/rltrain/qtable_file.hpp"
#include "mforge/sim/run.hpp"
#include "mforge/sim/run_log.hpp"
#include "mforge/sim/svg.hpp"
#include "mforge/sim/world.hpp"

namespace mforge::cli {
namespace {

struct RunArgs {
  std::string mission;
  std::string world;
  std::vector<std::string> libs;
  std::uint64_t seed = 1;
  std::int64_t max_steps = 5000;
  std::string log;
  bool log_obstacles = false;
  bool log_features = false;
  int feature_regions = 4;         // --feature-regions: the logged features' angular regions
  std::string svg;
  std::string start;
  double dt = 1.0;
  double sensor_range = 1000.0;
  double sensor_noise = 0.0;
  bool json = false;
  std::string record_io;           // --record-io DIR (docs/formats/line-protocol.md)
  std::string lm_strategy = "balloon";
  int lm_max_persistence = 15;
  double q_gamma = 0.8;
  std::string qtable;
  std::string cases;               // --cases FILE: GoTo_CBR's case library (.cases or .json)
  bool cbr_learn = false;
  std::string cases_out;           // --cases-out FILE: the library --cbr-learn ends with
  bool cbr_sqrt = false;
  int episodes = 1;                // --episodes N: seeds S..S+N-1, QLEARN tables and learned libraries carried
};

// Episode i's file for a per-run output: PATH itself for a single run, else PATH with "-i" before
// its extension (run.jsonl -> run-0.jsonl, run-1.jsonl, ...).
std::string episodePath(const std::string& path, int episodes, int i) {
  if (path.empty() || episodes <= 1) return path;
  const std::filesystem::path p(path);
  return (p.parent_path() / (p.stem().string() + "-" + std::to_string(i) + p.extension().string())).string();
}

Expected<void> loadCases(const RunArgs& a, const runtime::Mission& mission, sim::RunOptions& o) {
  auto cases = loadCaseLibraryFor(a.cases, a.mission, mission, o.cbr.features.num_regions);
  if (!cases) return cases.error();
  if (*cases) {
    o.cbr_cases = std::move((*cases)->cases);
    o.cbr_case_names = std::move((*cases)->names);
  }
  return {};
}

Expected<std::vector<double>> parseStart(const std::string& text) {
  std::vector<double> v;
  std::stringstream ss(text);
  std::string item;
  auto bad = [&] { return Error{ErrorCode::kUsage, fmt::format("--start expects X,Y[,HEADING], got '{}'", text), {}}; };
  while (std::getline(ss, item, ',')) {
    try {
      std::size_t n = 0;
      double d = std::stod(item, &n);
      if (n != item.size()) return bad();
      v.push_back(d);
    } catch (const std::exception&) {
      return bad();
    }
  }
  if (v.size() < 2 || v.size() > 3 || (!text.empty() && text.back() == ',')) return bad();
  return v;
}

nlohmann::ordered_json robotJson(const sim::RobotResult& r) {
  nlohmann::ordered_json j;
  j["name"] = r.name;
  j["completed"] = r.completed;
  if (r.fsas.size() <= 1) {
    j["final_state"] = r.final_state;
  } else {  // several FSAs (sub-FSAs, camera): one entry per FSA
    nlohmann::ordered_json fs = nlohmann::ordered_json::array();
    for (const auto& f : r.fsas) fs.push_back({{"fsa", f.fsa}, {"state", f.final_state}, {"terminal", f.terminal}});
    j["final_state"] = fs;
  }
  j["steps"] = r.steps;
  j["distance"] = r.distance;
  j["collisions"] = r.collisions;
  j["collision_steps"] = r.collision_steps;
  j["states_visited"] = r.states_visited;
  j["states_total"] = r.states_total;
  j["picked_up"] = r.picked_up;
  j["dropped"] = r.dropped;
  j["halted"] = r.halted;
  j["safe_stops"] = r.safe_stops;
  return j;
}

int runRun(const RunArgs& a) {
  auto t0 = std::chrono::steady_clock::now();
  sim::RunOptions o;
  o.seed = a.seed;
  o.max_steps = a.max_steps;
  o.dt = a.dt;
  o.sensor_range = a.sensor_range;
  o.sensor_noise = a.sensor_noise;
  o.mission_path = a.mission;
  if (a.lm_strategy == "balloon" || a.lm_strategy == "ballooning") o.lm_strategy = runtime::LmStrategy::kBallooning;
  else if (a.lm_strategy == "squeeze" || a.lm_strategy == "squeezing") o.lm_strategy = runtime::LmStrategy::kSqueezing;
  else return fail(Error{ErrorCode::kUsage, fmt::format("--lm-strategy expects balloon or squeeze, got '{}'", a.lm_strategy), {}});
  o.lm_max_persistence = a.lm_max_persistence;
  o.q_gamma = a.q_gamma;
  o.cbr.learn = a.cbr_learn;
  o.cbr.sqrt_similarity = a.cbr_sqrt;
  if (!a.qtable.empty()) {
    auto tables = rltrain::readQTableFile(a.qtable);
    if (!tables) return fail(tables.error());
    o.qtables_in = std::move(*tables);
  }
  if (!a.start.empty()) {
    auto s = parseStart(a.start);
    if (!s) return fail(s.error());
    o.start = sim::Vec2{(*s)[0], (*s)[1]};
    if (s->size() == 3) o.start_heading_deg = (*s)[2];
  }
  if (auto v = o.validate(); !v) return fail(v.error());

  auto loaded = loadMission(a.mission, a.libs);
  if (!loaded) return fail(loaded.error());
  if (auto c = loadCases(a, loaded->mission, o); !c) return fail(c.error());

  auto world = loadWorld(a.world);
  if (!world) return fail(world.error());

  if (a.episodes > 1 && !a.record_io.empty())
    return fail(Error{ErrorCode::kUsage, "--record-io records one run: use it without --episodes", {}});
  if (!a.cases_out.empty() && !a.cbr_learn)
    return fail(Error{ErrorCode::kUsage, "--cases-out writes the library that --cbr-learn learns: add --cbr-learn", {}});
  if (!a.cases_out.empty())
    if (const auto cbr = sim::cbrRobotNames(loaded->mission, o); cbr.size() > 1)
      return fail(Error{ErrorCode::kUsage,
                        fmt::format("--cases-out holds one library, but robots {} and {} each run GoTo_CBR", cbr[0], cbr[1]),
                        {}});
  std::vector<std::string> inputs{a.mission, a.world};
  nlohmann::ordered_json episodes_json = nlohmann::ordered_json::array();
  int completed = 0;
  double steps_completed = 0.0, distance_completed = 0.0;
  std::int64_t collisions = 0;
  std::vector<sim::QTable> tables = std::move(o.qtables_in);
  std::vector<sim::RobotCases> libraries;  // with --cbr-learn: each CBR robot's library, episode to episode
  for (int ep = 0; ep < a.episodes; ++ep) {
    // An episode's time; the first one's includes loading the mission and world, as a single run's does.
    const auto te = ep == 0 ? t0 : std::chrono::steady_clock::now();
    sim::RunOptions oe = o;
    oe.seed = a.seed + static_cast<std::uint64_t>(ep);
    oe.qtables_in = std::move(tables);
    oe.cbr_libraries_in = std::move(libraries);
    const std::string log_path = episodePath(a.log, a.episodes, ep), svg_path = episodePath(a.svg, a.episodes, ep);
    std::ostringstream log_text;
    std::unique_ptr<sim::RunLogWriter> writer;
    if (!log_path.empty()) {
      writer = std::make_unique<sim::RunLogWriter>(log_text, a.log_obstacles);
      if (a.log_features) {  // MissionLab's feature settings but the regions (CbrFeatureConfig, TrainOptions)
        sim::RunLogFeatureConfig features;
        features.regions = a.feature_regions;
        writer->logFeatures(features);
      }
    }
    std::unique_ptr<emit::LineIoRecorder> recorder;
    if (!a.record_io.empty()) oe.record_io = (recorder = std::make_unique<emit::LineIoRecorder>(a.record_io)).get();
    auto run = sim::runMission(loaded->mission, *world, oe, writer.get());
    if (!run) return fail(run.error());
    if (recorder)
      if (auto w = recorder->finish(); !w) return fail(w.error());
    const sim::RunSummary& r = *run;
    // The next episode continues from the learned tables, as a repeated `run --qtable` would.
    const bool learned = !r.qtables.empty();
    tables = std::move(run->qtables);
    libraries = std::move(run->cbr_libraries);  // and from the case libraries the robots learned
    if (!log_path.empty())
      if (auto w = writeArtifact(log_path, log_text.str(), inputs); !w) return fail(w.error());
    if (!svg_path.empty()) {
      sim::SvgOptions svg;
      svg.time = r.sim_time;
      for (const auto& rr : r.robots) svg.trajectories.push_back(rr.trajectory);
      if (auto w = writeArtifact(svg_path, sim::renderSvg(r.final_world, svg), inputs); !w) return fail(w.error());
    }
    if (r.completed) {
      ++completed;
      steps_completed += static_cast<double>(r.steps);
      distance_completed += r.distance;
    }
    collisions += r.collisions;
    double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - te).count();
    if (a.json) {
      nlohmann::ordered_json j;
      j["mission"] = a.mission;
      j["world"] = a.world;
      j["seed"] = oe.seed;
      j["dt"] = a.dt;
      j["outcome"] = r.completed ? "completed" : "max_steps";
      j["completed"] = r.completed;
      j["steps"] = r.steps;
      j["sim_time"] = r.sim_time;
      j["distance"] = r.distance;
      j["collisions"] = r.collisions;
      if (r.robots.size() == 1) {
        j["final_state"] = robotJson(r.robots.front())["final_state"];
      } else {
        nlohmann::ordered_json fs = nlohmann::ordered_json::array();
        for (const auto& rr : r.robots) fs.push_back(robotJson(rr)["final_state"]);
        j["final_state"] = fs;
      }
      j["states_visited"] = r.states_visited;
      j["states_total"] = r.states_total;
      nlohmann::ordered_json robots = nlohmann::ordered_json::array();
      for (const auto& rr : r.robots) robots.push_back(robotJson(rr));
      j["robots"] = robots;
      if (!log_path.empty()) j["log"] = log_path;
      if (!svg_path.empty()) j["svg"] = svg_path;
      if (!a.record_io.empty()) j["record_io"] = a.record_io;
      if (!a.qtable.empty() && learned) j["qtable"] = a.qtable;
      j["time_s"] = seconds;
      episodes_json.push_back(std::move(j));
    } else {
      std::fprintf(stderr, "%s%s: %s after %lld step(s) (%.6g s simulated), %zu robot(s), distance %.3f m, %lld "
                   "collision(s), states visited %d of %d, %.2f s\n",
                   a.mission.c_str(), a.episodes > 1 ? fmt::format(" (episode {}, seed {})", ep, oe.seed).c_str() : "",
                   r.completed ? "completed" : "stopped at --max-steps", static_cast<long long>(r.steps), r.sim_time,
                   r.robots.size(), r.distance, static_cast<long long>(r.collisions), r.states_visited, r.states_total,
                   seconds);
      for (const auto& rr : r.robots)
        std::fprintf(stderr, "  %s: final state %s, %.3f m, %lld collision(s), states %d/%d\n", rr.name.c_str(),
                     rr.final_state.empty() ? "-" : rr.final_state.c_str(), rr.distance,
                     static_cast<long long>(rr.collisions), rr.states_visited, rr.states_total);
    }
  }
  // The learned tables replace the file (or create it): the next run continues from them.
  if (!a.qtable.empty() && !tables.empty())
    if (auto w = writeArtifact(a.qtable, rltrain::qTableFileJson(tables, a.mission), inputs); !w) return fail(w.error());
  // The learned library, as MissionLab saves a modifiable library after learning; a mission without
  // a CBR robot leaves FILE alone.
  const bool cases_written = !a.cases_out.empty() && !libraries.empty();
  if (cases_written) {
    const casebase::CaseLibrary lib = casebase::fromRuntimeCases(libraries.front().cases, true, libraries.front().names);
    auto text = casebase::caseLibraryFileText(lib, a.cases_out);
    if (!text) return fail(text.error());
    if (auto w = writeArtifact(a.cases_out, *text, inputs); !w) return fail(w.error());
    if (!a.json)
      std::fprintf(stderr, "%s: the case library robot %s learned, %zu case(s)\n", a.cases_out.c_str(),
                   libraries.front().robot.c_str(), lib.cases.size());
  } else if (!a.cases_out.empty()) {
    std::fprintf(stderr, "no robot ran GoTo_CBR: %s not written\n", a.cases_out.c_str());
  }
  const double mean_steps = completed > 0 ? steps_completed / completed : 0.0;
  const double mean_distance = completed > 0 ? distance_completed / completed : 0.0;
  if (a.json) {
    if (a.episodes == 1) {
      if (cases_written) episodes_json.front()["cases_out"] = a.cases_out;
      printJson(episodes_json.front());
    } else {
      nlohmann::ordered_json j;
      j["mission"] = a.mission;
      j["world"] = a.world;
      j["episodes"] = a.episodes;
      j["first_seed"] = a.seed;
      j["completed_episodes"] = completed;
      j["mean_steps_completed"] = completed > 0 ? nlohmann::ordered_json(mean_steps) : nlohmann::ordered_json();
      j["mean_distance_completed"] = completed > 0 ? nlohmann::ordered_json(mean_distance) : nlohmann::ordered_json();
      j["collisions"] = collisions;
      if (!a.qtable.empty() && !tables.empty()) j["qtable"] = a.qtable;
      if (cases_written) j["cases_out"] = a.cases_out;
      j["runs"] = std::move(episodes_json);
      j["time_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      printJson(j);
    }
  } else if (a.episodes > 1) {
    std::fprintf(stderr, "%d episode(s) (seeds %llu..%llu): %d completed", a.episodes,
                 static_cast<unsigned long long>(a.seed),
                 static_cast<unsigned long long>(a.seed + static_cast<std::uint64_t>(a.episodes) - 1), completed);
    if (completed > 0) std::fprintf(stderr, ", mean %.1f step(s) and %.3f m over those", mean_steps, mean_distance);
    std::fprintf(stderr, ", %lld collision(s)\n", static_cast<long long>(collisions));
  }
  return kExitOk;
}

}  // namespace

void registerRunCommands(CLI::App& app, Dispatcher& dispatcher) {
  auto a = std::make_shared<RunArgs>();
  auto* c = app.add_subcommand("run", "Run every robot of a CDL mission in a simulated world (.ovl)");
  c->add_option("MISSION", a->mission, "Mission .cdl")->required();
  c->add_option("--world", a->world, "World .ovl")->required();
  c->add_option("--lib", a->libs,
                "Directory of CDL libraries replacing the built-in library; repeatable. Default: $MFORGE_CDL_LIB if set.");
  c->add_option("--seed", a->seed, "Seed for NOISE and sensor noise (same seed, same run)")->capture_default_str();
  c->add_option("--max-steps", a->max_steps, "Cycles before a run that has not completed stops")
      ->capture_default_str()->check(CLI::Range(std::int64_t{1}, std::int64_t{100'000'000}));
  auto* log = c->add_option("--log", a->log, "Write the run log (JSON Lines, docs/formats/runlog.md)");
  c->add_flag("--log-obstacles", a->log_obstacles, "Include the perceived obstacles in each log record");
  c->add_flag("--log-features", a->log_features,
              "Include the CBR features of the perceived obstacles in each log record with a goal: what `casebase "
              "train` needs, without the obstacles, and read faster")
      ->needs(log);
  c->add_option("--feature-regions", a->feature_regions, "Angular regions of --log-features (MissionLab: 4)")
      ->capture_default_str()->check(CLI::Range(1, 16))->needs("--log-features");
  c->add_option("--svg", a->svg, "Draw the world, trajectories and FSA state changes as SVG");
  c->add_option("--start", a->start, "Start X,Y[,HEADING degrees] of robot 0 (robot k at +k m in x)");
  c->add_option("--dt", a->dt, "Seconds per control cycle")->capture_default_str();
  c->add_option("--sensor-range", a->sensor_range, "Sensor range in metres (each primitive applies its own)")
      ->capture_default_str();
  c->add_option("--sensor-noise", a->sensor_noise, "Std-dev (m) of Gaussian noise on perceived positions (seeded)")
      ->capture_default_str();
  c->add_option("--lm-strategy", a->lm_strategy,
                "Learning momentum (GoTo_LM) when blocked by obstacles: balloon (grow the sphere) or squeeze (shrink it)")
      ->capture_default_str();
  c->add_option("--lm-max-persistence", a->lm_max_persistence, "Learning momentum's largest wander persistence (cycles)")
      ->capture_default_str();
  c->add_option("--q-gamma", a->q_gamma, "QLEARN discount factor")->capture_default_str();
  c->add_option("--qtable", a->qtable,
                "QLEARN Q-table (JSON, docs/formats/qtable.md): loaded if it exists, rewritten with the learned table");
  c->add_option("--cases", a->cases,
                "CBR case library for GoTo_CBR (MissionLab .cases or mforge JSON, docs/formats/cases.md); "
                "default: cbr_behavioral_select.cases beside the mission");
  c->add_flag("--cbr-learn", a->cbr_learn, "CBR online learning: case success and case creation (library capped at 10)");
  c->add_option("--cases-out", a->cases_out,
                "With --cbr-learn: write the learned case library after the last run (mforge JSON, or MissionLab "
                ".cases by extension)");
  c->add_flag("--cbr-sqrt-similarity", a->cbr_sqrt, "CBR spatial similarity with the seed report's square root");
  c->add_option("--record-io", a->record_io,
                "Write each robot's line-protocol streams to DIR/<robot>/{sensors,commands}.txt (replay with runtime emit)");
  c->add_option("--episodes", a->episodes,
                "Run N episodes, seeds S..S+N-1, QLEARN tables and --cbr-learn libraries carried from one to the "
                "next (--log/--svg: one file per episode, PATH-i)")
      ->capture_default_str()->check(CLI::Range(1, 100000));
  c->add_flag("--json", a->json, "Print a JSON summary on stdout");
  dispatcher.bind(c, [a] { return runRun(*a); });
}

Expected<std::optional<LoadedCases>> loadCaseLibraryFor(const std::string& cases, const std::string& mission_path,
                                                        const runtime::Mission& mission, int num_regions) {
  std::string path = cases;
  if (path.empty()) {
    bool cbr = false;
    for (const runtime::Fsa* f : mission.allFsas())
      for (const runtime::State& s : f->states) cbr = cbr || s.assemblage == "GoTo_CBR" || s.assemblage == "GoToOutdoor_CBR";
    for (const runtime::Robot& r : mission.robots)
      for (const runtime::Output& out : r.outputs)
        cbr = cbr || out.controller.agent == "GoTo_CBR" || out.controller.agent == "GoToOutdoor_CBR";
    if (!cbr) return std::optional<LoadedCases>{};
    std::filesystem::path beside = std::filesystem::path(mission_path).parent_path() / casebase::kMissionLabCasesFile;
    if (!std::filesystem::exists(beside)) return std::optional<LoadedCases>{};
    path = beside.string();
    std::fprintf(stderr, "using the case library %s (MissionLab's file name; --cases FILE chooses another)\n",
                 path.c_str());
  }
  auto lib = casebase::readCaseLibraryFile(path);
  if (!lib) return lib.error();
  if (lib->numRegions() != 0 && lib->numRegions() != num_regions)
    return Error{ErrorCode::kBadInput,
                 fmt::format("the case library has {} regions per case; the CBR controller uses {}", lib->numRegions(),
                             num_regions),
                 SourceLocation{path, 0, 0}};
  return std::optional<LoadedCases>(LoadedCases{casebase::toRuntimeCases(*lib), casebase::caseNames(*lib)});
}

}  // namespace mforge::cli
