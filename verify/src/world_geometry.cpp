// The verifier's world geometry on CGAL (the only translation unit that includes CGAL, whose
// headers are heavy): point in the mission area, point in an obstacle, distance to the walls.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <cmath>
#include <limits>

#include "mforge/verify/world.hpp"

namespace mforge::verify {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_2;
using Segment = Kernel::Segment_2;
using Circle = Kernel::Circle_2;
using Rect = Kernel::Iso_rectangle_2;

}  // namespace

bool insideArea(const World& world, double x, double y) {
  if (!world.has_area) return true;
  Rect area(Point(0, 0), Point(world.width, world.height));
  return !area.has_on_unbounded_side(Point(x, y));
}

int obstacleContaining(const World& world, double x, double y) {
  Point p(x, y);
  for (std::size_t i = 0; i < world.obstacles.size(); ++i) {
    const Obstacle& o = world.obstacles[i];
    if (!(o.r > 0)) continue;
    if (Circle(Point(o.x, o.y), o.r * o.r).has_on_bounded_side(p)) return static_cast<int>(i);
  }
  return -1;
}

double distanceToWalls(const World& world, double x, double y, int* wall) {
  Point p(x, y);
  double best = std::numeric_limits<double>::infinity();
  int best_wall = -1;
  for (std::size_t i = 0; i < world.walls.size(); ++i) {
    const std::vector<WorldPoint>& pts = world.walls[i].points;
    for (std::size_t k = 0; k < pts.size(); ++k) {
      double d2;
      if (pts.size() == 1) {
        d2 = CGAL::squared_distance(p, Point(pts[0].x, pts[0].y));
      } else if (k + 1 < pts.size()) {
        Point a(pts[k].x, pts[k].y), b(pts[k + 1].x, pts[k + 1].y);
        d2 = a == b ? CGAL::squared_distance(p, a) : CGAL::squared_distance(p, Segment(a, b));
      } else {
        continue;
      }
      double d = std::sqrt(d2);
      if (d < best) {
        best = d;
        best_wall = static_cast<int>(i);
      }
    }
  }
  if (wall) *wall = best_wall;
  return best;
}

}  // namespace mforge::verify
