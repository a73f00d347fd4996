// The schedule simulator (tasks/partition/schedule_sim.h) against closed forms — equal tasks
// (speedup n / ceil(n/P)), Amdahl's law, Graham's LPT worst case (4/3 − 1/(3P) of the optimum) and
// the LPT bound against brute-force optima, hand-worked greedy/static schedules with overheads, the
// critical-path and work lower bounds — and against measurement on this machine at one thread: the
// simulated step time from recorded task costs, measured serial parts and the measured dispatch
// overhead equals the step time measured around the coupled step. At two threads this machine
// delivers about one core, so only the busy-time ACCOUNTING is checked there, never a speedup.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "bench/support/taut_spread.h"
#include "engine/coupling/floating_system.h"
#include "engine/io/hull_loader.h"
#include "tasks/graph/graph_runner.h"
#include "tasks/observe/dispatch_overhead.h"
#include "tasks/observe/task_recorder.h"
#include "tasks/partition/partitioned_runner.h"
#include "tasks/partition/recorded_profile.h"
#include "tasks/partition/schedule_sim.h"

namespace fps::tasks {
namespace {

// Sums of at most a few hundred doubles of like magnitude: relative rounding ≲ 1e-14; 1e-12 is
// far below any modelling error and far above round-off.
constexpr double kRoundoff = 1e-12;

StepProfile EqualTasks(int n, double cost_s, double serial_before_s = 0.0, double serial_after_s = 0.0) {
  StepProfile p;
  p.phases.push_back({serial_before_s, std::vector<double>(static_cast<std::size_t>(n), cost_s)});
  p.serial_after_s = serial_after_s;
  return p;
}

SimConfig Config(Strategy s, int cores, int grain = 1) {
  SimConfig c;
  c.strategy = s;
  c.cores = cores;
  c.grain = grain;
  return c;
}

TEST(ScheduleSim, EqualTasksSpeedupIsNOverCeilNOverP) {
  const double cost = 1.1e-4;  // not a power of two: the sums round
  for (int n : {8, 16, 30, 63})
    for (Strategy s : kAllStrategies)
      for (int P = 1; P <= 128; ++P) {
        const SimResult r = SimulateStep(EqualTasks(n, cost), Config(s, P));
        const int rounds = (n + P - 1) / P;
        EXPECT_NEAR(r.makespan_s, rounds * cost, kRoundoff * n * cost) << ToString(s) << " n " << n << " P " << P;
        EXPECT_NEAR(r.speedup, static_cast<double>(n) / rounds, kRoundoff * n) << ToString(s) << " n " << n << " P " << P;
        EXPECT_NEAR(r.efficiency, static_cast<double>(n) / rounds / P, kRoundoff * n);
        // max busy = ceil(n/P) c, mean busy = n c / P.
        EXPECT_NEAR(r.imbalance, rounds * P / static_cast<double>(n), kRoundoff * P);
      }
}

TEST(ScheduleSim, AmdahlWithASerialFraction) {
  // T1 = 1 s: serial fraction f split before and after the phase, (1 − f) over n = 128 equal tasks;
  // for P dividing n the schedule is perfect and S(P) = 1 / (f + (1 − f)/P).
  for (double f : {0.0, 0.02, 0.1, 0.5}) {
    const StepProfile p = EqualTasks(128, (1.0 - f) / 128, 0.7 * f, 0.3 * f);
    for (int P = 1; P <= 128; P *= 2)
      for (Strategy s : kAllStrategies) {
        const SimResult r = SimulateStep(p, Config(s, P));
        EXPECT_NEAR(r.speedup, 1.0 / (f + (1.0 - f) / P), kRoundoff * P) << ToString(s) << " f " << f << " P " << P;
        EXPECT_NEAR(r.loss_serial_s, f * (1.0 - 1.0 / P), kRoundoff);
        EXPECT_NEAR(r.loss_idle_s, 0.0, kRoundoff);
      }
  }
}

// Graham (1969): 2P+1 jobs, two each of 2P−1, 2P−2, ..., P+1 and three of P. The optimum packs
// {2P−k, P+k} (k = 1..P−1) and {P, P, P}: makespan 3P; LPT reaches 4P − 1, the bound 4/3 − 1/(3P).
TEST(ScheduleSim, LptReachesGrahamsBoundOnTheClassicWorstCase) {
  for (int P = 2; P <= 12; ++P) {
    std::vector<double> cost;
    for (int v = 2 * P - 1; v >= P + 1; --v) cost.insert(cost.end(), {double(v), double(v)});
    cost.insert(cost.end(), {double(P), double(P), double(P)});
    StepProfile prof;
    prof.phases.push_back({0.0, cost});
    SimConfig c = Config(Strategy::kLpt, P);
    c.lpt_costs = cost;
    const SimResult lpt = SimulateStep(prof, c);
    EXPECT_EQ(lpt.makespan_s, 4.0 * P - 1.0) << "P " << P;  // integers: exact

    // The optimum as an explicit assignment: jobs 2k and 2k+1 hold 2P−1−k.
    Assignment opt;
    std::vector<bool> used(cost.size(), false);
    opt.begin.push_back(0);
    for (int k = 1; k < P; ++k) {  // pair 2P−k (job 2(k−1)) with P+k (job 2(P−1−k)+1)
      opt.order.push_back(2 * (k - 1));
      opt.order.push_back(2 * (P - 1 - k) + 1);
      opt.begin.push_back(static_cast<int>(opt.order.size()));
    }
    const int m = static_cast<int>(cost.size());
    opt.order.insert(opt.order.end(), {m - 3, m - 2, m - 1});
    opt.begin.push_back(m);
    for (int i : opt.order) used[i] = true;
    ASSERT_TRUE(std::all_of(used.begin(), used.end(), [](bool u) { return u; }));
    std::vector<double> busy;
    const double best = SimulatePhase(cost, opt, true, P, {}, &busy);
    EXPECT_EQ(best, 3.0 * P);
    EXPECT_NEAR(lpt.makespan_s / best, 4.0 / 3.0 - 1.0 / (3.0 * P), kRoundoff);
  }
}

// Optimum by exhaustive search over all P^n assignments (n = 9, P = 2, 3: at most 19 683).
double BruteForceOptimum(const std::vector<double>& cost, int P) {
  const int n = static_cast<int>(cost.size());
  long total = 1;
  for (int i = 0; i < n; ++i) total *= P;
  double best = 1e300;
  std::vector<double> load(P);
  for (long code = 0; code < total; ++code) {
    std::fill(load.begin(), load.end(), 0.0);
    long c = code;
    for (int i = 0; i < n; ++i, c /= P) load[c % P] += cost[i];
    best = std::min(best, *std::max_element(load.begin(), load.end()));
  }
  return best;
}

TEST(ScheduleSim, LptWithinGrahamsBoundOfTheBruteForceOptimum) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(1.0, 10.0);
  int strictly_worse = 0;
  for (int trial = 0; trial < 40; ++trial)
    for (int P : {2, 3}) {
      std::vector<double> cost(9);
      for (double& c : cost) c = u(rng);
      StepProfile prof;
      prof.phases.push_back({0.0, cost});
      SimConfig cfg = Config(Strategy::kLpt, P);
      cfg.lpt_costs = cost;
      const double lpt = SimulateStep(prof, cfg).makespan_s;
      const double opt = BruteForceOptimum(cost, P);
      EXPECT_GE(lpt, opt * (1.0 - kRoundoff));
      EXPECT_LE(lpt, (4.0 / 3.0 - 1.0 / (3.0 * P)) * opt * (1.0 + kRoundoff)) << "trial " << trial << " P " << P;
      if (lpt > opt * (1.0 + 1e-9)) ++strictly_worse;
    }
  EXPECT_GT(strictly_worse, 0) << "the instances never separate LPT from the optimum: the test is too easy";
}

// Worked by hand: costs {3, 1, 1, 1, 2}, P = 2, 0.5 per task, no per-index or per-phase cost.
//   greedy (per index): core0 runs 0 [0, 3.5]; core1 runs 1 [0, 1.5], 2 [1.5, 3], 3 [3, 4.5]
//                        (core1 frees first each time); core0 runs 4 [3.5, 6]           -> 6
//   static blocks {0,1,2} {3,4}: 0.5 + 5, 0.5 + 3                                      -> 5.5
//   round robin {0,2,4} {1,3}: 0.5 + 6, 0.5 + 2                                        -> 6.5
//   LPT, by decreasing cost 0(3) 4(2) 1 2 3 (1 each): 0 -> g0 [3,0], 4 -> g1 [3,2],
//   1 -> g1 [3,3], 2 -> g0 (tie: lower group) [4,3], 3 -> g1 [4,4]                      -> 4.5
TEST(ScheduleSim, HandWorkedSchedulesWithTaskOverhead) {
  StepProfile prof;
  prof.phases.push_back({0.0, {3, 1, 1, 1, 2}});
  struct Case {
    Strategy s;
    double makespan, max_busy, total_busy;
  };
  for (const Case& k : {Case{Strategy::kPerIndex, 6.0, 6.0, 10.5}, Case{Strategy::kStaticBlocks, 5.5, 5.5, 9.0},
                        Case{Strategy::kRoundRobin, 6.5, 6.5, 9.0}, Case{Strategy::kLpt, 4.5, 4.5, 9.0}}) {
    SimConfig c = Config(k.s, 2);
    c.overheads.per_task_s = 0.5;
    const SimResult r = SimulateStep(prof, c);
    EXPECT_DOUBLE_EQ(r.makespan_s, k.makespan) << ToString(k.s);
    EXPECT_DOUBLE_EQ(r.imbalance, k.max_busy / (k.total_busy / 2)) << ToString(k.s);
    EXPECT_DOUBLE_EQ(r.serial_runner_s, 8.0);
  }
}

// The fan-out by hand: costs {3, 1, 1, 1, 2}, P = 2, 0.25 per spawn, nothing else. Core 0 spawns
// first, so it is free only after all G spawns; task j is available at (j+1)·0.25.
//   greedy, G = 5 (core 0 free at 1.25): 0 -> core1 [0.25, 3.25]; 1 -> core0 [1.25, 2.25];
//     2 -> core0 [2.25, 3.25]; 3 -> tie at 3.25, core0 [3.25, 4.25]; 4 -> core1 [3.25, 5.25] -> 5.25
//   static blocks, G = 2 (core 0 free at 0.5): {0,1,2} on core 1 [0.25, 5.25]; {3,4} on core 0
//     [0.5, 3.5] -> 5.25; critical path: one spawn + the heaviest task = 0.25 + 3 = 3.25
TEST(ScheduleSim, HandWorkedFanOut) {
  StepProfile prof;
  prof.phases.push_back({0.0, {3, 1, 1, 1, 2}});
  for (Strategy s : {Strategy::kPerIndex, Strategy::kStaticBlocks}) {
    SimConfig c = Config(s, 2);
    c.overheads.per_spawn_s = 0.25;
    const SimResult r = SimulateStep(prof, c);
    EXPECT_DOUBLE_EQ(r.makespan_s, 5.25) << ToString(s);
    EXPECT_DOUBLE_EQ(r.critical_path_s, 3.25) << ToString(s);
    // busy: per index 5 spawns + 8 on core 0 ... core0 1.25 + 1 + 1 + 1 = 4.25, core1 3 + 2 = 5;
    // static: core0 0.5 + 3 = 3.5, core1 5.
    const double max_busy = 5.0, total = s == Strategy::kPerIndex ? 9.25 : 8.5;
    EXPECT_DOUBLE_EQ(r.imbalance, max_busy / (total / 2)) << ToString(s);
  }
}

TEST(ScheduleSim, LowerBoundsLossSplitAndOneCoreOverheads) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0.2, 3.0);
  for (int trial = 0; trial < 30; ++trial) {
    StepProfile prof;
    const int phases = 1 + trial % 3;
    for (int k = 0; k < phases; ++k) {
      StepProfile::Phase ph;
      ph.serial_before_s = 0.1 * u(rng);
      ph.cost_s.resize(1 + static_cast<int>(u(rng) * 13));
      for (double& c : ph.cost_s) c = u(rng);
      prof.phases.push_back(ph);
    }
    prof.serial_after_s = 0.2 * u(rng);
    SimOverheads o{0.05 * u(rng), 0.01 * u(rng), 0.003 * u(rng), 0.004 * u(rng)};
    for (Strategy s : kAllStrategies)
      for (int P : {1, 2, 3, 7, 16, 128})
        for (int grain : {1, 3}) {
          SimConfig c = Config(s, P, grain);
          c.overheads = o;
          const SimResult r = SimulateStep(prof, c);
          const double tol = kRoundoff * r.makespan_s;
          EXPECT_GE(r.makespan_s, r.critical_path_s - tol) << ToString(s) << " P " << P;
          EXPECT_GE(r.makespan_s, r.work_bound_s - tol) << ToString(s) << " P " << P;
          EXPECT_GE(r.imbalance, 1.0 - kRoundoff);
          EXPECT_NEAR(r.loss_serial_s + r.loss_overhead_s + r.loss_idle_s, r.makespan_s - r.serial_runner_s / P, tol);
          // Enough cores for every chunk to be its own task: the schedule IS the critical path
          int chunks = 0;
          for (const auto& ph : prof.phases) chunks = std::max(chunks, NumChunks(static_cast<int>(ph.cost_s.size()), grain));
          if (P >= chunks) {
            // (without fan-out cost: with it, the tasks spawned late finish later than the bound)
            SimConfig c0 = c;
            c0.overheads.per_spawn_s = 0.0;
            const SimResult r0 = SimulateStep(prof, c0);
            EXPECT_NEAR(r0.makespan_s, r0.critical_path_s, tol) << ToString(s) << " P " << P;
          }
          if (P == 1) {
            // One core: everything in turn; per-index makes (spawns, dispatches) one task per
            // chunk, the static strategies one task per phase.
            double expect = prof.SerialRunnerSeconds();
            for (const auto& ph : prof.phases) {
              const int n = static_cast<int>(ph.cost_s.size());
              expect += o.per_phase_s + n * o.per_index_s +
                        (s == Strategy::kPerIndex ? NumChunks(n, grain) : 1) * (o.per_task_s + o.per_spawn_s);
            }
            EXPECT_NEAR(r.makespan_s, expect, tol) << ToString(s);
          }
        }
  }
}

