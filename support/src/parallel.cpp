#include "mforge/support/parallel.hpp"

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <thread>

#if defined(__linux__)
#include <sched.h>
#endif

namespace mforge::support {

namespace {
// The hardware threads this process may run on: its CPU affinity on Linux (what `nproc` reports, so a
// process pinned to 2 of 64 cores starts 2 threads), else std::thread::hardware_concurrency.
unsigned availableThreads() {
#if defined(__linux__)
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) == 0) {
    const int n = CPU_COUNT(&set);
    if (n > 0) return static_cast<unsigned>(n);
  }
#endif
  return std::max(1u, std::thread::hardware_concurrency());
}
}  // namespace

unsigned resolveJobs(unsigned jobs) {
  if (jobs == 0) jobs = availableThreads();
  return std::min(jobs, kMaxJobs);
}

void parallelFor(std::size_t n, unsigned jobs, const std::function<bool(std::size_t)>& body) {
  const std::size_t threads = std::min<std::size_t>(resolveJobs(jobs), n);
  if (threads <= 1) {
    for (std::size_t i = 0; i < n; ++i)
      if (!body(i)) return;
    return;
  }
  std::atomic<std::size_t> next{0};
  std::atomic<bool> stop{false};
  std::mutex failure_mutex;
  std::size_t failed_item = n;
  std::exception_ptr failure;
  auto worker = [&] {
    for (;;) {
      if (stop.load(std::memory_order_acquire)) return;
      const std::size_t i = next.fetch_add(1, std::memory_order_relaxed);
      if (i >= n) return;
      try {
        if (!body(i)) stop.store(true, std::memory_order_release);
      } catch (...) {
        std::lock_guard<std::mutex> lock(failure_mutex);
        if (i < failed_item) {
          failed_item = i;
          failure = std::current_exception();
        }
        stop.store(true, std::memory_order_release);
      }
    }
  };
  std::vector<std::thread> pool;
  pool.reserve(threads - 1);
  for (std::size_t t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
}

}  // namespace mforge::support
