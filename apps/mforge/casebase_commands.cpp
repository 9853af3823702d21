// mforge casebase train | show | import | export | eval | tune: learn a CBR case library from run logs,
// look at one, convert between MissionLab's .cases and our JSON, measure one with GoTo_CBR in the
// simulator, and fine-tune and shrink one there (docs/casebase.md).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "cli.hpp"
#include "mforge/casebase/case_library.hpp"
#include "mforge/casebase/train.hpp"
#include "mforge/casebase/tune.hpp"
#include "mforge/experiments/svg_plot.hpp"
#include "mforge/cdlgen/frontend.hpp"
#include "mforge/sim/field.hpp"
#include "mforge/sim/run.hpp"
#include "mforge/sim/world.hpp"
#include "mforge/support/parallel.hpp"

namespace mforge::cli {

void registerCasebaseCommands(CLI::App& app, Dispatcher& dispatcher);

namespace {

namespace rt = mforge::runtime;
using casebase::Case;
using casebase::CaseLibrary;

bool endsWith(const std::string& s, const char* ext) {
  std::string e(ext);
  return s.size() >= e.size() && s.compare(s.size() - e.size(), e.size(), e) == 0;
}

// The traversability vector a case presents to the selector (the runtime's formula and defaults).
std::vector<double> caseTraversability(const Case& c) {
  rt::CbrCase r = casebase::toRuntimeCases(CaseLibrary{true, {c}}).front();
  rt::CbrConfig config;
  double f[rt::kCbrMaxRegions];
  rt::cbrTraversability(r.features.spatial, config.d_min, config.d_max, f);
  return std::vector<double>(f, f + r.features.spatial.num_regions);
}

// A library as file text: MissionLab's `.cases` layout or our JSON.
Expected<std::string> libraryText(const CaseLibrary& lib, bool missionlab) {
  if (missionlab) return casebase::writeCasesText(lib);
  return casebase::writeCasesJson(lib);
}

// ---- train -----------------------------------------------------------------------------------------

struct TrainArgs {
  std::vector<std::string> logs;
  std::string output;
  int max_cases = 10;
  int regions = 4;
  std::string from;
  std::string forget = "activation";
  bool json = false;
  bool quiet = false;
};

int runTrain(const TrainArgs& a) {
  casebase::TrainOptions o;
  o.max_cases = a.max_cases;
  o.cbr.features.num_regions = a.regions;
  if (a.forget == "activation") o.forget = casebase::ForgetPolicy::kActivation;
  else if (a.forget == "usage") o.forget = casebase::ForgetPolicy::kUsage;
  else return fail(Error{ErrorCode::kUsage, fmt::format("--forget expects activation or usage, got '{}'", a.forget), {}});
  if (auto v = o.validate(); !v) return fail(v.error());
  CaseLibrary start;
  if (!a.from.empty()) {
    auto lib = casebase::readCaseLibraryFile(a.from);
    if (!lib) return fail(lib.error());
    if (lib->numRegions() != 0 && lib->numRegions() != a.regions)
      return fail(badInput(SourceLocation{a.from, 0, 0},
                           fmt::format("the library has {} regions per case; --regions is {}", lib->numRegions(), a.regions)));
    if (static_cast<int>(lib->cases.size()) > a.max_cases)
      return fail(badInput(SourceLocation{a.from, 0, 0},
                           fmt::format("the library has {} cases, more than --max-cases {}", lib->cases.size(), a.max_cases)));
    start = std::move(*lib);
  }
  casebase::CaseTrainer trainer(o, start);
  for (std::size_t i = 0; i < a.logs.size(); ++i) {
    // Progress within a long log: a line every 2^20 step records (about a second of reading).
    auto within = [&](const casebase::CaseTrainer::LogProgress& p) {
      std::string share = p.size > 0 ? fmt::format("{:.0f} %, ", 100.0 * static_cast<double>(p.bytes) / static_cast<double>(p.size)) : "";
      std::fprintf(stderr, "casebase train: %s: %s%lld record(s), %zu case(s)\n", a.logs[i].c_str(), share.c_str(),
                   static_cast<long long>(p.records), trainer.cases().size());
    };
    const std::int64_t other_before = trainer.stats().logs_with_other_features;
    if (auto t = a.quiet ? trainer.trainLog(a.logs[i]) : trainer.trainLog(a.logs[i], within); !t) return fail(t.error());
    if (!a.quiet && trainer.stats().logs_with_other_features > other_before)
      std::fprintf(stderr, "%s",
                   fmt::format("casebase train: {}: its features were logged with other settings than the trainer's "
                               "({} regions, inflation {} m, density threshold {}, range {} m); they were computed from "
                               "its obstacles\n",
                               a.logs[i], o.cbr.features.num_regions, o.cbr.features.inflate,
                               o.cbr.features.dense_enough, o.range)
                       .c_str());
    if (!a.quiet && a.logs.size() > 1) {  // progress: one line per log
      const casebase::TrainStats& s = trainer.stats();
      std::fprintf(stderr, "casebase train: log %zu/%zu %s read; %lld record(s) so far, %zu case(s)\n", i + 1,
                   a.logs.size(), a.logs[i].c_str(), static_cast<long long>(s.records), trainer.cases().size());
    }
  }
  CaseLibrary lib = trainer.library();
  auto written = casebase::caseLibraryFileText(lib, a.output);
  if (!written) return fail(written.error());
  const std::string& text = *written;
  std::vector<std::string> inputs = a.logs;
  if (!a.from.empty()) inputs.push_back(a.from);
  if (auto w = writeArtifact(a.output, text, inputs); !w) return fail(w.error());
  const casebase::TrainStats& s = trainer.stats();
  if (a.json) {
    nlohmann::ordered_json j;
    j["output"] = a.output;
    j["logs"] = s.logs;
    j["records"] = s.records;
    j["records_with_goal"] = s.used;
    j["records_with_logged_features"] = s.logged_features;
    j["episodes"] = s.episodes;
    j["created"] = s.created;
    j["forgotten"] = s.forgotten;
    j["cases"] = lib.cases.size();
    printJson(j);
  } else if (!a.quiet) {
    const std::string features =
        s.logged_features > 0 ? fmt::format(" ({} with logged features)", s.logged_features) : std::string();
    std::fprintf(stderr, "%s: %zu case(s) from %lld record(s)%s of %lld log(s): %lld episode(s), %lld created, %lld forgotten\n",
                 a.output.c_str(), lib.cases.size(), static_cast<long long>(s.records), features.c_str(),
                 static_cast<long long>(s.logs), static_cast<long long>(s.episodes), static_cast<long long>(s.created),
                 static_cast<long long>(s.forgotten));
  }
  return kExitOk;
}

// ---- show ------------------------------------------------------------------------------------------

struct ShowArgs {
  std::string cases;
  std::string svg;
  bool json = false;
};

// One polar glyph per case: region j is a wedge centred on its direction (region 0, the goal, points
// up; then counter-clockwise) whose radius is F_j; the dashed circle is F = 1.
std::string libraryGlyphs(const CaseLibrary& lib) {
  constexpr double kCell = 170.0, kRadius = 60.0, kPi = 3.14159265358979323846;
  std::size_t n = lib.cases.size();
  std::size_t cols = n < 5 ? (n == 0 ? 1 : n) : 5;
  std::size_t rows = (n + cols - 1) / cols;
  double width = std::fmax(480.0, kCell * static_cast<double>(cols)), height = kCell * static_cast<double>(rows == 0 ? 1 : rows) + 30.0;
  std::string s = fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{0}\" height=\"{1}\" viewBox=\"0 0 {0} {1}\" "
      "font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
      "<text x=\"8\" y=\"18\" font-size=\"13\">traversability F per region (goal up, counter-clockwise); "
      "dashed: F = 1</text>\n",
      width, height);
  for (std::size_t i = 0; i < n; ++i) {
    const Case& c = lib.cases[i];
    std::vector<double> f = caseTraversability(c);
    double cx = kCell * (static_cast<double>(i % cols) + 0.5), cy = 30.0 + kCell * (static_cast<double>(i / cols) + 0.45);
    s += fmt::format("<g><circle cx=\"{:.2f}\" cy=\"{:.2f}\" r=\"{}\" fill=\"none\" stroke=\"#999\" stroke-dasharray=\"4 3\"/>\n",
                     cx, cy, kRadius);
    double width_deg = 360.0 / static_cast<double>(f.size());
    for (std::size_t j = 0; j < f.size(); ++j) {
      double r = kRadius * std::fmax(0.0, std::fmin(1.0, f[j]));
      double mid = 90.0 + width_deg * static_cast<double>(j);
      double a0 = (mid - width_deg / 2.0) * kPi / 180.0, a1 = (mid + width_deg / 2.0) * kPi / 180.0;
      // Screen y grows downward: a counter-clockwise angle subtracts its sine.
      double x0 = cx + r * std::cos(a0), y0 = cy - r * std::sin(a0), x1 = cx + r * std::cos(a1), y1 = cy - r * std::sin(a1);
      int green = static_cast<int>(std::lround(80.0 + 140.0 * std::fmax(0.0, std::fmin(1.0, f[j]))));
      if (f.size() == 1) {  // one region is the whole circle (an arc cannot end where it starts)
        s += fmt::format("<circle cx=\"{:.2f}\" cy=\"{:.2f}\" r=\"{:.2f}\" fill=\"rgb(60,{},90)\" fill-opacity=\"0.8\" "
                         "stroke=\"#333\" stroke-width=\"0.5\"/>\n",
                         cx, cy, r, green);
        continue;
      }
      s += fmt::format("<path d=\"M {:.2f} {:.2f} L {:.2f} {:.2f} A {:.2f} {:.2f} 0 {} 0 {:.2f} {:.2f} Z\" "
                       "fill=\"rgb(60,{},90)\" fill-opacity=\"0.8\" stroke=\"#333\" stroke-width=\"0.5\"/>\n",
                       cx, cy, x0, y0, r, r, width_deg > 180.0 ? 1 : 0, x1, y1, green);
    }
    s += fmt::format("<line x1=\"{0:.2f}\" y1=\"{1:.2f}\" x2=\"{0:.2f}\" y2=\"{2:.2f}\" stroke=\"#c00\" stroke-width=\"1.5\"/>\n",
                     cx, cy - kRadius - 6.0, cy - kRadius + 6.0);
    s += fmt::format("<text x=\"{:.2f}\" y=\"{:.2f}\" text-anchor=\"middle\">case {} · D {:.1f} · success {:.2f}</text></g>\n",
                     cx, cy + kRadius + 20.0, c.id, c.goal_distance.value, c.success);
  }
  s += "</svg>\n";
  return s;
}

std::string joinF(const std::vector<double>& f) {
  std::string s;
  for (std::size_t j = 0; j < f.size(); ++j) s += fmt::format("{}{:.2f}", j ? " " : "", f[j]);
  return s;
}

int runShow(const ShowArgs& a) {
  auto lib = casebase::readCaseLibraryFile(a.cases);
  if (!lib) return fail(lib.error());
  if (!a.svg.empty())
    if (auto w = writeArtifact(a.svg, libraryGlyphs(*lib), {a.cases}); !w) return fail(w.error());
  auto out = [&](const Case& c, int k) { return c.outputs[static_cast<std::size_t>(k)].value; };
  if (a.json) {
    nlohmann::ordered_json j;
    j["cases_file"] = a.cases;
    j["regions"] = lib->numRegions();
    nlohmann::ordered_json list = nlohmann::ordered_json::array();
    for (const Case& c : lib->cases) {
      nlohmann::ordered_json e;
      e["id"] = c.id;
      e["name"] = c.name;
      e["goal_distance"] = c.goal_distance.value;
      e["traversability"] = caseTraversability(c);
      e["short_term"] = c.short_term.value;
      e["long_term"] = c.long_term.value;
      e["case_time"] = c.case_time.value;
      nlohmann::ordered_json outs;
      for (int k = 0; k < rt::kCbrOutputs; ++k) outs[rt::cbrOutputSpec(k).name] = out(c, k);
      e["outputs"] = outs;
      e["success"] = c.success;
      e["uses"] = c.uses;
      e["activation"] = c.activation;
      list.push_back(e);
    }
    j["cases"] = list;
    if (!a.svg.empty()) j["svg"] = a.svg;
    printJson(j);
    return kExitOk;
  }
  std::printf("%s: %zu case(s), %d region(s)\n", a.cases.c_str(), lib->cases.size(), lib->numRegions());
  std::printf("%5s %-14s %7s %-24s %5s %5s %4s | %5s %5s %4s %5s %6s | %7s %6s %7s\n", "id", "name", "D", "F (goal first)",
              "ST", "LT", "time", "goal", "noise", "pers", "obst", "sphere", "success", "uses", "activ");
  for (const Case& c : lib->cases)
    std::printf("%5d %-14s %7.2f %-24s %5.2f %5.2f %4.0f | %5.2f %5.2f %4.0f %5.2f %6.2f | %7.3f %6lld %7.3f\n", c.id,
                c.name.c_str(), c.goal_distance.value, joinF(caseTraversability(c)).c_str(), c.short_term.value,
                c.long_term.value, c.case_time.value, out(c, rt::kCbrMoveToGoalGain), out(c, rt::kCbrNoiseGain),
                out(c, rt::kCbrNoisePersistence), out(c, rt::kCbrObstacleGain), out(c, rt::kCbrObstacleSphere),
                c.success, static_cast<long long>(c.uses), c.activation);
  return kExitOk;
}

// ---- import | export: MissionLab's .cases <-> our JSON ------------------------------------------------

struct ConvertArgs {
  std::string input;
  std::string output;
  bool json = false;
};

// `import` writes our JSON, `export` MissionLab's text; either reads both formats.
int runConvert(const ConvertArgs& a, bool to_missionlab) {
  const char* verb = to_missionlab ? "export" : "import";
  if (to_missionlab ? endsWith(a.output, ".json") : endsWith(a.output, ".cases")) {
    return fail(Error{ErrorCode::kUsage,
                      fmt::format("casebase {} writes {}: '{}' names the other format (use casebase {})", verb,
                                  to_missionlab ? "MissionLab .cases" : "mforge JSON", a.output,
                                  to_missionlab ? "import" : "export"),
                      {}});
  }
  auto lib = casebase::readCaseLibraryFile(a.input);
  if (!lib) return fail(lib.error());
  auto text = libraryText(*lib, to_missionlab);
  if (!text) return fail(text.error());
  // MissionLab's text has no place for the training statistics: say what is dropped.
  std::size_t with_stats = 0;
  for (const Case& c : lib->cases) with_stats += (c.uses != 0 || c.activation != 0.0) ? 1 : 0;
  if (to_missionlab && with_stats > 0)
    std::fprintf(stderr, "note: %zu case(s) carry training statistics (uses, activation) that .cases cannot hold; "
                 "they are not written\n", with_stats);
  if (auto w = writeArtifact(a.output, *text, {a.input}); !w) return fail(w.error());
  if (a.json) {
    nlohmann::ordered_json j;
    j["input"] = a.input;
    j["output"] = a.output;
    j["format"] = to_missionlab ? "missionlab-cases" : "mforge-cases";
    j["cases"] = lib->cases.size();
    j["regions"] = lib->numRegions();
    j["dropped_statistics"] = to_missionlab ? with_stats : 0;
    printJson(j);
  } else {
    std::printf("wrote %s: %zu case(s), %d region(s), from %s\n", a.output.c_str(), lib->cases.size(),
                lib->numRegions(), a.input.c_str());
  }
  return kExitOk;
}

// ---- eval ------------------------------------------------------------------------------------------

struct EvalArgs {
  std::string cases;
  std::string world;
  double density = -1.0;
  std::string size = "100x100";
  int runs = 10;
  std::uint64_t seed = 1;
  std::int64_t max_steps = 3000;
  unsigned jobs = 0;
  bool json = false;
};

Expected<sim::Vec2> worldGoal(const sim::World& w, const std::string& path) {
  if (const sim::Place* p = w.placeNamed("Goal")) return p->position;
  return badInput(SourceLocation{path, 0, 0}, "the world has no place named Goal (PP Goal x y), which eval drives to");
}

Expected<std::pair<double, double>> parseSize(const std::string& text) {
  auto x = text.find('x');
  auto bad = [&] { return Error{ErrorCode::kUsage, fmt::format("--size expects WxH in metres, got '{}'", text), {}}; };
  if (x == std::string::npos) return bad();
  char* end = nullptr;
  std::string ws = text.substr(0, x), hs = text.substr(x + 1);
  double w = std::strtod(ws.c_str(), &end);
  if (ws.empty() || *end) return bad();
  double h = std::strtod(hs.c_str(), &end);
  if (hs.empty() || *end || !(w >= 10.0 && w <= 10000.0) || !(h >= 10.0 && h <= 10000.0)) return bad();
  return std::make_pair(w, h);
}

int runEval(const EvalArgs& a) {
  bool field = a.density >= 0.0;
  if (field == !a.world.empty())
    return fail(Error{ErrorCode::kUsage, "give either --world W.ovl or --density D (a generated field)", {}});
  if (a.runs < 1 || a.runs > 100000) return fail(Error{ErrorCode::kUsage, "--runs must lie in [1, 100000]", {}});
  auto lib = casebase::readCaseLibraryFile(a.cases);
  if (!lib) return fail(lib.error());
  sim::RunOptions base;
  base.max_steps = a.max_steps;
  base.mission_path = "<casebase eval>";
  if (lib->numRegions() != 0) base.cbr.features.num_regions = lib->numRegions();
  base.cbr_cases = casebase::toRuntimeCases(*lib);
  if (auto v = base.validate(); !v) return fail(v.error());

  sim::World fixed;
  sim::FieldOptions fo;
  if (field) {
    auto size = parseSize(a.size);
    if (!size) return fail(size.error());
    fo.density = a.density;
    fo.width = size->first;
    fo.height = size->second;
    fo.start = sim::Vec2{5.0, fo.height / 2.0};
    fo.goal = sim::Vec2{fo.width - 5.0, fo.height / 2.0};
    if (auto v = fo.validate(); !v) return fail(v.error());
  } else {
    auto w = loadWorld(a.world);
    if (!w) return fail(w.error());
    fixed = std::move(*w);
  }
  const cdl::LibraryOptions libs = cdlLibraries({});

  struct RunRow {
    std::uint64_t seed;
    bool completed;
    std::int64_t steps;
    double distance;
  };
  // The runs are independent (own seed, own field): on --jobs threads, rows in seed order.
  auto ran = support::parallelMap<RunRow>(static_cast<std::size_t>(a.runs), a.jobs, [&](std::size_t i) -> Expected<RunRow> {
    std::uint64_t seed = a.seed + static_cast<std::uint64_t>(i);
    sim::World generated;
    if (field) {
      sim::FieldOptions fi = fo;
      fi.seed = seed;
      auto w = sim::generateField(fi);
      if (!w) return w.error();
      generated = std::move(*w);
    }
    const sim::World& world = field ? generated : fixed;
    auto goal = worldGoal(world, field ? std::string("<generated field>") : a.world);
    if (!goal) return goal.error();
    auto mission = cdl::loadMissionText(casebase::goToCbrMissionCdl(goal->x, goal->y), "<casebase eval mission>", libs);
    if (!mission) return mission.error();
    sim::RunOptions o = base;
    o.seed = seed;
    auto run = sim::runMission(mission->mission, world, o);
    if (!run) return run.error();
    return RunRow{seed, run->completed, run->steps, run->distance};
  });
  if (!ran) return fail(ran.error());
  const std::vector<RunRow>& rows = *ran;
  int solved = 0;
  double steps = 0.0, distance = 0.0;
  for (const RunRow& r : rows)
    if (r.completed) {
      ++solved;
      steps += static_cast<double>(r.steps);
      distance += r.distance;
    }
  if (a.json) {
    nlohmann::ordered_json j;
    j["cases_file"] = a.cases;
    if (field) {
      j["density"] = a.density;
      j["size"] = a.size;
    } else {
      j["world"] = a.world;
    }
    j["runs"] = a.runs;
    j["seed"] = a.seed;
    j["solved"] = solved;
    j["mean_steps"] = solved ? nlohmann::ordered_json(steps / solved) : nlohmann::ordered_json(nullptr);
    j["mean_distance"] = solved ? nlohmann::ordered_json(distance / solved) : nlohmann::ordered_json(nullptr);
    nlohmann::ordered_json list = nlohmann::ordered_json::array();
    for (const RunRow& r : rows)
      list.push_back({{"seed", r.seed}, {"completed", r.completed}, {"steps", r.steps}, {"distance", r.distance}});
    j["per_run"] = list;
    printJson(j);
  } else {
    std::printf("%s: solved %d of %d run(s)", a.cases.c_str(), solved, a.runs);
    if (solved) std::printf(", mean steps %.1f, mean distance %.2f m (over the solved runs)", steps / solved, distance / solved);
    std::printf("\n");
  }
  return kExitOk;
}


// ---- tune ------------------------------------------------------------------------------------------

struct TuneArgs {
  std::string cases;
  std::string output;
  std::vector<int> keep;
  int fields = 4;
  int held_out = 10;
  std::vector<double> density = {0.15};
  int evals = 60;
  std::string algorithm = "bobyqa";
  std::uint64_t seed = 1;
  std::int64_t max_steps = 3000;
  std::string size = "100x100";
  std::string report;
  unsigned jobs = 0;
  bool json = false;
};

// The command line that regenerates a report (recorded in its markdown).
std::string tuneCommand(const TuneArgs& a) {
  std::string c = fmt::format("mforge casebase tune {} -o {}", a.cases, a.output);
  if (!a.keep.empty()) {
    c += " --keep";
    for (int k : a.keep) c += fmt::format(" {}", k);
  }
  c += " --density";
  for (double d : a.density) c += fmt::format(" {}", d);
  c += fmt::format(" --fields {} --held-out {} --evals {} --algorithm {} --seed {} --max-steps {} --size {}", a.fields,
                   a.held_out, a.evals, a.algorithm, a.seed, a.max_steps, a.size);
  if (!a.report.empty()) c += fmt::format(" --report {}", a.report);
  return c;
}

// Held-out solved % and mean steps against the library size, untuned and tuned, side by side.
std::string tuneSvg(const casebase::TuneResult& r) {
  auto series = [&](bool tuned, auto value) {
    experiments::LineSeries s;
    s.name = tuned ? "tuned" : "untuned";
    s.dashed = !tuned;
    for (const casebase::TuneRow& row : r.rows)
      if (row.tuned == tuned) {
        s.x.push_back(row.cases);
        s.y.push_back(value(row.held_out));
      }
    return s;
  };
  auto solved = [](const casebase::TuneScore& s) { return s.runs ? 100.0 * s.solved / s.runs : 0.0; };
  auto steps = [](const casebase::TuneScore& s) { return s.solved ? s.mean_steps : std::nan(""); };
  experiments::LinePlot a{"Held-out runs solved", "cases in the library", "solved (%)",
                          {series(false, solved), series(true, solved)}};
  experiments::LinePlot b{"Held-out mean steps (solved runs)", "cases in the library", "mean steps",
                          {series(false, steps), series(true, steps)}};
  std::string left = experiments::renderLinePlot(a), right = experiments::renderLinePlot(b);
  right.replace(0, 4, fmt::format("<svg x=\"{}\"", a.width));
  return fmt::format("<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{0}\" height=\"{1}\" viewBox=\"0 0 {0} {1}\">\n",
                     a.width + b.width, std::max(a.height, b.height)) +
         left + right + "</svg>\n";
}

int runTune(const TuneArgs& a) {
  casebase::TuneOptions o;
  o.keep = a.keep;
  o.fields = a.fields;
  o.held_out = a.held_out;
  o.densities = a.density;
  o.evals = a.evals;
  o.seed = a.seed;
  o.max_steps = a.max_steps;
  o.jobs = a.jobs;
  if (a.algorithm == "bobyqa") o.algorithm = casebase::TuneAlgorithm::kBobyqa;
  else if (a.algorithm == "cobyla") o.algorithm = casebase::TuneAlgorithm::kCobyla;
  else return fail(Error{ErrorCode::kUsage, fmt::format("--algorithm expects bobyqa or cobyla, got '{}'", a.algorithm), {}});
  auto size = parseSize(a.size);
  if (!size) return fail(size.error());
  o.width = size->first;
  o.height = size->second;
  if (auto v = o.validate(); !v) return fail(v.error());
  auto lib = casebase::readCaseLibraryFile(a.cases);
  if (!lib) return fail(lib.error());
  if (lib->cases.empty()) return fail(badInput(SourceLocation{a.cases, 0, 0}, "the library has no case to tune"));
  auto result = casebase::tune(*lib, o, [](const std::string& line) { std::fprintf(stderr, "%s\n", line.c_str()); });
  if (!result) return fail(result.error());
  auto text = casebase::caseLibraryFileText(result->library, a.output);
  if (!text) return fail(text.error());
  if (auto w = writeArtifact(a.output, *text, {a.cases}); !w) return fail(w.error());
  std::vector<std::string> written = {a.output};
  if (!a.report.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(a.report, ec);
    if (ec) return fail(Error{ErrorCode::kIo, fmt::format("cannot create {}: {}", a.report, ec.message()), {}});
    const std::string stem = (std::filesystem::path(a.report) / "casebase-tune").string();
    const std::pair<std::string, std::string> files[] = {
        {stem + ".csv", casebase::tuneCsv(*result)},
        {stem + ".md", casebase::tuneMarkdown(*result, o, tuneCommand(a))},
        {stem + ".svg", tuneSvg(*result)}};
    for (const auto& [path, content] : files) {
      if (auto w = writeArtifact(path, content, {a.cases}); !w) return fail(w.error());
      written.push_back(path);
    }
  }
  const casebase::TuneRow& first = result->rows.front();
  const casebase::TuneRow& last = result->rows.back();
  if (a.json) {
    nlohmann::ordered_json j;
    j["output"] = a.output;
    j["cases_in"] = first.cases;
    j["cases_out"] = last.cases;
    j["held_out_solved_untuned"] = first.held_out.solved;
    j["held_out_solved_tuned"] = last.held_out.solved;
    j["held_out_runs"] = last.held_out.runs;
    nlohmann::ordered_json rows = nlohmann::ordered_json::array();
    for (const casebase::TuneRow& r : result->rows) {
      auto score = [](const casebase::TuneScore& s) {
        nlohmann::ordered_json e;
        e["runs"] = s.runs;
        e["solved"] = s.solved;
        e["mean_steps"] = s.solved ? nlohmann::ordered_json(s.mean_steps) : nlohmann::ordered_json(nullptr);
        e["mean_distance"] = s.solved ? nlohmann::ordered_json(s.mean_distance) : nlohmann::ordered_json(nullptr);
        e["objective"] = s.objective;
        return e;
      };
      rows.push_back({{"cases", r.cases}, {"tuned", r.tuned}, {"evaluations", r.evaluations}, {"train", score(r.train)},
                      {"held_out", score(r.held_out)}});
    }
    j["rows"] = rows;
    j["written"] = written;
    printJson(j);
  } else {
    std::fprintf(stderr, "%s: %d case(s) (from %d), held-out solved %d of %d (untuned %d-case library: %d)\n",
                 a.output.c_str(), last.cases, first.cases, last.held_out.solved, last.held_out.runs, first.cases,
                 first.held_out.solved);
  }
  return kExitOk;
}

}  // namespace

