// mforge sim field | show | info | plot-log: random obstacle fields, SVG drawings and summaries of
// worlds, and pictures of run logs (docs/sim.md, docs/formats/world.md).
#include <chrono>
#include <cstdio>
#include <memory>
#include <string>

#include <fmt/format.h>

#include "cli.hpp"
#include "mforge/experiments/log_plot.hpp"
#include "mforge/sim/field.hpp"
#include "mforge/sim/geometry.hpp"
#include "mforge/sim/svg.hpp"
#include "mforge/sim/world.hpp"

namespace mforge::cli {

Expected<sim::Vec2> parsePair(const std::string& text, char sep, const char* flag) {
  auto bad = [&] {
    return Error{ErrorCode::kUsage, fmt::format("{} expects two numbers separated by '{}', got '{}'", flag, sep, text), {}};
  };
  std::size_t at = text.find(sep);
  if (at == std::string::npos) return bad();
  try {
    std::size_t n1 = 0, n2 = 0;
    std::string a = text.substr(0, at), b = text.substr(at + 1);
    double x = std::stod(a, &n1), y = std::stod(b, &n2);
    if (n1 != a.size() || n2 != b.size()) return bad();
    return sim::Vec2{x, y};
  } catch (const std::exception&) {
    return bad();
  }
}

namespace {

using namespace mforge::sim;

struct FieldArgs {
  double density = 0.2;
  std::string size = "50x50";
  std::uint64_t seed = 1;
  std::string out;
  double radius_min = 0.5;
  double radius_max = 2.0;
  std::string start;
  std::string goal;
  double clear = 1.5;
  bool json = false;
};

int runField(const FieldArgs& a) {
  FieldOptions o;
  o.density = a.density;
  auto size = parsePair(a.size, 'x', "--size");
  if (!size) return fail(size.error());
  o.width = size->x;
  o.height = size->y;
  o.seed = a.seed;
  o.radius_min = a.radius_min;
  o.radius_max = a.radius_max;
  o.clear = a.clear;
  if (!a.start.empty()) {
    auto p = parsePair(a.start, ',', "--start");
    if (!p) return fail(p.error());
    o.start = *p;
  }
  if (!a.goal.empty()) {
    auto p = parsePair(a.goal, ',', "--goal");
    if (!p) return fail(p.error());
    o.goal = *p;
  }
  FieldSummary summary;
  auto t0 = std::chrono::steady_clock::now();
  auto world = generateField(o, &summary);
  double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!world) return fail(world.error());
  if (auto w = writeArtifact(a.out, writeOvl(*world)); !w) return fail(w.error());
  if (a.json) {
    nlohmann::ordered_json j;
    j["output"] = a.out;
    j["obstacles"] = world->obstacles.size();
    j["density"] = summary.coverage;
    j["target"] = o.density;
    j["attempts"] = summary.attempts;
    j["cell"] = summary.cell;
    j["seconds"] = seconds;
    printJson(j);
  } else {
    std::fprintf(stderr, "%s: %zu obstacles, density %.4f (target %.4f), %.2f s\n", a.out.c_str(),
                 world->obstacles.size(), summary.coverage, o.density, seconds);
  }
  return kExitOk;
}

struct ShowArgs {
  std::string world;
  std::string out;
  double pixels = 900;
  bool no_labels = false;
  double time = 0;
};

int runShow(const ShowArgs& a) {
  auto world = loadWorld(a.world);
  if (!world) return fail(world.error());
  SvgOptions opt;
  opt.max_pixels = a.pixels;
  opt.labels = !a.no_labels;
  opt.time = a.time;
  if (auto w = writeArtifact(a.out, renderSvg(*world, opt), {a.world}); !w) return fail(w.error());
  return kExitOk;
}

struct PlotLogArgs {
  std::string log;
  std::string out;
  experiments::LogPlotOptions options;
  bool json = false;
};

int runPlotLog(const PlotLogArgs& a) {
  auto plot = experiments::plotRunLog(a.log, a.options);
  if (!plot) return fail(plot.error());
  if (auto w = writeArtifact(a.out, plot->svg, {a.log}); !w) return fail(w.error());
  if (a.json) {
    nlohmann::ordered_json j;
    j["svg"] = a.out;
    j["robot"] = plot->robot;
    j["robots"] = plot->robots;
    j["steps"] = plot->steps;
    j["panels"] = plot->panels;
    printJson(j);
  } else {
    std::string names;
    for (const std::string& r : plot->robots) names += (names.empty() ? "" : ", ") + r;
    std::fprintf(stderr, "%s: robot%s %s, %lld step record(s), %zu panel(s)\n", a.out.c_str(),
                 plot->robots.size() > 1 ? "s" : "", names.c_str(), static_cast<long long>(plot->steps),
                 plot->panels.size());
  }
  return kExitOk;
}

struct InfoArgs {
  std::string world;
  bool json = false;
};

int runInfo(const InfoArgs& a) {
  auto world = loadWorld(a.world);
  if (!world) return fail(world.error());
  const World& w = *world;
  double density = obstacleCoverage(w, 0);
  Vec2 start = w.startPosition();
  if (a.json) {
    nlohmann::ordered_json j;
    j["world"] = a.world;
    j["area"] = {{"width", w.areaWidth()}, {"height", w.areaHeight()}, {"declared", w.has_area}};
    j["origin"] = {w.origin.x, w.origin.y};
    j["obstacles"] = w.obstacles.size();
    j["walls"] = w.walls.size();
    j["regions"] = w.regions.size();
    j["objects"] = w.objects.size();
    j["moving"] = w.moving.size();
    j["sounds"] = w.sounds.size();
    j["places"] = w.places.size();
    j["start"] = {start.x, start.y};
    j["heading_deg"] = w.heading_deg;
    j["density"] = density;
    printJson(j);
  } else {
    std::printf("%s: %gx%g m%s, %zu obstacles, %zu walls, %zu regions, %zu objects, %zu moving, %zu sounds, %zu places\n",
                a.world.c_str(), w.areaWidth(), w.areaHeight(), w.has_area ? "" : " (no MISSION-AREA: extent)",
                w.obstacles.size(), w.walls.size(), w.regions.size(), w.objects.size(), w.moving.size(),
                w.sounds.size(), w.places.size());
    std::printf("start (%g, %g) heading %g deg, obstacle density %.4f\n", start.x, start.y, w.heading_deg, density);
  }
  return kExitOk;
}

}  // namespace

