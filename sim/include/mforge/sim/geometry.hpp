// Geometric queries on a World for a disc robot: collisions, clearance, sensing, ray casting and the
// obstacle coverage of the mission area. CGAL-free header; the implementation (src/geometry.cpp)
// is the only translation unit of sim/ that includes CGAL.
//
// Solid things are the OBSTACLE discs and the WALL polylines (each segment; a one-point wall is a
// post). Boundaries, rooms and other regions are drawn only; objects (OBJECT, Obj, MOVING) are
// detectable but never collide.
#pragma once

#include <algorithm>
#include <cstdint>
#include <optional>
#include <vector>

#include "mforge/sim/world.hpp"

namespace mforge::sim {

inline constexpr double kRobotRadius = 0.25;  // MISSIONLAB.md §9

struct Pose {
  Vec2 position;
  double heading = 0.0;  // radians, CCW from +x (east)
};

enum class SolidKind { kObstacle, kWall };

// One solid thing: obstacle i, or segment `segment` of wall i (segment k joins points k and k+1).
struct SolidRef {
  SolidKind kind = SolidKind::kObstacle;
  int index = -1;
  int segment = 0;
  friend bool operator==(const SolidRef&, const SolidRef&) = default;
};

// Distance from a point to the surface of the nearest solid (negative inside an obstacle disc).
struct Clearance {
  SolidRef solid;
  double distance = 0.0;
  Vec2 closest;  // nearest point of that solid's surface
};

// True when a disc of `radius` at `center` overlaps (touching counts) any solid.
bool collides(const World& world, Vec2 center, double radius = kRobotRadius);
// Every solid the disc overlaps, obstacles first then walls, each in file order.
std::vector<SolidRef> collisions(const World& world, Vec2 center, double radius = kRobotRadius);
// The nearest solid to a point, or nullopt when the world has none.
std::optional<Clearance> nearestSolid(const World& world, Vec2 point);
// The nearest wall segment to a point, or nullopt when the world has no walls.
std::optional<Clearance> nearestWall(const World& world, Vec2 point);
// The first obstacle (file order) whose disc strictly contains the point, or -1.
int obstacleContaining(const World& world, Vec2 point);
// The point lies in [0, W] x [0, H] of the MISSION-AREA (true when the world has none).
bool insideArea(const World& world, Vec2 point);

// What a sensor reports: a circle relative to the robot (egocentric). `offset` is the centre minus
// the robot's position in world axes; `local` is the same vector in the robot's frame (x ahead, y
// left). Walls are reported as the nearest point of each segment in range (radius 0).
struct Sensed {
  enum class Kind { kObstacle, kWall, kObject, kMoving } kind = Kind::kObstacle;
  int index = -1;        // into obstacles / walls / objects / moving
  int segment = 0;       // walls only
  Vec2 offset;
  Vec2 local;
  double radius = 0.0;
  double distance = 0.0;  // from the robot's centre to the circle's edge (0 when inside)
  std::uint32_t class_bits = 0;  // objects only
};

// Solids whose surface is within `range` of the robot's centre, nearest first (ties: file order); at
// most the nearest `max_count` of them (the same ones, in the same order, as the first max_count of
// the full list).
std::vector<Sensed> senseObstacles(const World& world, const Pose& pose, double range,
                                   std::size_t max_count = static_cast<std::size_t>(-1));
// A uniform grid over a world's obstacle discs (by centre), for the queries a simulation makes every
// cycle near the robots. The indexed forms of senseObstacles and collides return exactly what the full
// scans return (the same solids, values and order: the distances are computed by the same formula and
// ordered by the same total order; the grid only skips discs that cannot be among them). The world's
// obstacles must stay as they were when the index was built (walls are not indexed and always scanned).
class ObstacleIndex {
 public:
  explicit ObstacleIndex(const World& world);

  // Whether queries at p can use the grid (false for an unusable world or a point so far away that its
  // cell coordinates would not fit; the indexed queries then scan every obstacle).
  bool usable(Vec2 p) const;
  // Calls f(i) for every obstacle i whose centre lies in ring k of cells around p's cell (k = 0: the
  // cell itself; ring k: the cells at Chebyshev distance k in cell coordinates; cells outside the grid
  // are skipped), in no particular order.
  template <typename F>
  void forEachInRing(Vec2 p, int k, F&& f) const;
  // A lower bound on |p - c| for every centre c in rings k and beyond (0 for k <= 1): such a cell is
  // k - 1 whole cells away along one axis (less a slack for the rounding of cell coordinates).
  double ringDistance(int k) const { return k <= 1 ? 0.0 : std::max(0.0, (k - 1) * cell_ - slack_); }
  // The ring index beyond which no cell of the grid lies, seen from p.
  int ringsToCover(Vec2 p) const;
  std::size_t size() const { return items_.size(); }
  double maxRadius() const { return max_radius_; }