TEST(ScheduleSim, SplittingTasksHalvesTheHeaviestTaskTerm) {
  StepProfile prof;
  prof.phases.push_back({0.5, {4.0, 1.0, 1.0}});
  prof.serial_after_s = 0.25;
  const StepProfile split = SplitTasks(prof, 2, 0.125);
  EXPECT_DOUBLE_EQ(split.WorkSeconds(), prof.WorkSeconds());
  EXPECT_DOUBLE_EQ(split.SerialPartSeconds(), prof.SerialPartSeconds() + 0.125);
  // P = ∞ (P >= tasks): 0.5 + 4 + 0.25 before, 0.5 + 2 + 0.25 + 0.125 after.
  EXPECT_DOUBLE_EQ(SimulateStep(prof, Config(Strategy::kPerIndex, 8)).makespan_s, 4.75);
  EXPECT_DOUBLE_EQ(SimulateStep(split, Config(Strategy::kPerIndex, 8)).makespan_s, 2.875);
}

// Five recorded steps: three of shape {2 tasks, 3 tasks}, two of shape {2 tasks}; one of the three
// has a "preempted" task (100 s). The typical step is the element-wise median of the three.
TEST(ScheduleSim, TypicalStepIsTheElementwiseMedianOfTheCommonestShape) {
  auto step = [](double s0, std::vector<double> a, double s1, std::vector<double> b, double after) {
    StepProfile p;
    p.phases.push_back({s0, std::move(a)});
    if (!b.empty()) p.phases.push_back({s1, std::move(b)});
    p.serial_after_s = after;
    return p;
  };
  const std::vector<StepProfile> steps = {step(1, {10, 20}, 2, {30, 40, 50}, 3),
                                          step(9, {9, 9}, 0, {}, 9),
                                          step(1.5, {11, 100}, 2.5, {31, 41, 51}, 3.5),
                                          step(0.5, {12, 21}, 1.5, {29, 39, 49}, 2.5),
                                          step(8, {8, 8}, 0, {}, 8)};
  int used = 0;
  const StepProfile t = TypicalStep(steps, &used);
  EXPECT_EQ(used, 3);
  ASSERT_EQ(t.phases.size(), 2u);
  EXPECT_EQ(t.phases[0].serial_before_s, 1.0);
  EXPECT_EQ(t.phases[0].cost_s, (std::vector<double>{11, 21}));
  EXPECT_EQ(t.phases[1].serial_before_s, 2.0);
  EXPECT_EQ(t.phases[1].cost_s, (std::vector<double>{30, 40, 50}));
  EXPECT_EQ(t.serial_after_s, 3.0);
}

