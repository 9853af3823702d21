// casebase_bench: throughput of `mforge casebase train`'s loop (docs/benchmarks/casebase.md).
//
//   casebase_bench [--records 1000000] [--density 0.15] [--sensor-range 10] [--path FILE] [--reuse] [--keep]
//                  [--passes read,features,train] [--memory-records N] [--regions 4] [--log-features]
//
// Writes a run log with sim::RunLogWriter in the shape `mforge run --log L --log-obstacles` writes: one
// robot crossing a generated 100 x 100 m field (sim::generateField) back and forth at 0.1 m per cycle
// toward the far side, with the obstacles within --sensor-range delivered egocentric, nearest first;
// --sensor-range 0 writes no obstacles. Then it streams the log three times and reports CPU and wall
// time per pass and records per CPU second (the per-core rate):
//   read      RunLogReader::next only, touching each record (the reader's own cost);
//   features  read + the runtime's feature extraction (runtime::CbrSituation::update);
//   train     CaseTrainer::trainLog: read + features + matching + learning (what casebase train runs).
// --memory-records N adds two passes over the first N records decoded into memory beforehand, which
// split the train pass's cost from the reader's:
//   mem-feat  the runtime's feature extraction alone;
//   mem-train CaseTrainer::record alone (features + matching + learning, no parsing).
// --log-features writes the log as `mforge run --log L --log-features` does instead: each record
// carries the CBR features of the same perceived obstacles (computed while writing) and not the
// obstacles; the features and train passes then use the logged features (no memory passes).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "bench_field.hpp"
#include "throughput.hpp"
#include "mforge/casebase/train.hpp"
#include "mforge/runtime/cbr.hpp"
#include "mforge/sim/field.hpp"
#include "mforge/sim/run.hpp"
#include "mforge/sim/run_log.hpp"
#include "mforge/sim/run_log_reader.hpp"

