// A minimal reader of MissionLab overlays (`.ovl`, MISSIONLAB.md §9), enough for the verifier's goal
// checks: MISSION-AREA, ORIGIN, OBSTACLE circles, WALL and BOUNDARY polylines (whose point lists may
// continue over the following lines), with keywords matched without regard to case and `--`
// comments. Every other item (PP, OBJECT, Obj, AA, ROOM, DOOR, ...) is skipped. Malformed numbers in
// the items read are errors with file:line:col.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "mforge/support/error.hpp"

namespace mforge::verify {

struct WorldPoint {
  double x = 0.0;
  double y = 0.0;
};

struct Obstacle {
  double x = 0.0, y = 0.0, r = 0.0;
  SourceLocation where;
};

struct Polyline {
  std::string name;
  std::vector<WorldPoint> points;
  SourceLocation where;
};

struct World {
  std::string path;
  bool has_area = false;
  double width = 0.0, height = 0.0;  // MISSION-AREA W H: the area is [0, W] x [0, H]
  WorldPoint origin;                  // ORIGIN x y (recorded; not applied to coordinates)
  std::vector<Obstacle> obstacles;
  std::vector<Polyline> walls;
  std::vector<Polyline> boundaries;   // drawn lines, not obstacles
};

Expected<World> readOvl(std::string_view text, const std::string& path);
Expected<World> readOvlFile(const std::string& path);

// Geometry queries (CGAL, one translation unit). All coordinates are mission coordinates.
bool insideArea(const World& world, double x, double y);          // true when the world has no area
int obstacleContaining(const World& world, double x, double y);   // index, or -1
// Smallest distance from (x, y) to any wall segment; `wall` receives the wall's index (-1: none).
double distanceToWalls(const World& world, double x, double y, int* wall);

}  // namespace mforge::verify
