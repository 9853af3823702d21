// The line protocol (runtime/include/mforge/runtime/line_protocol.hpp, docs/formats/line-protocol.md):
// format -> parse -> format is a fixed point, numbers round-trip bit for bit, and bad lines are
// rejected with the column of the offending token.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <memory>
#include <random>
#include <string>

#include "mforge/runtime/line_protocol.hpp"
#include "mutation.hpp"

namespace rt = mforge::runtime;
namespace lp = mforge::runtime::lp;

namespace {

std::string formatFrame(const rt::SensorFrame& f) {
  std::string buf(lp::kMaxLine + 1, '\0');
  std::size_t n = lp::formatFrame(f, buf.data(), buf.size());
  EXPECT_GT(n, 0u);
  buf.resize(n);
  return buf;
}

std::string formatCommand(const rt::Command& c, bool completed) {
  std::string buf(lp::kMaxLine + 1, '\0');
  std::size_t n = lp::formatCommand(c, completed, buf.data(), buf.size());
  EXPECT_GT(n, 0u);
  buf.resize(n);
  return buf;
}

std::uint64_t bits(double v) {
  std::uint64_t b;
  std::memcpy(&b, &v, sizeof b);
  return b;
}

// A double drawn from every corner of the format: any bit pattern that is finite, and plain values.
double anyDouble(std::mt19937_64& rng) {
  switch (rng() % 4) {
    case 0: {
      double v;
      do {
        std::uint64_t b = rng();
        std::memcpy(&v, &b, sizeof v);
      } while (!std::isfinite(v));
      return v;
    }
    case 1: return std::uniform_real_distribution<double>(-50.0, 50.0)(rng);
    case 2: return static_cast<double>(static_cast<int>(rng() % 2001) - 1000) / 10.0;
    default: return (rng() % 2) ? 0.0 : -0.0;
  }
}

rt::Command randomCommand(std::mt19937_64& rng) {
  rt::Command c;
  c.velocity = rt::Vec2(anyDouble(rng), anyDouble(rng));
  c.safe_stop = rng() % 3 == 0;
  c.reason = c.safe_stop ? static_cast<rt::SafeStopReason>(rng() % 10) : rt::SafeStopReason::kNone;
  c.halted = rng() % 2 == 0;
  c.pantilt_valid = rng() % 2 == 0;
  c.pan_deg = anyDouble(rng);
  c.tilt_deg = anyDouble(rng);
  c.num_events = static_cast<int>(rng() % (rt::kMaxEvents + 1));
  for (int i = 0; i < c.num_events; ++i) {
    c.events[i].kind = static_cast<rt::EventKind>(rng() % 6);
    c.events[i].object_id = rng() % 3 == 0 ? rt::kNoId : static_cast<int>(rng() % 100);
    c.events[i].code = static_cast<int>(rng() % 10);
  }
  return c;
}

std::unique_ptr<rt::SensorFrame> randomFrame(std::mt19937_64& rng) {
  auto f = std::make_unique<rt::SensorFrame>();
  f->time = anyDouble(rng);
  f->has_pose = rng() % 5 != 0;
  if (f->has_pose) {
    f->pose_time = anyDouble(rng);
    f->pose = rt::Pose{anyDouble(rng), anyDouble(rng), anyDouble(rng)};
  }
  f->has_obstacles = rng() % 4 != 0;
  if (f->has_obstacles) {
    f->obstacles_time = anyDouble(rng);
    f->num_obstacles = static_cast<int>(rng() % (rt::kMaxObstacles + 1));
    for (int i = 0; i < f->num_obstacles; ++i)
      f->obstacles[i] = rt::Obstacle{rt::Vec2(anyDouble(rng), anyDouble(rng)), anyDouble(rng)};
  }
  f->has_objects = rng() % 4 != 0;
  if (f->has_objects) {
    f->objects_time = anyDouble(rng);
    f->num_objects = static_cast<int>(rng() % (rt::kMaxObjects + 1));
    for (int i = 0; i < f->num_objects; ++i) {
      rt::PerceivedObject& o = f->objects[i];
      o.id = rng() % 7 == 0 ? rt::kNoId : static_cast<int>(rng() % 2000000) - 1000000;
      o.class_bits = static_cast<std::uint32_t>(rng());
      o.center = rt::Vec2(anyDouble(rng), anyDouble(rng));
      o.radius = anyDouble(rng);
      o.movable = rng() % 2 == 0;
    }
  }
  f->has_sound = rng() % 3 == 0;
  if (f->has_sound) {
    f->sound_time = anyDouble(rng);
    f->sound_level = anyDouble(rng);
  }
  return f;
}

void expectSameFrame(const rt::SensorFrame& a, const rt::SensorFrame& b) {
  EXPECT_EQ(bits(a.time), bits(b.time));
  ASSERT_EQ(a.has_pose, b.has_pose);
  if (a.has_pose) {
    EXPECT_EQ(bits(a.pose_time), bits(b.pose_time));
    EXPECT_EQ(bits(a.pose.x), bits(b.pose.x));
    EXPECT_EQ(bits(a.pose.y), bits(b.pose.y));
    EXPECT_EQ(bits(a.pose.heading_deg), bits(b.pose.heading_deg));
  }
  ASSERT_EQ(a.has_obstacles, b.has_obstacles);
  ASSERT_EQ(a.num_obstacles, b.num_obstacles);
  for (int i = 0; i < a.num_obstacles; ++i) {
    EXPECT_EQ(bits(a.obstacles[i].center.x), bits(b.obstacles[i].center.x));
    EXPECT_EQ(bits(a.obstacles[i].center.y), bits(b.obstacles[i].center.y));
    EXPECT_EQ(bits(a.obstacles[i].radius), bits(b.obstacles[i].radius));
  }
  ASSERT_EQ(a.has_objects, b.has_objects);
  ASSERT_EQ(a.num_objects, b.num_objects);
  for (int i = 0; i < a.num_objects; ++i) {
    EXPECT_EQ(a.objects[i].id, b.objects[i].id);
    EXPECT_EQ(a.objects[i].class_bits, b.objects[i].class_bits);
    EXPECT_EQ(bits(a.objects[i].center.x), bits(b.objects[i].center.x));
    EXPECT_EQ(bits(a.objects[i].center.y), bits(b.objects[i].center.y));
    EXPECT_EQ(bits(a.objects[i].radius), bits(b.objects[i].radius));
    EXPECT_EQ(a.objects[i].movable, b.objects[i].movable);
  }
  ASSERT_EQ(a.has_sound, b.has_sound);
  if (a.has_sound) {
    EXPECT_EQ(bits(a.sound_time), bits(b.sound_time));
    EXPECT_EQ(bits(a.sound_level), bits(b.sound_level));
  }
}

TEST(LineProtocol, FrameRoundTripIsBitExactAndAFixedPoint) {
  std::mt19937_64 rng(20261213);
  for (int trial = 0; trial < 300; ++trial) {
    auto f = randomFrame(rng);
    std::string text = formatFrame(*f);
    ASSERT_LE(text.size(), lp::kMaxLine);
    EXPECT_EQ(lp::classify(text.data(), text.size()), lp::LineKind::kFrame);
    auto g = std::make_unique<rt::SensorFrame>();
    lp::ParseError err;
    ASSERT_TRUE(lp::parseFrame(text.data(), text.size(), *g, err)) << err.col << ": " << err.message << "\n" << text;
    expectSameFrame(*f, *g);
    EXPECT_EQ(formatFrame(*g), text);
  }
}

TEST(LineProtocol, CommandRoundTripIsAFixedPoint) {
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 300; ++trial) {
    rt::Command c = randomCommand(rng);
    bool completed = rng() % 2 == 0;
    std::string text = formatCommand(c, completed);
    rt::Command d;
    bool done = !completed;
    lp::ParseError err;
    ASSERT_TRUE(lp::parseCommand(text.data(), text.size(), d, done, err)) << err.col << ": " << err.message << "\n" << text;
    EXPECT_EQ(done, completed);
    EXPECT_EQ(bits(d.velocity.x), bits(c.velocity.x));
    EXPECT_EQ(bits(d.velocity.y), bits(c.velocity.y));
    EXPECT_EQ(d.safe_stop, c.safe_stop);
    EXPECT_EQ(d.reason, c.reason);
    EXPECT_EQ(d.halted, c.halted);
    EXPECT_EQ(d.num_events, c.num_events);
    for (int i = 0; i < c.num_events; ++i) {
      EXPECT_EQ(d.events[i].kind, c.events[i].kind);
      EXPECT_EQ(d.events[i].object_id, c.events[i].object_id);
      EXPECT_EQ(d.events[i].code, c.events[i].code);
    }
    EXPECT_EQ(formatCommand(d, done), text);
  }
}

