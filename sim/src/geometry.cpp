// World geometry on CGAL's exact-predicates kernel. The only translation unit of sim/ that includes
// CGAL (its headers are heavy); everything else sees geometry.hpp.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/intersections.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "coverage_grid.hpp"
#include "mforge/sim/geometry.hpp"

namespace mforge::sim {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_2;
using Segment = Kernel::Segment_2;
using Ray = Kernel::Ray_2;
using Direction = Kernel::Direction_2;

Point pt(Vec2 v) { return Point(v.x, v.y); }
Vec2 vec(const Point& p) { return Vec2{CGAL::to_double(p.x()), CGAL::to_double(p.y())}; }

// Visits every wall segment (a one-point wall is a degenerate segment, i.e. a post).
template <typename F>
void forEachSegment(const World& world, F&& f) {
  for (std::size_t i = 0; i < world.walls.size(); ++i) {
    const auto& p = world.walls[i].points;
    if (p.size() == 1) {
      f(static_cast<int>(i), 0, p[0], p[0]);
      continue;
    }
    for (std::size_t k = 0; k + 1 < p.size(); ++k) f(static_cast<int>(i), static_cast<int>(k), p[k], p[k + 1]);
  }
}

// Squared distance from p to segment ab and the nearest point of it.
double segmentDistance2(Vec2 p, Vec2 a, Vec2 b, Vec2* nearest) {
  Point P = pt(p), A = pt(a), B = pt(b);
  if (A == B) {
    if (nearest) *nearest = a;
    return CGAL::to_double(CGAL::squared_distance(P, A));
  }
  Segment s(A, B);
  if (nearest) {
    // Projection clamped to the segment.
    Kernel::Vector_2 d = B - A;
    double t = CGAL::to_double((P - A) * d) / CGAL::to_double(d.squared_length());
    t = std::clamp(t, 0.0, 1.0);
    *nearest = Vec2{a.x + t * (b.x - a.x), a.y + t * (b.y - a.y)};
  }
  return CGAL::to_double(CGAL::squared_distance(P, s));
}

double pointDistance(Vec2 a, Vec2 b) { return std::sqrt(CGAL::to_double(CGAL::squared_distance(pt(a), pt(b)))); }

// World axes -> the robot's frame (x ahead, y left), with the heading's cosine and sine computed once
// per sensing call rather than once per solid (the same values).
struct LocalFrame {
  double c, s;
  explicit LocalFrame(const Pose& pose) : c(std::cos(pose.heading)), s(std::sin(pose.heading)) {}
  Vec2 operator()(Vec2 offset) const { return Vec2{c * offset.x + s * offset.y, -s * offset.x + c * offset.y}; }
};

bool nearer(const Sensed& a, const Sensed& b) {
  if (a.distance != b.distance) return a.distance < b.distance;
  if (a.kind != b.kind) return a.kind < b.kind;
  if (a.index != b.index) return a.index < b.index;
  return a.segment < b.segment;
}

// The first max_count of `v` in the strict order `less`, sorted: selecting them and sorting only them
// gives exactly the prefix a full sort would.
template <typename T, typename Less>
void keepFirst(std::vector<T>& v, std::size_t max_count, Less less) {
  if (v.size() > max_count) {
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(max_count), v.end(), less);
    v.resize(max_count);
  }
  std::sort(v.begin(), v.end(), less);
}

// The nearest max_count of `out`, nearest first (`nearer` orders any two distinct solids strictly:
// distance, then kind, index and segment).
void sortNearest(std::vector<Sensed>& out, std::size_t max_count) {
  keepFirst(out, max_count, [](const Sensed& a, const Sensed& b) { return nearer(a, b); });  // inlined, unlike &nearer
}

}  // namespace

std::vector<SolidRef> collisions(const World& world, Vec2 c, double radius) {
  std::vector<SolidRef> out;
  Point C = pt(c);
  for (std::size_t i = 0; i < world.obstacles.size(); ++i) {
    const Obstacle& o = world.obstacles[i];
    double reach = o.radius + radius;
    if (CGAL::to_double(CGAL::squared_distance(C, pt(o.center))) <= reach * reach)
      out.push_back(SolidRef{SolidKind::kObstacle, static_cast<int>(i), 0});
  }
  forEachSegment(world, [&](int wall, int seg, Vec2 a, Vec2 b) {
    if (segmentDistance2(c, a, b, nullptr) <= radius * radius) out.push_back(SolidRef{SolidKind::kWall, wall, seg});
  });
  return out;
}