Expected<sim::World> loadWorld(const std::string& path) {
  std::vector<Error> warnings;
  auto world = sim::readOvlFile(path, &warnings);
  for (const auto& w : warnings) {
    std::string place = w.where.str();
    std::fprintf(stderr, "%s%swarning: %s\n", place.c_str(), place.empty() ? "" : ": ", w.message.c_str());
  }
  return world;
}

void registerSimCommands(CLI::App& app, Dispatcher& dispatcher) {
  auto* sim = app.add_subcommand("sim", "Simulator worlds and run logs: random obstacle fields, drawings, summaries, log plots");
  sim->require_subcommand(1);

  auto field = std::make_shared<FieldArgs>();
  auto* c_field = sim->add_subcommand("field", "Generate a random circular-obstacle field (.ovl)");
  c_field->add_option("--density", field->density, "Fraction of the area covered by the union of obstacles")
      ->required()->check(CLI::Range(0.0, 0.6));
  c_field->add_option("--size", field->size, "Mission area WxH in metres")->required();
  c_field->add_option("--seed", field->seed, "Random seed (same seed, same file)")->required();
  c_field->add_option("-o,--output", field->out, "Output .ovl")->required();
  c_field->add_option("--radius-min", field->radius_min, "Smallest obstacle radius (m)")->capture_default_str();
  c_field->add_option("--radius-max", field->radius_max, "Largest obstacle radius (m)")->capture_default_str();
  c_field->add_option("--start", field->start, "Start X,Y kept clear (default 2,H/2)");
  c_field->add_option("--goal", field->goal, "Goal X,Y kept clear (default W-2,H/2)");
  c_field->add_option("--clear", field->clear, "Free radius around start and goal (m)")->capture_default_str();
  c_field->add_flag("--json", field->json, "Print a JSON summary on stdout");
  dispatcher.bind(c_field, [field] { return runField(*field); });

  auto show = std::make_shared<ShowArgs>();
  auto* c_show = sim->add_subcommand("show", "Draw a world as SVG");
  c_show->add_option("WORLD", show->world, "World .ovl")->required();
  c_show->add_option("-o,--output", show->out, "Output .svg")->required();
  c_show->add_option("--pixels", show->pixels, "Longer side of the drawing in pixels")->capture_default_str()
      ->check(CLI::Range(10.0, 100000.0));
  c_show->add_flag("--no-labels", show->no_labels, "Do not label places");
  c_show->add_option("--time", show->time, "Draw MOVING objects where they are at this time (s)")
      ->check(CLI::NonNegativeNumber);
  dispatcher.bind(c_show, [show] { return runShow(*show); });

  auto info = std::make_shared<InfoArgs>();
  auto* c_info = sim->add_subcommand("info", "Summarize a world: area, obstacles, walls, objects, density");
  c_info->add_option("WORLD", info->world, "World .ovl")->required();
  c_info->add_flag("--json", info->json, "Print one JSON object");
  dispatcher.bind(c_info, [info] { return runInfo(*info); });

  auto plot = std::make_shared<PlotLogArgs>();
  auto* c_plot = sim->add_subcommand("plot-log", "Draw a robot's run log over time as SVG (or every robot's): distance to the goal, "
                                                 "learning momentum's parameters and situation, the CBR case and its outputs, the CBR features, QLEARN's choices");
  c_plot->add_option("LOG", plot->log, "Run log (.jsonl, mforge run --log)")->required();
  c_plot->add_option("-o,--output", plot->out, "Output .svg")->required();
  auto* one_robot = c_plot->add_option("--robot", plot->options.robot, "Robot name (default: the log's first robot)");
  c_plot->add_flag("--all-robots", plot->options.all_robots, "Every robot of the log, one below the other")
      ->excludes(one_robot);
  c_plot->add_option("--max-points", plot->options.max_points, "Points per line at most (a longer log is thinned evenly)")
      ->capture_default_str();
  c_plot->add_flag("--json", plot->json, "Print a JSON summary on stdout");
  dispatcher.bind(c_plot, [plot] { return runPlotLog(*plot); });
}

}  // namespace mforge::cli
