// The deliberative layer (SPEC roadmap: OMPL + CGAL waypoint planning into missions). A disc robot's
// collision-free path through a simulator world is planned with OMPL's RRT-Connect in the plane, its
// states checked against the world's solids by sim's CGAL geometry, then shortened greedily, and the
// corners become the via points of a GoTo mission (cdl::GoalMission): the reactive layer drives from
// corner to corner and still avoids what it meets. `mforge plan` (docs/plan.md).
//
// Deterministic: the planner samples from its own seeded generator, finds nearest neighbours by a
// linear scan and stops on an iteration budget, never on a clock, so the same world, points and
// seed give the same path in any process.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "mforge/cdlgen/goal_mission.hpp"
#include "mforge/sim/world.hpp"
#include "mforge/support/error.hpp"

namespace mforge::plan {

struct PlanOptions {
  double clearance = 0.5;      // m from the path to every solid surface (the 0.25 m robot disc included)
  std::uint64_t seed = 1;      // the sampler's generator
  int max_iterations = 100000; // RRT-Connect's iterations before it gives up (no wall-clock limit)
  double resolution = 0.05;    // m between the checked points of a segment
  double range = 5.0;          // m: RRT-Connect's longest extension step
  // Called after every tenth of max_iterations with the iterations done so far, while no path is
  // found (a plan found early reports nothing). Only reports: the path does not depend on it.
  std::function<void(int done, int budget)> progress;
  // kUsage error naming the bad option, or success.
  Expected<void> validate() const;
};

// Which points are free: inside the world's MISSION-AREA (when it has one) by at least the
// clearance, and at least `clearance` from every obstacle disc and wall segment.
class FreeSpace {
 public:
  FreeSpace(const sim::World& world, double clearance, double resolution);
  bool free(sim::Vec2 p) const;
  // Every point of the segment a-b at most `resolution` apart (both ends included) is free.
  bool segmentFree(sim::Vec2 a, sim::Vec2 b) const;
  // The smallest clearanceAt over those points.
  double segmentClearance(sim::Vec2 a, sim::Vec2 b) const;
  // The distance from p to the nearest solid surface (or area edge); +inf in an empty, open world.
  double clearanceAt(sim::Vec2 p) const;
  // The planning bounds: the mission area, or the box around every solid and the two points, grown.
  void bounds(sim::Vec2 start, sim::Vec2 goal, double& x_lo, double& x_hi, double& y_lo, double& y_hi) const;
  double resolution() const { return resolution_; }

 private:
  const sim::World& world_;
  double clearance_, resolution_;
};

struct PlannedPath {
  bool found = false;                // false: the iteration budget ran out (the rest is empty)
  std::vector<sim::Vec2> raw;        // the planner's path, start to goal
  std::vector<sim::Vec2> waypoints;  // shortened: start, the corners, goal
  double raw_length = 0.0, length = 0.0;
  double min_clearance = 0.0;        // along the shortened path, at the checked points
  int iterations = 0;                // RRT-Connect's
};

// Plans from `start` to `goal`: kBadInput (naming the point and its clearance) when the start or
// goal is not free, kUsage for bad options, and a path with found = false when RRT-Connect's budget
// runs out (no path may exist: RRT-Connect is probabilistically complete only).
Expected<PlannedPath> planPath(const sim::World& world, sim::Vec2 start, sim::Vec2 goal, const PlanOptions& options);

// Greedy shortcut: from each kept point, the farthest later point the segment to which is free.
std::vector<sim::Vec2> shortcut(const FreeSpace& space, const std::vector<sim::Vec2>& path);
double pathLength(const std::vector<sim::Vec2>& path);

// The mission settings for a path planned at `clearance`: GoTo with a safety margin of
// min(0.5, clearance / 2) and a sphere of influence ending at the clearance, so obstacles push only
// where the robot leaves the path (on it, every surface is at least `clearance` away and the pull
// toward the next corner is all that acts); via points left within 0.3 m; robot "plannedRobot".
cdl::GoalMission waypointMission(double clearance);

// `mission` with the path's goal and corners (rounded to the millimetre; the start is where the
// robot is) as its goal and via points: Start -> Via1 ... ViaN -> Go -> Done.
std::string pathMissionCdl(const PlannedPath& path, cdl::GoalMission mission);

// The raw RRT-Connect path (OMPL; src/ompl_planner.cpp), or an empty vector when the budget ran out.
std::vector<sim::Vec2> rrtConnect(const FreeSpace& space, sim::Vec2 start, sim::Vec2 goal, const PlanOptions& options,
                                  int& iterations);

}  // namespace mforge::plan