bool collides(const World& world, Vec2 c, double radius) {
  Point C = pt(c);
  for (const Obstacle& o : world.obstacles) {
    double reach = o.radius + radius;
    if (CGAL::to_double(CGAL::squared_distance(C, pt(o.center))) <= reach * reach) return true;
  }
  bool hit = false;
  forEachSegment(world, [&](int, int, Vec2 a, Vec2 b) {
    if (!hit && segmentDistance2(c, a, b, nullptr) <= radius * radius) hit = true;
  });
  return hit;
}

std::optional<Clearance> nearestSolid(const World& world, Vec2 p) {
  std::optional<Clearance> best;
  for (std::size_t i = 0; i < world.obstacles.size(); ++i) {
    const Obstacle& o = world.obstacles[i];
    double dc = pointDistance(p, o.center);
    double d = dc - o.radius;
    if (!best || d < best->distance) {
      Vec2 closest = o.center;
      if (dc > 0) closest = Vec2{o.center.x + (p.x - o.center.x) * o.radius / dc, o.center.y + (p.y - o.center.y) * o.radius / dc};
      else closest = Vec2{o.center.x + o.radius, o.center.y};
      best = Clearance{SolidRef{SolidKind::kObstacle, static_cast<int>(i), 0}, d, closest};
    }
  }
  forEachSegment(world, [&](int wall, int seg, Vec2 a, Vec2 b) {
    Vec2 q;
    double d = std::sqrt(segmentDistance2(p, a, b, &q));
    if (!best || d < best->distance) best = Clearance{SolidRef{SolidKind::kWall, wall, seg}, d, q};
  });
  return best;
}

std::optional<Clearance> nearestWall(const World& world, Vec2 p) {
  std::optional<Clearance> best;
  forEachSegment(world, [&](int wall, int seg, Vec2 a, Vec2 b) {
    Vec2 q;
    double d = std::sqrt(segmentDistance2(p, a, b, &q));
    if (!best || d < best->distance) best = Clearance{SolidRef{SolidKind::kWall, wall, seg}, d, q};
  });
  return best;
}

int obstacleContaining(const World& world, Vec2 p) {
  for (std::size_t i = 0; i < world.obstacles.size(); ++i) {
    const Obstacle& o = world.obstacles[i];
    if (o.radius > 0 && pointDistance(p, o.center) < o.radius) return static_cast<int>(i);
  }
  return -1;
}

bool insideArea(const World& world, Vec2 p) {
  if (!world.has_area) return true;
  return p.x >= 0 && p.x <= world.width && p.y >= 0 && p.y <= world.height;
}

namespace {

// An obstacle in range, as (distance to its edge, index): the part of a report the selection needs.
struct Near {
  double distance;
  int index;
};
// nearer's order restricted to obstacles: distance, then index.
bool nearerObstacle(const Near& a, const Near& b) {
  return a.distance != b.distance ? a.distance < b.distance : a.index < b.index;
}

// The distance senseObstacles reports for obstacle o, and whether it is in range.
bool obstacleInRange(const Obstacle& o, Vec2 p, double range, double& d) {
  d = std::max(0.0, pointDistance(p, o.center) - o.radius);
  return !(d > range);  // the test of before (worlds are finite)
}

void keepNearest(std::vector<Near>& near, std::size_t max_count) {
  keepFirst(near, max_count, [](const Near& a, const Near& b) { return nearerObstacle(a, b); });
}

// The reports of the nearest obstacles `near` (at most max_count, sorted by nearerObstacle) and of the
// walls, nearest first.
std::vector<Sensed> reports(const World& world, const Pose& pose, double range, std::size_t max_count,
                            const std::vector<Near>& near) {
  std::vector<Sensed> out;
  out.reserve(near.size());
  const LocalFrame toLocal(pose);
  for (const Near& n : near) {
    const Obstacle& o = world.obstacles[static_cast<std::size_t>(n.index)];
    Sensed s;
    s.kind = Sensed::Kind::kObstacle;
    s.index = n.index;
    s.offset = Vec2{o.center.x - pose.position.x, o.center.y - pose.position.y};
    s.local = toLocal(s.offset);
    s.radius = o.radius;
    s.distance = n.distance;
    out.push_back(s);
  }
  forEachSegment(world, [&](int wall, int seg, Vec2 a, Vec2 b) {
    Vec2 q;
    double d = std::sqrt(segmentDistance2(pose.position, a, b, &q));
    if (d > range) return;
    Sensed s;
    s.kind = Sensed::Kind::kWall;
    s.index = wall;
    s.segment = seg;
    s.offset = Vec2{q.x - pose.position.x, q.y - pose.position.y};
    s.local = toLocal(s.offset);
    s.distance = d;
    out.push_back(s);
  });
  // The obstacles are already in nearer's order (same kind: distance, then index); walls mix in.
  if (out.size() > near.size()) sortNearest(out, max_count);
  return out;
}

}  // namespace