void registerCasebaseCommands(CLI::App& app, Dispatcher& dispatcher) {
  auto* cb = app.add_subcommand("casebase",
                                "CBR case libraries: learn one from run logs, show, import, export, evaluate or tune one");
  cb->require_subcommand(1);

  auto t = std::make_shared<TrainArgs>();
  auto* train = cb->add_subcommand("train", "Learn a case library from run logs (mforge run --log L --log-features, or --log-obstacles)");
  train->add_option("LOG", t->logs, "Run logs (JSON Lines, docs/formats/runlog.md), read in order")->required();
  train->add_option("-o,--output", t->output, "Case library to write (.json, or MissionLab .cases)")->required();
  train->add_option("--max-cases", t->max_cases, "Library cap; a full library forgets a case")->capture_default_str();
  train->add_option("--regions", t->regions, "Angular regions of the features (MissionLab: 4)")->capture_default_str();
  train->add_option("--from", t->from, "Start from this library (.cases or .json) instead of an empty one");
  train->add_option("--forget", t->forget, "What a full library forgets: activation (spreading activation) or usage")
      ->capture_default_str();
  train->add_flag("--json", t->json, "Print a JSON summary on stdout");
  train->add_flag("-q,--quiet", t->quiet, "No progress or summary lines on stderr");
  dispatcher.bind(train, [t] { return runTrain(*t); });

  auto s = std::make_shared<ShowArgs>();
  auto* show = cb->add_subcommand("show", "Print a case library as a table; --svg draws each case's traversability");
  show->add_option("CASES", s->cases, "Case library (.cases or .json)")->required();
  show->add_option("--svg", s->svg, "Write a polar glyph of each case's traversability vector");
  show->add_flag("--json", s->json, "Print the table as JSON");
  dispatcher.bind(show, [s] { return runShow(*s); });

  // import and export: the same options, each verb writing its own format.
  struct ConvertVerb {
    const char* name;
    const char* about;
    const char* input;
    const char* output;
    bool to_missionlab;
  };
  for (const ConvertVerb& v :
       {ConvertVerb{"import", "Convert a MissionLab .cases library into mforge JSON",
                    "Case library to read (.cases, or mforge JSON)", "mforge JSON library to write (docs/formats/cases.md)",
                    false},
        ConvertVerb{"export", "Write a case library in MissionLab's .cases format",
                    "Case library to read (mforge JSON, or .cases)", "MissionLab .cases file to write", true}}) {
    auto args = std::make_shared<ConvertArgs>();
    auto* cmd = cb->add_subcommand(v.name, v.about);
    cmd->add_option("CASES", args->input, v.input)->required();
    cmd->add_option("-o,--output", args->output, v.output)->required();
    cmd->add_flag("--json", args->json, "Print a JSON summary on stdout");
    const bool to_missionlab = v.to_missionlab;
    dispatcher.bind(cmd, [args, to_missionlab] { return runConvert(*args, to_missionlab); });
  }

  auto e = std::make_shared<EvalArgs>();
  auto* eval = cb->add_subcommand("eval", "Run GoTo_CBR with a case library: solved runs, mean steps and distance");
  eval->add_option("CASES", e->cases, "Case library (.cases or .json)")->required();
  eval->add_option("--world", e->world, "World .ovl with a start place and a PP Goal");
  eval->add_option("--density", e->density, "Instead of --world: generated fields of this density (one per run)");
  eval->add_option("--size", e->size, "Generated field size WxH (m); start (5, H/2), goal (W-5, H/2)")->capture_default_str();
  eval->add_option("--runs", e->runs, "Runs (seeds SEED, SEED+1, ...; a new field per run with --density)")
      ->capture_default_str();
  eval->add_option("--seed", e->seed, "First seed")->capture_default_str();
  eval->add_option("--max-steps", e->max_steps, "Cycles before a run counts as unsolved")
      ->capture_default_str()->check(CLI::Range(std::int64_t{1}, std::int64_t{100'000'000}));
  eval->add_option("-j,--jobs", e->jobs, "Threads for the runs (0: every hardware thread); the results do not depend on it")
      ->capture_default_str()
      ->check(CLI::Range(0u, 256u));
  eval->add_flag("--json", e->json, "Print a JSON summary on stdout");
  dispatcher.bind(eval, [e] { return runEval(*e); });

  auto u = std::make_shared<TuneArgs>();
  auto* tn = cb->add_subcommand("tune", "Fine-tune a library's outputs with NLopt over simulated GoTo_CBR runs, and shrink it");
  tn->add_option("CASES", u->cases, "Case library (.cases or .json)")->required();
  tn->add_option("-o,--output", u->output, "Tuned library to write (.json, or MissionLab .cases)")->required();
  tn->add_option("--keep", u->keep, "Library sizes to shrink to, decreasing (the most used cases are kept, then re-tuned)");
  tn->add_option("--fields", u->fields, "Training fields per density")->capture_default_str();
  tn->add_option("--held-out", u->held_out, "Held-out fields per density (the reported performance)")->capture_default_str();
  tn->add_option("--density", u->density, "Field densities")->capture_default_str();
  tn->add_option("--evals", u->evals, "Objective evaluations per library size (the untuned one included)")
      ->capture_default_str();
  tn->add_option("--algorithm", u->algorithm, "NLopt algorithm: bobyqa or cobyla")->capture_default_str();
  tn->add_option("--seed", u->seed, "First field seed (held-out fields start 1000000 later)")->capture_default_str();
  tn->add_option("--max-steps", u->max_steps, "Cycles before a run counts as unsolved")
      ->capture_default_str()->check(CLI::Range(std::int64_t{1}, std::int64_t{100'000'000}));
  tn->add_option("--size", u->size, "Field size WxH (m); start (5, H/2), goal (W-5, H/2)")->capture_default_str();
  tn->add_option("-j,--jobs", u->jobs, "Threads for the runs (0: every hardware thread); the results do not depend on it")
      ->capture_default_str()
      ->check(CLI::Range(0u, 256u));
  tn->add_option("--report", u->report, "Write casebase-tune.{csv,md,svg} (library size vs performance) here");
  tn->add_flag("--json", u->json, "Print a JSON summary on stdout");
  dispatcher.bind(tn, [u] { return runTune(*u); });
}

}  // namespace mforge::cli
