// The nested phase served first (tasks/graph/help_first_phase.h, docs/performance.md §33): its
// claim protocol, its use inside a runner's phase, its recording, the pipelined weak coupling on it,
// and the simulation of its schedule (SimulateHelpFirstStep).
#include <algorithm>
#include <atomic>
#include <chrono>
#include <numeric>
#include <random>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "engine/coupling/floating_system.h"
#include "engine/hull/radiation.h"
#include "engine/io/scenario_loader.h"
#include "tasks/graph/graph_runner.h"
#include "tasks/graph/help_first_phase.h"
#include "tasks/observe/chrome_trace_writer.h"
#include "tasks/observe/task_recorder.h"
#include "tasks/partition/partitioned_runner.h"
#include "tasks/partition/recorded_profile.h"
#include "tasks/partition/schedule_sim.h"

namespace fps {
namespace {

using tasks::HelpFirstPhase;

// Spins until flag is set or the deadline passes (a test that would otherwise hang fails instead).
bool WaitFor(const std::atomic<bool>& flag, double seconds) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (!flag.load(std::memory_order_acquire))
    if (std::chrono::steady_clock::now() > end) return false;
  return true;
}

TEST(HelpFirstPhase, AnotherThreadsHelpRunsAnIndexTheCallerCannotReach) {
  // The caller claims index 0 first, and body(0) holds it until index 1 has run: only the helper
  // thread's Help() can run index 1, so the phase completes only through the protocol.
  HelpFirstPhase phase(2);
  std::atomic<bool> stop{false}, one_ran{false};
  std::thread helper([&] {
    while (!stop.load(std::memory_order_acquire)) phase.Help();
  });
  std::vector<int> ran(2, 0);
  bool waited = false;
  phase.ForEach(2, [&](int i) {
    ++ran[i];
    if (i == 0) waited = WaitFor(one_ran, 20.0);
    if (i == 1) one_ran.store(true, std::memory_order_release);
  });
  stop.store(true, std::memory_order_release);
  helper.join();
  EXPECT_TRUE(waited);
  EXPECT_EQ(ran[0], 1);
  EXPECT_EQ(ran[1], 1);
  EXPECT_EQ(phase.helped(), 1);
}

TEST(HelpFirstPhase, EveryIndexOnceAcrossManyPhasesWithConcurrentHelpers) {
  // Phases of 1..17 indices, one after another, while three threads call Help() without pause: a
  // helper that read one phase's fields and claimed in another (the race the idle word and the
  // generation exclude) would run an index twice, run one beyond n, or use a stale body (the
  // phase's tag is checked in the body).
  HelpFirstPhase phase(4);
  std::atomic<bool> stop{false};
  std::vector<std::thread> helpers;
  for (int h = 0; h < 3; ++h)
    helpers.emplace_back([&] {
      while (!stop.load(std::memory_order_acquire)) phase.Help();
    });
  constexpr int kPhases = 20000, kMaxN = 17;
  std::vector<std::atomic<int>> count(kMaxN);
  std::atomic<int> wrong_tag{0};
  int bad = 0;
  for (int p = 0; p < kPhases; ++p) {
    const int n = 1 + p % kMaxN;
    for (auto& c : count) c.store(0, std::memory_order_relaxed);
    const int tag = p;
    phase.ForEach(n, [&count, &wrong_tag, tag, p](int i) {
      if (tag != p) wrong_tag.fetch_add(1);
      count[i].fetch_add(1, std::memory_order_relaxed);
    });
    for (int i = 0; i < kMaxN; ++i)
      if (count[i].load() != (i < n ? 1 : 0)) ++bad;
  }
  stop.store(true, std::memory_order_release);
  for (auto& t : helpers) t.join();
  EXPECT_EQ(bad, 0);
  EXPECT_EQ(wrong_tag.load(), 0);
}

TEST(HelpFirstPhase, AnExceptionIsRethrownAfterEveryOtherIndexRan) {
  HelpFirstPhase phase(1);
  std::vector<int> ran(8, 0);
  EXPECT_THROW(phase.ForEach(8,
                             [&](int i) {
                               ++ran[i];
                               if (i == 3) throw std::runtime_error("chunk 3");
                             }),
               std::runtime_error);
  for (int i = 0; i < 8; ++i) EXPECT_EQ(ran[i], 1) << i;
  // The phase is usable again, without the old error.
  int sum = 0;
  phase.ForEach(4, [&](int i) { sum += i; });
  EXPECT_EQ(sum, 6);
}

TEST(HelpFirstPhase, NestedInsideGraphAndPartitionedRunnersAtOneToFourThreads) {
  // The use the engine makes of it: task 0 of an outer phase runs 4 nested phases of 16 chunks;
  // every chunk once, the other tasks untouched, for each runner and thread count.
  for (int threads : {1, 2, 4}) {
    tasks::GraphRunner graph(33, threads);
    tasks::PartitionedRunner blocks(33, threads, tasks::PartitionOptions{tasks::Strategy::kStaticBlocks});
    for (engine::ParallelRunner* outer : {static_cast<engine::ParallelRunner*>(&graph),
                                          static_cast<engine::ParallelRunner*>(&blocks)}) {
      engine::ParallelRunner* nested = outer->Nested();
      ASSERT_NE(nested, nullptr);
      for (int rep = 0; rep < 50; ++rep) {
        std::vector<std::atomic<int>> chunk(4 * 16);
        std::vector<int> task(33, 0);
        outer->ForEach(33, [&](int i) {
          ++task[i];
          if (i != 0) return;
          for (int stage = 0; stage < 4; ++stage)
            nested->ForEach(16, [&](int c) { chunk[stage * 16 + c].fetch_add(1, std::memory_order_relaxed); });
        });
        for (int i = 0; i < 33; ++i) ASSERT_EQ(task[i], 1) << "threads " << threads << " task " << i;
        for (int k = 0; k < 64; ++k) ASSERT_EQ(chunk[k].load(), 1) << "threads " << threads << " chunk " << k;
      }
    }
  }
}

TEST(HelpFirstPhase, TheRecorderKeepsNestedPhasesWithTheirOuterPhase) {
  tasks::GraphRunner graph(5, 2);
  tasks::TaskRecorder rec(&graph, 5, 8);
  ASSERT_NE(rec.Nested(), nullptr);
  engine::SerialRunner serial;
  tasks::TaskRecorder plain(&serial, 5, 8);
  EXPECT_EQ(plain.Nested(), nullptr);  // the serial runner has none
  rec.Nested()->ForEach(2, [](int) {});  // outside any phase
  rec.BeginStep();
  rec.ForEach(5, [&](int i) {
    if (i == 0)
      for (int k = 0; k < 2; ++k) rec.Nested()->ForEach(3, [](int) {});
  });
  rec.EndStep();
  ASSERT_EQ(rec.nested_started(), 3);
  EXPECT_EQ(rec.nested_phase(0)->outer_phase, -1);
  for (std::int64_t q = 1; q <= 2; ++q) {
    const tasks::NestedPhaseRecord* p = rec.nested_phase(q);
    ASSERT_NE(p, nullptr);
    EXPECT_EQ(p->outer_phase, 0);
    EXPECT_EQ(p->n, 3);
    EXPECT_EQ(p->state, tasks::PhaseState::kDone);
    EXPECT_LE(p->begin_ns, p->end_ns);
    for (const tasks::TaskEvent& e : rec.nested_events(q)) {
      EXPECT_TRUE(e.done());
      EXPECT_GE(e.start_ns, p->begin_ns);
      EXPECT_LE(e.end_ns, p->end_ns);
    }
  }
  // In the shape OverlapChain reads: two chain stages of 3, then the 4 line tasks.
  tasks::StepProfile prof;
  ASSERT_TRUE(tasks::RecordedHelpFirstProfile(rec, 0, &prof));
  ASSERT_EQ(prof.phases.size(), 3u);
  EXPECT_EQ(prof.phases[0].cost_s.size(), 3u);
  EXPECT_EQ(prof.phases[1].cost_s.size(), 3u);
  EXPECT_EQ(prof.phases[2].cost_s.size(), 4u);
  const tasks::OverlappedStep step = tasks::OverlapChain(prof, 4);
  EXPECT_EQ(step.chain.size(), 2u);
  // T₁ of the profile: task 0's own duration is split into its serial parts and its chunks.
  const tasks::PhaseRecord& ph = *rec.phase(0);
  const tasks::TaskEvent& t0 = rec.events(0)[0];
  double inside = 0.0;
  for (const auto& st : step.chain) {
    inside += st.serial_before_s;
    for (double c : st.cost_s) inside += c;
  }
  EXPECT_LE(inside + step.chain_tail_s, 1e-9 * static_cast<double>(t0.duration_ns()) + 1e-12);
  EXPECT_GE(step.serial_after_s, 0.0);
  EXPECT_LE(step.serial_after_s, 1e-9 * static_cast<double>(rec.step(0)->end_ns - rec.step(0)->begin_ns -
                                                            (ph.end_ns - ph.begin_ns)) + 1e-12);
}

TEST(HelpFirstPhase, TheChromeTraceShowsEveryNestedChunk) {
  const std::string path = ::testing::TempDir() + "/help_first_trace.json";
  {
    tasks::GraphRunner graph(4, 2);
    tasks::TaskRecorder rec(&graph, 4, 4);  // a ring of 4 phases: the flushes before overwriting run
    tasks::ChromeTraceWriter trace(path);
    rec.AttachTrace(&trace);
    for (int p = 0; p < 10; ++p)
      rec.ForEach(4, [&](int i) {
        if (i == 0) rec.Nested()->ForEach(3, [](int) {});
      });
    trace.Flush(rec);
    EXPECT_EQ(trace.lost_phases(), 0);
  }
  std::FILE* f = std::fopen(path.c_str(), "r");
  ASSERT_NE(f, nullptr);
  std::string text;
  char buf[4096];
  for (std::size_t got; (got = std::fread(buf, 1, sizeof buf, f)) > 0;) text.append(buf, got);
  std::fclose(f);
  int nested = 0;
  for (std::size_t at = 0; (at = text.find("\"cat\":\"nested\"", at)) != std::string::npos; ++at) ++nested;
  EXPECT_EQ(nested, 10 * 3);
  EXPECT_EQ(text.substr(text.size() - 3), "]}\n");
}

// The hull track of the 8-line case study, pipelined, over `steps` steps.
std::vector<double> PipelinedTrack(engine::ParallelRunner* runner, int steps, tasks::TaskRecorder* rec) {
  engine::Scenario sc =
      engine::LoadScenarioFile(std::string(FPS_SOURCE_DIR) + "/scenarios/case_study/semisub_8.yaml");
  sc.analysis.coupling.pipelined = true;
  engine::FloatingSystem sys(sc, runner);
  sys.StartDynamics();
  std::vector<double> out;
  for (int k = 0; k < steps; ++k) {
    if (rec != nullptr) rec->BeginStep();
    const auto r = sys.Step(0.01);
    if (rec != nullptr) rec->EndStep();
    EXPECT_TRUE(r.ok) << "step " << k;
    const auto& s = sys.hull_state();
    for (int c = 0; c < 3; ++c) out.push_back(s.position[c]);
    for (int c = 0; c < 3; ++c) out.push_back(s.euler[c]);
  }
  return out;
}

TEST(HelpFirstPhase, PipelinedCaseStudyRunsItsMembersNestedWithTheSameBits) {
  constexpr int kSteps = 12;
  engine::SerialRunner serial;
  const std::vector<double> ref = PipelinedTrack(&serial, kSteps, nullptr);
  engine::Scenario sc =
      engine::LoadScenarioFile(std::string(FPS_SOURCE_DIR) + "/scenarios/case_study/semisub_8.yaml");
  sc.analysis.coupling.pipelined = true;
  const int indices = engine::FloatingSystem::RunnerIndices(sc);
  ASSERT_EQ(indices, 9);
  for (int threads : {1, 2}) {
    tasks::GraphRunner graph(indices, threads);
    tasks::TaskRecorder rec(&graph, indices, 64);
    const std::vector<double> got = PipelinedTrack(&rec, kSteps, &rec);
    ASSERT_EQ(got.size(), ref.size());
    for (std::size_t k = 0; k < ref.size(); ++k) ASSERT_EQ(got[k], ref[k]) << "threads " << threads << " at " << k;
    // Every step after the first: one outer phase of 9 tasks; inside it, nested, the radiation
    // memory's 8 blocks beside one time-only-loads chunk per hull model, then the hull's 4 RK4
    // stages of its members' 8 chunks (min(16, lines)).
    const std::vector<tasks::StepProfile> prof = tasks::RecordedHelpFirstProfiles(rec);
    ASSERT_GE(prof.size(), static_cast<std::size_t>(kSteps - 1));
    for (std::size_t k = 1; k < prof.size(); ++k) {
      ASSERT_EQ(prof[k].phases.size(), 6u) << "step " << k;
      EXPECT_GT(prof[k].phases[0].cost_s.size(), static_cast<std::size_t>(engine::RadiationMemory::kSumBlocks));
      for (int st = 1; st <= 4; ++st) EXPECT_EQ(prof[k].phases[st].cost_s.size(), 8u);
      EXPECT_EQ(prof[k].phases[5].cost_s.size(), 8u);  // the lines
    }
  }
}

// --- SimulateHelpFirstStep ---

tasks::SimConfig Cores(int p, double spawn = 0.0, double task = 0.0, double index = 0.0, double phase = 0.0) {
  tasks::SimConfig c;
  c.cores = p;
  c.overheads.per_spawn_s = spawn;
  c.overheads.per_task_s = task;
  c.overheads.per_index_s = index;
  c.overheads.per_phase_s = phase;
  return c;
}

TEST(SimulateHelpFirstStep, OneCoreRunsEveryCostAndOverheadInARow) {
  tasks::OverlappedStep s;
  s.chain = {{1.0, {0.5, 0.25}}, {2.0, {}}, {0.5, {1.0, 1.0, 1.0}}};
  s.chain_tail_s = 0.75;
  s.tasks_s = {3.0, 1.0, 2.0};
  s.serial_after_s = 0.5;
  const double spawn = 0.01, task = 0.02, index = 0.03, phase = 0.04;
  const tasks::SimResult r = tasks::SimulateHelpFirstStep(s, Cores(1, spawn, task, index, phase));
  const double t1 = s.SerialRunnerSeconds();
  EXPECT_DOUBLE_EQ(t1, 1.0 + 0.75 + 2.0 + 0.5 + 3.0 + 0.75 + 6.0 + 0.5);
  // n + 1 spawns, n + 1 tasks (task + index), 5 chunks (index), one phase.
  EXPECT_NEAR(r.makespan_s, t1 + 4 * spawn + 4 * (task + index) + 5 * index + phase, 1e-12);
  EXPECT_NEAR(r.loss_serial_s + r.loss_overhead_s + r.loss_idle_s, r.makespan_s - t1, 1e-12);
  EXPECT_NEAR(r.loss_idle_s, 0.0, 1e-12);
}

TEST(SimulateHelpFirstStep, AHandWorkedScheduleOnThreeCores) {
  // No overheads. Core 0 takes the hull's task 0 at t = 0 (serial 1), cores 1 and 2 the line tasks
  // 1 and 2 (cost 2 and 4). At t = 1 the hull core publishes 4 chunks of 1 and claims the first
  // (1-2). At 2 it claims the second (2-3), and core 1, free at 2 with chunks left, claims the third
  // (2-3) before a line task. At 3 the hull core claims the last (3-4); core 1 finds none and takes
  // line 3 (3-6). Core 2 (line 2 until 4) takes line 4 (4-5). The hull core waits for its last
  // chunk (4), runs the tail (4-4.5) and finds no line left: makespan 6.
  tasks::OverlappedStep s;
  s.chain = {{1.0, {1.0, 1.0, 1.0, 1.0}}};
  s.chain_tail_s = 0.5;
  s.tasks_s = {2.0, 4.0, 3.0, 1.0};
  const tasks::SimResult r = tasks::SimulateHelpFirstStep(s, Cores(3));
  EXPECT_DOUBLE_EQ(r.makespan_s, 6.0);
  EXPECT_DOUBLE_EQ(r.serial_runner_s, 1.0 + 4.0 + 0.5 + 10.0);
  // The chain: 1 + its heaviest chunk 1 + 0.5; the heaviest line 4.
  EXPECT_DOUBLE_EQ(r.critical_path_s, 4.0);
  EXPECT_NEAR(r.loss_idle_s, 6.0 - 15.5 / 3, 1e-12);
}

TEST(SimulateHelpFirstStep, ACoreWithNoLineLeftServesTheLaterStages) {
  // Two cores, no overheads. Core 0 takes the hull (serial 1); core 1 its only line (0-0.5), then,
  // no line left, waits for the chain: it claims one chunk of each stage beside the hull core
  // (1-2 and 3-4). Makespan 4; were it done after its line, the hull core alone would take 6.
  tasks::OverlappedStep s;
  s.chain = {{1.0, {1.0, 1.0}}, {1.0, {1.0, 1.0}}};
  s.tasks_s = {0.5};
  const tasks::SimResult r = tasks::SimulateHelpFirstStep(s, Cores(2));
  EXPECT_DOUBLE_EQ(r.makespan_s, 4.0);
  EXPECT_DOUBLE_EQ(r.critical_path_s, 4.0);  // 1 + 1 + 1 + 1: the chain with one chunk a stage
  EXPECT_DOUBLE_EQ(r.sum_max_busy_s, 4.0);   // the hull core: its serial parts and two chunks
}

TEST(SimulateHelpFirstStep, BoundsAndLossesForRandomSteps) {
  std::mt19937 gen(7);
  std::uniform_real_distribution<double> u(0.1, 2.0);
  for (int trial = 0; trial < 200; ++trial) {
    tasks::OverlappedStep s;
    const int stages = 1 + trial % 4;
    for (int st = 0; st < stages; ++st) {
      tasks::StepProfile::Phase ph;
      ph.serial_before_s = u(gen);
      const int m = trial % 5 == 0 ? 0 : 1 + static_cast<int>(gen() % 16);
      for (int c = 0; c < m; ++c) ph.cost_s.push_back(0.1 * u(gen));
      s.chain.push_back(ph);
    }
    s.chain_tail_s = u(gen);
    const int n = 1 + static_cast<int>(gen() % 70);
    for (int j = 0; j < n; ++j) s.tasks_s.push_back(u(gen));
    s.serial_after_s = 0.2 * u(gen);
    for (int P : {1, 2, 3, 8, 16, 64, 128}) {
      const tasks::SimConfig c = Cores(P, 1e-3, 2e-3, 5e-4, 1e-2);
      const tasks::SimResult r = tasks::SimulateHelpFirstStep(s, c);
      EXPECT_GE(r.makespan_s, r.critical_path_s - 1e-12) << trial << " P " << P;
      EXPECT_GE(r.makespan_s, r.work_bound_s - 1e-12) << trial << " P " << P;
      EXPECT_GE(r.makespan_s, r.serial_runner_s / P) << trial << " P " << P;
      EXPECT_NEAR(r.loss_serial_s + r.loss_overhead_s + r.loss_idle_s, r.makespan_s - r.serial_runner_s / P, 1e-9);
      EXPECT_GE(r.loss_idle_s, -1e-9) << trial << " P " << P;
      EXPECT_GE(r.imbalance, 1.0 - 1e-12);
    }
  }
}

}  // namespace
}  // namespace fps