 private:
  long long cellCoord(double v, double origin) const;
  bool ok_ = true;
  double x0_ = 0, y0_ = 0, cell_ = 1, slack_ = 0;
  int nx_ = 1, ny_ = 1;
  double max_radius_ = 0;
  std::vector<int> start_;  // per cell (row-major), the first of its entries in items_; one more at the end
  std::vector<int> items_;  // obstacle indices, by cell, ascending within a cell
};

template <typename F>
void ObstacleIndex::forEachInRing(Vec2 p, int k, F&& f) const {
  const long long cx = cellCoord(p.x, x0_), cy = cellCoord(p.y, y0_);
  auto visit = [&](long long x, long long y) {
    if (x < 0 || y < 0 || x >= nx_ || y >= ny_) return;
    const std::size_t c = static_cast<std::size_t>(y) * static_cast<std::size_t>(nx_) + static_cast<std::size_t>(x);
    for (int i = start_[c]; i < start_[c + 1]; ++i) f(items_[static_cast<std::size_t>(i)]);
  };
  if (k == 0) {
    visit(cx, cy);
    return;
  }
  // The ring's rows y = cy - k and cy + k, then its columns without their corners; clipped to the grid.
  const long long lo_x = std::max(cx - k, 0LL), hi_x = std::min(cx + k, static_cast<long long>(nx_) - 1);
  const long long lo_y = std::max(cy - k + 1, 0LL), hi_y = std::min(cy + k - 1, static_cast<long long>(ny_) - 1);
  for (long long y : {cy - k, cy + k})
    if (y >= 0 && y < ny_)
      for (long long x = lo_x; x <= hi_x; ++x) visit(x, y);
  for (long long x : {cx - k, cx + k})
    if (x >= 0 && x < nx_)
      for (long long y = lo_y; y <= hi_y; ++y) visit(x, y);
}

// What the indexed senseObstacles keeps of one robot's previous call: it starts from the obstacles it
// reported then (a robot moves little between cycles), which bounds the search at once and leaves
// them nearly sorted. Optional; the answers do not depend on it. One per robot and world.
struct SenseMemory {
  std::vector<int> last;            // the obstacles reported last time, nearest first
  std::vector<std::uint32_t> seen;  // per obstacle: the call that last measured it
  std::uint32_t call = 0;
};

// senseObstacles and collides with an index of `world` (the same results as without).
std::vector<Sensed> senseObstacles(const World& world, const ObstacleIndex& index, const Pose& pose, double range,
                                   std::size_t max_count = static_cast<std::size_t>(-1), SenseMemory* memory = nullptr);
bool collides(const World& world, const ObstacleIndex& index, Vec2 center, double radius = kRobotRadius);

// Objects (static ones, and moving ones at time t) whose edge is within `range`, restricted to
// those with a class bit in `class_mask` (all objects when class_mask is ~0u), nearest first; at most
// the nearest `max_count`.
std::vector<Sensed> senseObjects(const World& world, const Pose& pose, double range,
                                 std::uint32_t class_mask = ~0u, double t = 0.0,
                                 std::size_t max_count = static_cast<std::size_t>(-1));

// First solid hit by a ray from `origin` in direction `angle` (radians) within max_range.
struct RayHit {
  SolidRef solid;
  double distance = 0.0;
  Vec2 point;
};
std::optional<RayHit> castRay(const World& world, Vec2 origin, double angle, double max_range);

// Fraction of the mission area [0,W]x[0,H] covered by the union of the obstacle discs, measured on
// a grid of square cells of side `cell` (cell centres tested). Grid error is O(perimeter·cell/area).
double obstacleCoverage(const World& world, double cell);

// The cell size obstacleCoverage() uses by default for an area: at most ~4M cells, at most 2 cm.
double defaultCoverageCell(double width, double height);

}  // namespace mforge::sim
