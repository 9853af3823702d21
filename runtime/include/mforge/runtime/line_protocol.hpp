// The runtime's line protocol (docs/formats/line-protocol.md, version 1): one text line per control
// cycle between a robot (or the simulator) and the mission program. Sensor records go in
// (SensorFrame), command records come out (Command + completed()). The simulator's --record-io and
// the emitted program's main share this one implementation, so what the simulator's executor saw is
// exactly what the emitted program parses.
//
// Numbers are written in the shortest of %.15g / %.16g / %.17g that reads back to the same double
// (glibc's printf and strtod are correctly rounded, so this is lossless and the same on every
// platform); NaN is written "nan" and infinities "inf" / "-inf". Reading uses strtod in the C locale
// (the runtime never calls setlocale). Formatting and parsing never allocate.
#pragma once

#include <cstddef>
#include <cstdint>

#include "mforge/runtime/executor.hpp"
#include "mforge/runtime/robot_io.hpp"

namespace mforge::runtime::lp {

constexpr int kVersion = 1;
// The first line of every stream, in both directions.
constexpr const char* kHeaderLine = "mforge-line-protocol 1";
// The longest line the protocol allows, newline excluded. A full frame (128 obstacles, 64 objects)
// needs about 17 KB.
constexpr std::size_t kMaxLine = 65536;

// What a line holds, decided by its first token.
enum class LineKind : std::uint8_t {
  kBlank,    // empty, only spaces, or a comment (first non-space character '#')
  kHeader,   // "mforge-line-protocol <version>"
  kConfig,   // "config seed=<u64> max_sensor_age=<s>": the executor configuration (before the first frame)
  kFrame,    // "S ...": one SensorFrame
  kCommand,  // "C ...": one Command
  kUnknown,  // anything else
};

// Where and why a line was rejected. `col` is 1-based (the first character of the offending token);
// `message` is a string literal.
struct ParseError {
  int col = 0;
  const char* message = "";
};

LineKind classify(const char* line, std::size_t len);

// Each formatter writes one line (without the newline) into buf[0, cap) and NUL-terminates it. It
// returns the line's length, or 0 when cap is too small (kMaxLine + 1 is always enough).
std::size_t formatHeader(char* buf, std::size_t cap);
std::size_t formatConfig(const ExecutorConfig& config, char* buf, std::size_t cap);
// Counts outside [0, capacity] are clamped (a valid frame never has them).
std::size_t formatFrame(const SensorFrame& frame, char* buf, std::size_t cap);
std::size_t formatCommand(const Command& command, bool completed, char* buf, std::size_t cap);

// Each parser reads one line (len bytes, newline excluded, no NUL needed) and returns false with
// `error` filled when the line is not a valid record of its kind. On success every field of the
// output is set (sections absent from a frame leave has_* false and the counts 0), except that
// parseConfig changes only the keys the line gives.
bool parseHeader(const char* line, std::size_t len, int& version, ParseError& error);
bool parseConfig(const char* line, std::size_t len, ExecutorConfig& config, ParseError& error);
bool parseFrame(const char* line, std::size_t len, SensorFrame& frame, ParseError& error);
bool parseCommand(const char* line, std::size_t len, Command& command, bool& completed, ParseError& error);

// The protocol's names of safe-stop reasons and events ("bad_clock", "pick_up", ...): one token each.
const char* reasonToken(SafeStopReason reason);
const char* eventToken(EventKind kind);

}  // namespace mforge::runtime::lp
