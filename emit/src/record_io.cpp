// `mforge run --record-io` (record_io.hpp): the line-protocol streams of every robot.
#include "mforge/emit/record_io.hpp"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <system_error>
#include <unistd.h>

#include <fmt/format.h>

#include "mforge/emit/emit.hpp"
#include "mforge/runtime/line_protocol.hpp"

namespace mforge::emit {

namespace lp = mforge::runtime::lp;

LineIoRecorder::~LineIoRecorder() {
  for (RobotStreams& r : robots_)
    for (Stream* s : {&r.sensors, &r.commands})
      if (s->file) {
        std::fclose(s->file);
        std::remove(s->tmp.c_str());
      }
}

void LineIoRecorder::fail(std::string message) {
  if (failed_) return;
  failed_ = true;
  error_ = Error{ErrorCode::kIo, std::move(message), {}};
}

bool LineIoRecorder::open(Stream& s, const std::string& path) {
  s.path = path;
  s.tmp = fmt::format("{}.tmp.{}", path, static_cast<long>(::getpid()));
  s.file = std::fopen(s.tmp.c_str(), "wb");
  if (!s.file) fail(fmt::format("cannot write '{}': {}", s.tmp, std::strerror(errno)));
  return s.file != nullptr;
}

void LineIoRecorder::write(Stream& s, std::size_t len) {
  if (!s.file) return;
  buf_[len] = '\n';
  if (std::fwrite(buf_.data(), 1, len + 1, s.file) != len + 1) fail(fmt::format("cannot write '{}'", s.tmp));
}

void LineIoRecorder::robot(int index, const std::string& name, const runtime::ExecutorConfig& config) {
  if (buf_.empty()) buf_.resize(lp::kMaxLine + 2);
  if (static_cast<int>(robots_.size()) <= index) robots_.resize(static_cast<std::size_t>(index) + 1);
  std::string sub = robotDirName(name);
  for (int n = 2; std::find(used_dirs_.begin(), used_dirs_.end(), sub) != used_dirs_.end(); ++n)
    sub = fmt::format("{}_{}", robotDirName(name), n);
  used_dirs_.push_back(sub);
  std::filesystem::path d = std::filesystem::path(dir_) / sub;
  std::error_code ec;
  std::filesystem::create_directories(d, ec);
  if (ec) return fail(fmt::format("cannot create directory '{}': {}", d.string(), ec.message()));
  RobotStreams& r = robots_[static_cast<std::size_t>(index)];
  if (!open(r.sensors, (d / "sensors.txt").string()) || !open(r.commands, (d / "commands.txt").string())) return;
  std::size_t cap = buf_.size() - 1;
  write(r.sensors, lp::formatHeader(buf_.data(), cap));
  std::string comment = fmt::format("# robot '{}' (mforge run --record-io)", name);
  for (char& c : comment)
    if (c == '\n' || c == '\r') c = ' ';
  std::copy(comment.begin(), comment.end(), buf_.begin());
  write(r.sensors, comment.size());
  write(r.sensors, lp::formatConfig(config, buf_.data(), cap));
  write(r.commands, lp::formatHeader(buf_.data(), cap));
}

void LineIoRecorder::cycle(int index, const runtime::SensorFrame& frame, const runtime::Command& command,
                           bool completed) {
  if (index < 0 || index >= static_cast<int>(robots_.size())) return;
  RobotStreams& r = robots_[static_cast<std::size_t>(index)];
  std::size_t cap = buf_.size() - 1;
  write(r.sensors, lp::formatFrame(frame, buf_.data(), cap));
  write(r.commands, lp::formatCommand(command, completed, buf_.data(), cap));
}

Expected<std::vector<std::string>> LineIoRecorder::finish() {
  std::vector<std::string> written;
  for (RobotStreams& r : robots_) {
    for (Stream* s : {&r.sensors, &r.commands}) {
      if (!s->file) continue;
      bool ok = std::fflush(s->file) == 0;
      ok = std::fclose(s->file) == 0 && ok;
      s->file = nullptr;
      if (!ok) fail(fmt::format("cannot write '{}'", s->tmp));
      if (failed_ || std::rename(s->tmp.c_str(), s->path.c_str()) != 0) {
        fail(fmt::format("cannot write '{}': {}", s->path, std::strerror(errno)));
        std::remove(s->tmp.c_str());
        continue;
      }
      written.push_back(s->path);
    }
  }
  if (failed_) return error_;
  return written;
}

}  // namespace mforge::emit
