// mforge plan: the deliberative layer (docs/plan.md). A collision-free path through a world,
// planned with OMPL and shortened, written as a waypoint mission that `mforge run` and `runtime emit`
// take like any other.
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include <fmt/format.h>

#include "cli.hpp"
#include "mforge/plan/planner.hpp"
#include "mforge/sim/svg.hpp"
#include "mforge/support/format.hpp"

namespace mforge::cli {
namespace {

struct PlanArgs {
  std::string world;
  std::string out;
  std::string start, goal;  // X,Y; default: the world's start place and its place named Goal
  plan::PlanOptions options;
  std::string svg;
  bool json = false;
  bool quiet = false;
};

int runPlan(const PlanArgs& a) {
  auto world = loadWorld(a.world);
  if (!world) return fail(world.error());
  sim::Vec2 start = world->startPosition(), goal;
  if (!a.start.empty()) {
    auto s = parsePair(a.start, ',', "--start");
    if (!s) return fail(s.error());
    start = *s;
  }
  if (!a.goal.empty()) {
    auto g = parsePair(a.goal, ',', "--goal");
    if (!g) return fail(g.error());
    goal = *g;
  } else if (const sim::Place* p = world->placeNamed("Goal")) {
    goal = p->position;
  } else {
    return fail(Error{ErrorCode::kUsage, fmt::format("{} has no place named Goal: give --goal X,Y", a.world), {}});
  }
  plan::PlanOptions options = a.options;
  if (!a.quiet)
    options.progress = [](int done, int budget) {
      std::fprintf(stderr, "plan: %d/%d RRT-Connect iterations, no path yet\n", done, budget);
    };
  auto planned = plan::planPath(*world, start, goal, options);
  if (!planned) return fail(planned.error());
  const plan::PlannedPath& p = *planned;
  if (!p.found) {
    std::fprintf(stderr, "no path found within %d RRT-Connect iteration(s) at clearance %g m "
                 "(--max-iterations, --clearance; there may be none)\n", p.iterations, a.options.clearance);
    if (a.json) printJson(nlohmann::ordered_json{{"found", false}, {"iterations", p.iterations}});
    return kExitNegative;
  }
  cdl::GoalMission mission = plan::waypointMission(a.options.clearance);
  mission.comment = fmt::format("GoTo through {} via point(s) planned by mforge plan (OMPL RRT-Connect, clearance {} m, "
                                "seed {}) in {}", p.waypoints.size() - 2, formatDouble(a.options.clearance),
                                a.options.seed, a.world);
  const std::vector<std::string> inputs{a.world};
  if (auto w = writeArtifact(a.out, plan::pathMissionCdl(p, mission), inputs); !w) return fail(w.error());
  if (!a.svg.empty()) {
    sim::SvgOptions svg;
    svg.trajectories.push_back(sim::Trajectory{"RRT-Connect", p.raw, {}});
    svg.trajectories.push_back(sim::Trajectory{"plan", p.waypoints, {}});
    if (auto w = writeArtifact(a.svg, sim::renderSvg(*world, svg), inputs); !w) return fail(w.error());
  }
  const double straight = std::hypot(goal.x - start.x, goal.y - start.y);
  if (a.json) {
    nlohmann::ordered_json j;
    j["found"] = true;
    j["mission"] = a.out;
    nlohmann::ordered_json points = nlohmann::ordered_json::array();
    for (const sim::Vec2& w : p.waypoints) points.push_back({w.x, w.y});
    j["waypoints"] = points;
    j["length"] = p.length;
    j["raw_length"] = p.raw_length;
    j["straight_line"] = straight;
    j["min_clearance"] = p.min_clearance;
    j["iterations"] = p.iterations;
    if (!a.svg.empty()) j["svg"] = a.svg;
    printJson(j);
  } else {
    std::fprintf(stderr, "%s: %zu via point(s), %.2f m (straight line %.2f m, RRT-Connect's path %.2f m), "
                 "clearance >= %.2f m, %d iteration(s)\n", a.out.c_str(), p.waypoints.size() - 2, p.length, straight,
                 p.raw_length, p.min_clearance, p.iterations);
  }
  return kExitOk;
}

}  // namespace

void registerPlanCommands(CLI::App& app, Dispatcher& dispatcher) {
  auto a = std::make_shared<PlanArgs>();
  auto* c = app.add_subcommand("plan", "Plan a collision-free path through a world (OMPL) and write it as a waypoint "
                                       "mission (GoTo through the corners)");
  c->add_option("WORLD", a->world, "World .ovl")->required();
  c->add_option("-o,--output", a->out, "Mission .cdl to write")->required();
  c->add_option("--start", a->start, "Start X,Y (default: the world's StartPlace)");
  c->add_option("--goal", a->goal, "Goal X,Y (default: the world's place named Goal)");
  c->add_option("--clearance", a->options.clearance, "Metres from the path to every solid and the area's edge")
      ->capture_default_str();
  c->add_option("--seed", a->options.seed, "Seed of the planner's sampler (same seed, same path)")->capture_default_str();
  c->add_option("--max-iterations", a->options.max_iterations, "RRT-Connect's iterations before giving up")
      ->capture_default_str();
  c->add_option("--range", a->options.range, "RRT-Connect's longest step (m)")->capture_default_str();
  c->add_option("--svg", a->svg, "Draw the world, RRT-Connect's path and the shortened one");
  c->add_flag("--json", a->json, "Print a JSON summary on stdout");
  c->add_flag("-q,--quiet", a->quiet, "No progress lines on stderr (a long search reports every tenth of its budget)");
  dispatcher.bind(c, [a] { return runPlan(*a); });
}

}  // namespace mforge::cli