TEST(LineProtocol, NumbersAreShortAndNonFiniteValuesHaveNames) {
  rt::Command c;
  c.velocity = rt::Vec2(0.1, -0.0);
  c.pan_deg = std::numeric_limits<double>::infinity();
  c.tilt_deg = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(formatCommand(c, false), "C 0.1 -0 - 0 0 0 inf nan 0");
  rt::Command d;
  bool done = false;
  lp::ParseError err;
  std::string text = formatCommand(c, false);
  ASSERT_TRUE(lp::parseCommand(text.data(), text.size(), d, done, err));
  EXPECT_TRUE(std::signbit(d.velocity.y));
  EXPECT_TRUE(std::isinf(d.pan_deg));
  EXPECT_TRUE(std::isnan(d.tilt_deg));
}

TEST(LineProtocol, ConfigAndHeaderRoundTrip) {
  rt::ExecutorConfig c;
  c.seed = 0xfedcba9876543210ull;
  c.max_sensor_age = 2.5;
  c.lm.strategy = rt::LmStrategy::kSqueezing;
  c.lm.max_persistence = 10;
  c.q_gamma = 0.75;
  char buf[256];
  std::size_t n = lp::formatConfig(c, buf, sizeof buf);
  EXPECT_EQ(std::string(buf, n),
            "config seed=18364758544493064720 max_sensor_age=2.5 lm_strategy=squeeze lm_max_persistence=10 q_gamma=0.75");
  rt::ExecutorConfig d;
  lp::ParseError err;
  ASSERT_TRUE(lp::parseConfig(buf, n, d, err)) << err.message;
  EXPECT_EQ(d.seed, c.seed);
  EXPECT_EQ(d.max_sensor_age, c.max_sensor_age);
  EXPECT_EQ(d.lm.strategy, c.lm.strategy);
  EXPECT_EQ(d.lm.max_persistence, c.lm.max_persistence);
  EXPECT_EQ(d.q_gamma, c.q_gamma);
  // Out-of-range learning settings are rejected at their value.
  const char* bad = "config lm_strategy=sideways";
  EXPECT_FALSE(lp::parseConfig(bad, std::strlen(bad), d, err));
  EXPECT_EQ(err.col, 20);
  const char* zero = "config lm_max_persistence=0";
  EXPECT_FALSE(lp::parseConfig(zero, std::strlen(zero), d, err));
  n = lp::formatHeader(buf, sizeof buf);
  int version = 0;
  ASSERT_TRUE(lp::parseHeader(buf, n, version, err));
  EXPECT_EQ(version, lp::kVersion);
  EXPECT_EQ(lp::formatHeader(buf, 5), 0u);  // too small: nothing written
}

