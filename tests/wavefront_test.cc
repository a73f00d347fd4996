// The wavefront: K steps of the pipelined weak coupling as one dependency graph without a barrier
// per step (ParallelRunner::Wavefront, GraphRunner's lanes and its graph of a node per task,
// WeakCoupling::StepBlock; docs/performance.md §36, §37). The runtime tests run on both.
// - The lanes alone: one lane runs a whole block (progress needs no other), and owns the lines it
//   took, so its next block takes none.
// - The graph: every task once per block, and every dependency of the header's list held, checked
//   from tickets drawn at each task's start and end (an atomic counter), not from the graph: at 1,
//   2 and 4 threads, blocks of several sizes on one reserved graph (the smaller ones skip the rest),
//   tasks of random lengths so that steps overlap.
// - The steps do overlap at 2 threads: an item of step 0 that waits for an item of step 1 to start
//   is released (a barrier per step would never release it).
// - One thread runs each step's chain first, then its items in slot order (the node priorities), and
//   the slot order follows the measured costs, heaviest first.
// - An exception in a task is rethrown, and the runner runs the next block normally.
// - The chain's nested phase (HelpFirstPhase) inside the wavefront: every chunk once.
// - StepBlock against Step: the same bits (hull track, every line's top force), on the serial
//   runner and the oneTBB runner at 1, 2 and 4 threads, with the first step (the hull's serial
//   first step) inside the first block; a line failing in the middle of a block gives the report of
//   the step-by-step run (the step, the line, its result); no allocation once reserved.
// - The recorder records a block as K phases of n + 1 tasks (the chain, the items) whose times obey
//   the dependencies, the chain's nested phases under their step's phase, with the same bits.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <random>
#include <stdexcept>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "bench/support/taut_spread.h"
#include "engine/coupling/floating_system.h"
#include "tasks/graph/graph_runner.h"
#include "tasks/graph/help_first_phase.h"
#include "tasks/graph/wavefront_lanes.h"
#include "tasks/observe/task_recorder.h"
#include "tests/support/allocation_counter.h"

namespace fps::tasks {
namespace {

// A body that draws tickets at each task's start and end and works for a given time.
class TicketBody final : public engine::WavefrontBody {
 public:
  TicketBody(int n, int K, unsigned seed, double chain_us, double item_us_max)
      : n_(n), K_(K), chain_start_(K), chain_end_(K), join_start_(K), join_end_(K), item_start_(n * K),
        item_end_(n * K), item_us_(n * K), runs_(n * K + 2 * K) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(0.0, item_us_max);
    for (double& t : item_us_) t = u(rng);
    chain_us_ = chain_us;
  }
  void Chain(int k) override { Run(chain_start_[k], chain_end_[k], chain_us_, n_ * K_ + k); }
  void Item(int i, int k) override { Run(item_start_[k * n_ + i], item_end_[k * n_ + i], item_us_[k * n_ + i], k * n_ + i); }
  void Join(int k) override { Run(join_start_[k], join_end_[k], 0.0, n_ * K_ + K_ + k); }

