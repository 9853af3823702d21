// What a robot learned, written by the runtime itself in mforge's file formats, so that learning done
// on the robot outlives the program: the QLEARN tables as a Q-table file (docs/formats/qtable.md, read
// by `mforge run --qtable` and `mforge runtime emit --qtable`) and the CBR case library as a case
// library in JSON (docs/formats/cases.md, read by `--cases` and every `casebase` verb). No JSON
// library: the emitted program has no dependencies. Numbers are std::to_chars' shortest form, which
// reads back to the same double, so save and load are exact.
#pragma once

#include <cstdint>
#include <cstdio>
#include <string>

#include "mforge/runtime/executor.hpp"

namespace mforge::runtime {

// Every QLEARN table of `ex` with its learning rate and exploration probability, as `mforge run
// --qtable` rewrites the file after a run: call ex.endRun() first, so that alpha and epsilon are the
// next run's. `trained_runs(i)` counts the runs that had trained learner i's table before this one
// (null: none), so the file's `runs` is that + 1. `mission` and `robot` name them; `gamma` is the
// discount the run used. False when a value is not finite (nothing sensible to save) or the stream
// reports an error.
bool writeQTableFile(std::FILE* out, const Executor& ex, const char* mission, const char* robot, double gamma,
                     std::int64_t (*trained_runs)(int learner));

// The CBR controller's case library (ex.cbr().library()), as `mforge run --cases-out` writes it: the
// runtime's view of each case, named by cbrCaseName, with its uses (and the activation it came with).
// False when the robot has no CBR controller, a value is not finite or the stream reports an error.
bool writeCaseLibraryFile(std::FILE* out, const Executor& ex);

// The name a saved library gives case k of ex.cbr().library(): for the cases the program's library
// holds, their name (Program::cbr_case_names; DEFAULT*<id> when none was given); for the cases the
// controller created, LEARNED*<id>, as `casebase train` names the cases it creates.
std::string cbrCaseName(const Executor& ex, std::size_t k);

}  // namespace mforge::runtime