// Each bad line is rejected at the column of its offending token.
TEST(LineProtocol, BadLinesAreRejectedWithTheirColumn) {
  struct Case {
    const char* line;
    int col;
  };
  const Case frames[] = {
      {"S", 2},                           // no time
      {"S x", 3},                         // not a number
      {"S 1 P 1 2 3", 12},                // heading missing
      {"S 1 O 1 129", 9},                 // too many obstacles
      {"S 1 O 1 2 0 0 1", 16},            // second obstacle missing
      {"S 1 O 1 -1", 9},                  // negative count
      {"S 0x10", 3},                      // hex floats are not part of the protocol
      {"S 1e999", 3},                     // out of range
      {"S 1 J 1 1 5 1 0 0 1 2", 21},      // movable must be 0 or 1
      {"S 1 J 1 1 5 4294967296 0 0 1 0", 13},  // class bits beyond 32 bits
      {"S 1 Q", 5},                       // unknown section
      {"S 1 O 1 0 P 1 2 3 4", 11},        // sections out of order
      {"S 1 A 1", 8},                     // sound level missing
      {"S 1 A 1 2 J 1 0", 11},            // the sound section comes last
  };
  for (const Case& c : frames) {
    auto f = std::make_unique<rt::SensorFrame>();
    lp::ParseError err;
    EXPECT_FALSE(lp::parseFrame(c.line, std::strlen(c.line), *f, err)) << c.line;
    EXPECT_EQ(err.col, c.col) << c.line << ": " << err.message;
    EXPECT_GT(std::strlen(err.message), 0u);
  }
  const Case commands[] = {
      {"C 0 0 - 0 0 0 0 0 1 halt - 0 extra", 30}, {"C 0 0 maybe 0 0 0 0 0 0", 7},
      {"C 0 0 - 2 0 0 0 0 0", 9},                {"C 0 0 - 0 0 0 0 0 1 jump - 0", 21},
  };
  for (const Case& c : commands) {
    rt::Command cmd;
    bool done = false;
    lp::ParseError err;
    EXPECT_FALSE(lp::parseCommand(c.line, std::strlen(c.line), cmd, done, err)) << c.line;
    EXPECT_EQ(err.col, c.col) << c.line << ": " << err.message;
  }
  rt::ExecutorConfig cfg;
  lp::ParseError err;
  const char* bad_key = "config seed=1 speed=3";
  EXPECT_FALSE(lp::parseConfig(bad_key, std::strlen(bad_key), cfg, err));
  EXPECT_EQ(err.col, 15);
  const char* bad_age = "config max_sensor_age=-1";
  EXPECT_FALSE(lp::parseConfig(bad_age, std::strlen(bad_age), cfg, err));
  EXPECT_EQ(err.col, 23);
  int version = 0;
  EXPECT_FALSE(lp::parseHeader("mforge-line-protocol x", 22, version, err));
  EXPECT_EQ(err.col, 22);
}

