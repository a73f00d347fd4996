// BM_WavefrontPredict (issue 7; docs/performance.md §32): is the 16-core target (E >= 85 % for the
// 63-line case study) reachable by a BARRIER-FREE schedule of the pipelined weak coupling?
//
// Records the CLASSIC case study (scenarios/case_study/semisub_63.yaml, WkC, Δt = 0.01 s: run from
// the source tree or set FPS_CASE_STUDY_DIR) as BM_SchedulePredict's system 1 does (20 warm steps,
// 40 recorded on GraphRunner(63, 1) under the TaskRecorder, 20 on the static runner; overheads fitted
// in situ, 6 µs wake-up per phase unless FPS_SCHEDULE_WAKE_US: bench/support/schedule_recording.h),
// takes the typical step and builds the pipelined step from it with tasks::OverlapChain: the hull's
// recorded phases as the chain, the line phase's tasks as the lines, the step's last serial part as
// the reduction R: system:1, as for §27's what-if. system:2 records the pipelined case study as
// built (§33: the hull as task 0 of its phase, its radiation blocks, time-only loads and members'
// chunks as nested phases) and takes the chain from those nested phases (RecordedHelpFirstProfiles).
// Then, for P = 1..128:
//   barrier_per_index, barrier_lpt_order: §27's what-if (SimulateOverlappedStep, one phase a step;
//     the lines spawned in index order / heaviest first), for reference;
//   wavefront_<rule>: tasks::SimulateWavefront over K = 40 steps, one per_phase for the 40, under
//     each priority rule (wavefront_sim.h);
//   wavefront_<rule>_nowake: the same without the assumed wake-up (its one per_phase is negligible
//     over 40 steps anyway; shows that).
// Writes wavefront_wkc_63_case_study[_pipelined].csv in $FPS_SCHEDULE_CSV_DIR (default: the working directory),
// every time per STEP (the K-step makespan / K). Counters: E(16), E(32) of the best wavefront rule
// and of the barrier's LPT order, the per-step critical path of the wavefront.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <exception>
#include <functional>
#include <memory>
#include <ctime>
#include <string>
#include <vector>

#include "bench/support/schedule_recording.h"
#include "tasks/graph/graph_runner.h"
#include "tasks/partition/schedule_sim.h"
#include "tasks/partition/wavefront_sim.h"

namespace {

using namespace fps;

std::string CsvDir() {
  const char* d = std::getenv("FPS_SCHEDULE_CSV_DIR");
  return d != nullptr && *d != '\0' ? std::string(d) : std::string(".");
}

class EmptyWave final : public engine::WavefrontBody {
 public:
  void Chain(int) override {}
  void Item(int, int) override {}
  void Join(int) override {}
};

// What one task of the wavefront (on its lanes, the default, or on the graph of a node per task)
// costs more than one task of a ForEach phase, at one thread, with empty bodies, the fastest of 20 alternated rounds each (the least disturbed): a wavefront of
// K = 40 steps of n items (+ chain + join, with priorities) per task, W / (K (n + 2)), against the
// phases' per task with their trigger and join taken out, (P − K E) / (K (n + 1)), P = 40 phases of
// n + 1 tasks, E = one phase of ONE task (its trigger, join and one task: taking all of it out
// makes the phases' task cheaper and the difference larger, so conservative). The simulator
// charges the wavefront's one trigger and join per K steps through per_phase.
double WavefrontExtraTaskSeconds(int n, bool lanes = true) {
  constexpr int K = 40, kRounds = 20;
  tasks::GraphRunner runner(n + 1, 1);
  runner.SetWavefrontLanes(lanes);
  runner.ReserveWavefront(n, K);
  EmptyWave body;
  double w = 1e30, p = 1e30, e = 1e30;
  using Clock = std::chrono::steady_clock;
  auto secs = [](Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); };
  for (int r = 0; r < kRounds; ++r) {
    const auto t0 = Clock::now();
    runner.Wavefront(n, K, body);
    const auto t1 = Clock::now();
    for (int k = 0; k < K; ++k) runner.ForEach(n + 1, [](int) {});
    const auto t2 = Clock::now();
    for (int k = 0; k < K; ++k) runner.ForEach(1, [](int) {});
    const auto t3 = Clock::now();
    w = std::min(w, secs(t0, t1));
    p = std::min(p, secs(t1, t2));
    e = std::min(e, secs(t2, t3) / K);
  }
  return std::max(0.0, w / (static_cast<double>(K) * (n + 2)) - (p - K * e) / (static_cast<double>(K) * (n + 1)));
}

