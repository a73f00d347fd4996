// The barrier-free ("wavefront") schedule of the pipelined weak coupling over K steps
// (tasks/partition/wavefront_sim.h). Checked against a schedule worked by hand; against
// SimulateOverlappedStep where the two models are the same schedule (with a barrier per step: any
// overheads, any K; without: K = 1, no per-item cost and no reduction, see SingleStepWithoutBarrier);
// at one core (every cost in a row); and, for random steps at 1–128 cores, the schedule itself:
// every item once, no core running two items at once, every dependency of the pipelined scheme
// respected (rebuilt here from the items' labels, not from the simulator's graph), the bounds and
// the loss split.
#include <algorithm>
#include <cstdio>
#include <map>
#include <random>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>

#include "tasks/partition/schedule_sim.h"
#include "tests/support/schedule_cases.h"
#include "tasks/partition/wavefront_sim.h"

namespace fps::tasks {
namespace {

// Sums of at most a few thousand doubles of like magnitude: relative rounding ≲ 1e-13; 1e-12 is
// far below any modelling difference and far above round-off.
constexpr double kRoundoff = 1e-12;

WavefrontConfig Cores(int P, WavefrontPriority prio = WavefrontPriority::kChainFirstIndex) {
  WavefrontConfig c;
  c.cores = P;
  c.priority = prio;
  return c;
}

// H = one item of 1 (no stages, tail 1); lines {3, 1}; R = 1; K = 2; P = 2; no overhead;
// chain first. By hand (a completion before a decision at the same instant, lower core first):
//   core 0 [0,1] H0; core 1 [0,3] L(0,0); core 0 [1,2] L(1,0); core 0 [2,3] L(1,1) (needs
//   L(1,0) and H0: both done at 2); at 3 L(0,0) ends: R0 and L(0,1) ready: core 0 [3,4] R0 (chain
//   first), core 1 [3,6] L(0,1); core 0 [4,5] H1 (needs H0, R0); core 0 idles to 6; [6,7] R1.
//   Makespan 7 = the critical path L(0,0) -> L(0,1) -> R1. With a barrier per step: each step
//   max(1 + 1, 3) + R = 4, so 8. T₁ = 2 (1 + 3 + 1 + 1) = 12; busy 6 and 6.
TEST(WavefrontSim, HandWorkedSchedule) {
  OverlappedStep s;
  s.chain_tail_s = 1.0;
  s.tasks_s = {3.0, 1.0};
  s.serial_after_s = 1.0;
  std::vector<WavefrontItem> items;
  const SimResult r = SimulateWavefront(s, 2, Cores(2), &items);
  EXPECT_DOUBLE_EQ(r.makespan_s, 7.0);
  EXPECT_DOUBLE_EQ(r.serial_runner_s, 12.0);
  EXPECT_DOUBLE_EQ(r.critical_path_s, 7.0);
  EXPECT_DOUBLE_EQ(r.work_bound_s, 6.0);
  EXPECT_DOUBLE_EQ(r.loss_idle_s, 1.0);
  EXPECT_DOUBLE_EQ(r.loss_overhead_s, 0.0);
  using K = WavefrontItem::Kind;
  std::map<std::tuple<int, int, int>, WavefrontItem> by;  // (kind, step, index)
  for (const WavefrontItem& it : items) by[{it.kind, it.step, it.index}] = it;
  ASSERT_EQ(items.size(), 8u);
  auto at = [&](K k, int n, int i) { return by.at({k, n, i}); };
  EXPECT_EQ(at(K::kChainTail, 0, 0).core, 0);
  EXPECT_DOUBLE_EQ(at(K::kLine, 0, 0).end_s, 3.0);
  EXPECT_EQ(at(K::kLine, 0, 0).core, 1);
  EXPECT_DOUBLE_EQ(at(K::kLine, 1, 1).start_s, 2.0);  // step 1's line before step 0 is over
  EXPECT_DOUBLE_EQ(at(K::kReduction, 0, 0).start_s, 3.0);
  EXPECT_EQ(at(K::kReduction, 0, 0).core, 0);
  EXPECT_DOUBLE_EQ(at(K::kChainTail, 1, 0).start_s, 4.0);
  EXPECT_DOUBLE_EQ(at(K::kLine, 1, 0).start_s, 3.0);
  EXPECT_EQ(at(K::kLine, 1, 0).core, 1);
  EXPECT_DOUBLE_EQ(at(K::kReduction, 1, 0).start_s, 6.0);
  WavefrontConfig b = Cores(2);
  b.barrier_per_step = true;
  EXPECT_DOUBLE_EQ(SimulateWavefront(s, 2, b).makespan_s, 8.0);
  // H(n) waiting for L(0, n) as well: core 0 [0,3] L(0,0), core 1 [0,1] L(1,0), idle to 3; then
  // R0 (chain, first in a step's chain) on core 0 [3,4], H0 on core 1 [3,4]; L(0,1) [4,7] and
  // L(1,1) [4,5]; R1 and H1 [7,8]: 8, the cycle L(0,n) -> H(n) -> L(0,n+1) twice (3 + 1 per step).
  WavefrontConfig a = Cores(2);
  a.chain_after_line = 0;
  const SimResult ra = SimulateWavefront(s, 2, a);
  EXPECT_DOUBLE_EQ(ra.makespan_s, 8.0);
  EXPECT_DOUBLE_EQ(ra.critical_path_s, 8.0);
}

// Stage 1 without chunks, too.
OverlappedStep RandomStep(std::mt19937& rng, int stages, int chunks, int lines) {
  return test::RandomOverlappedStep(rng, stages, chunks, lines, /*empty_stage=*/1);
}

using test::SomeOverheads;

SimConfig OverlapConfig(int P, const SimOverheads& o) {
  SimConfig c;
  c.strategy = Strategy::kPerIndex;
  c.cores = P;
  c.overheads = o;
  return c;
}

// With a barrier per step the K-step schedule is K SimulateOverlappedStep's in a row, for any
// overheads: same order (chain first, lines in index order), same ties, the reduction after the
// join as serial_after_s.
TEST(WavefrontSim, BarrierPerStepIsTheOverlappedStep) {
  std::mt19937 rng(21);
  for (int trial = 0; trial < 24; ++trial) {
    std::vector<OverlappedStep> steps;
    for (int n = 0; n < 3; ++n) steps.push_back(RandomStep(rng, trial % 4, 1 + trial % 9, 3 + 3 * trial));
    for (int P : {1, 2, 3, 7, 16, 64}) {
      WavefrontConfig w = Cores(P);
      w.overheads = SomeOverheads();
      w.barrier_per_step = true;
      double makespan = 0, cp = 0, wb = 0, serial = 0, over = 0, idle = 0, t1 = 0;
      for (const OverlappedStep& s : steps) {
        const SimResult o = SimulateOverlappedStep(s, OverlapConfig(P, w.overheads));
        makespan += o.makespan_s;
        cp += o.critical_path_s;
        wb += o.work_bound_s;
        serial += o.loss_serial_s;
        over += o.loss_overhead_s;
        idle += o.loss_idle_s;
        t1 += o.serial_runner_s;
      }
      const SimResult r = SimulateWavefront(steps, w);
      EXPECT_NEAR(r.makespan_s, makespan, kRoundoff * makespan) << trial << " P " << P;
      EXPECT_NEAR(r.critical_path_s, cp, kRoundoff * makespan) << trial << " P " << P;
      EXPECT_NEAR(r.work_bound_s, wb, kRoundoff * makespan) << trial << " P " << P;
      EXPECT_NEAR(r.loss_serial_s, serial, kRoundoff * makespan);
      EXPECT_NEAR(r.loss_overhead_s, over, kRoundoff * makespan);
      EXPECT_NEAR(r.loss_idle_s, idle, kRoundoff * makespan);
      EXPECT_NEAR(r.serial_runner_s, t1, kRoundoff * t1);
    }
  }
}

// Without the barrier, K = 1: the wavefront differs from the overlapped step only in its
// reduction, a graph item waiting for the lines alone (the overlapped step's serial_after_s waits
// for the chain too, and costs no per_task + per_index). With serial_after_s = 0 and
// per_task = per_index = 0 the reduction is an item of no duration that delays nothing, so the two
// are the same schedule (per_spawn and per_phase as they come). Otherwise the wavefront is no
// slower... except for its reduction's own per_task + per_index: checked as an inequality with
// those costs zero.
TEST(WavefrontSim, SingleStepWithoutBarrier) {
  std::mt19937 rng(23);
  for (int trial = 0; trial < 24; ++trial) {
    OverlappedStep s = RandomStep(rng, trial % 4, 1 + trial % 9, 3 + 3 * trial);
    for (int P : {1, 2, 3, 7, 16, 64}) {
      SimOverheads o = SomeOverheads();
      o.per_task_s = o.per_index_s = 0.0;
      WavefrontConfig w = Cores(P);
      w.overheads = o;
      OverlappedStep z = s;
      z.serial_after_s = 0.0;
      const double a = SimulateWavefront(z, 1, w).makespan_s;
      const double b = SimulateOverlappedStep(z, OverlapConfig(P, o)).makespan_s;
      EXPECT_NEAR(a, b, kRoundoff * b) << trial << " P " << P;
      const double a2 = SimulateWavefront(s, 1, w).makespan_s;
      const double b2 = SimulateOverlappedStep(s, OverlapConfig(P, o)).makespan_s;
      EXPECT_LE(a2, b2 * (1 + kRoundoff)) << trial << " P " << P;
    }
  }
}

// One core: per_phase, then every spawn (the first items' and every chunk and line after), every
// item's per_task + per_index and every cost, with no idle time.
TEST(WavefrontSim, OneCoreIsEveryCostInARow) {
  std::mt19937 rng(29);
  const OverlappedStep s = RandomStep(rng, 3, 16, 63);
  const int K = 5;
  for (bool barrier : {false, true}) {
    WavefrontConfig w = Cores(1);
    w.overheads = SomeOverheads();
    w.barrier_per_step = barrier;
    const SimOverheads& o = w.overheads;
    // per step: 3 serial parts + 2 × 16 chunks (stage 1 has none) + the tail + 63 lines (+ R)
    const int items = 3 + 32 + 1 + 63 + (barrier ? 0 : 1);
    const int spawns = 32 + 63 + 1;  // the chunks, the lines, and the graph's (phase's) first item
    const double expected = (barrier ? K : 1) * o.per_phase_s + K * s.SerialRunnerSeconds() +
                            K * items * (o.per_task_s + o.per_index_s) +
                            (barrier ? K * spawns : K * (spawns - 1) + 1) * o.per_spawn_s;
    const SimResult r = SimulateWavefront(s, K, w);
    EXPECT_NEAR(r.makespan_s, expected, kRoundoff * expected) << barrier;
    EXPECT_NEAR(r.loss_idle_s, 0.0, kRoundoff * expected) << barrier;
    EXPECT_NEAR(r.speedup, K * s.SerialRunnerSeconds() / expected, kRoundoff) << barrier;
  }
}

// The schedule itself, for random steps (K = 6, the chain's shape varying between steps) at
// 1–128 cores under every priority rule, with and without the barrier.
TEST(WavefrontSim, ScheduleRespectsEveryDependencyAndBound) {
  std::mt19937 rng(31);
  using Kd = WavefrontItem::Kind;
  const WavefrontPriority rules[] = {WavefrontPriority::kChainFirstIndex, WavefrontPriority::kChainFirstLpt,
                                     WavefrontPriority::kStepFirstLpt, WavefrontPriority::kFifo,
                                     WavefrontPriority::kLanes};
  for (int trial = 0; trial < 16; ++trial) {
    const int K = 6, lines = 1 + 5 * trial;
    std::vector<OverlappedStep> steps;
    for (int n = 0; n < K; ++n) steps.push_back(RandomStep(rng, (trial + n) % 4, 1 + (trial * 3 + n) % 7, lines));
    for (bool barrier : {false, true})
      for (int after_line : {-1, 0, lines - 1})
      for (WavefrontPriority prio : rules)
        for (int P : {1, 2, 5, 16, 128}) {
          if (after_line >= 0 && (P == 5 || prio == WavefrontPriority::kStepFirstLpt)) continue;  // (time)
          WavefrontConfig w = Cores(P, prio);
          w.overheads = SomeOverheads();
          // A migration cost on odd trials: a line item on another core than its last costs it more.
          w.migration_s = trial % 2 == 1 ? 0.3 * steps[0].tasks_s[0] : 0.0;
          w.lanes_follow = trial % 4 >= 2;  // the lanes' follow rule on half the trials (others ignore it)
          w.lanes_chain_owner = trial % 8 >= 4;  // and the chain-owner what-if on half
          w.barrier_per_step = barrier;
          w.chain_after_line = after_line;
          const SimOverheads& o = w.overheads;
          std::vector<WavefrontItem> items;
          const SimResult r = SimulateWavefront(steps, w, &items);
          const std::string where = "trial " + std::to_string(trial) + " P " + std::to_string(P) + " " +
                                    WavefrontPriorityName(prio) + (barrier ? " barrier" : "") + " after line " +
                                    std::to_string(after_line);
          // Every item once.
          std::map<std::tuple<int, int, int, int>, WavefrontItem> by;  // (kind, step, stage, index)
          std::size_t expected_items = 0;
          for (const OverlappedStep& s : steps) {
            expected_items += s.chain.size() + 1 + s.tasks_s.size() + 1;
            for (const auto& st : s.chain) expected_items += st.cost_s.size();
          }
          ASSERT_EQ(items.size(), expected_items) << where;
          for (const WavefrontItem& it : items) by[{it.kind, it.step, it.stage, it.index}] = it;
          ASSERT_EQ(by.size(), expected_items) << where;
          // No core runs two items at once (an item holds its core until its spawns are made). A line
          // item costs the migration when its line's previous item (its step before; at the start
          // core i % P, the lanes' deal) ran on another core.
          std::vector<std::vector<std::pair<double, double>>> per_core(static_cast<std::size_t>(P));
          long migrations = 0;
          for (const WavefrontItem& it : items) {
            if (it.core < 0) continue;
            ASSERT_LT(it.core, P);
            per_core[it.core].push_back({it.start_s, it.busy_until_s});
            double migration = 0.0;
            if (it.kind == Kd::kLine) {
              const int prev = it.step == 0 ? it.index % P : by.at({Kd::kLine, it.step - 1, 0, it.index}).core;
              if (prev != it.core && w.migration_s > 0.0) migration = w.migration_s, ++migrations;
            }
            EXPECT_NEAR(it.end_s - it.start_s,
                        migration + o.per_task_s + o.per_index_s +
                            (it.kind == Kd::kLine           ? steps[it.step].tasks_s[it.index]
                             : it.kind == Kd::kChainChunk   ? steps[it.step].chain[it.stage].cost_s[it.index]
                             : it.kind == Kd::kChainSerial  ? steps[it.step].chain[it.stage].serial_before_s
                             : it.kind == Kd::kChainTail    ? steps[it.step].chain_tail_s
                                                            : steps[it.step].serial_after_s),
                        1e-15)
                << where;
            EXPECT_GE(it.start_s, it.ready_s) << where;
          }
          EXPECT_EQ(r.migrations, migrations) << where;
          for (auto& v : per_core) {
            std::sort(v.begin(), v.end());
            for (std::size_t k = 1; k < v.size(); ++k) EXPECT_GE(v[k].first, v[k - 1].second - 1e-15) << where;
          }
          // Every dependency: start >= each predecessor's end (+ per_spawn for a spawned item).
          auto item = [&](Kd k, int n, int st, int i) -> const WavefrontItem& { return by.at({k, n, st, i}); };
          auto tail = [&](int n) -> const WavefrontItem& {
            return item(Kd::kChainTail, n, static_cast<int>(steps[n].chain.size()), 0);
          };
          auto after = [&](const WavefrontItem& it, const WavefrontItem& pred, double delay) {
            EXPECT_GE(it.start_s, pred.end_s + delay - 1e-15) << where << " kind " << it.kind << " step " << it.step;
          };
          // The items that end stage st of step n's chain (its chunks, or its part if it has none).
          auto stage_end = [&](const WavefrontItem& it, int n, int st) {
            const auto& stage = steps[n].chain[st];
            if (stage.cost_s.empty()) after(it, item(Kd::kChainSerial, n, st, 0), 0.0);
            for (int j = 0; j < static_cast<int>(stage.cost_s.size()); ++j)
              after(it, item(Kd::kChainChunk, n, st, j), 0.0);
          };
          for (int n = 0; n < K; ++n) {
            const OverlappedStep& s = steps[n];
            const int stages = static_cast<int>(s.chain.size());
            const WavefrontItem& first = stages > 0 ? item(Kd::kChainSerial, n, 0, 0) : tail(n);
            if (after_line >= 0) after(first, item(Kd::kLine, n, 0, after_line), 0.0);
            if (n > 0) {
              after(first, tail(n - 1), 0.0);
              after(first, item(Kd::kReduction, n - 1, 0, 0), barrier ? o.per_phase_s : 0.0);
            }
            for (int st = 0; st < stages; ++st) {
              if (st > 0) stage_end(item(Kd::kChainSerial, n, st, 0), n, st - 1);
              for (int j = 0; j < static_cast<int>(s.chain[st].cost_s.size()); ++j)
                after(item(Kd::kChainChunk, n, st, j), item(Kd::kChainSerial, n, st, 0), o.per_spawn_s);
            }
            if (stages > 0) stage_end(tail(n), n, stages - 1);
            const WavefrontItem& red = item(Kd::kReduction, n, 0, 0);
            for (int i = 0; i < lines; ++i) {
              const WavefrontItem& l = item(Kd::kLine, n, 0, i);
              if (n > 0) {
                after(l, item(Kd::kLine, n - 1, 0, i), o.per_spawn_s);
                after(l, tail(n - 1), o.per_spawn_s);
                if (barrier) after(l, item(Kd::kReduction, n - 1, 0, 0), o.per_phase_s + o.per_spawn_s);
              }
              after(red, l, 0.0);
            }
            if (barrier) after(red, tail(n), 0.0);
          }
          // The bounds, the loss split, the ratios.
          const double tol = kRoundoff * r.makespan_s;
          EXPECT_GE(r.makespan_s, r.critical_path_s - tol) << where;
          EXPECT_GE(r.makespan_s, r.work_bound_s - tol) << where;
          EXPECT_NEAR(r.loss_serial_s + r.loss_overhead_s + r.loss_idle_s, r.makespan_s - r.serial_runner_s / P, tol)
              << where;
          EXPECT_GE(r.loss_idle_s, -tol) << where;
          EXPECT_NEAR(r.efficiency, r.speedup / P, 1e-15) << where;
          double last = 0.0;
          for (const WavefrontItem& it : items) last = std::max(last, it.busy_until_s);
          EXPECT_NEAR(r.makespan_s, last, tol) << where;
        }
  }
}

// Enough cores, no overhead, identical steps: the wavefront's makespan is its critical path, and
// with the barrier it is K × (the longer of the chain and the heaviest line, + R).
TEST(WavefrontSim, ManyCoresReachTheCriticalPath) {
  std::mt19937 rng(37);
  for (int trial = 0; trial < 8; ++trial) {
    const OverlappedStep s = RandomStep(rng, 1 + trial % 3, 6, 12);
    const SimResult r = SimulateWavefront(s, 10, Cores(128));
    EXPECT_NEAR(r.makespan_s, r.critical_path_s, kRoundoff * r.makespan_s) << trial;
    WavefrontConfig b = Cores(128);
    b.barrier_per_step = true;
    double chain = s.chain_tail_s;
    for (const StepProfile::Phase& st : s.chain)
      chain += st.serial_before_s + (st.cost_s.empty() ? 0.0 : *std::max_element(st.cost_s.begin(), st.cost_s.end()));
    const double step = std::max(chain, *std::max_element(s.tasks_s.begin(), s.tasks_s.end())) + s.serial_after_s;
    EXPECT_NEAR(SimulateWavefront(s, 10, b).makespan_s, 10 * step, kRoundoff * 10 * step) << trial;
    EXPECT_LE(r.makespan_s, 10 * step * (1 + kRoundoff)) << trial;
  }
}


// The lanes keep their lines: 2 cores, 8 lines of equal cost, a chain of little cost, 20 steps. A
// core has a base line of its own until its share of the step is done, so a line moves only when
// the core that runs the chain (0.15 a step more) falls two lines behind: then the other core takes
// one of its lines, for good. The chain-first list rule moves lines every step (a free core takes
// the best-ranked ready line, whoever ran it last), and with a migration cost pays for it.
TEST(WavefrontSim, TheLanesKeepTheirLinesWhereTheListRuleMovesThem) {
  OverlappedStep s;
  s.chain_tail_s = 0.1;
  s.tasks_s.assign(8, 1.0);
  s.serial_after_s = 0.05;
  constexpr int K = 20;
  WavefrontConfig lanes = Cores(2, WavefrontPriority::kLanes);
  lanes.migration_s = 0.5;
  const SimResult kept = SimulateWavefront(s, K, lanes);
  WavefrontConfig list = Cores(2, WavefrontPriority::kChainFirstLpt);
  list.migration_s = 0.5;
  const SimResult moved = SimulateWavefront(s, K, list);
  std::printf("2 cores, 8 lines, 20 steps, migration 0.5: lanes %ld migrations, makespan %.2f; list %ld, %.2f\n",
              kept.migrations, kept.makespan_s, moved.migrations, moved.makespan_s);
  EXPECT_LE(kept.migrations, 3);  // the balance: 20 steps × 0.15 ≈ 3 line costs, half of it moved
  EXPECT_GE(moved.migrations, 10 * std::max(1L, kept.migrations));
  EXPECT_GT(moved.makespan_s, kept.makespan_s);
}

}  // namespace
}  // namespace fps::tasks