namespace {

using namespace mforge;

struct Options {
  long records = 1'000'000;
  double density = 0.15;
  double sensor_range = 10.0;
  std::string path = "/tmp/mforge_casebase_bench.jsonl";
  bool reuse = false;
  bool keep = false;
  long memory_records = 0;
  std::string passes = "read,features,train";
  int regions = 4;  // angular regions of the features (casebase train --regions)
  bool log_features = false;
};

runtime::CbrConfig cbrConfig(const Options& o) {
  runtime::CbrConfig c;
  c.features.num_regions = o.regions;
  return c;
}

casebase::TrainOptions trainOptions(const Options& o) {
  casebase::TrainOptions t;
  t.cbr = cbrConfig(o);
  return t;
}

int generate(const Options& o) {
  auto world = sim::generateField(bench::benchFieldOptions(o.density, 11));
  if (!world) {
    std::fprintf(stderr, "%s\n", world.error().str().c_str());
    return 3;
  }
  std::ofstream out(o.path, std::ios::binary);
  sim::RunLogWriter w(out, !o.log_features);
  sim::RunLogFeatureConfig features;
  features.regions = o.regions;
  if (o.log_features) w.logFeatures(features);
  runtime::Obstacle perceived[runtime::kMaxObstacles];
  sim::RunLogHeader h;
  h.mission = "bench/missions/goto_cbr.cdl";
  h.world = "field.ovl";
  h.max_steps = o.records;
  h.sensor_range = o.sensor_range;
  sim::RunLogHeader::RobotInfo r;
  r.name = "fieldRobot";
  r.start = sim::Vec2{5.0, 50.0};
  r.max_vel = 0.5;
  r.fsas = {"FSA"};
  r.states_total = 3;
  h.robots.push_back(r);
  h.features = w.features();
  w.header(h);
  sim::RunLogStep s;
  s.fsas = {{"FSA", "Go", "GoTo_CBR"}};
  std::vector<std::pair<double, std::pair<sim::Vec2, double>>> seen;
  for (long i = 0; i < o.records; ++i) {
    long leg = i / 900, k = i % 900;  // 900 cycles of 0.1 m per crossing
    bool east = leg % 2 == 0;
    double x = east ? 5.0 + 0.1 * k : 95.0 - 0.1 * k, y = 50.0 + 8.0 * std::sin(0.01 * static_cast<double>(i));
    double heading = east ? 0.0 : 180.0;
    s.step = i;
    s.t = static_cast<double>(i);
    s.x = x;
    s.y = y;
    s.heading_deg = heading;
    s.goal = sim::Vec2{east ? 95.0 : 5.0, 50.0};
    s.vx = 0.1;
    s.vy = 0.0;
    seen.clear();
    double c = std::cos(heading * M_PI / 180.0), sn = std::sin(heading * M_PI / 180.0);
    for (const sim::Obstacle& ob : world->obstacles) {
      double dx = ob.center.x - x, dy = ob.center.y - y;
      double d = std::sqrt(dx * dx + dy * dy);
      if (d > ob.radius + o.sensor_range) continue;
      seen.push_back({d, {sim::Vec2{dx * c + dy * sn, -dx * sn + dy * c}, ob.radius}});
    }
    std::sort(seen.begin(), seen.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    s.obstacles.clear();
    for (std::size_t j = 0; j < seen.size() && j < 128; ++j) s.obstacles.push_back(seen[j].second);
    s.num_obstacles = static_cast<int>(s.obstacles.size());
    if (o.log_features) {  // what runMission logs: the features of the perceived obstacles, exact
      for (int j = 0; j < s.num_obstacles; ++j) {
        const auto& [centre, radius] = s.obstacles[static_cast<std::size_t>(j)];
        perceived[j] = runtime::Obstacle{runtime::Vec2(centre.x, centre.y), radius};
      }
      sim::logStepFeatures(features, perceived, s.num_obstacles, s);
      s.obstacles.clear();
    }
    w.step(s);
  }
  sim::RunSummary sum;
  sum.steps = o.records;
  sum.robots.push_back(sim::RobotResult{});
  sum.robots.back().name = "fieldRobot";
  w.footer(sum);
  return 0;
}

using bench::PassTimer;
using bench::reportThroughput;
using bench::forEachStep;

// Passes read and features: the reader's loop, with or without the runtime's feature extraction.
int readPass(const Options& o, bool features) {
  PassTimer t;
  auto reader = sim::RunLogReader::open(o.path);
  if (!reader) {
    std::fprintf(stderr, "%s\n", reader.error().str().c_str());
    return 3;
  }
  runtime::CbrSituation situation;
  situation.configure(cbrConfig(o));
  runtime::Obstacle obstacles[runtime::kMaxObstacles];
  sim::RunLogStep step;
  long records = 0, seen = 0;
  double sink = 0.0;
  bool ok = forEachStep(*reader, step, [&](const sim::RunLogStep& st) {
    ++records;
    seen += static_cast<long>(st.obstacles.size());
    sink += st.x + static_cast<double>(st.obstacles.size());
    if (!features || !st.goal) return true;
    runtime::Vec2 pos(st.x, st.y);
    const runtime::Vec2 goal_ego = runtime::worldToEgo(runtime::Vec2(st.goal->x, st.goal->y), pos, st.heading_deg);
    if (st.has_features) {  // a --log-features log: what the trainer uses
      situation.update(pos, goal_ego, st.density.data(), st.distance.data());
      sink += situation.traversability()[0];
      return true;
    }
    int n = static_cast<int>(std::min<std::size_t>(st.obstacles.size(), runtime::kMaxObstacles));
    for (int i = 0; i < n; ++i) {
      obstacles[i].center = runtime::Vec2(st.obstacles[static_cast<std::size_t>(i)].first.x,
                                          st.obstacles[static_cast<std::size_t>(i)].first.y);
      obstacles[i].radius = st.obstacles[static_cast<std::size_t>(i)].second;
    }
    situation.update(pos, goal_ego, obstacles, n, 1000.0);
    sink += situation.traversability()[0];
    return true;
  });
  if (!ok) return 3;
  reportThroughput(features ? "features" : "read", records, t);
  if (!features) std::printf("          -> %.2f obstacles per record\n", records ? static_cast<double>(seen) / records : 0.0);
  if (sink == 42.0) std::printf(" ");  // keeps the loop's work observable
  return 0;
}

int trainPass(const Options& o) {
  PassTimer t;
  casebase::CaseTrainer trainer(trainOptions(o), casebase::CaseLibrary{});
  if (auto r = trainer.trainLog(o.path); !r) {
    std::fprintf(stderr, "%s\n", r.error().str().c_str());
    return 3;
  }
  reportThroughput("train", static_cast<long>(trainer.stats().records), t);
  std::printf("          -> %zu cases, %lld episodes, %lld created, %lld forgotten\n", trainer.cases().size(),
              static_cast<long long>(trainer.stats().episodes), static_cast<long long>(trainer.stats().created),
              static_cast<long long>(trainer.stats().forgotten));
  return 0;
}

// Pass "memory": the first --memory-records records decoded into memory, then the runtime's feature
// extraction alone and the trainer's record loop alone over them, without the reader (the split of
// the train pass into its parts).
struct MemRecord {
  int robot = 0;
  runtime::Vec2 position, goal;
  double heading = 0.0;
  std::size_t first = 0, count = 0;  // into the flat obstacle array
  bool has_goal = false;
};

int memoryPass(const Options& o) {
  auto reader = sim::RunLogReader::open(o.path);
  if (!reader) {
    std::fprintf(stderr, "%s\n", reader.error().str().c_str());
    return 3;
  }
  std::vector<MemRecord> recs;
  std::vector<runtime::Obstacle> obs;
  sim::RunLogStep step;
  bool ok = forEachStep(*reader, step, [&](const sim::RunLogStep& st) {
    if (static_cast<long>(recs.size()) >= o.memory_records) return false;
    MemRecord r;
    r.robot = st.robot;
    r.position = runtime::Vec2(st.x, st.y);
    r.heading = st.heading_deg;
    r.has_goal = st.goal.has_value();
    if (st.goal) r.goal = runtime::Vec2(st.goal->x, st.goal->y);
    r.first = obs.size();
    r.count = std::min<std::size_t>(st.obstacles.size(), runtime::kMaxObstacles);
    for (std::size_t i = 0; i < r.count; ++i) {
      runtime::Obstacle ob;
      ob.center = runtime::Vec2(st.obstacles[i].first.x, st.obstacles[i].first.y);
      ob.radius = st.obstacles[i].second;
      obs.push_back(ob);
    }
    recs.push_back(r);
    return true;
  });
  if (!ok) return 3;
  const long n = static_cast<long>(recs.size());
  double sink = 0.0;
  {
    PassTimer t;
    runtime::CbrSituation situation;
    situation.configure(cbrConfig(o));
    for (const MemRecord& r : recs) {
      if (!r.has_goal) continue;
      situation.update(r.position, runtime::worldToEgo(r.goal, r.position, r.heading), obs.data() + r.first,
                       static_cast<int>(r.count), 1000.0);
      sink += situation.traversability()[0];
    }
    reportThroughput("mem-feat", n, t);
  }
  {
    PassTimer t;
    casebase::CaseTrainer trainer(trainOptions(o), casebase::CaseLibrary{});
    trainer.beginRun(static_cast<int>(reader->header().robots.size()));
    for (const MemRecord& r : recs) {
      if (!r.has_goal) trainer.noGoal(r.robot);
      else trainer.record(r.robot, r.position, r.heading, r.goal, obs.data() + r.first, static_cast<int>(r.count));
    }
    trainer.endRun();
    reportThroughput("mem-train", n, t);
    sink += static_cast<double>(trainer.cases().size());
  }
  if (sink == 42.0) std::printf(" ");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  CLI::App app{"casebase_bench: records/s of the case-library training loop"};
  app.add_option("--records", o.records, "Step records to generate")->capture_default_str();
  app.add_option("--density", o.density, "Field density")->capture_default_str();
  app.add_option("--sensor-range", o.sensor_range, "Obstacles within this range are logged (0: none)")->capture_default_str();
  app.add_option("--path", o.path, "Log file")->capture_default_str();
  app.add_flag("--reuse", o.reuse, "Read an existing log instead of generating one");
  app.add_flag("--keep", o.keep, "Keep the log afterwards");
  app.add_option("--regions", o.regions, "Angular regions of the features (1 to 16)")->capture_default_str()
      ->check(CLI::Range(1, runtime::kCbrMaxRegions));
  app.add_option("--passes", o.passes, "Passes to run, comma-separated: read, features, train")->capture_default_str();
  app.add_option("--memory-records", o.memory_records,
                 "Also time features and training alone on this many records decoded into memory (0: skip)")
      ->capture_default_str();
  app.add_flag("--log-features", o.log_features,
               "Write the log with the CBR features instead of the obstacles (mforge run --log-features)");
  CLI11_PARSE(app, argc, argv);
  if (!o.reuse || !std::ifstream(o.path)) {
    PassTimer t;
    if (int rc = generate(o)) return rc;
    std::printf("generated %s (%ld records) in %.1f s\n", o.path.c_str(), o.records, t.wallS());
  }
  std::ifstream in(o.path, std::ios::binary | std::ios::ate);
  std::printf("log %s: %lld bytes\n", o.path.c_str(), static_cast<long long>(in.tellg()));
  auto wanted = [&](const char* pass) { return ("," + o.passes + ",").find(std::string(",") + pass + ",") != std::string::npos; };
  int rc = 0;
  if (!rc && wanted("read")) rc = readPass(o, false);
  if (!rc && wanted("features")) rc = readPass(o, true);
  if (!rc && wanted("train")) rc = trainPass(o);
  if (!rc && o.memory_records > 0 && !o.log_features) rc = memoryPass(o);
  if (!o.keep) std::remove(o.path.c_str());
  return rc;
}
