// runlog_bench: streams a large run log with sim::RunLogReader and reports records/s and peak RSS
// (docs/benchmarks/runlog.md).
//
//   runlog_bench [--size-mb 1024] [--path /tmp/mforge_runlog_bench.jsonl] [--reuse] [--keep]
//
// Generates a log of about --size-mb MiB with sim::RunLogWriter (two robots, a root FSA and a
// sub-FSA, occasional transitions and events, no obstacles: the shape `mforge run --log` writes),
// unless --reuse finds one already there; then reads it once, start to end, touching every record.
// The reading phase runs alone after /proc/self/clear_refs resets the peak-RSS mark, so VmHWM is the
// reader's peak; run with --reuse under `/usr/bin/time -v` for the whole process's.
#include <chrono>
#include <ctime>
#include <cstdio>
#include <fstream>
#include <random>
#include <string>

#include <CLI/CLI.hpp>

#include "mforge/sim/run.hpp"
#include "mforge/sim/run_log.hpp"
#include "mforge/sim/run_log_reader.hpp"

namespace {

using namespace mforge::sim;

long procStatusKb(const std::string& key) {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(key + ":", 0) == 0) return std::stol(line.substr(key.size() + 1));
  }
  return -1;
}

RunLogHeader header() {
  RunLogHeader h;
  h.mission = "bench/mission.cdl";
  h.world = "bench/world.ovl";
  h.dt = 0.1;
  h.max_steps = 1'000'000'000;
  h.sensor_range = 10;
  for (int i = 0; i < 2; ++i) {
    RunLogHeader::RobotInfo r;
    r.name = "robot" + std::to_string(i + 1);
    r.start = Vec2{1.0 + i, 1.0};
    r.max_vel = 0.5;
    r.fsas = {"FSA", "Search"};
    r.states_total = 6;
    h.robots.push_back(r);
  }
  return h;
}

// Returns bytes written.
std::uint64_t generate(const std::string& path, std::uint64_t target_bytes, std::uint64_t& records) {
  std::ofstream out(path, std::ios::binary);
  RunLogWriter w(out);
  w.header(header());
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(0.0, 20.0);
  const char* states[] = {"Start", "GoToDoor", "Search", "Report", "Done"};
  const char* tasks[] = {"GoTo", "MoveToward", "Wander", "Stop", "Halt"};
  RunLogStep s;
  std::int64_t step = 0;
  records = 1;
  while (static_cast<std::uint64_t>(out.tellp()) < target_bytes) {
    for (int r = 0; r < 2; ++r) {
      s.step = step;
      s.t = static_cast<double>(step) * 0.1;
      s.robot = r;
      s.x = u(rng);
      s.y = u(rng);
      s.heading_deg = u(rng) * 18;
      s.goal = Vec2{u(rng), u(rng)};
      const auto k = static_cast<std::size_t>(rng() % 5);
      s.fsas = {{"FSA", states[k], tasks[k]}, {"Search", "Look", "Wander"}};
      s.transitions.clear();
      if (rng() % 20 == 0) s.transitions.push_back(std::string("FSA:Start->") + states[k]);
      s.vx = u(rng) / 40;
      s.vy = 0;
      s.collisions = step / 1000;
      s.in_collision = rng() % 50 == 0;
      s.events.clear();
      if (rng() % 100 == 0) s.events.push_back({"pick_up", 3, 0});
      s.num_obstacles = static_cast<int>(rng() % 10);
      s.num_objects = static_cast<int>(rng() % 3);
      s.carrying = rng() % 4 == 0 ? 3 : -1;
      w.step(s);
      ++records;
    }
    ++step;
  }
  RunSummary sum;
  sum.steps = step;
  w.footer(sum);
  ++records;
  out.flush();
  return static_cast<std::uint64_t>(out.tellp());
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"runlog_bench: stream a large run log with sim::RunLogReader"};
  double size_mb = 1024;
  std::string path = "/tmp/mforge_runlog_bench.jsonl";
  bool reuse = false, keep = false;
  app.add_option("--size-mb", size_mb, "Size of the generated log in MiB")->capture_default_str();
  app.add_option("--path", path, "Where to write the log")->capture_default_str();
  app.add_flag("--reuse", reuse, "Read an existing log at --path instead of generating one");
  app.add_flag("--keep", keep, "Keep the log afterwards");
  CLI11_PARSE(app, argc, argv);
  using Clock = std::chrono::steady_clock;

  if (!reuse || !std::ifstream(path).good()) {
    std::uint64_t records = 0;
    const auto t0 = Clock::now();
    const std::uint64_t bytes = generate(path, static_cast<std::uint64_t>(size_mb * 1024 * 1024), records);
    const double dt = std::chrono::duration<double>(Clock::now() - t0).count();
    std::printf("generated %s: %llu bytes, %llu records in %.2f s (writer: %.0f records/s)\n", path.c_str(),
                static_cast<unsigned long long>(bytes), static_cast<unsigned long long>(records), dt,
                static_cast<double>(records) / dt);
  }

  { std::ofstream("/proc/self/clear_refs") << "5"; }
  const long rss_before = procStatusKb("VmHWM");
  const auto t0 = Clock::now();
  const std::clock_t c0 = std::clock();
  auto reader = RunLogReader::open(path);
  if (!reader) {
    std::fprintf(stderr, "%s\n", reader.error().str().c_str());
    return 3;
  }
  RunLogStep s;
  std::uint64_t steps = 0;
  double checksum = 0;  // keeps the reads observable
  for (;;) {
    auto more = reader->next(s);
    if (!more) {
      std::fprintf(stderr, "%s\n", more.error().str().c_str());
      return 3;
    }
    if (!*more) break;
    ++steps;
    checksum += s.x + static_cast<double>(s.fsas.size() + s.fsas[0].state.size());
  }
  const double dt = std::chrono::duration<double>(Clock::now() - t0).count();
  const double cpu = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
  const long rss_after = procStatusKb("VmHWM");
  const double records = static_cast<double>(steps + 2);
  std::printf("read %s: %llu records (%llu steps), %llu bytes in %.3f s\n", path.c_str(),
              static_cast<unsigned long long>(steps + 2), static_cast<unsigned long long>(steps),
              static_cast<unsigned long long>(reader->bytesRead()), dt);
  std::printf("  wall %.3f s: %.3g records/s, %.0f MiB/s\n", dt, records / dt,
              static_cast<double>(reader->bytesRead()) / dt / (1024.0 * 1024.0));
  std::printf("  cpu  %.3f s: %.3g records/s per core, %.0f MiB/s\n", cpu, records / cpu,
              static_cast<double>(reader->bytesRead()) / cpu / (1024.0 * 1024.0));
  std::printf("  peak RSS (VmHWM) while reading: %ld kB (%ld kB at the start of the read, growth %ld kB)\n",
              rss_after, rss_before, rss_after - rss_before);
  std::printf("  checksum %.6g\n", checksum);
  if (!keep) std::remove(path.c_str());
  return 0;
}