ObstacleIndex::ObstacleIndex(const World& world) {
  const std::size_t n = world.obstacles.size();
  if (n > static_cast<std::size_t>(std::numeric_limits<int>::max() / 4)) {
    ok_ = false;
    return;
  }
  double x1 = 0, y1 = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const Obstacle& o = world.obstacles[i];
    if (!std::isfinite(o.center.x) || !std::isfinite(o.center.y) || !std::isfinite(o.radius) ||
        std::fabs(o.center.x) > 1e12 || std::fabs(o.center.y) > 1e12) {
      ok_ = false;
      return;
    }
    if (i == 0) {
      x0_ = x1 = o.center.x;
      y0_ = y1 = o.center.y;
    }
    x0_ = std::min(x0_, o.center.x);
    y0_ = std::min(y0_, o.center.y);
    x1 = std::max(x1, o.center.x);
    y1 = std::max(y1, o.center.y);
    max_radius_ = std::max(max_radius_, o.radius);
  }
  const double w = x1 - x0_, h = y1 - y0_, extent = std::max(w, h);
  // About two centres per cell, then coarser until the grid has at most 4n + 64 cells.
  cell_ = n > 0 ? std::sqrt(std::max(w * h, extent * extent * 1e-6) * 2.0 / static_cast<double>(n)) : 1.0;
  if (!(cell_ > 0.0)) cell_ = 1.0;
  auto cells = [&](double span) { return static_cast<long long>(std::floor(span / cell_)) + 1; };
  while (cells(w) * cells(h) > static_cast<long long>(4 * n + 64)) cell_ *= 2.0;
  nx_ = static_cast<int>(cells(w));
  ny_ = static_cast<int>(cells(h));
  slack_ = 1e-9 * (1.0 + extent + std::fabs(x0_) + std::fabs(y0_));
  // Counting sort by cell; within a cell the indices stay ascending.
  const std::size_t num_cells = static_cast<std::size_t>(nx_) * static_cast<std::size_t>(ny_);
  std::vector<int> cell_of(n);
  start_.assign(num_cells + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const Obstacle& o = world.obstacles[i];
    const long long cx = std::clamp(cellCoord(o.center.x, x0_), 0LL, static_cast<long long>(nx_) - 1);
    const long long cy = std::clamp(cellCoord(o.center.y, y0_), 0LL, static_cast<long long>(ny_) - 1);
    cell_of[i] = static_cast<int>(cy * nx_ + cx);
    ++start_[static_cast<std::size_t>(cell_of[i]) + 1];
  }
  for (std::size_t c = 0; c < num_cells; ++c) start_[c + 1] += start_[c];
  items_.resize(n);
  std::vector<int> fill(start_.begin(), start_.end() - 1);
  for (std::size_t i = 0; i < n; ++i) items_[static_cast<std::size_t>(fill[static_cast<std::size_t>(cell_of[i])]++)] = static_cast<int>(i);
}

long long ObstacleIndex::cellCoord(double v, double origin) const {
  return static_cast<long long>(std::floor((v - origin) / cell_));
}

bool ObstacleIndex::usable(Vec2 p) const {
  // Far enough inside long long's range that every ring index stays an int.
  const double limit = 1e8 * cell_;
  return ok_ && std::fabs(p.x - x0_) < limit && std::fabs(p.y - y0_) < limit;
}

int ObstacleIndex::ringsToCover(Vec2 p) const {
  const long long cx = cellCoord(p.x, x0_), cy = cellCoord(p.y, y0_);
  const long long k = std::max({std::llabs(cx), std::llabs(nx_ - 1 - cx), std::llabs(cy), std::llabs(ny_ - 1 - cy)});
  return static_cast<int>(k);
}

