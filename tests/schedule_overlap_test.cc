// The overlapped-chain what-if of the schedule simulator (tasks/partition/schedule_sim.h,
// SimulateOverlappedStep): a chain of hull stages running concurrently with one phase of line tasks.
// Checked against a schedule worked by hand, against the phase simulator where the two models are
// the same schedule (an empty chain: greedy list scheduling of the tasks in order), against the
// closed forms at one core (every cost and overhead in a row) and at many cores (the longer of the
// chain and the heaviest task), and for the bounds and the loss split every schedule obeys.
#include <algorithm>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "tasks/partition/schedule_sim.h"
#include "tests/support/schedule_cases.h"

namespace fps::tasks {
namespace {

// Sums of at most a few hundred doubles of like magnitude: relative rounding ≲ 1e-14; 1e-12 is
// far below any modelling error and far above round-off.
constexpr double kRoundoff = 1e-12;

SimConfig Cores(int P) {
  SimConfig c;
  c.strategy = Strategy::kPerIndex;
  c.cores = P;
  return c;
}

// Chain: serial 1, chunks {1, 1}; tail 1; tasks {2, 2, 2}; P = 2, no overhead. By hand (a free core
// takes a ready chain item first, ties to the lower core):
//   core 0 [0, 1] serial; core 1 [0, 2] task 0 (the chunks are not ready before 1);
//   core 0 [1, 2] chunk 0; core 0 [2, 3] chunk 1 (tie at 2, lower core); core 1 [2, 4] task 1
//   (the tail waits for chunk 1, ready at 3); core 0 [3, 4] tail; core 0 [4, 6] task 2 -> 6.
//   T₁ = 10; busy core 0: 6, core 1: 4; critical path max(1 + 1 + 1, 2) = 3.
TEST(ScheduleOverlap, HandWorkedSchedule) {
  OverlappedStep s;
  s.chain.push_back({1.0, {1.0, 1.0}});
  s.chain_tail_s = 1.0;
  s.tasks_s = {2.0, 2.0, 2.0};
  const SimResult r = SimulateOverlappedStep(s, Cores(2));
  EXPECT_DOUBLE_EQ(r.makespan_s, 6.0);
  EXPECT_DOUBLE_EQ(r.serial_runner_s, 10.0);
  EXPECT_DOUBLE_EQ(r.speedup, 10.0 / 6.0);
  EXPECT_DOUBLE_EQ(r.imbalance, 6.0 / 5.0);
  EXPECT_DOUBLE_EQ(r.critical_path_s, 3.0);
  EXPECT_DOUBLE_EQ(r.work_bound_s, 5.0);
  // With the chain's tail 3 instead, the chain (1 + 1 + 3 = 5 from core 0's start) is the limit:
  // core 0 serial [0,1], chunks [1,2] [2,3], tail [3,6]; core 1 tasks [0,2] [2,4] [4,6] -> 6 still,
  // and with tail 4: core 0 ends at 7 while core 1 idles from 6.
  s.chain_tail_s = 4.0;
  const SimResult r4 = SimulateOverlappedStep(s, Cores(2));
  EXPECT_DOUBLE_EQ(r4.makespan_s, 7.0);
  EXPECT_DOUBLE_EQ(r4.critical_path_s, 6.0);
}

// With an empty chain and no overhead the overlapped step is the phase simulator's greedy schedule
// of the same tasks (each in turn on the core free first, lower core on ties).
TEST(ScheduleOverlap, EmptyChainIsTheGreedyPhase) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> cost(1e-6, 1e-4);
  for (int trial = 0; trial < 20; ++trial) {
    OverlappedStep s;
    const int n = 1 + trial * 3;
    for (int j = 0; j < n; ++j) s.tasks_s.push_back(cost(rng));
    StepProfile p;
    p.phases.push_back({0.0, s.tasks_s});
    for (int P : {1, 2, 3, 7, 16}) {
      const SimResult a = SimulateOverlappedStep(s, Cores(P));
      const SimResult b = SimulateStep(p, Cores(P));
      EXPECT_NEAR(a.makespan_s, b.makespan_s, kRoundoff * b.makespan_s) << "n " << n << " P " << P;
    }
  }
}

OverlappedStep RandomStep(std::mt19937& rng, int stages, int chunks, int tasks) {
  return test::RandomOverlappedStep(rng, stages, chunks, tasks);
}

using test::SomeOverheads;

// One core: everything in a row — per_phase, every spawn (the tasks', the chain's start and its
// chunks'), every item's per_task + per_index, every cost.
TEST(ScheduleOverlap, OneCoreIsEveryCostInARow) {
  std::mt19937 rng(7);
  const OverlappedStep s = RandomStep(rng, 3, 16, 63);
  SimConfig c = Cores(1);
  c.overheads = SomeOverheads();
  const SimOverheads& o = c.overheads;
  const int items = 63 + 1 + 3 * (1 + 16), spawns = 63 + 1 + 3 * 16;
  const double expected = o.per_phase_s + spawns * o.per_spawn_s + items * (o.per_task_s + o.per_index_s) +
                          s.SerialRunnerSeconds();
  const SimResult r = SimulateOverlappedStep(s, c);
  EXPECT_NEAR(r.makespan_s, expected, kRoundoff * expected);
  EXPECT_NEAR(r.loss_idle_s, 0.0, kRoundoff * expected);
}

// Enough cores for every item at once, no overhead: the longer of the chain (its parts and, per
// stage, the heaviest chunk) and the heaviest task, plus the serial part after.
TEST(ScheduleOverlap, ManyCoresReachTheCriticalPath) {
  std::mt19937 rng(9);
  for (int trial = 0; trial < 10; ++trial) {
    const OverlappedStep s = RandomStep(rng, 1 + trial % 4, 8, 20);
    const SimResult r = SimulateOverlappedStep(s, Cores(64));
    double chain = s.chain_tail_s;
    for (const StepProfile::Phase& st : s.chain)
      chain += st.serial_before_s + *std::max_element(st.cost_s.begin(), st.cost_s.end());
    const double heaviest = *std::max_element(s.tasks_s.begin(), s.tasks_s.end());
    const double expected = std::max(chain, heaviest) + s.serial_after_s;
    EXPECT_NEAR(r.makespan_s, expected, kRoundoff * expected) << trial;
    EXPECT_NEAR(r.critical_path_s, expected, kRoundoff * expected) << trial;
  }
}

// Every schedule: makespan >= the critical path and the work bound; the losses add up to
// makespan − T₁/P; efficiency = speedup / P.
TEST(ScheduleOverlap, BoundsAndLossSplit) {
  std::mt19937 rng(13);
  for (int trial = 0; trial < 30; ++trial) {
    const OverlappedStep s = RandomStep(rng, trial % 4, 1 + trial % 17, 5 + 2 * trial);
    for (int P : {1, 2, 4, 16, 128}) {
      SimConfig c = Cores(P);
      c.overheads = SomeOverheads();
      const SimResult r = SimulateOverlappedStep(s, c);
      EXPECT_GE(r.makespan_s, r.critical_path_s * (1 - kRoundoff)) << trial << " P " << P;
      EXPECT_GE(r.makespan_s, r.work_bound_s * (1 - kRoundoff)) << trial << " P " << P;
      EXPECT_GE(r.loss_idle_s, -kRoundoff * r.makespan_s) << trial << " P " << P;
      EXPECT_NEAR(r.loss_serial_s + r.loss_overhead_s + r.loss_idle_s, r.makespan_s - r.serial_runner_s / P,
                  kRoundoff * r.makespan_s);
      EXPECT_DOUBLE_EQ(r.efficiency, r.speedup / P);
    }
  }
}

// From a recorded WkC step (hull phases of 16 chunks, then the line phase): the chain is the hull
// phases, the line phase's serial part its tail, the serial part after stays; T₁ is unchanged.
TEST(ScheduleOverlap, OverlapChainOfARecordedStep) {
  StepProfile p;
  p.phases.push_back({1.0, std::vector<double>(16, 0.5)});
  p.phases.push_back({2.0, std::vector<double>(16, 0.25)});
  p.phases.push_back({3.0, std::vector<double>(63, 1.5)});
  p.serial_after_s = 4.0;
  const OverlappedStep s = OverlapChain(p, 63);
  ASSERT_EQ(s.chain.size(), 2u);
  EXPECT_EQ(s.chain[0].serial_before_s, 1.0);
  EXPECT_EQ(s.chain[1].cost_s.size(), 16u);
  EXPECT_EQ(s.chain_tail_s, 3.0);
  EXPECT_EQ(s.tasks_s.size(), 63u);
  EXPECT_EQ(s.serial_after_s, 4.0);
  EXPECT_DOUBLE_EQ(s.SerialRunnerSeconds(), p.SerialRunnerSeconds());
  StepProfile two = p;
  two.phases.push_back({0.0, std::vector<double>(63, 1.0)});
  EXPECT_ANY_THROW(OverlapChain(two, 63));
  EXPECT_ANY_THROW(OverlapChain(p, 10));
}

}  // namespace
}  // namespace fps::tasks