// --- against measurement ---------------------------------------------------------------------

struct Recorded {
  std::vector<double> wall_s;          // each step, by this test's own clock around the step
  std::vector<StepProfile> profile;    // each step, from the recorder
  std::vector<std::int64_t> first_phase, end_phase;
};

// Runs `steps` coupled steps of `sys` through `rec` (after a short warm-up), timing each step with
// the driver's clock.
Recorded RunRecorded(engine::FloatingSystem* sys, TaskRecorder* rec, int steps) {
  using Clock = std::chrono::steady_clock;
  for (int k = 0; k < 5; ++k) EXPECT_TRUE(sys->Step(0.01).ok);  // warm caches and the runner
  Recorded out;
  for (int k = 0; k < steps; ++k) {
    const auto t0 = Clock::now();
    rec->BeginStep();
    const engine::CoupledStepReport rep = sys->Step(0.01);
    rec->EndStep();
    out.wall_s.push_back(std::chrono::duration<double>(Clock::now() - t0).count());
    EXPECT_TRUE(rep.ok);
    const std::int64_t s = rec->steps_started() - 1;
    StepProfile p;
    EXPECT_TRUE(RecordedStepProfile(*rec, s, &p)) << "step " << s;
    out.profile.push_back(std::move(p));
    out.first_phase.push_back(rec->step(s)->first_phase);
    out.end_phase.push_back(rec->step(s)->end_phase);
  }
  return out;
}