std::vector<Sensed> senseObstacles(const World& world, const ObstacleIndex& index, const Pose& pose, double range,
                                   std::size_t max_count, SenseMemory* memory) {
  if (index.size() != world.obstacles.size() || !index.usable(pose.position)) {
    if (memory) memory->last.clear();
    return senseObstacles(world, pose, range, max_count);
  }
  const std::size_t n = world.obstacles.size();
  std::vector<Near> near;
  if (n == 0) return reports(world, pose, range, max_count, near);  // walls only
  const int rings = index.ringsToCover(pose.position);
  auto order = [](const Near& a, const Near& b) { return nearerObstacle(a, b); };
  auto beyond = [&](int k) { return index.ringDistance(k + 1) - index.maxRadius(); };  // no later ring is nearer
  int last = rings;       // the last ring to visit; set once max_count have been found
  double cut = HUGE_VAL;  // then the max_count-th distance: a farther obstacle cannot be among them
  // With a memory: last call's obstacles first, in their order. When max_count of them are in range,
  // the farthest of those bounds the max_count-th nearest at once.
  const bool remember = memory != nullptr && max_count > 0;
  bool nearly_sorted = false;
  if (remember) {
    SenseMemory& m = *memory;
    if (m.seen.size() != n) {
      m.seen.assign(n, 0);
      m.last.clear();
      m.call = 0;
    }
    if (++m.call == 0) {  // wrapped: no stamp may look current
      std::fill(m.seen.begin(), m.seen.end(), 0);
      m.call = 1;
    }
    for (int i : m.last) {
      if (i < 0 || static_cast<std::size_t>(i) >= n) continue;
      m.seen[static_cast<std::size_t>(i)] = m.call;
      double d;
      if (obstacleInRange(world.obstacles[static_cast<std::size_t>(i)], pose.position, range, d)) near.push_back(Near{d, i});
    }
    if (near.size() == max_count) {  // (a call with another max_count starts afresh)
      cut = 0.0;
      for (const Near& x : near) cut = std::max(cut, x.distance);
      for (last = 0; last < rings && !(beyond(last) > cut);) ++last;
      nearly_sorted = true;
    } else {
      near.clear();
    }
  }
  // Ring by ring outward from the robot's cell, until the rings left cannot hold an obstacle in range
  // or one nearer than the max_count-th found so far (strictly farther: ties cannot be missed).
  for (int k = 0; k <= last; ++k) {
    index.forEachInRing(pose.position, k, [&](int i) {
      if (nearly_sorted && memory->seen[static_cast<std::size_t>(i)] == memory->call) return;  // measured above
      double d;
      if (obstacleInRange(world.obstacles[static_cast<std::size_t>(i)], pose.position, range, d) && !(d > cut))
        near.push_back(Near{d, i});
    });
    if (beyond(k) > range) break;
    if (!nearly_sorted && last == rings && max_count > 0 && near.size() >= max_count) {
      // The max_count-th distance so far only falls as rings are added, so the rings beyond it now
      // stay beyond it, and so do the obstacles farther than it (ties stay: the index decides them).
      std::nth_element(near.begin(), near.begin() + static_cast<std::ptrdiff_t>(max_count - 1), near.end(), order);
      cut = near[max_count - 1].distance;
      near.erase(std::remove_if(near.begin() + static_cast<std::ptrdiff_t>(max_count), near.end(),
                                [&](const Near& n) { return n.distance > cut; }),
                 near.end());
      for (last = k; last < rings && !(beyond(last) > cut);) ++last;
    }
  }
  if (nearly_sorted) {
    // Nearly sorted (last call's order, then the few newcomers): an insertion sort is linear in the
    // displacements.
    for (std::size_t i = 1; i < near.size(); ++i) {
      const Near x = near[i];
      std::size_t j = i;
      for (; j > 0 && order(x, near[j - 1]); --j) near[j] = near[j - 1];
      near[j] = x;
    }
    if (near.size() > max_count) near.resize(max_count);
  } else {
    keepNearest(near, max_count);
  }
  if (remember) {
    memory->last.clear();
    for (const Near& x : near) memory->last.push_back(x.index);
  }
  return reports(world, pose, range, max_count, near);
}

bool collides(const World& world, const ObstacleIndex& index, Vec2 c, double radius) {
  if (index.size() != world.obstacles.size() || !index.usable(c)) return collides(world, c, radius);
  Point C = pt(c);
  bool hit = false;
  const double reach_max = index.maxRadius() + radius;
  const int rings = index.ringsToCover(c);
  for (int k = 0; k <= rings && !hit && !(index.ringDistance(k) > reach_max); ++k)
    index.forEachInRing(c, k, [&](int i) {
      const Obstacle& o = world.obstacles[static_cast<std::size_t>(i)];
      double reach = o.radius + radius;
      if (!hit && CGAL::to_double(CGAL::squared_distance(C, pt(o.center))) <= reach * reach) hit = true;
    });
  if (hit) return true;
  forEachSegment(world, [&](int, int, Vec2 a, Vec2 b) {
    if (!hit && segmentDistance2(c, a, b, nullptr) <= radius * radius) hit = true;
  });
  return hit;
}