void BM_WavefrontPredict(benchmark::State& state) {
  constexpr int n = 63, kWarm = 20, kSteps = 40, K = 40;
  // system 1: the classic recording (the chain from its hull phases, the acceptance inside line 0);
  // system 2: the pipelined case study as built (§33): the chain is the hull task's nested phases,
  // the acceptance's radiation blocks and the time-only loads among them; the lines are pure lines.
  const int system = static_cast<int>(state.range(0));
  engine::Scenario scenario;
  try {
    scenario = bench::PredictScenario(n, engine::CouplingKind::kWkc, system);
  } catch (const std::exception& e) {
    state.SkipWithError((std::string("cannot load the case study (run from the source tree or set "
                                     "FPS_CASE_STUDY_DIR): ") + e.what()).c_str());
    for (auto _ : state) {
    }
    return;
  }
  for (auto _ : state) {
    const bench::TypicalRecording rec = bench::RecordTypicalStep(scenario, n, kWarm, kSteps);
    const tasks::OverlappedStep step = tasks::OverlapChain(system == 2 ? rec.typical_help : rec.typical, n);
    tasks::OverlappedStep step_lpt = step;  // §27's LPT order: the lines spawned heaviest first
    std::sort(step_lpt.tasks_s.begin(), step_lpt.tasks_s.end(), std::greater<double>());

    const std::string path =
        CsvDir() + (system == 2 ? "/wavefront_wkc_63_case_study_pipelined.csv" : "/wavefront_wkc_63_case_study.csv");
    std::FILE* f = std::fopen(path.c_str(), "w");
    if (f == nullptr) {
      state.SkipWithError(("cannot write " + path).c_str());
      return;
    }
    std::fprintf(f,
                 "variant,cores,steps,step_us,serial_runner_us,speedup,efficiency,critical_path_us,work_bound_us,"
                 "loss_serial_us,loss_overhead_us,loss_idle_us,per_phase_ns,per_spawn_ns,per_task_ns,per_index_ns\n");
    struct Variant {
      std::string name;
      bool wavefront;
      tasks::WavefrontPriority rule;
      bool lpt_order;  // barrier: step_lpt
      bool nowake;
      bool nospawn = false;  // diagnosis: the fan-out free (per_spawn = 0)
      int after_line = -1;   // WavefrontConfig::chain_after_line
      bool barrier = false;  // the wavefront simulator with a barrier per step
      bool split = false;    // step_split: the acceptance moved from line 0 into the chain
      bool extra_task = false;  // step_built: the wavefront runtime's own extra cost per task
      bool graph_extra = false;  // that of the graph of a node per task (step_graph), not the lanes'
      double migration_s = 0.0;  // WavefrontConfig::migration_s
      bool follow = false;       // WavefrontConfig::lanes_follow
      bool chain_owner = false;  // WavefrontConfig::lanes_chain_owner (what-if)
    };
    std::vector<Variant> variants = {{"barrier_per_index", false, tasks::WavefrontPriority::kChainFirstIndex, false, false},
                                     {"barrier_lpt_order", false, tasks::WavefrontPriority::kChainFirstIndex, true, false}};
    const tasks::WavefrontPriority rules[] = {tasks::WavefrontPriority::kChainFirstIndex, tasks::WavefrontPriority::kChainFirstLpt,
                                              tasks::WavefrontPriority::kStepFirstLpt, tasks::WavefrontPriority::kFifo};
    for (tasks::WavefrontPriority r : rules) {
      variants.push_back({std::string("wavefront_") + tasks::WavefrontPriorityName(r), true, r, false, false});
      variants.push_back({std::string("wavefront_") + tasks::WavefrontPriorityName(r) + "_nowake", true, r, false, true});
    }
    variants.push_back({"wavefront_chain_first_lpt_nospawn", true, tasks::WavefrontPriority::kChainFirstLpt, false, false, true});
    // System 2: the runtimes as built. The lanes (§37, the default): chains first, then the oldest
    // step with ownership (kLanes); the graph of a node per task (§36): chains first, then by step,
    // then heaviest first (kChainFirstLpt). Each task pays what it costs more than a phase's task,
    // measured here with empty bodies (extra_task_s, extra_graph_s). "_migrating": a line step on
    // another core than its last costs kMigrationSeconds more (its state from the other core's
    // cache: §37 measured 12.56 against 8.67 µs a step on this machine's two vCPUs when they did not
    // share a cache; on a 16-core machine sharing an L3 it would be less).
    constexpr double kMigrationSeconds = 3.9e-6;
    double extra_task_s = 0.0, extra_graph_s = 0.0;
    if (system == 2) {
      extra_task_s = WavefrontExtraTaskSeconds(n, true);
      extra_graph_s = WavefrontExtraTaskSeconds(n, false);
      // What-if: the lanes with a chain owner (WavefrontConfig::lanes_chain_owner), with the migration cost.
      variants.push_back({"wavefront_chain_owner_migrating", true, tasks::WavefrontPriority::kLanes, false, false});
      variants.back().extra_task = true;
      variants.back().follow = true;
      variants.back().chain_owner = true;
      variants.back().migration_s = kMigrationSeconds;
      // The lanes with their follow rule (the default), without it, and the graph.
      for (int runtime : {0, 1, 2})
        for (bool migrating : {false, true}) {
          const bool graph = runtime == 2;
          variants.push_back({std::string(graph ? "graph_as_built" : "wavefront_as_built") + (runtime == 1 ? "_nofollow" : "") +
                                  (migrating ? "_migrating" : ""),
                              true, graph ? tasks::WavefrontPriority::kChainFirstLpt : tasks::WavefrontPriority::kLanes,
                              false, false});
          variants.back().extra_task = true;
          variants.back().graph_extra = graph;
          variants.back().follow = runtime == 0;
          variants.back().migration_s = migrating ? kMigrationSeconds : 0.0;
        }
    }
    // The hull's acceptance of s_{n+1} (radiation memory) runs in line 0's task in this recording;
    // H(n) needs it. Conservative: H(n) waits for all of L(0, n). Split (an estimate): the
    // acceptance costs what line 0's task has above the median line; that part moves into the
    // chain's first serial part, line 0 keeps the median.
    // (System 2 has the acceptance on its chain already: none of these.)
    if (system == 1) {
      for (tasks::WavefrontPriority r : {tasks::WavefrontPriority::kChainFirstLpt, tasks::WavefrontPriority::kStepFirstLpt})
        variants.push_back({std::string("wavefront_") + tasks::WavefrontPriorityName(r) + "_after_line0", true, r, false,
                            false, false, 0});
      variants.push_back({"wavefront_chain_first_lpt_accept_split", true, tasks::WavefrontPriority::kChainFirstLpt,
                          false, false, false});
      variants.back().split = true;
      variants.push_back({"barrier_lpt_order_after_line0", true, tasks::WavefrontPriority::kChainFirstLpt, false,
                          false, false, 0});
      variants.back().barrier = true;
    }
    tasks::OverlappedStep step_split = step;
    if (system == 1) {
      std::vector<double> sorted = step.tasks_s;
      std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
      const double accept = std::max(0.0, step.tasks_s[0] - sorted[sorted.size() / 2]);
      step_split.tasks_s[0] -= accept;
      if (step_split.chain.empty()) step_split.chain_tail_s += accept;
      else step_split.chain[0].serial_before_s += accept;
      state.counters["accept_split_us"] = 1e6 * accept;
    }
    // As built: each of the graph's tasks (the lines, the chain's node, the join) costs
    // extra_task_s more than the recording's phase tasks (its nested chunks are claims, not graph
    // tasks: they keep their costs); the efficiency stays against the serial runner's step.
    auto built = [&](double extra) {
      tasks::OverlappedStep b = step;
      for (double& t : b.tasks_s) t += extra;
      b.chain_tail_s += extra;
      b.serial_after_s += extra;
      return b;
    };
    const tasks::OverlappedStep step_built = built(extra_task_s), step_graph = built(extra_graph_s);
    double p2_makespan[2][2] = {};  // [graph][migrating] at 2 cores
    double best_e16 = 0.0, best_e32 = 0.0, barrier_e16 = 0.0, barrier_e32 = 0.0, cp_step = 0.0;
    for (const Variant& v : variants) {
      for (int P = 1; P <= 128; P += P < 32 ? 1 : P < 64 ? 8 : 32) {
        tasks::SimOverheads o = rec.overheads;
        if (P == 1 || v.nowake) o.per_phase_s = rec.base1;  // no second thread to wake
        if (v.nospawn) o.per_spawn_s = 0.0;
        tasks::SimResult r;
        int steps = 1;
        if (v.wavefront) {
          tasks::WavefrontConfig c;
          c.cores = P;
          c.overheads = o;
          c.priority = v.rule;
          c.chain_after_line = v.after_line;
          c.barrier_per_step = v.barrier;
          c.migration_s = v.migration_s;
          c.lanes_follow = v.follow;
          c.lanes_chain_owner = v.chain_owner;
          r = tasks::SimulateWavefront(
              v.split ? step_split : v.extra_task ? (v.graph_extra ? step_graph : step_built) : step, K, c);
          steps = K;
          if (v.extra_task) {  // against the serial runner's step, without the graph's extra costs
            r.serial_runner_s = K * step.SerialRunnerSeconds();
            r.speedup = r.serial_runner_s / r.makespan_s;
            r.efficiency = r.speedup / P;
          }
        } else {
          tasks::SimConfig c;
          c.strategy = tasks::Strategy::kPerIndex;
          c.cores = P;
          c.overheads = o;
          r = tasks::SimulateOverlappedStep(v.lpt_order ? step_lpt : step, c);
        }
        const double u = 1e6 / steps;  // per step, µs
        std::fprintf(f, "%s,%d,%d,%.3f,%.3f,%.4f,%.4f,%.3f,%.3f,%.3f,%.3f,%.3f,%.0f,%.0f,%.0f,%.0f\n", v.name.c_str(), P,
                     steps, u * r.makespan_s, u * r.serial_runner_s, r.speedup, r.efficiency, u * r.critical_path_s,
                     u * r.work_bound_s, u * r.loss_serial_s, u * r.loss_overhead_s, u * r.loss_idle_s,
                     1e9 * o.per_phase_s, 1e9 * o.per_spawn_s, 1e9 * o.per_task_s, 1e9 * o.per_index_s);
        const bool main_rule =
            v.wavefront && !v.nowake && !v.nospawn && !v.barrier && !v.split && !v.extra_task && v.after_line < 0;
        if (v.chain_owner) {
          if (P == 16) state.counters["chain_owner_migrating_E16_pct"] = 100 * r.efficiency;
          if (P == 16) state.counters["chain_owner_migrating_moves_per_step_16"] = static_cast<double>(r.migrations) / K;
        } else if (v.extra_task) {
          const std::string key = std::string(v.graph_extra ? "graph" : "as_built") +
                                  (!v.graph_extra && !v.follow ? "_nofollow" : "") + (v.migration_s > 0.0 ? "_migrating" : "");
          if (P == 16) state.counters[key + "_E16_pct"] = 100 * r.efficiency;
          if (P == 16 && v.migration_s > 0.0) state.counters[key + "_moves_per_step_16"] = static_cast<double>(r.migrations) / K;
          if (P == 32) state.counters[key + "_E32_pct"] = 100 * r.efficiency;
          if (P == 2 && (v.graph_extra || v.follow)) p2_makespan[v.graph_extra ? 1 : 0][v.migration_s > 0.0 ? 1 : 0] = r.makespan_s;
        }
        if (main_rule && P == 16 && r.efficiency > best_e16) {
          best_e16 = r.efficiency;
          cp_step = u * r.critical_path_s;
        }
        if (main_rule && P == 32) best_e32 = std::max(best_e32, r.efficiency);
        if (v.lpt_order && P == 16) barrier_e16 = r.efficiency;
        if (v.lpt_order && P == 32) barrier_e32 = r.efficiency;
      }
    }
    std::fclose(f);
    if (system == 2) {
      state.counters["wavefront_extra_task_ns"] = 1e9 * extra_task_s;
      state.counters["graph_extra_task_ns"] = 1e9 * extra_graph_s;
      // At 2 cores, the graph's makespan over the lanes': against the measured ratio (§37).
      state.counters["P2_graph_over_lanes"] = p2_makespan[1][0] / p2_makespan[0][0];
      state.counters["P2_graph_over_lanes_migrating"] = p2_makespan[1][1] / p2_makespan[0][1];
    }
    state.counters["wavefront_E16_pct"] = 100 * best_e16;
    state.counters["wavefront_E32_pct"] = 100 * best_e32;
    state.counters["barrier_lpt_E16_pct"] = 100 * barrier_e16;
    state.counters["barrier_lpt_E32_pct"] = 100 * barrier_e32;
    state.counters["wavefront_cp_step_us"] = cp_step;
    state.counters["serial_runner_step_us"] = 1e6 * step.SerialRunnerSeconds();
    state.counters["typical_of_steps"] = rec.typical_of;
    // The parts of the per-step cycles (§32), with their overheads: the chain H(n) (its parts, per
    // stage the heaviest chunk, one spawn per stage with chunks), the heaviest line, the reduction,
    // and the fan-out of the L(., n+1) that H(n)'s tail readies (n spawns on one core).
    const tasks::SimOverheads& o = rec.overheads;
    const double tc = o.per_task_s + o.per_index_s;
    double chain = tc + step.chain_tail_s;
    for (const tasks::StepProfile::Phase& st : step.chain) {
      chain += tc + st.serial_before_s;
      if (!st.cost_s.empty()) chain += o.per_spawn_s + tc + *std::max_element(st.cost_s.begin(), st.cost_s.end());
    }
    state.counters["chain_us"] = 1e6 * chain;
    state.counters["heaviest_line_us"] = 1e6 * (o.per_spawn_s + tc + *std::max_element(step.tasks_s.begin(), step.tasks_s.end()));
    state.counters["reduction_us"] = 1e6 * (tc + step.serial_after_s);
    state.counters["fanout_us"] = 1e6 * n * o.per_spawn_s;
    double lines = 0.0;
    for (double c : step.tasks_s) lines += c;
    state.counters["lines_work_us"] = 1e6 * lines;
    // Which line is the heaviest, and by how much (the wavefront's per-step bound at many cores).
    std::vector<double> sorted = step.tasks_s;
    std::sort(sorted.begin(), sorted.end(), std::greater<double>());
    state.counters["heaviest_line_index"] =
        static_cast<double>(std::max_element(step.tasks_s.begin(), step.tasks_s.end()) - step.tasks_s.begin());
    state.counters["second_line_us"] = 1e6 * sorted[1];
    state.counters["median_line_us"] = 1e6 * sorted[sorted.size() / 2];
    state.SetLabel(path);
  }
}
BENCHMARK(BM_WavefrontPredict)->ArgName("system")->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->Iterations(1);

