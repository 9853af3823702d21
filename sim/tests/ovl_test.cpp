// The .ovl reader on the 77 MissionLab demo overlays (with counts from an independent scan),
// malformed input with exact file:line:col, the MOVING extension and the writer's round trip.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "mforge/sim/world.hpp"
#include "mutation.hpp"

namespace mforge::sim {
namespace {

namespace fs = std::filesystem;

fs::path demosDir() { return fs::path(MFORGE_SHARED_DIR) / "missionlab" / "demos"; }

std::vector<fs::path> allOverlays() {
  std::vector<fs::path> out;
  if (!fs::is_directory(demosDir())) return out;
  for (const auto& e : fs::recursive_directory_iterator(demosDir()))
    if (e.is_regular_file() && e.path().extension() == ".ovl") out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Oracle: lines whose first word (before any `--`) is `keyword`, case-insensitively. Independent
// of the reader: no tokenizer, no grammar.
int countLines(const std::string& text, const std::string& keyword) {
  std::istringstream in(text);
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    if (auto c = line.find("--"); c != std::string::npos) line.resize(c);
    std::istringstream words(line);
    std::string first;
    if (!(words >> first)) continue;
    std::string up;
    for (char ch : first) up += static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
    if (up == keyword) ++n;
  }
  return n;
}

Error readError(const std::string& text) {
  auto w = readOvl(text, "t.ovl");
  EXPECT_FALSE(w.ok()) << text;
  if (w.ok()) return Error{};
  return w.error();
}

TEST(OvlCorpus, All77OverlaysLoad) {
  auto files = allOverlays();
  if (files.empty()) GTEST_SKIP() << "no MissionLab demos under " << demosDir();
  EXPECT_EQ(files.size(), 77u);
  for (const auto& f : files) {
    std::vector<Error> warnings;
    auto w = readOvlFile(f.string(), &warnings);
    ASSERT_TRUE(w.ok()) << w.error().str();
    std::string text = slurp(f);
    EXPECT_EQ(static_cast<int>(w->obstacles.size()), countLines(text, "OBSTACLE")) << f;
    EXPECT_EQ(static_cast<int>(w->walls.size()), countLines(text, "WALL")) << f;
    int objects = countLines(text, "OBJECT");
    EXPECT_GE(static_cast<int>(w->objects.size()), objects) << f;
    EXPECT_EQ(static_cast<int>(w->places.size()),
              countLines(text, "PP") + countLines(text, "BP") + countLines(text, "SP") + countLines(text, "ATK"))
        << f;
  }
}

TEST(OvlCorpus, RoundTripEveryOverlay) {
  auto files = allOverlays();
  if (files.empty()) GTEST_SKIP() << "no MissionLab demos";
  for (const auto& f : files) {
    auto a = readOvlFile(f.string());
    ASSERT_TRUE(a.ok()) << a.error().str();
    std::string text = writeOvl(*a);
    auto b = readOvl(text, "rt.ovl");
    ASSERT_TRUE(b.ok()) << f << ": " << b.error().str();
    EXPECT_TRUE(withoutSourceLocations(*a) == withoutSourceLocations(*b)) << f;
    EXPECT_EQ(writeOvl(*b), text) << f;  // the writer is a fixed point
  }
}

TEST(OvlCorpus, SampleLm) {
  fs::path p = demosDir() / "mars_demos" / "sample_lm.ovl";
  if (!fs::exists(p)) GTEST_SKIP();
  auto w = readOvlFile(p.string());
  ASSERT_TRUE(w.ok()) << w.error().str();
  EXPECT_TRUE(w->has_area);
  EXPECT_EQ(w->width, 70);
  EXPECT_EQ(w->height, 50);
  ASSERT_EQ(w->obstacles.size(), 4u);
  EXPECT_EQ(w->obstacles[0].center, (Vec2{35, 23}));
  EXPECT_EQ(w->obstacles[0].radius, 1);
  EXPECT_EQ(w->obstacles[0].where.line, 11);
  EXPECT_EQ(w->obstacles[0].where.col, 1);
  ASSERT_NE(w->startPlace(), nullptr);
  EXPECT_EQ(w->startPosition(), (Vec2{10, 10}));
  EXPECT_EQ(w->places.size(), 3u);
}

TEST(OvlCorpus, HospitalObjectsAndClasses) {
  fs::path p = demosDir() / "usability_demos-2000" / "hospital.ovl";
  if (!fs::exists(p)) GTEST_SKIP();
  auto w = readOvlFile(p.string());
  ASSERT_TRUE(w.ok()) << w.error().str();
  EXPECT_EQ(w->width, 800);
  EXPECT_EQ(w->startPosition(), (Vec2{107.0, 448.5}));
  // OBJECT 107.0 448.5 8 Fixed blue: diameter 8, blue = bit 10.
  ASSERT_FALSE(w->objects.empty());
  EXPECT_EQ(w->objects[0].radius, 4.0);
  EXPECT_EQ(w->objects[0].class_bits, 1u << 10);
  EXPECT_EQ(w->objects[0].mobility, Mobility::kFixed);
  EXPECT_EQ(w->load_map, "FSH_Hospital.mapinfo");
}

TEST(OvlCorpus, ContinuedPointLists) {
  fs::path p = demosDir() / "mlab-2.0_demos" / "democ.ovl";
  if (!fs::exists(p)) GTEST_SKIP();
  auto w = readOvlFile(p.string());
  ASSERT_TRUE(w.ok()) << w.error().str();
  // AA Alpha-1 480 70 + 7 continuation lines; OBJ Recon 30 900 + 7 lines (an objective polygon).
  auto aa = std::find_if(w->regions.begin(), w->regions.end(), [](const Region& r) { return r.name == "Alpha-1"; });
  ASSERT_NE(aa, w->regions.end());
  EXPECT_EQ(aa->kind, RegionKind::kAssembly);
  EXPECT_EQ(aa->points.size(), 8u);
  EXPECT_EQ(aa->points[7], (Vec2{490, 45}));
  auto obj = std::find_if(w->regions.begin(), w->regions.end(), [](const Region& r) { return r.name == "Recon"; });
  ASSERT_NE(obj, w->regions.end());
  EXPECT_EQ(obj->kind, RegionKind::kObjective);
  EXPECT_EQ(obj->points.size(), 8u);
}

TEST(OvlRead, KeywordsAreCaseInsensitiveAndCommentsIgnored) {
  auto w = readOvl("mission-area 10 20 -- comment\nObstacle 1 2 3\nobstacle 4,5,6\n\"x\"--\n", "t.ovl");
  ASSERT_FALSE(w.ok());  // a quoted word is not a keyword
  auto v = readOvl("mission-area 10 20 -- comment\nObstacle 1 2 3\nobstacle 4,5,6\n-- OBSTACLE 9 9 9\n", "t.ovl");
  ASSERT_TRUE(v.ok()) << v.error().str();
  EXPECT_EQ(v->obstacles.size(), 2u);
  EXPECT_EQ(v->obstacles[1].radius, 6);
}

TEST(OvlRead, WallContinuesUntilBlankLine) {
  auto w = readOvl("WALL \"w\" 0 0 1 0\n  1 1\n-- a comment does not end it\n 2 1\n\nOBSTACLE 5 5 1\n", "t.ovl");
  ASSERT_TRUE(w.ok()) << w.error().str();
  ASSERT_EQ(w->walls.size(), 1u);
  EXPECT_EQ(w->walls[0].name, "w");
  EXPECT_EQ(w->walls[0].points.size(), 4u);
  EXPECT_EQ(w->obstacles.size(), 1u);
}

TEST(OvlRead, ObjForms) {
  auto w = readOvl("Obj \"tank\" 1 2 0.5\nOBJECT 3 4 2 Movable orange\n", "t.ovl");
  ASSERT_TRUE(w.ok()) << w.error().str();
  ASSERT_EQ(w->objects.size(), 2u);
  EXPECT_TRUE(w->objects[0].obj_form);
  EXPECT_EQ(w->objects[0].radius, 0.5);
  EXPECT_EQ(w->objects[0].class_bits, 0u);
  EXPECT_EQ(w->objects[1].radius, 1.0);
  EXPECT_EQ(w->objects[1].class_bits, 1u);
  EXPECT_TRUE(w->obstacles.empty());  // objects are not obstacles
}

TEST(OvlRead, AxisWidthAndBom) {
  auto w = readOvl("\xEF\xBB\xBF" "Axis a* 80 300 900 300 150\n\nAXIS b 1 2 5\n", "t.ovl");
  ASSERT_TRUE(w.ok()) << w.error().str();
  ASSERT_EQ(w->regions.size(), 2u);
  EXPECT_EQ(w->regions[0].points.size(), 2u);
  EXPECT_EQ(w->regions[0].width, 150);
  EXPECT_EQ(w->regions[1].points.size(), 1u);
  EXPECT_EQ(w->regions[1].width, 5);
  auto again = readOvl(writeOvl(*w), "rt.ovl");
  ASSERT_TRUE(again.ok()) << again.error().str();
  EXPECT_TRUE(withoutSourceLocations(*w) == withoutSourceLocations(*again));
}

TEST(OvlRead, HeightmapWarns) {
  std::vector<Error> warnings;
  auto w = readOvl("MISSION-AREA 5 5\n  HEIGHTMAP a.hm 1 2 3 4\n", "t.ovl", &warnings);
  ASSERT_TRUE(w.ok());
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_EQ(warnings[0].where.line, 2);
  EXPECT_EQ(warnings[0].where.col, 3);
}

TEST(OvlRead, MalformedInputHasExactLocation) {
  struct Case {
    const char* text;
    int line, col;
    const char* needle;
  } cases[] = {
      {"OBSTACLE 1 2\n", 1, 13, "radius"},
      {"\nOBSTACLE 1 x 3\n", 2, 12, "got 'x'"},
      {"OBSTACLE 1 2 -3\n", 1, 14, "negative"},
      {"OBSTACLE 1 2 3 4\n", 1, 16, "unexpected '4'"},
      {"MISSION-AREA 0 10\n", 1, 14, "positive"},
      {"  FROB 1 2\n", 1, 3, "unknown overlay keyword 'FROB'"},
      {"PP \"open 1 2\n", 1, 4, "unterminated"},
      {"WALL 0 0 1 1\n 2\n\n", 2, 2, "odd number"},
      {"12 13\n", 1, 1, "without an item"},
      {"OBJECT 1 2 3 Flying red\n", 1, 14, "Fixed, Movable or Container"},
      {"OBJECT 1 2 3 Fixed\n", 1, 19, "color"},
      {"HALLWAY h CENTERLINE 0 0 1 1 WIDE 2 EXTENTS 0 0 1 1\n", 1, 30, "WIDTH"},
      {"MISSION-AREA 1e10 5\n", 1, 14, "out of range"},
      {"OBSTACLE nan 1 1\n", 1, 10, "got 'nan'"},
      {"CONTROL MEASURE\n", 1, 9, "CONTROL MEASURES:"},
      {"Obj \"a\" 1 2\n", 1, 1, "OBJ needs"},
      {"MOVING \"m\" 1 red 2 ZIGZAG 0 0\n", 1, 20, "LOOP, BOUNCE or STOP"},
      {"MOVING \"m\" 1 mauve 2 LOOP 0 0\n", 1, 14, "color"},
      {"SOUND \"s\" 1 2\n", 1, 14, "sound level"},
      {"SOUND \"s\" 1 2 -4\n", 1, 15, "negative"},
      {"SOUND \"s\" 1 2 4 1.5\n", 1, 17, "[0, 1]"},
      {"SOUND \"s\" 1 2 4 0.5 9\n", 1, 21, "unexpected '9'"},
      {"MISSION-AREA 5 5\nOBSTACLE 1 1 1\0 2\n", 2, 15, "NUL"},
  };
  for (const auto& c : cases) {
    std::string text(c.text);
    if (std::string(c.needle) == "NUL") text = std::string("MISSION-AREA 5 5\nOBSTACLE 1 1 1\0 2\n", 35);
    Error e = readError(text);
    EXPECT_EQ(e.where.file, "t.ovl") << c.text;
    EXPECT_EQ(e.where.line, c.line) << c.text << " -> " << e.str();
    EXPECT_EQ(e.where.col, c.col) << c.text << " -> " << e.str();
    EXPECT_NE(e.message.find(c.needle), std::string::npos) << c.text << " -> " << e.str();
    EXPECT_EQ(e.str().rfind("t.ovl:", 0), 0u);
  }
}

TEST(OvlRead, GarbageNeverCrashes) {
  // A cheap deterministic fuzz: byte soup built from overlay fragments.
  const char* parts[] = {"WALL ", "OBSTACLE ", "1 ", "-2.5 ", "\"n\" ", "\n", "\n\n", "--c", "OBJ ", "AA ", "x ",
                         "HALLWAY ", "CENTERLINE ", "\"", ",", "MOVING ", "LOOP ", "red ", "1e400 "};
  std::uint64_t s = 7;
  for (int iter = 0; iter < 3000; ++iter) {
    std::string text;
    for (int k = 0; k < 30; ++k) {
      s = s * 6364136223846793005ULL + 1442695040888963407ULL;
      text += parts[(s >> 33) % std::size(parts)];
    }
    auto w = readOvl(text, "fuzz.ovl");
    if (!w.ok()) {
      EXPECT_GE(w.error().where.line, 1);
      EXPECT_GE(w.error().where.col, 1);
    }
  }
}

TEST(OvlRead, MutatedCorpusNeverCrashes) {
  // Byte flips, deletions and truncations of real overlays: the reader returns a value or an error
  // with a location, never crashes (run under ASan/UBSan with -DMFORGE_SANITIZE=ON).
  auto files = allOverlays();
  if (files.empty()) GTEST_SKIP() << "no MissionLab demos";
  const char alphabet[] = "0123456789.-\" \n\t,*OBJECTWALLxyz";
  mforge::testing::Mutator mutate(12345);
  int errors = 0;
  for (std::size_t f = 0; f < files.size(); f += 3) {
    const std::string text = slurp(files[f]);
    for (int iter = 0; iter < 40; ++iter) {
      const std::string m = mutate(text, 4, alphabet);
      auto w = readOvl(m, "mut.ovl");
      if (!w.ok()) {
        ++errors;
        EXPECT_GE(w.error().where.line, 1) << w.error().str();
        EXPECT_GE(w.error().where.col, 1) << w.error().str();
      } else {
        auto again = readOvl(writeOvl(*w), "rt.ovl");
        ASSERT_TRUE(again.ok()) << again.error().str();
        EXPECT_TRUE(withoutSourceLocations(*w) == withoutSourceLocations(*again));
      }
    }
  }
  EXPECT_GT(errors, 0);
}

TEST(OvlMoving, ParseAndKinematics) {
  auto w = readOvl("MISSION-AREA 20 20\nMOVING \"intruder\" 1 red 2 BOUNCE 0 0 10 0\n  10 10\n\n", "t.ovl");
  ASSERT_TRUE(w.ok()) << w.error().str();
  ASSERT_EQ(w->moving.size(), 1u);
  const MovingObject& m = w->moving[0];
  EXPECT_EQ(m.radius, 0.5);
  EXPECT_EQ(m.class_bits, 1u << 1);
  EXPECT_EQ(m.waypoints.size(), 3u);
  EXPECT_EQ(positionAt(m, 0), (Vec2{0, 0}));
  EXPECT_EQ(positionAt(m, 2.5), (Vec2{5, 0}));
  EXPECT_EQ(positionAt(m, 7.5), (Vec2{10, 5}));
  EXPECT_EQ(positionAt(m, 12.5), (Vec2{10, 5}));  // s = 25 > 20: bounced back to 15 m along
  EXPECT_EQ(positionAt(m, 17.5), (Vec2{5, 0}));   // s = 35: 5 m along
  MovingObject loop = m;
  loop.mode = PathMode::kLoop;  // legs 10 + 10 + sqrt(200)
  double total = 20 + std::sqrt(200.0);
  Vec2 corner = positionAt(loop, 10);  // s = 20: at the third waypoint
  EXPECT_NEAR(corner.x, 10, 1e-9);
  EXPECT_NEAR(corner.y, 10, 1e-9);
  Vec2 start = positionAt(loop, total / 2.0);  // speed 2: s = total
  EXPECT_NEAR(start.x, 0, 1e-9);
  EXPECT_NEAR(start.y, 0, 1e-9);
  MovingObject stop = m;
  stop.mode = PathMode::kStop;
  EXPECT_EQ(positionAt(stop, 100), (Vec2{10, 10}));

  std::string text = writeOvl(*w);
  auto again = readOvl(text, "rt.ovl");
  ASSERT_TRUE(again.ok()) << again.error().str();
  EXPECT_TRUE(withoutSourceLocations(*w) == withoutSourceLocations(*again));
}

TEST(OvlSound, ParseDefaultsAndRoundTrip) {
  auto w = readOvl("MISSION-AREA 20 20\nSOUND \"radio\" 3 4 50\nSOUND \"cough\" 5 5 200 0.25\n", "t.ovl");
  ASSERT_TRUE(w.ok()) << w.error().str();
  ASSERT_EQ(w->sounds.size(), 2u);
  EXPECT_EQ(w->sounds[0].name, "radio");
  EXPECT_EQ(w->sounds[0].position, (Vec2{3, 4}));
  EXPECT_EQ(w->sounds[0].level, 50.0);
  EXPECT_EQ(w->sounds[0].probability, 1.0);  // default: always sounding
  EXPECT_EQ(w->sounds[1].probability, 0.25);
  EXPECT_EQ(w->sounds[1].where.line, 3);
  std::string text = writeOvl(*w);
  auto again = readOvl(text, "rt.ovl");
  ASSERT_TRUE(again.ok()) << again.error().str();
  EXPECT_TRUE(withoutSourceLocations(*w) == withoutSourceLocations(*again));
}

TEST(OvlClasses, ColorAndNameTables) {
  EXPECT_EQ(colorClassBit("orange"), 0);
  EXPECT_EQ(colorClassBit("DARKSEAGREEN"), 5);
  EXPECT_EQ(colorClassBit("blue"), 10);
  EXPECT_EQ(colorClassBit("mauve"), -1);
  EXPECT_EQ(classNameBit("Enemy_Robots"), 1);
  EXPECT_EQ(classNameBit("mines"), 0);
  EXPECT_EQ(classNameBit("StartPlace"), 6);
  EXPECT_EQ(classNameBit("Friendly_Robots"), 10);
}

}  // namespace
}  // namespace mforge::sim