// One thread: recorded per-task costs + recorded serial gaps + a measured dispatch overhead must
// reproduce the step time measured around each coupled step (second half of the run; the median of
// the per-step relative errors), with the overhead measured two ways:
//  (a) on EMPTY bodies (MeasureDispatchOverhead, independent of the run). Real bodies leave the
//      runner's code and data cold, so this underestimates the per-task cost (~30 ns vs ~70–130 ns
//      per graph task in situ, ~0.6 vs ~0.4–1 µs per phase): measured −0.05 … −0.40 % over three runs
//      on this loaded machine. kEmptyBodyTolerance = 1 %, 2.5× the worst. The bias is a cost per
//      task, so it grows as the kernels get faster: after session 21's kernel work StC's graph
//      steps (≈ 0.35 ms) reached −1.02 % with the machine to themselves. The lower bound therefore
//      adds what the empty bodies miss by this run's own in-situ measurement (b); (a) still checks
//      that the independent estimate is a lower bound within that, and never overshoots by 1 %.
//  (b) IN SITU from the run's FIRST half (OverheadFromRecording: lead, tail and the gaps between
//      tasks), predicting the SECOND half; left are the medians' bias over StC's mixed phases and
//      the recorder's bookkeeping outside the recorded intervals: measured −0.00 … −0.16 %.
//      kInSituTolerance = 0.5 %, 3× the worst.
// Either fails if StC's serial parts were lost (4–8 % of its step, asserted > 1 %) or if costs were
// mis-recorded; the overhead itself is too small at one thread (≤ 0.3 % of a step) to be resolved
// here — which is the ≤ 3 % overhead target, met.
constexpr double kEmptyBodyTolerance = 0.01;
constexpr double kInSituTolerance = 0.005;

