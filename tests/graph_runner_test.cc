// GraphRunner::ForEach on its lanes (one flow-graph node per thread claiming indices from a shared
// counter, the default since session 26) and on the graph of a node per index: every index exactly
// once, the lanes in ascending order at one thread and concurrently at two, an exception rethrown
// after the phase and the next phase whole again.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <stdexcept>
#include <thread>
#include <vector>

#include "tasks/graph/graph_runner.h"

namespace fps::tasks {
namespace {

constexpr int kMaxN = 64;

TEST(GraphRunnerForEach, EveryIndexOnceInEveryPhaseOnLanesAndOnANodePerIndex) {
  for (bool lanes : {true, false})
    for (int threads : {1, 2, 4}) {
      GraphRunner runner(kMaxN, threads);
      runner.SetForEachLanes(lanes);
      ASSERT_EQ(runner.foreach_lanes(), lanes);
      std::vector<std::atomic<int>> count(kMaxN);
      long phases = 0;
      for (int rep = 0; rep < 50; ++rep)
        for (int n : {1, 2, 5, 31, 63, kMaxN}) {
          for (auto& c : count) c.store(0);
          runner.ForEach(n, [&](int i) { count[static_cast<std::size_t>(i)].fetch_add(1); });
          for (int i = 0; i < kMaxN; ++i)
            ASSERT_EQ(count[static_cast<std::size_t>(i)].load(), i < n ? 1 : 0)
                << "lanes " << lanes << " threads " << threads << " n " << n << " index " << i;
          ++phases;
        }
      EXPECT_EQ(phases, 300);
    }
}

TEST(GraphRunnerForEach, OneThreadsLaneRunsTheIndicesInAscendingOrder) {
  GraphRunner runner(kMaxN, 1);
  std::vector<int> order;
  order.reserve(kMaxN);
  runner.ForEach(kMaxN, [&](int i) { order.push_back(i); });
  ASSERT_EQ(static_cast<int>(order.size()), kMaxN);
  for (int i = 0; i < kMaxN; ++i) EXPECT_EQ(order[static_cast<std::size_t>(i)], i);
}

TEST(GraphRunnerForEach, TwoLanesRunConcurrently) {
  // Each of the first two indices waits (up to 10 s) until both are running: one lane alone would
  // time out, with at most one index in flight.
  GraphRunner runner(kMaxN, 2);
  std::atomic<int> in_flight{0}, most{0};
  runner.ForEach(2, [&](int) {
    const int now = in_flight.fetch_add(1) + 1;
    int seen = most.load();
    while (now > seen && !most.compare_exchange_weak(seen, now)) {
    }
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (most.load() < 2 && std::chrono::steady_clock::now() < until) std::this_thread::yield();
    in_flight.fetch_sub(1);
  });
  EXPECT_EQ(most.load(), 2);
}

TEST(GraphRunnerForEach, AnExceptionIsRethrownAndTheNextPhaseRunsWhole) {
  for (bool lanes : {true, false})
    for (int threads : {1, 2}) {
      GraphRunner runner(kMaxN, threads);
      runner.SetForEachLanes(lanes);
      EXPECT_THROW(runner.ForEach(40, [](int i) {
        if (i == 17) throw std::runtime_error("index 17");
      }),
                   std::runtime_error)
          << "lanes " << lanes << " threads " << threads;
      std::vector<std::atomic<int>> count(kMaxN);
      runner.ForEach(kMaxN, [&](int i) { count[static_cast<std::size_t>(i)].fetch_add(1); });
      for (int i = 0; i < kMaxN; ++i) ASSERT_EQ(count[static_cast<std::size_t>(i)].load(), 1) << i;
    }
}

}  // namespace
}  // namespace fps::tasks
