// Independent work items on a few threads, with results that do not depend on how many.
//
// The experiments and tuners run hundreds of simulations that share nothing but read-only inputs
// (a compiled mission, a world, a case library). `parallelMap` runs them on up to `jobs` threads and
// returns the results in item order, so the output is byte-identical for every thread count: each
// item computes from its own inputs (its own seed) and writes only its own slot. Nothing here is a
// pool: threads are started per call, which costs tens of microseconds against runs of milliseconds.
#pragma once

#include <cstddef>
#include <functional>
#include <optional>
#include <utility>
#include <vector>

#include "mforge/support/error.hpp"

namespace mforge::support {

// The largest thread count honoured (more is clipped to it).
inline constexpr unsigned kMaxJobs = 256;

// The thread count `jobs` stands for: 0 means the hardware threads this process may use (its CPU
// affinity on Linux, as `nproc` counts; at least 1); anything else is taken as given, clipped to
// kMaxJobs.
unsigned resolveJobs(unsigned jobs);

// Calls body(i) once for each i in [0, n) on up to resolveJobs(jobs) threads (with one thread, or
// n <= 1, on the calling thread, in order). Items are handed out in increasing order. body returns
// false to stop: items not yet handed out are skipped, while every item below it has been handed out
// and finishes. If a body throws, that counts as a stop, and after all threads have joined the
// exception of the lowest item that threw is rethrown.
void parallelFor(std::size_t n, unsigned jobs, const std::function<bool(std::size_t)>& body);

// fn(i) -> Expected<T> for each i in [0, n), results in item order. On errors, the error of the
// lowest failing item (the same one whatever the thread count: every item below a failure runs).
template <typename T, typename Fn>
Expected<std::vector<T>> parallelMap(std::size_t n, unsigned jobs, Fn&& fn) {
  std::vector<std::optional<T>> slots(n);
  std::vector<std::optional<Error>> errors(n);
  parallelFor(n, jobs, [&](std::size_t i) {
    Expected<T> r = fn(i);
    if (!r) {
      errors[i] = r.error();
      return false;
    }
    slots[i] = std::move(r.value());
    return true;
  });
  for (std::size_t i = 0; i < n; ++i)
    if (errors[i]) return *errors[i];
  std::vector<T> out;
  out.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (!slots[i]) return Error{ErrorCode::kInternal, "parallelMap: item skipped without an error", {}};
    out.push_back(std::move(*slots[i]));
  }
  return out;
}

}  // namespace mforge::support