TEST(ScheduleSim, OneThreadSimulationMatchesMeasuredStepTime) {
  constexpr int kLines = 8;
  constexpr int kSteps = 80;
  for (auto kind : {engine::CouplingKind::kWkc, engine::CouplingKind::kStcCondensed}) {
    struct RunnerCase {
      const char* name;
      std::unique_ptr<engine::ParallelRunner> runner;
      bool per_task;  // one task per index (graph) vs one group per phase
    };
    std::vector<RunnerCase> cases;
    cases.push_back({"serial", std::make_unique<engine::SerialRunner>(), false});
    cases.push_back({"graph", std::make_unique<GraphRunner>(kLines, 1), true});
    cases.push_back({"static_blocks", std::make_unique<PartitionedRunner>(kLines, 1, PartitionOptions{Strategy::kStaticBlocks}), false});
    for (auto& rc : cases) {
      auto config = [&](const DispatchOverhead& fit) {
        SimConfig cfg;
        cfg.cores = 1;
        cfg.strategy = rc.per_task ? Strategy::kPerIndex : Strategy::kStaticBlocks;
        cfg.overheads.per_phase_s = fit.per_phase_s;
        (rc.per_task ? cfg.overheads.per_task_s : cfg.overheads.per_index_s) = fit.per_index_s;
        return cfg;
      };
      const DispatchOverhead empty = MeasureDispatchOverhead(rc.runner.get(), kLines, 300);
      TaskRecorder rec(rc.runner.get(), kLines, 2048);
      engine::FloatingSystem sys(bench::TautSpreadScenario(kLines, kind), &rec);
      sys.StartDynamics();
      const Recorded run = RunRecorded(&sys, &rec, kSteps);
      const int half = kSteps / 2;
      const DispatchOverhead in_situ = OverheadFromRecording(rec, run.first_phase[0], run.end_phase[half - 1]);
      // Per step, relative error of the simulation; the median over the second half's steps. A
      // preemption (several ms on this shared machine) landing between two tasks is in the step's
      // wall time but in no cost and in no median overhead: the median over steps ignores it.
      const SimConfig ca = config(empty), cb = config(in_situ);
      std::vector<double> ea, eb;
      double measured = 0.0, sim_a = 0.0, sim_b = 0.0, serial = 0.0;
      for (int k = half; k < kSteps; ++k) {
        const SimResult a = SimulateStep(run.profile[k], ca), b = SimulateStep(run.profile[k], cb);
        ea.push_back((a.makespan_s - run.wall_s[k]) / run.wall_s[k]);
        eb.push_back((b.makespan_s - run.wall_s[k]) / run.wall_s[k]);
        measured += run.wall_s[k];
        sim_a += a.makespan_s;
        sim_b += b.makespan_s;
        serial += a.serial_part_s;
      }
      auto median = [](std::vector<double> v) {
        std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
        return v[v.size() / 2];
      };
      const double rel_a = median(ea), rel_b = median(eb);
      const double per = 1e6 / (kSteps - half);
      std::printf("[ one thread ] %-13s %-13s step %.1f us (mean); median error of the simulated step %+.3f %% with "
                  "the empty-body overhead (%.0f ns/phase + %.0f ns/index), %+.3f %% in situ (%.0f + %.0f); "
                  "totals %.1f / %.1f us; serial parts %.1f %%\n",
                  engine::CouplingName(kind), rc.name, measured * per, 100 * rel_a, 1e9 * empty.per_phase_s,
                  1e9 * empty.per_index_s, 100 * rel_b, 1e9 * in_situ.per_phase_s, 1e9 * in_situ.per_index_s,
                  sim_a * per, sim_b * per, 100 * serial / measured);
      // (a) from below by at most the tolerance plus what the empty bodies miss, as this run's own
      // in-situ overhead shows it ((sim_b − sim_a) / measured: at one thread the makespan is the sum
      // of costs and overheads); from above by the tolerance: empty bodies never cost MORE than real
      // ones, so the prediction must not overshoot.
      const double missed = std::max(0.0, (sim_b - sim_a) / measured);
      EXPECT_GT(rel_a, -kEmptyBodyTolerance - missed) << engine::CouplingName(kind) << " " << rc.name;
      EXPECT_LT(rel_a, kEmptyBodyTolerance) << engine::CouplingName(kind) << " " << rc.name;
      EXPECT_LT(std::abs(rel_b), kInSituTolerance) << engine::CouplingName(kind) << " " << rc.name;
      if (kind == engine::CouplingKind::kStcCondensed) {
        // Losing the serial parts would move the prediction by more than the tolerance (4–8 % of
        // the step normally, 1.7 % seen with the machine at load 6 and the tests run two at once).
        EXPECT_GT(serial / measured, kEmptyBodyTolerance)
            << "StC's serial parts should be large enough for this test to notice them lost";
      }
    }
  }
}