TEST(LineProtocol, ClassifiesLinesByTheirFirstToken) {
  auto kind = [](const char* s) { return lp::classify(s, std::strlen(s)); };
  EXPECT_EQ(kind(""), lp::LineKind::kBlank);
  EXPECT_EQ(kind("   # a comment"), lp::LineKind::kBlank);
  EXPECT_EQ(kind("S 1"), lp::LineKind::kFrame);
  EXPECT_EQ(kind("  C 0 0"), lp::LineKind::kCommand);
  EXPECT_EQ(kind("config seed=1"), lp::LineKind::kConfig);
  EXPECT_EQ(kind("mforge-line-protocol 1"), lp::LineKind::kHeader);
  EXPECT_EQ(kind("Sx 1"), lp::LineKind::kUnknown);
}

}  // namespace

// Mutated frames and commands (tests/mutation.hpp; MFORGE_MUTATIONS=N for more): a line is parsed or
// rejected with a column inside it (or just past its end) and a message, and a parsed line formats to
// a line that parses to the same text again.
TEST(LineProtocol, MutatedLinesAreParsedOrRejectedWithTheirColumn) {
  std::mt19937_64 rng(20261214);
  mforge::testing::Mutator mutate(20261214);
  const int count = mforge::testing::mutationCount(2000);
  int parsed = 0, rejected = 0;
  auto frame = std::make_unique<rt::SensorFrame>(), again = std::make_unique<rt::SensorFrame>();
  for (int i = 0; i < count; ++i) {
    const bool is_frame = i % 3 != 0;
    std::string text;
    if (is_frame) {
      text = formatFrame(*randomFrame(rng));
    } else {
      text = formatCommand(randomCommand(rng), rng() % 2 == 0);
    }
    const std::string m = mutate(text, 1 + i % 4, "0123456789.-+eE naif,;:=SCxyz#\t");
    lp::ParseError err;
    rt::Command command, command_again;
    bool completed = false, completed_again = false;
    const bool ok = is_frame ? lp::parseFrame(m.data(), m.size(), *frame, err)
                             : lp::parseCommand(m.data(), m.size(), command, completed, err);
    if (!ok) {
      ++rejected;
      EXPECT_GE(err.col, 1) << m;
      EXPECT_LE(err.col, static_cast<int>(m.size()) + 1) << m;
      EXPECT_NE(std::string(err.message), "") << m;
      continue;
    }
    ++parsed;
    const std::string once = is_frame ? formatFrame(*frame) : formatCommand(command, completed);
    const bool ok_again = is_frame ? lp::parseFrame(once.data(), once.size(), *again, err)
                                   : lp::parseCommand(once.data(), once.size(), command_again, completed_again, err);
    ASSERT_TRUE(ok_again) << err.col << ": " << err.message << "\n" << once;
    EXPECT_EQ(is_frame ? formatFrame(*again) : formatCommand(command_again, completed_again), once);
  }
  EXPECT_GT(rejected, count / 4);
  EXPECT_GT(parsed, 0);  // a digit for a digit keeps a line valid
}