// BM_WavefrontOverhead (docs/performance.md §36, §37): what the wavefront runtimes cost, measured
// side by side in one process. Five copies of the pipelined case study (63 lines, the ramp
// shortened to 5 s, started from the catenary, warmed up over warm_s seconds), each on its own
// runner, advanced in turns of kBlock = 50 steps (the case study's output interval, 0.5 s: the
// block the CLI runs as one wavefront), kTurns turns each, the order of the five rotating per turn,
// each turn timed by the process's CPU clock:
//   serial:     Step() on the SerialRunner (the reference: no graph at all);
//   phases:     Step() on GraphRunner(64, 1): one flow-graph phase a step (analysis.coupling.wavefront
//               false, the §33 runtime);
//   wave:       StepBlock(50) on GraphRunner(64, 1): the wavefront on its lanes (the default, §37);
//   wave_graph: the same on the graph of a node per task with node priorities (§36,
//               SetWavefrontLanes(false));
//   wave_fifo:  that graph without priorities (SetWavefrontPriorities(false)).
// threads:2 runs the graph runners at 2 threads and times every turn by the wall clock (the serial
// runner is still one thread): when this machine's two vCPUs give one core of throughput, that
// shows what the runtimes' waits and spins cost when they share a core; when they give two, the
// speedups. Counters: µs per step of each (CPU at one thread, wall at two), the ratios to serial
// (the scheduling overhead of each runtime at one thread), and same_bits = 1 when the five hull
// tracks (the hull's position after every turn) are bit-identical.
void BM_WavefrontOverhead(benchmark::State& state) {
  const int threads = static_cast<int>(state.range(1));
  constexpr int kBlock = 50, kTurns = 40;
  constexpr int kVariants = 6;
  const char* names[kVariants] = {"serial", "phases", "wave", "wave_graph", "wave_fifo", "wave_nofollow"};
  engine::SerialRunner serial;
  std::unique_ptr<tasks::GraphRunner> graph[kVariants];
  std::unique_ptr<engine::FloatingSystem> sys[kVariants];
  try {
    engine::Scenario sc = bench::PredictScenario(63, engine::CouplingKind::kWkc, 2);  // pipelined
    sc.analysis.ramp_s = 5.0;
    const int indices = engine::FloatingSystem::RunnerIndices(sc);
    for (int v = 0; v < kVariants; ++v) {
      engine::ParallelRunner* r = &serial;
      if (v > 0) {
        graph[v] = std::make_unique<tasks::GraphRunner>(indices, threads);
        if (v == 3 || v == 4) graph[v]->SetWavefrontLanes(false);
        if (v == 4) graph[v]->SetWavefrontPriorities(false);
        if (v == 5) graph[v]->SetWavefrontFollow(false);
        r = graph[v].get();
      }
      engine::Scenario s = sc;
      s.analysis.coupling.wavefront = v >= 2;
      sys[v] = std::make_unique<engine::FloatingSystem>(s, r);
    }
  } catch (const std::exception& e) {
    state.SkipWithError((std::string("cannot load the case study (run from the source tree or set "
                                     "FPS_CASE_STUDY_DIR): ") + e.what()).c_str());
    for (auto _ : state) {
    }
    return;
  }
  const double dt = sys[0]->scenario().analysis.dt_s;
  const int warm_blocks = static_cast<int>(std::lround(state.range(0) / dt)) / kBlock;
  for (int v = 0; v < kVariants; ++v) {
    sys[v]->StartDynamics();
    sys[v]->ReserveBlock(kBlock);
  }
  auto turn = [&](int v) {
    if (v >= 2) return sys[v]->StepBlock(dt, kBlock).last.ok;
    bool ok = true;
    for (int k = 0; k < kBlock; ++k) ok = sys[v]->Step(dt).ok && ok;
    return ok;
  };
  for (int b = 0; b < warm_blocks; ++b)
    for (int v = 0; v < kVariants; ++v)
      if (!turn(v)) state.SkipWithError("a step failed in the warm-up");
  auto cpu = [] {
    timespec t{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
  };
  auto wall = [] { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); };
  for (auto _ : state) {
    double secs[kVariants] = {};
    bool same = true;
    for (int t = 0; t < kTurns; ++t) {
      for (int j = 0; j < kVariants; ++j) {
        const int v = (j + t) % kVariants;
        const double c0 = threads == 1 ? cpu() : wall();
        if (!turn(v)) state.SkipWithError("a step failed");
        secs[v] += (threads == 1 ? cpu() : wall()) - c0;
      }
      for (int v = 1; v < kVariants; ++v) same = same && sys[v]->hull_state().position == sys[0]->hull_state().position;
    }
    const double steps = static_cast<double>(kTurns) * kBlock;
    for (int v = 0; v < kVariants; ++v) {
      state.counters[std::string(names[v]) + "_us"] = 1e6 * secs[v] / steps;
      if (v > 0) state.counters[std::string(names[v]) + "_over_serial"] = secs[v] / secs[0];
    }
    state.counters["wave_over_phases"] = secs[2] / secs[1];
    state.counters["wave_graph_over_phases"] = secs[3] / secs[1];
    state.counters["wave_over_nofollow"] = secs[2] / secs[5];
    state.counters["same_bits"] = same ? 1.0 : 0.0;
  }
}
BENCHMARK(BM_WavefrontOverhead)
    ->Args({5, 1})
    ->Args({5, 2})
    ->ArgNames({"warm_s", "threads"})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);


// BM_WavefrontDispatch/runtime: the runtime's own cost with empty bodies at one thread, per step of
// 63 items (+ the chain and the join): runtime 0, 50 ForEach phases of 64 tasks (the per-step
// runtime); 1, K = 50 steps as one wavefront on the lanes (the default, §37); 2, on the graph of a
// node per task with node priorities (§36); 3, that graph without priorities.
void BM_WavefrontDispatch(benchmark::State& state) {
  constexpr int n = 63, K = 50;
  tasks::GraphRunner runner(n + 1, 1);
  const int runtime = static_cast<int>(state.range(0));
  runner.SetWavefrontLanes(runtime == 1);
  runner.SetWavefrontPriorities(runtime != 3);
  runner.ReserveWavefront(n, K);
  EmptyWave body;
  for (auto _ : state) {
    if (runtime > 0) {
      runner.Wavefront(n, K, body);
    } else {
      for (int k = 0; k < K; ++k) runner.ForEach(n + 1, [](int) {});
    }
  }
  state.counters["us_per_step"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * K, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_WavefrontDispatch)->DenseRange(0, 3)->ArgNames({"runtime"})->Unit(benchmark::kMicrosecond);

}  // namespace