// Two threads (about one core of throughput here): no speedup is asserted. What is checked is the
// busy-time accounting the 1–128-core predictions rest on, on the real coupled step for every
// strategy: per phase, the tasks each thread slot ran are disjoint in time (a slot is one thread)
// and lie inside the phase, so each slot's busy time ≤ the phase wall time and Σ busy ≤ 2 × wall;
// every index ran on a slot of the 2-thread arena. The utilisation Σ busy / (2 × wall) is printed.
TEST(ScheduleSim, TwoThreadBusyAccounting) {
  constexpr int kLines = 8, kSteps = 30, kSlots = 2;
  for (Strategy s : kAllStrategies) {
    PartitionedRunner runner(kLines, kSlots, PartitionOptions{s, 1, 4, 4});
    TaskRecorder rec(&runner, kLines, 1024);
    runner.SetCostSource(&rec);
    engine::FloatingSystem sys(bench::TautSpreadScenario(kLines, engine::CouplingKind::kWkc), &rec);
    sys.StartDynamics();
    for (int k = 0; k < kSteps; ++k) {
      rec.BeginStep();
      ASSERT_TRUE(sys.Step(0.01).ok);
      rec.EndStep();
    }
    double used = 0.0, available = 0.0;
    for (std::int64_t seq = rec.oldest_phase(); seq < rec.phases_started(); ++seq) {
      const PhaseRecord& p = *rec.phase(seq);
      const auto ev = rec.events(seq);
      ASSERT_EQ(static_cast<int>(ev.size()), kLines);
      const double wall = (p.end_ns - p.begin_ns) * 1e-9;
      for (const TaskEvent& e : ev) {
        ASSERT_TRUE(e.done());
        ASSERT_GE(e.slot, 0);
        ASSERT_LT(e.slot, kSlots);
      }
      for (int c = 0; c < kSlots; ++c) {
        std::vector<int> mine;
        for (int i = 0; i < kLines; ++i)
          if (ev[i].slot == c) mine.push_back(i);
        std::sort(mine.begin(), mine.end(), [&](int a, int b) { return ev[a].start_ns < ev[b].start_ns; });
        for (std::size_t j = 0; j < mine.size(); ++j) {
          EXPECT_GE(ev[mine[j]].start_ns, p.begin_ns);
          EXPECT_LE(ev[mine[j]].end_ns, p.end_ns);
          if (j > 0) {
            EXPECT_GE(ev[mine[j]].start_ns, ev[mine[j - 1]].end_ns) << "slot " << c << " ran two tasks at once";
          }
        }
      }
      const std::vector<double> busy = SlotBusy(rec, seq, kSlots);
      double total = 0.0;
      for (int c = 0; c < kSlots; ++c) {
        EXPECT_LE(busy[c], wall * (1.0 + kRoundoff));
        total += busy[c];
      }
      EXPECT_LE(total, kSlots * wall * (1.0 + kRoundoff));
      used += total;
      available += kSlots * wall;
    }
    std::printf("[ two threads ] %-13s utilisation of the 2 slots in the line phases: %.2f\n", ToString(s),
                used / available);
  }
}

}  // namespace
}  // namespace fps::tasks