  // Every task ran once and every dependency held; returns the first violation ("" if none).
  std::string Check() const {
    char buf[160];
    for (std::size_t r = 0; r < runs_.size(); ++r)
      if (runs_[r] != 1) {
        std::snprintf(buf, sizeof buf, "task %zu ran %d times", r, runs_[r].load());
        return buf;
      }
    auto before = [&](long end, long start, const char* what, int i, int k) -> std::string {
      if (end < start) return "";
      std::snprintf(buf, sizeof buf, "%s (i %d, k %d): end ticket %ld, start ticket %ld", what, i, k, end, start);
      return buf;
    };
    for (int k = 0; k < K_; ++k) {
      for (int i = 0; i < n_; ++i) {
        const long s = item_start_[k * n_ + i];
        if (k > 0) {
          if (auto e = before(item_end_[(k - 1) * n_ + i], s, "item after its own step before", i, k); !e.empty())
            return e;
          if (auto e = before(chain_end_[k - 1], s, "item after the chain of the step before", i, k); !e.empty())
            return e;
        }
        if (auto e = before(item_end_[k * n_ + i], join_start_[k], "join after every item", i, k); !e.empty())
          return e;
      }
      if (auto e = before(chain_end_[k], join_start_[k], "join after its chain", -1, k); !e.empty()) return e;
      if (k > 0)
        if (auto e = before(join_end_[k - 1], chain_start_[k], "chain after the join before", -1, k); !e.empty())
          return e;
    }
    return "";
  }
 private:
  void Run(long& start, long& end, double us, int r) {
    start = ticket_.fetch_add(1);
    ++runs_[static_cast<std::size_t>(r)];
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double, std::micro>(us);
    while (std::chrono::steady_clock::now() < until) {
    }
    end = ticket_.fetch_add(1);
  }
  int n_, K_;
  double chain_us_ = 0.0;
  std::atomic<long> ticket_{0};
  std::vector<long> chain_start_, chain_end_, join_start_, join_end_, item_start_, item_end_;
  std::vector<double> item_us_;
  std::vector<std::atomic<int>> runs_;
};

TEST(Wavefront, EveryTaskOnceAndEveryDependencyAtOneToFourThreads) {
  for (int threads : {1, 2, 4})
  for (bool lanes : {true, false}) {
    GraphRunner runner(63, threads);
    runner.SetWavefrontLanes(lanes);
    runner.ReserveWavefront(63, 12);
    int case_no = 0;
    for (const auto& [n, K] : {std::pair{63, 12}, std::pair{5, 3}, std::pair{1, 12}, std::pair{63, 1}, std::pair{17, 7}}) {
      for (int rep = 0; rep < 3; ++rep) {
        TicketBody body(n, K, static_cast<unsigned>(100 * threads + 10 * case_no + rep), 20.0, 8.0);
        runner.Wavefront(n, K, body);
        const std::string e = body.Check();
        EXPECT_TRUE(e.empty()) << "threads " << threads << (lanes ? " lanes" : " graph") << " n " << n << " K " << K
                               << ": " << e;
      }
      ++case_no;
    }
  }
}

// Start tickets in the order the tasks began (one thread: the execution order).
class OrderBody final : public engine::WavefrontBody {
 public:
  OrderBody(int n, int K) : n_(n), chain_(K), item_(n * K) {}
  void Chain(int k) override { chain_[k] = next_++; }
  void Item(int i, int k) override { item_[k * n_ + i] = next_++; }
  void Join(int) override {}
  int chain(int k) const { return chain_[k]; }
  int item(int i, int k) const { return item_[k * n_ + i]; }

