// Streaming reader of the run log (docs/formats/runlog.md, "Reading a log"): schema "mforge-runlog",
// version 1, JSON Lines as RunLogWriter writes them.
//
// The reader holds one fixed-size buffer (default 1 MiB) and a simdjson on-demand parser sized to it,
// and hands out one record at a time, so a log of any size is read in constant memory: the longest
// line it accepts is the buffer size (minus simdjson's padding). open() reads and validates the header
// (schema and version); next() fills a caller-owned RunLogStep, reusing its strings and vectors, so a
// loop that passes the same object allocates nothing once the capacities have grown. The footer is
// kept when it is reached. Malformed input is an Error at `file:line:col` (the column is where the
// JSON parser stopped, or the start of the offending value); unknown keys are skipped.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "mforge/sim/run_log.hpp"
#include "mforge/support/error.hpp"

namespace mforge::sim {

// The footer record: the same numbers as RunSummary / `mforge run --json`.
struct RunLogFooter {
  bool completed = false;          // outcome "completed" (else "max_steps")
  std::int64_t steps = 0;
  double sim_time = 0.0;
  double distance = 0.0;
  std::int64_t collisions = 0;
  int states_visited = 0;
  int states_total = 0;
  struct RobotRec {
    std::string name;
    bool completed = false;
    std::string final_state;
    std::int64_t steps = 0;
    double distance = 0.0;
    std::int64_t collisions = 0;
    int states_visited = 0;
    int states_total = 0;
  };
  std::vector<RobotRec> robots;
};

// Which step fields the reader extracts. kQLearning (for `rltrain q`) reads "step", "t", "robot" and
// "q" and only checks that the other keys version 1 always writes are present, skipping their values
// unread (they are still well-formed JSON: simdjson checks the line's structure); the RunLogStep's
// other members keep the values of the last step that set them.
enum class RunLogFields { kAll, kQLearning };

struct RunLogReaderOptions {
  // Bytes of the read buffer; also bounds the longest line. At least 4 KiB.
  std::size_t buffer_bytes = std::size_t{1} << 20;
  // A log that ends without a footer (a run that was killed) is an error unless this is false.
  bool require_footer = true;
  RunLogFields fields = RunLogFields::kAll;
  // A step line in exactly RunLogWriter's shape (its key order, no blanks, strings without escapes) is
  // read by a direct scan of its bytes instead of simdjson, to the same values (with kQLearning it
  // fills the other fields too); any other line takes the general path. False sends every line to the
  // general path (the tests compare both).
  bool writer_shape_fast_path = true;
};

class RunLogReader {
 public:
  // Opens `path` and reads its header. Errors: kIo when the file cannot be opened or read, kBadInput
  // (with file:line:col) when the first line is not a valid version-1 header, kUsage for bad options.
  static Expected<RunLogReader> open(const std::string& path, const RunLogReaderOptions& options = {});

  RunLogReader(RunLogReader&&) noexcept;
  RunLogReader& operator=(RunLogReader&&) noexcept;
  ~RunLogReader();

  const RunLogHeader& header() const;

  // Reads the next step record into `step`: true when one was read, false at the end of the log
  // (after the footer, which footer() then returns). Once it has returned false or an error, it keeps
  // returning the same.
  Expected<bool> next(RunLogStep& step);

  // The footer, once next() has returned false (empty for a log without one when !require_footer).
  const std::optional<RunLogFooter>& footer() const;

  // 1-based line number of the last record read.
  std::int64_t line() const;
  // Bytes consumed so far.
  std::uint64_t bytesRead() const;
  // Step records read so far by the writer-shape scan (RunLogReaderOptions::writer_shape_fast_path).
  std::int64_t writerShapeSteps() const;

 private:
  struct Impl;
  explicit RunLogReader(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// Callback form: calls on_header once, on_step for every step (the reference is reused between calls:
// copy what you keep) and on_footer when the log has one. A callback returning an Error stops the
// read and is returned as is.
struct RunLogVisitor {
  std::function<Expected<void>(const RunLogHeader&)> on_header;
  std::function<Expected<void>(const RunLogStep&)> on_step;
  std::function<Expected<void>(const RunLogFooter&)> on_footer;
};
Expected<void> readRunLog(const std::string& path, const RunLogVisitor& visitor,
                          const RunLogReaderOptions& options = {});

}  // namespace mforge::sim