std::vector<Sensed> senseObstacles(const World& world, const Pose& pose, double range, std::size_t max_count) {
  // The obstacles in range as (distance, index) first: only the nearest max_count of them can be among
  // the nearest max_count solids, and only those become reports (a field holds hundreds of
  // obstacles, the robot gets 128).
  std::vector<Near> near;
  near.reserve(world.obstacles.size());
  for (std::size_t i = 0; i < world.obstacles.size(); ++i) {
    double d;
    if (obstacleInRange(world.obstacles[i], pose.position, range, d)) near.push_back(Near{d, static_cast<int>(i)});
  }
  keepNearest(near, max_count);
  return reports(world, pose, range, max_count, near);
}

std::vector<Sensed> senseObjects(const World& world, const Pose& pose, double range, std::uint32_t mask, double t,
                                 std::size_t max_count) {
  std::vector<Sensed> out;
  const LocalFrame toLocal(pose);
  auto consider = [&](Sensed::Kind kind, int index, Vec2 c, double r, std::uint32_t bits) {
    if (mask != ~0u && (bits & mask) == 0) return;
    double d = std::max(0.0, pointDistance(pose.position, c) - r);
    if (d > range) return;
    Sensed s;
    s.kind = kind;
    s.index = index;
    s.offset = Vec2{c.x - pose.position.x, c.y - pose.position.y};
    s.local = toLocal(s.offset);
    s.radius = r;
    s.distance = d;
    s.class_bits = bits;
    out.push_back(s);
  };
  for (std::size_t i = 0; i < world.objects.size(); ++i)
    consider(Sensed::Kind::kObject, static_cast<int>(i), world.objects[i].center, world.objects[i].radius,
             world.objects[i].class_bits);
  for (std::size_t i = 0; i < world.moving.size(); ++i)
    consider(Sensed::Kind::kMoving, static_cast<int>(i), positionAt(world.moving[i], t), world.moving[i].radius,
             world.moving[i].class_bits);
  sortNearest(out, max_count);
  return out;
}

std::optional<RayHit> castRay(const World& world, Vec2 origin, double angle, double max_range) {
  std::optional<RayHit> best;
  const double dx = std::cos(angle), dy = std::sin(angle);
  auto offer = [&](SolidRef ref, double d) {
    if (d < 0 || d > max_range) return;
    if (!best || d < best->distance) best = RayHit{ref, d, Vec2{origin.x + d * dx, origin.y + d * dy}};
  };
  // Discs: |o + s·u - c|² = r², smallest s >= 0 (s = 0 when the origin is inside).
  for (std::size_t i = 0; i < world.obstacles.size(); ++i) {
    const Obstacle& o = world.obstacles[i];
    double fx = origin.x - o.center.x, fy = origin.y - o.center.y;
    double b = fx * dx + fy * dy;
    double c = fx * fx + fy * fy - o.radius * o.radius;
    if (c <= 0) {
      offer(SolidRef{SolidKind::kObstacle, static_cast<int>(i), 0}, 0.0);
      continue;
    }
    double disc = b * b - c;
    if (disc < 0) continue;
    double s = -b - std::sqrt(disc);
    if (s >= 0) offer(SolidRef{SolidKind::kObstacle, static_cast<int>(i), 0}, s);
  }
  Ray ray(pt(origin), Direction(dx, dy));
  forEachSegment(world, [&](int wall, int seg, Vec2 a, Vec2 b) {
    SolidRef ref{SolidKind::kWall, wall, seg};
    if (a == b) {
      if (ray.has_on(pt(a))) offer(ref, pointDistance(origin, a));
      return;
    }
    Segment s(pt(a), pt(b));
    if (!CGAL::do_intersect(ray, s)) return;
    auto x = CGAL::intersection(ray, s);
    if (!x) return;
    if (const Point* p = boost::get<Point>(&*x)) {
      offer(ref, pointDistance(origin, vec(*p)));
    } else if (const Segment* q = boost::get<Segment>(&*x)) {  // collinear overlap: nearer end
      offer(ref, std::min(pointDistance(origin, vec(q->source())), pointDistance(origin, vec(q->target()))));
    }
  });
  return best;
}

double defaultCoverageCell(double width, double height) {
  return std::max(std::sqrt(width * height / 4.0e6), 0.02);
}

double obstacleCoverage(const World& world, double cell) {
  double w = world.areaWidth(), h = world.areaHeight();
  if (!(cell > 0)) cell = defaultCoverageCell(w, h);
  detail::CoverageGrid grid(w, h, cell);
  for (const Obstacle& o : world.obstacles) grid.add(o.center.x, o.center.y, o.radius, true);
  return grid.fraction();
}

}  // namespace mforge::sim