 private:
  int n_, next_ = 0;
  std::vector<int> chain_, item_;
};

TEST(Wavefront, OneThreadRunsEachStepsChainFirstThenItsItemsInSlotOrder) {
  // The rule (chains first, then by step, then slot 0 first) at one thread: the one lane picks by
  // it, and on the graph every ready task is in oneTBB's priority queue, so the order is exactly the
  // priority order. The slot order is fixed here (the runner would re-sort it by measured cost
  // every 8th block).
  constexpr int n = 7, K = 5;
  for (bool lanes : {true, false}) {
  GraphRunner runner(n + 1, 1);
  runner.SetWavefrontLanes(lanes);
  runner.SetWavefrontFollow(false);  // the lanes' follow rule reorders (the next test)
  runner.ReserveWavefront(n, K);
  const std::vector<int> order{4, 0, 6, 2, 5, 1, 3};
  runner.SetWavefrontOrder(order);
  for (int rep = 0; rep < 3; ++rep) {
    OrderBody body(n, K);
    runner.Wavefront(n, K, body);
    int expect = 0;
    for (int k = 0; k < K; ++k) {
      EXPECT_EQ(body.chain(k), expect++) << "chain " << k;
      for (int j = 0; j < n; ++j)
        EXPECT_EQ(body.item(order[static_cast<std::size_t>(j)], k), expect++)
            << "slot " << j << " step " << k << (lanes ? " lanes" : " graph");
    }
  }
  EXPECT_EQ(runner.wavefront_order(), order);
  }
}

// The lanes' follow rule at one thread: after a line's step, the same line's next step when it is
// ready (its chain is done), so each line runs its steps in pairs (2m, 2m + 1) with no other line's
// step between them (only a chain that became ready: chains come first); the chain of step 2m + 1
// needs the join of step 2m, which needs every line's step 2m, so the pair is as far as a line can
// go. Every dependency still holds (the tickets test runs with it on).
TEST(Wavefront, TheFollowRuleRunsEachLinesStepsInPairsAtOneThread) {
  constexpr int n = 7, K = 6;
  GraphRunner runner(n + 1, 1);
  runner.ReserveWavefront(n, K);
  for (int rep = 0; rep < 3; ++rep) {
    OrderBody body(n, K);
    runner.Wavefront(n, K, body);
    std::vector<int> chain_at(n * K + K, 0);  // 1 where a start ticket is a chain's
    for (int k = 0; k < K; ++k) chain_at[static_cast<std::size_t>(body.chain(k))] = 1;
    for (int i = 0; i < n; ++i)
      for (int m = 0; 2 * m + 1 < K; ++m) {
        const int a = body.item(i, 2 * m), b = body.item(i, 2 * m + 1);
        ASSERT_LT(a, b);
        for (int t = a + 1; t < b; ++t)
          EXPECT_EQ(chain_at[static_cast<std::size_t>(t)], 1)
              << "line " << i << " steps " << 2 * m << ", " << 2 * m + 1 << ": ticket " << t << " between is an item";
      }
    TicketBody tickets(n, K, 5u + static_cast<unsigned>(rep), 0.0, 0.0);
    runner.Wavefront(n, K, tickets);
    EXPECT_EQ(tickets.Check(), "");
  }
}

class HeavyItemBody final : public engine::WavefrontBody {
 public:
  void Chain(int) override {}
  void Item(int i, int) override {
    if (i != 2) return;  // item 2 works 2 ms a step, the others nothing
    const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(2);
    while (std::chrono::steady_clock::now() < until) {
    }
  }
  void Join(int) override {}
};

TEST(Wavefront, TheSlotOrderFollowsTheMeasuredCostsHeaviestFirst) {
  // The first block is timed; after it item 2 (6 ms over the block, against the ~0.1 µs of the
  // others, whose relative order is their clock noise) has slot 0.
  GraphRunner runner(4, 1);
  HeavyItemBody body;
  runner.Wavefront(3, 3, body);
  ASSERT_EQ(runner.wavefront_order().size(), 3u);
  EXPECT_EQ(runner.wavefront_order()[0], 2);
}

TEST(Wavefront, TheSerialDefaultIsTheReferenceOrder) {
  engine::SerialRunner serial;
  TicketBody body(6, 4, 7u, 0.0, 0.0);
  serial.Wavefront(6, 4, body);
  EXPECT_EQ(body.Check(), "");
}

// Item 0 of step 0 waits (up to 10 s) until some item of step 1 has started: with a barrier per
// step that never happens (it would time out); the wavefront releases item i of step 1 as soon as
// item i of step 0 and the chain of step 0 are done, so the other thread starts one.
class WaitForTheNextStep final : public engine::WavefrontBody {
 public:
  void Chain(int) override {}
  void Item(int i, int k) override {
    if (i == 0 && k == 0) {
      const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
      while (!next_started.load() && std::chrono::steady_clock::now() < until) std::this_thread::yield();
      waited_for_it = next_started.load();
    } else if (k == 1) {
      next_started.store(true);
    }
  }
  void Join(int) override {}
  std::atomic<bool> next_started{false};
  bool waited_for_it = false;
};

TEST(Wavefront, AnItemOfTheNextStepRunsWhileOneOfThisStepDoesOnTwoThreads) {
  GraphRunner runner(8, 2);
  WaitForTheNextStep body;
  runner.Wavefront(8, 3, body);
  EXPECT_TRUE(body.waited_for_it);
}

class ThrowingBody final : public engine::WavefrontBody {
 public:
  void Chain(int) override {}
  void Item(int i, int k) override {
    if (i == 3 && k == 2) throw std::runtime_error("item 3 of step 2");
    ran.fetch_add(1);
  }
  void Join(int) override {}
  std::atomic<int> ran{0};
};

TEST(Wavefront, AnExceptionIsRethrownAndTheNextBlockRuns) {
  for (int threads : {1, 2})
  for (bool lanes : {true, false}) {
    GraphRunner runner(10, threads);
    runner.SetWavefrontLanes(lanes);
    ThrowingBody bad;
    EXPECT_THROW(runner.Wavefront(10, 5, bad), std::runtime_error);
    // Item 3's steps 3 and 4 depend on the failed task: they never ran.
    EXPECT_LE(bad.ran.load(), 10 * 5 - 3);
    TicketBody good(10, 5, 3u, 5.0, 5.0);
    runner.Wavefront(10, 5, good);
    EXPECT_EQ(good.Check(), "") << "threads " << threads << (lanes ? " lanes" : " graph");
  }
}

// The lanes' progress needs one lane (wavefront_lanes.h): lane 1 of 3, run alone on this thread,
// runs every task of the block in dependency order, taking (and then owning) the lines dealt to
// lanes 0 and 2; its next block adopts nothing. The other lanes then find the block done.
TEST(WavefrontLanes, OneLaneAloneRunsTheWholeBlockAndOwnsTheLinesItTook) {
  constexpr int n = 10, K = 6;
  HelpFirstPhase nested(3);
  WavefrontLanes lanes(3, &nested);
  lanes.Reserve(n, K);
  std::vector<int> order(n);
  for (int j = 0; j < n; ++j) order[static_cast<std::size_t>(j)] = j;
  std::vector<std::int64_t> cost(n, 0);
  for (int rep = 0; rep < 2; ++rep) {
    TicketBody body(n, K, 11u + static_cast<unsigned>(rep), 0.0, 0.0);
    lanes.Begin(n, K, &body, order.data(), n, cost.data(), false);
    lanes.Run(1);
    lanes.Run(0);
    lanes.Run(2);
    lanes.Finish();
    EXPECT_EQ(body.Check(), "") << "block " << rep;
    // Dealt round robin: lane 1 had items 1, 4, 7; it took the other 7 in the first block only.
    EXPECT_EQ(lanes.adoptions(), n - 3) << "block " << rep;
    for (int i = 0; i < n; ++i) EXPECT_EQ(lanes.owner(i), 1) << "item " << i;
  }
}

class NestedChainBody final : public engine::WavefrontBody {
 public:
  explicit NestedChainBody(engine::ParallelRunner* nested, int K) : nested_(nested), hits_(K * 16) {}
  void Chain(int k) override {
    nested_->ForEach(16, [&](int c) { hits_[static_cast<std::size_t>(k * 16 + c)].fetch_add(1); });
  }
  void Item(int, int) override {}
  void Join(int) override {}
  bool EveryChunkOnce() const {
    return std::all_of(hits_.begin(), hits_.end(), [](const std::atomic<int>& h) { return h.load() == 1; });
  }

