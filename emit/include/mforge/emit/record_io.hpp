// `mforge run --record-io DIR`: writes, per robot, DIR/<robot>/sensors.txt and DIR/<robot>/commands.txt,
// the line-protocol streams (docs/formats/line-protocol.md) that robot's emitted program would have
// read and written. `DIR/<robot>` is the robot's name with characters other than letters, digits,
// '_', '-' and '.' replaced by '_' (a second robot of the same name gets a "_2" suffix).
// The files are streamed to temporaries and renamed into place by finish().
#pragma once

#include <cstdio>
#include <string>
#include <vector>

#include "mforge/sim/run.hpp"
#include "mforge/support/error.hpp"

namespace mforge::emit {

class LineIoRecorder : public sim::RunIoRecorder {
 public:
  explicit LineIoRecorder(std::string dir) : dir_(std::move(dir)) {}
  ~LineIoRecorder() override;
  LineIoRecorder(const LineIoRecorder&) = delete;
  LineIoRecorder& operator=(const LineIoRecorder&) = delete;

  void robot(int index, const std::string& name, const runtime::ExecutorConfig& config) override;
  void cycle(int index, const runtime::SensorFrame& frame, const runtime::Command& command, bool completed) override;

  // Closes the streams and moves them into place; returns the written paths, or the first I/O error.
  Expected<std::vector<std::string>> finish();

 private:
  struct Stream {
    std::string path, tmp;
    std::FILE* file = nullptr;
  };
  struct RobotStreams {
    Stream sensors, commands;
  };
  bool open(Stream& s, const std::string& path);
  void write(Stream& s, std::size_t len);
  void fail(std::string message);

  std::string dir_;
  std::vector<RobotStreams> robots_;
  std::vector<std::string> used_dirs_;
  std::vector<char> buf_;
  bool failed_ = false;
  Error error_;
};

}  // namespace mforge::emit
