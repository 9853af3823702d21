#include "mforge/support/parallel.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <thread>


namespace mforge::support {
namespace {

// A deterministic, uneven amount of work per item, so that threads finish items out of order.
std::uint64_t work(std::size_t i) {
  std::uint64_t x = i * 0x9E3779B97F4A7C15ull + 1;
  const int rounds = 200 + static_cast<int>((i * 7919) % 5000);
  for (int r = 0; r < rounds; ++r) x = x * 6364136223846793005ull + 1442695040888963407ull;
  return x;
}

TEST(Parallel, ResolveJobsTakesTheMachineForZeroAndClipsLargeCounts) {
  EXPECT_GE(resolveJobs(0), 1u);
  EXPECT_EQ(resolveJobs(3), 3u);
  EXPECT_EQ(resolveJobs(100000), kMaxJobs);
}

TEST(Parallel, EveryItemRunsExactlyOnceForAnyThreadCount) {
  for (unsigned jobs : {1u, 2u, 3u, 8u}) {
    for (std::size_t n : {std::size_t{0}, std::size_t{1}, std::size_t{2}, std::size_t{7}, std::size_t{1000}}) {
      std::vector<std::atomic<int>> hits(n);
      parallelFor(n, jobs, [&](std::size_t i) {
        hits[i].fetch_add(1);
        return true;
      });
      for (std::size_t i = 0; i < n; ++i) EXPECT_EQ(hits[i].load(), 1) << "jobs " << jobs << " n " << n << " item " << i;
    }
  }
}

TEST(Parallel, MapResultsAreInItemOrderAndTheSameForEveryThreadCount) {
  auto run = [](unsigned jobs) {
    auto r = parallelMap<std::uint64_t>(500, jobs, [](std::size_t i) -> Expected<std::uint64_t> { return work(i); });
    EXPECT_TRUE(r.ok());
    return r.ok() ? r.value() : std::vector<std::uint64_t>{};
  };
  const std::vector<std::uint64_t> one = run(1);
  ASSERT_EQ(one.size(), 500u);
  for (std::size_t i = 0; i < one.size(); ++i) EXPECT_EQ(one[i], work(i));
  EXPECT_EQ(run(2), one);
  EXPECT_EQ(run(5), one);
}

TEST(Parallel, MapReportsTheLowestFailingItemWhateverTheThreadCount) {
  // Items 137, 211 and 400 fail; with any thread count the error is item 137's.
  for (unsigned jobs : {1u, 2u, 4u}) {
    std::atomic<int> ran_after{0};
    auto r = parallelMap<int>(600, jobs, [&](std::size_t i) -> Expected<int> {
      work(i);
      if (i == 137 || i == 211 || i == 400) return Error{ErrorCode::kBadInput, "item " + std::to_string(i), {}};
      if (i > 400) ran_after.fetch_add(1);
      return static_cast<int>(i);
    });
    ASSERT_FALSE(r.ok()) << "jobs " << jobs;
    EXPECT_EQ(r.error().message, "item 137") << "jobs " << jobs;
    // Items are not handed out after a failure: far fewer than the 199 items past the last failure ran.
    EXPECT_LT(ran_after.load(), 199) << "jobs " << jobs;
  }
}

TEST(Parallel, TheLowestThrowingItemsExceptionIsRethrownAfterEveryThreadStopped) {
  for (unsigned jobs : {1u, 2u, 4u}) {
    std::atomic<int> running{0};
    try {
      parallelFor(300, jobs, [&](std::size_t i) {
        running.fetch_add(1);
        work(i);
        running.fetch_sub(1);
        if (i == 50 || i == 90) throw std::runtime_error("item " + std::to_string(i));
        return true;
      });
      ADD_FAILURE() << "no exception with jobs " << jobs;
    } catch (const std::runtime_error& e) {
      EXPECT_STREQ(e.what(), "item 50") << "jobs " << jobs;
    }
    EXPECT_EQ(running.load(), 0);  // every thread had finished its item
  }
}

TEST(Parallel, ABodyReturningFalseStopsTheHandingOut) {
  std::atomic<int> count{0};
  parallelFor(1000, 1, [&](std::size_t i) {
    count.fetch_add(1);
    return i < 9;
  });
  EXPECT_EQ(count.load(), 10);  // one thread: items 0..9, in order
}

}  // namespace
}  // namespace mforge::support