 private:
  engine::ParallelRunner* nested_;
  std::vector<std::atomic<int>> hits_;
};

TEST(Wavefront, TheChainsNestedPhaseRunsEveryChunkOnce) {
  for (int threads : {1, 2, 4})
  for (bool lanes : {true, false}) {
    GraphRunner runner(20, threads);
    runner.SetWavefrontLanes(lanes);
    for (int rep = 0; rep < 20; ++rep) {
      NestedChainBody body(runner.Nested(), 9);
      runner.Wavefront(20, 9, body);
      ASSERT_TRUE(body.EveryChunkOnce()) << "threads " << threads << " rep " << rep;
    }
  }
}

}  // namespace
}  // namespace fps::tasks

namespace fps::engine {
namespace {

Scenario FourLegsPipelined() {
  Scenario sc = bench::TautSpreadScenario(4, CouplingKind::kWkc, 100.0);
  sc.analysis.dt_s = 0.01;
  sc.analysis.coupling.pipelined = true;
  sc.analysis.coupling.wavefront = true;
  return sc;
}

// Hull position and every line's top force after each block of `blocks` (steps per block), run by
// StepBlock; with blocks empty, step by step (Step) sampling at the same steps.
std::vector<double> Track(const Scenario& sc, ParallelRunner* runner, const std::vector<int>& blocks,
                          bool by_block) {
  FloatingSystem sys(sc, runner);
  sys.StartDynamics();
  std::vector<double> out;
  auto sample = [&] {
    const Vec3 x = sys.hull_state().position;
    out.insert(out.end(), {x.x(), x.y(), x.z(), sys.time()});
    for (int i = 0; i < sys.num_lines(); ++i)
      for (int c = 0; c < 3; ++c) out.push_back(sys.line_top_force(i)[c]);
  };
  for (int K : blocks) {
    if (by_block) {
      const CoupledBlockReport b = sys.StepBlock(sc.analysis.dt_s, K);
      EXPECT_TRUE(b.last.ok);
      EXPECT_EQ(b.steps, K);
    } else {
      for (int k = 0; k < K; ++k) EXPECT_TRUE(sys.Step(sc.analysis.dt_s).ok);
    }
    sample();
  }
  return out;
}

TEST(WkcWavefront, StepBlockGivesStepsBitsOnEveryRunnerAndThreadCount) {
  const Scenario sc = FourLegsPipelined();
  const std::vector<int> blocks{7, 10, 10, 1, 13, 10};  // the first holds the hull's serial first step
  SerialRunner serial;
  const std::vector<double> ref = Track(sc, &serial, blocks, false);
  ASSERT_EQ(Track(sc, &serial, blocks, true), ref) << "serial runner";
  for (int threads : {1, 2, 4}) {
    tasks::GraphRunner graph(FloatingSystem::RunnerIndices(sc), threads);
    const std::vector<double> got = Track(sc, &graph, blocks, true);
    ASSERT_EQ(got.size(), ref.size());
    for (std::size_t k = 0; k < ref.size(); ++k) ASSERT_EQ(got[k], ref[k]) << "threads " << threads << " at " << k;
  }
}

TEST(WkcWavefront, ALineFailingInsideABlockGivesTheStepByStepReport) {
  // The lines' Newton allowed 4 iterations and no cut: step 1 (the first after the hull's serial
  // first step, so the wavefront's step 0) fails, while the other lines' tasks of the next steps
  // may already run; their results must not leak into the report or the counts. (No allowance makes
  // this case fail later: its hardest step is the first after the catenary start.)
  Scenario sc = FourLegsPipelined();
  sc.analysis.line_newton.max_iterations = 4;
  sc.analysis.line_newton.max_step_cuts = 0;
  SerialRunner serial;
  int fail_step = -1;
  CoupledStepReport ref;
  long ref_iterations = 0;
  {
    FloatingSystem sys(sc, &serial);
    sys.StartDynamics();
    for (int s = 0; s < 100 && fail_step < 0; ++s) {
      ref = sys.Step(sc.analysis.dt_s);
      ref_iterations += ref.newton_iterations;
      if (!ref.ok) fail_step = s;
    }
  }
  ASSERT_EQ(fail_step, 1);
  ASSERT_GE(ref.failed_line, 0);
  for (int threads : {1, 2, 4}) {
    tasks::GraphRunner graph(FloatingSystem::RunnerIndices(sc), threads);
    FloatingSystem sys(sc, &graph);
    sys.StartDynamics();
    const int K = fail_step + 9;  // one block through the failure and beyond
    const CoupledBlockReport b = sys.StepBlock(sc.analysis.dt_s, K);
    EXPECT_FALSE(b.last.ok);
    EXPECT_EQ(b.steps, fail_step) << "threads " << threads;
    EXPECT_EQ(b.last.failed_line, ref.failed_line);
    EXPECT_EQ(b.last.failed_node, ref.failed_node);
    EXPECT_EQ(b.last.result.iterations, ref.result.iterations);
    EXPECT_EQ(b.last.result.residual_norm, ref.result.residual_norm);
    EXPECT_EQ(b.newton_iterations, ref_iterations);
  }
}

TEST(WkcWavefront, TheRecorderKeepsEachBlockStepAsAPhaseInDependencyOrder) {
  const Scenario sc = FourLegsPipelined();
  const std::vector<int> blocks{5, 10, 10};
  SerialRunner serial;
  const std::vector<double> ref = Track(sc, &serial, blocks, false);
  const int indices = FloatingSystem::RunnerIndices(sc);  // 4 lines + the hull's task
  tasks::GraphRunner graph(indices, 2);
  tasks::TaskRecorder rec(&graph, indices, 64);
  rec.BeginStep();  // one recorder step around everything: phases_in_step counts the block steps
  ASSERT_EQ(Track(sc, &rec, blocks, true), ref);
  rec.EndStep();
  // Block 1: the hull's serial first step's phase (5 tasks), then 4 wavefront phases; blocks 2, 3:
  // 10 each.
  ASSERT_EQ(rec.phases_started(), 1 + 4 + 10 + 10);
  const int n = 4;
  for (std::int64_t b : {std::int64_t{5}, std::int64_t{15}}) {  // the first phase of blocks 2 and 3
    for (int k = 0; k < 10; ++k) {
      const tasks::PhaseRecord* p = rec.phase(b + k);
      ASSERT_NE(p, nullptr);
      EXPECT_STREQ(p->label, "wavefront");
      ASSERT_EQ(p->n, n + 1);
      EXPECT_EQ(p->state, tasks::PhaseState::kDone);
      const auto ev = rec.events(b + k);
      for (int i = 0; i <= n; ++i) ASSERT_TRUE(ev[static_cast<std::size_t>(i)].done()) << "k " << k << " i " << i;
      if (k == 0) continue;
      const auto before = rec.events(b + k - 1);
      for (int i = 1; i <= n; ++i) {
        // Item i after its own step before and after the chain of the step before.
        EXPECT_GE(ev[static_cast<std::size_t>(i)].start_ns, before[static_cast<std::size_t>(i)].end_ns);
        EXPECT_GE(ev[static_cast<std::size_t>(i)].start_ns, before[0].end_ns);
        // The chain of this step after every item of the step before (through the join).
        EXPECT_GE(ev[0].start_ns, before[static_cast<std::size_t>(i)].end_ns);
      }
    }
  }
  // Every nested phase belongs to a chain: the hull's task (index 0) of its outer phase ran it.
  int nested_in_wave = 0;
  for (std::int64_t q = rec.oldest_nested(); q < rec.nested_started(); ++q) {
    const tasks::NestedPhaseRecord* np = rec.nested_phase(q);
    ASSERT_NE(np, nullptr);
    ASSERT_GE(np->outer_phase, 0);
    const auto outer = rec.events(np->outer_phase);
    EXPECT_GE(np->begin_ns, outer[0].start_ns);
    EXPECT_LE(np->end_ns, outer[0].end_ns);
    if (np->outer_phase >= 1) ++nested_in_wave;
  }
  // The accept's phase (radiation blocks beside the time-only loads) in each of the 24 wavefront
  // steps; this hull has no Morison members, so its RK4 stages start none.
  EXPECT_EQ(nested_in_wave, 24);
  // The busy-time accounting at 2 threads: on each thread slot the items and the nested chunks
  // never overlap (a chunk a thread serves runs before or after its items' bodies, never inside;
  // the chain's own event contains the chunks it claims itself, so it is left out), and the busy
  // time is at most threads × the wall time of the recorded span.
  std::vector<std::vector<std::pair<std::int64_t, std::int64_t>>> by_slot(8);
  std::int64_t first = -1, last = -1, busy = 0;
  auto add = [&](const tasks::TaskEvent& e) {
    ASSERT_TRUE(e.done());
    ASSERT_GE(e.slot, 0);
    ASSERT_LT(e.slot, 8);
    by_slot[static_cast<std::size_t>(e.slot)].push_back({e.start_ns, e.end_ns});
    first = first < 0 ? e.start_ns : std::min(first, e.start_ns);
    last = std::max(last, e.end_ns);
    busy += e.duration_ns();
  };
  for (std::int64_t q = 1; q < rec.phases_started(); ++q) {
    const auto ev = rec.events(q);
    for (std::size_t i = 1; i < ev.size(); ++i) add(ev[i]);
  }
  for (std::int64_t q = rec.oldest_nested(); q < rec.nested_started(); ++q)
    if (rec.nested_phase(q)->outer_phase >= 1)
      for (const tasks::TaskEvent& e : rec.nested_events(q)) add(e);
  for (auto& v : by_slot) {
    std::sort(v.begin(), v.end());
    for (std::size_t k = 1; k < v.size(); ++k) ASSERT_GE(v[k].first, v[k - 1].second) << "overlap on a slot";
  }
  EXPECT_LE(busy, 2 * (last - first));
}

TEST(WkcWavefront, NoAllocationInTheTimeLoopOnceReserved) {
  // One thread (the serial runner and the oneTBB graph): at more threads the first line task a
  // worker runs grows that thread's wave-sampling buffer once (airy_waves.cc, a thread_local), at
  // whichever block it first takes one: not a per-step allocation, but not deterministic to count.
  const Scenario sc = FourLegsPipelined();
  SerialRunner serial;
  tasks::GraphRunner graph(FloatingSystem::RunnerIndices(sc), 1);
  for (ParallelRunner* runner : {static_cast<ParallelRunner*>(&serial), static_cast<ParallelRunner*>(&graph)}) {
    FloatingSystem sys(sc, runner);
    sys.StartDynamics();
    sys.ReserveBlock(10);
    sys.StepBlock(sc.analysis.dt_s, 10);  // the first step integrates the hull serially first
    g_allocations = 0;
    g_counting = true;
    for (int b = 0; b < 4; ++b) sys.StepBlock(sc.analysis.dt_s, 10);
    g_counting = false;
    // oneTBB allocates its graph tasks from its own pools (not operator new); ours allocate nothing.
    EXPECT_EQ(g_allocations.load(), 0) << (runner == &serial ? "serial runner" : "graph runner");
  }
}

}  // namespace
}  // namespace fps::engine
