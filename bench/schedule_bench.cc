// Schedules of the coupled step (issue 7), on the synthetic systems of coupling_bench.cc (a hull on
// N = 8, 16, 30, 63 deep-water taut legs; bench/support/taut_spread.h).
//
// BM_RunnerVsSerial/lines/coupling/runner — scheduling overhead at ONE thread: two identical systems,
//   one on the SerialRunner and one on the runner under test, stepped alternately (so drifts of this
//   shared machine hit both alike), each step timed. Counters: serial_us, runner_us per step and
//   overhead_pct = 100 (runner / serial − 1). Runners: 0 GraphRunner (one task per line), 1 per-index
//   PartitionedRunner (grain 1), 2 static blocks, 3 round robin, 4 LPT (recorder-fed, rebalanced every
//   16 phases), 5 GraphRunner under the TaskRecorder (the cost of observing).
// BM_SchedulePredict/lines/coupling — records 40 steps on GraphRunner(…, 1) under the TaskRecorder
//   (and 20 on the static runner), takes the dispatch overhead IN SITU from those recordings
//   (tasks/observe/dispatch_overhead.h: per phase, per spawned task, per task, per index), adds a
//   wake-up latency per phase for P >= 2 (WakeSeconds below), simulates the TYPICAL recorded step
//   (element-wise median over steps: recorded_profile.h) under every strategy on P = 1..128 cores
//   (tasks/partition/schedule_sim.h) and writes schedule_<coupling>_<lines>.csv (one row per
//   strategy and P) and one row per strategy appended to schedule_summary.csv, in
//   $FPS_SCHEDULE_CSV_DIR (default: the working directory). The 1-thread check is per recorded step
//   (median of (simulated − measured) / measured). It also measures the 2-thread step (per-index
//   graph) beside the 2-core prediction: this machine delivers about one core, so the two are NOT
//   expected to agree. Counters: measured and simulated 1-thread step, predicted speedups, where
//   efficiency falls below 50 %. Argument `system`: 0 the taut spread above, 1 the case study's model
//   of as many lines (scenarios/case_study/semisub_<lines>.yaml, read from $FPS_CASE_STUDY_DIR, default
//   scenarios/case_study under the working directory: run from the source tree): its hull (Morison
//   members, radiation memory, excitation, drift, 200 wave components) and mixed lines. Its files
//   are schedule_<coupling>_<lines>_case_study.csv; both CSVs end with a `system` column. 2: the case
//   study with the pipelined weak coupling (docs/performance.md §28), schedule_wkc_63_case_study_pipelined.csv.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <functional>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <memory>
#include <string>
#include <vector>

#include "bench/support/schedule_recording.h"
#include "bench/support/taut_spread.h"
#include "engine/coupling/floating_system.h"
#include "engine/io/scenario_loader.h"
#include "tasks/graph/graph_runner.h"
#include "tasks/observe/dispatch_overhead.h"
#include "tasks/observe/task_recorder.h"
#include "tasks/partition/partitioned_runner.h"
#include "tasks/partition/recorded_profile.h"
#include "tasks/partition/schedule_sim.h"

namespace {

using namespace fps;
using Clock = std::chrono::steady_clock;

constexpr double kDt = bench::kScheduleDt;  // the recording helpers' step (schedule_recording.h)
using bench::MedianOf;
using bench::PredictScenario;
using bench::RecordSteps;
using bench::WakeSeconds;

const char* CouplingLabel(engine::CouplingKind k) {
  switch (k) {
    case engine::CouplingKind::kWkc: return "wkc";
    case engine::CouplingKind::kStcGlobal: return "stc_global";
    case engine::CouplingKind::kStcCondensed: return "stc_condensed";
    default: return "none";
  }
}

double Seconds(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }

// --- overhead at one thread --------------------------------------------------------------------

struct RunnerUnderTest {
  std::unique_ptr<engine::ParallelRunner> inner;
  std::unique_ptr<tasks::TaskRecorder> recorder;  // when the runner is observed or LPT needs costs
  engine::ParallelRunner* runner() { return recorder ? static_cast<engine::ParallelRunner*>(recorder.get()) : inner.get(); }
};

RunnerUnderTest MakeRunner(int id, int lines, int threads) {
  RunnerUnderTest r;
  using tasks::PartitionOptions;
  using tasks::Strategy;
  switch (id) {
    case 0: r.inner = std::make_unique<tasks::GraphRunner>(lines, threads); break;
    case 1: r.inner = std::make_unique<tasks::PartitionedRunner>(lines, threads, PartitionOptions{Strategy::kPerIndex}); break;
    case 2: r.inner = std::make_unique<tasks::PartitionedRunner>(lines, threads, PartitionOptions{Strategy::kStaticBlocks}); break;
    case 3: r.inner = std::make_unique<tasks::PartitionedRunner>(lines, threads, PartitionOptions{Strategy::kRoundRobin}); break;
    case 4: {
      auto p = std::make_unique<tasks::PartitionedRunner>(lines, threads, PartitionOptions{Strategy::kLpt, 1, 16, 16});
      r.recorder = std::make_unique<tasks::TaskRecorder>(p.get(), lines, 64);
      p->SetCostSource(r.recorder.get());
      r.inner = std::move(p);
      break;
    }
    case 6: {  // the graph of a node per index (GraphRunner's ForEach before its lanes)
      auto g = std::make_unique<tasks::GraphRunner>(lines, threads);
      g->SetForEachLanes(false);
      r.inner = std::move(g);
      break;
    }
    default:
      r.inner = std::make_unique<tasks::GraphRunner>(lines, threads);
      r.recorder = std::make_unique<tasks::TaskRecorder>(r.inner.get(), lines, 1024);
      break;
  }
  return r;
}

const char* RunnerLabel(int id) {
  static const char* names[] = {"graph", "per_index", "static_blocks", "round_robin", "lpt", "graph+recorder",
                                "graph_node_per_index"};
  return names[std::clamp(id, 0, 6)];
}

void BM_RunnerVsSerial(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const auto kind = static_cast<engine::CouplingKind>(state.range(1));
  const int id = static_cast<int>(state.range(2));
  engine::SerialRunner serial;
  RunnerUnderTest rt = MakeRunner(id, n, 1);
  engine::FloatingSystem a(bench::TautSpreadScenario(n, kind), &serial);
  engine::FloatingSystem b(bench::TautSpreadScenario(n, kind), rt.runner());
  a.StartDynamics();
  b.StartDynamics();
  for (int k = 0; k < 20; ++k) {  // past the start transient, caches and threads warm
    a.Step(kDt);
    b.Step(kDt);
  }
  // The two systems compute the same numbers (bit for bit), so each pair of steps is the same work.
  // This machine is shared: a preemption lands in one step of a pair, so the statistic is the MEDIAN
  // over pairs of the ratio, not a ratio of sums.
  std::vector<double> ts, tr, ratio, in_situ;
  long steps = 0;
  tasks::TaskRecorder* rec = id == 5 ? rt.recorder.get() : nullptr;
  for (auto _ : state) {
    // Alternate which goes first, so neither always runs on the other's warm cache.
    const bool serial_first = (steps & 1) == 0;
    double t[2] = {0.0, 0.0};
    for (int pass = 0; pass < 2; ++pass) {
      const bool do_serial = (pass == 0) == serial_first;
      if (!do_serial && rec) rec->BeginStep();
      const auto t0 = Clock::now();
      const engine::CoupledStepReport r = do_serial ? a.Step(kDt) : b.Step(kDt);
      t[do_serial ? 0 : 1] = Seconds(t0, Clock::now());
      if (!do_serial && rec) rec->EndStep();
      if (!r.ok) state.SkipWithError("step failed");
    }
    ts.push_back(t[0]);
    tr.push_back(t[1]);
    ratio.push_back(t[1] / t[0]);
    if (rec) {
      // In situ: the part of the step the runner itself took (phase wall − bodies), over the step.
      const tasks::StepRecord& st = *rec->step(rec->steps_started() - 1);
      double o = 0.0;
      for (std::int64_t p = st.first_phase; p < st.end_phase; ++p) {
        const tasks::PhaseRecord& ph = *rec->phase(p);
        double bodies = 0.0;
        for (const tasks::TaskEvent& e : rec->events(p)) bodies += e.duration_ns();
        o += (ph.end_ns - ph.begin_ns) - bodies;
      }
      in_situ.push_back(o / (st.end_ns - st.begin_ns));
    }
    ++steps;
  }
  state.counters["serial_us"] = 1e6 * MedianOf(ts);
  state.counters["runner_us"] = 1e6 * MedianOf(tr);
  state.counters["overhead_pct"] = 100.0 * (MedianOf(ratio) - 1.0);
  // (every run carries every counter: the CSV reporter needs it; NaN where not measured)
  state.counters["in_situ_pct"] = rec ? 100.0 * MedianOf(in_situ) : std::nan("");
  state.SetLabel(std::string(CouplingLabel(kind)) + " " + RunnerLabel(id));
}

void RunnerArgs(benchmark::internal::Benchmark* b) {
  for (int kind : {static_cast<int>(engine::CouplingKind::kWkc), static_cast<int>(engine::CouplingKind::kStcCondensed)})
    for (int n : {8, 16, 30, 63})
      for (int id = 0; id <= 6; ++id) b->Args({n, kind, id});
  b->ArgNames({"lines", "coupling", "runner"})->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(0.3);
}
BENCHMARK(BM_RunnerVsSerial)->Apply(RunnerArgs);

// --- prediction beyond this machine ---------------------------------------------------------------

std::string CsvDir() {
  const char* d = std::getenv("FPS_SCHEDULE_CSV_DIR");
  return d != nullptr && *d != '\0' ? std::string(d) : std::string(".");
}

// Which loss dominates at this P (schedule_sim.h: makespan − T₁/P = serial + overhead + idle).
const char* Limiter(const tasks::SimResult& r) {
  if (r.loss_serial_s >= r.loss_overhead_s && r.loss_serial_s >= r.loss_idle_s) return "serial_parts";
  if (r.loss_overhead_s >= r.loss_idle_s) return "overhead";
  return r.critical_path_s >= 0.9 * r.makespan_s ? "heaviest_task" : "imbalance";
}

// Fork/join latency of a phase that a second thread must take part in: ForEach(2, 200 µs busy-wait)
// on a 2-thread graph; over the repetitions in which both slots ran a task, the median of (phase
// wall − the longer slot's busy time). `both` returns the fraction of such repetitions (on this
// loaded 2-vCPU machine the calling thread often runs both tasks before the worker wakes up).
double ForkJoinLatency2(int reps, double* both) {
  tasks::GraphRunner g(2, 2);
  tasks::TaskRecorder rec(&g, 2, reps);
  auto spin = [](int) {
    const auto end = Clock::now() + std::chrono::microseconds(200);
    while (Clock::now() < end) {
    }
  };
  for (int k = 0; k < 20; ++k) rec.ForEach(2, spin);
  std::vector<double> lat;
  for (int k = 0; k < reps; ++k) {
    rec.ForEach(2, spin);
    const std::int64_t seq = rec.phases_started() - 1;
    const tasks::PhaseRecord& p = *rec.phase(seq);
    const std::vector<double> busy = tasks::SlotBusy(rec, seq, 2);
    if (busy[0] > 0.0 && busy[1] > 0.0)
      lat.push_back((p.end_ns - p.begin_ns) * 1e-9 - std::max(busy[0], busy[1]));
  }
  *both = static_cast<double>(lat.size()) / reps;
  if (lat.empty()) return 0.0;
  std::nth_element(lat.begin(), lat.begin() + lat.size() / 2, lat.end());
  return lat[lat.size() / 2];
}

// The case study's hull members (MorisonHull) run three of their four evaluations per WkC step as a
// parallel phase of FloatingSystem::kHullStripChunks chunks (the recorded profile has them: the
// phases whose size is not the number of lines); the first stage's runs inside the previous step's
// line phase already (WeakCoupling::SetLookahead, exact). What-if (not implemented in the engine;
// bench/README.md): the other three stages' strip kinematics evaluated at the start-of-step pose, as
// tasks inside the PREVIOUS step's line phase (it knows that pose) — an approximation (the strips'
// kinematics frozen over the step, as the lines' are): the recorded chunks of up to three hull
// phases move into the line phase, the hull phases and their overheads go, their serial gaps (the
// RK4's other work) stay serial.
tasks::StepProfile HullOverlappedWhatIf(const tasks::StepProfile& typical, int lines) {
  tasks::StepProfile p;
  p.serial_after_s = typical.serial_after_s;
  std::vector<double> moved;
  int hull_phases = 0;
  double carry = 0.0;
  for (const tasks::StepProfile::Phase& ph : typical.phases) {
    if (static_cast<int>(ph.cost_s.size()) != lines) {
      carry += ph.serial_before_s;
      if (hull_phases++ < 3) moved.insert(moved.end(), ph.cost_s.begin(), ph.cost_s.end());
      continue;
    }
    tasks::StepProfile::Phase q = ph;
    q.serial_before_s += carry;
    carry = 0.0;
    q.cost_s.insert(q.cost_s.end(), moved.begin(), moved.end());
    moved.clear();
    p.phases.push_back(q);
  }
  p.serial_after_s += carry;
  return p;
}

const char* SystemLabel(int system) {
  return system == 0 ? "taut_spread" : system == 1 ? "case_study" : "case_study_pipelined";
}

void BM_SchedulePredict(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const auto kind = static_cast<engine::CouplingKind>(state.range(1));
  const int system = static_cast<int>(state.range(2));
  engine::Scenario scenario;
  try {
    scenario = PredictScenario(n, kind, system);
  } catch (const std::exception& e) {
    state.SkipWithError((std::string("cannot load the case study (run from the source tree or set "
                                     "FPS_CASE_STUDY_DIR): ") + e.what()).c_str());
    for (auto _ : state) {
    }
    return;
  }
  constexpr int kWarm = 20, kSteps = 40, kMaxCores = 128;
  const int ri = engine::FloatingSystem::RunnerIndices(scenario);  // n, or n + 1 (the pipelined hull's task)
  for (auto _ : state) {
    // oneTBB applies the SMALLEST max_allowed_parallelism of all live global_control objects, so
    // every runner below lives in its own scope: a 1-thread runner alive would cap the 2-thread ones.
    std::vector<tasks::StepProfile> prof, help_prof;
    std::vector<double> wall1;
    bool hull_phases = false;  // the case study's Morison members run as phases of their own
    tasks::DispatchOverhead graph_in_situ, static_in_situ, graph_empty;
    {
      // The recorded run at one thread, one task per line (GraphRunner).
      tasks::GraphRunner graph1(ri, 1);
      tasks::TaskRecorder rec(&graph1, ri, 4096);
      engine::FloatingSystem sys(scenario, &rec);
      sys.StartDynamics();
      for (int k = 0; k < kWarm; ++k) sys.Step(kDt);
      const std::int64_t first_phase = rec.phases_started();
      wall1 = RecordSteps(&sys, &rec, kSteps);
      prof = tasks::RecordedStepProfiles(rec);
      // The pipelined system: the hull's task with its nested phases as the chain (§33).
      if (system == 2) help_prof = tasks::RecordedHelpFirstProfiles(rec);
      hull_phases = sys.hull_build().members != nullptr && kind == engine::CouplingKind::kWkc && system != 2;
      graph_in_situ = tasks::OverheadFromRecording(rec, first_phase, rec.phases_started());
      // For the record: the same fit on empty bodies (it misses the cold-cache part).
      graph_empty = tasks::MeasureDispatchOverhead(&graph1, n, 200);
    }
    {
      // The same work on the static runner (one group per phase at one thread): its gaps between
      // tasks are the per-index part alone, so the graph's extra per-task cost is the difference.
      tasks::PartitionedRunner static1(ri, 1, tasks::PartitionOptions{tasks::Strategy::kStaticBlocks});
      tasks::TaskRecorder rs(&static1, ri, 4096);
      engine::FloatingSystem ss(scenario, &rs);
      ss.StartDynamics();
      for (int k = 0; k < kWarm; ++k) ss.Step(kDt);
      const std::int64_t f0 = rs.phases_started();
      RecordSteps(&ss, &rs, kSteps / 2);
      static_in_situ = tasks::OverheadFromRecording(rs, f0, rs.phases_started());
    }
    double both = 0.0;
    const double fork_join2 = ForkJoinLatency2(400, &both);
    std::vector<double> wall2;
    {
      // The same system at two threads (per-index graph), for the record.
      tasks::GraphRunner graph2(ri, 2);
      tasks::TaskRecorder rec2(&graph2, ri, 4096);
      engine::FloatingSystem sys2(scenario, &rec2);
      sys2.StartDynamics();
      for (int k = 0; k < kWarm; ++k) sys2.Step(kDt);
      wall2 = RecordSteps(&sys2, &rec2, kSteps);
    }

    double base1 = 0.0;
    const tasks::SimOverheads o = bench::FitOverheads(graph_in_situ, static_in_situ, prof, n, &base1);
    const double wake = WakeSeconds();
    int typical_of = 0;
    const tasks::StepProfile typical = tasks::TypicalStep(prof, &typical_of);

    // The 1-thread check: median over steps of (simulated − measured) / measured.
    std::vector<double> err1;
    {
      tasks::SimConfig c1;
      c1.cores = 1;
      c1.overheads = o;
      c1.overheads.per_phase_s = base1;
      for (std::size_t k = 0; k < prof.size() && k < wall1.size(); ++k)
        err1.push_back((tasks::SimulateStep(prof[k], c1).makespan_s - wall1[k]) / wall1[k]);
    }
    const double measured1 = MedianOf(wall1), measured2 = MedianOf(wall2), error1 = MedianOf(err1);

    const std::string dir = CsvDir();
    const std::string path = dir + "/schedule_" + CouplingLabel(kind) + "_" + std::to_string(n) +
                             (system == 0 ? "" : system == 1 ? "_case_study" : "_case_study_pipelined") + ".csv";
    std::FILE* f = std::fopen(path.c_str(), "w");
    const std::string summary_path = dir + "/schedule_summary.csv";
    std::FILE* fsum = std::fopen(summary_path.c_str(), "a");
    if (f == nullptr || fsum == nullptr) {
      state.SkipWithError(("cannot write " + path).c_str());
      if (f) std::fclose(f);
      if (fsum) std::fclose(fsum);
      return;
    }
    std::fprintf(f,
                 "coupling,lines,strategy,cores,step_us,serial_runner_us,speedup,efficiency,imbalance,"
                 "critical_path_us,work_bound_us,serial_part_us,loss_serial_us,loss_overhead_us,loss_idle_us,"
                 "limiter,system\n");
    std::fseek(fsum, 0, SEEK_END);
    if (std::ftell(fsum) == 0)
      std::fprintf(fsum,
                   "coupling,lines,strategy,measured_1t_us,simulated_1t_error_pct,measured_2t_us,simulated_2t_us,"
                   "speedup_8,speedup_32,speedup_128,max_speedup,cores_below_half_efficiency,limiter_there,"
                   "serial_fraction,base_phase_ns,wake_ns,per_spawn_ns,per_task_ns,per_index_ns,fork_join2_ns,both_slots,"
                   "empty_phase_ns,empty_index_ns,typical_of_steps,typical_serial_runner_us,speedup_32_nowake,"
                   "speedup_128_nowake,system\n");
    struct Variant {
      const char* name;
      tasks::Strategy strategy;
      int split;
      bool hull_overlapped = false;  // what-if (case study): the hull's strips inside the line phase
      bool pipelined = false;        // what-if (case study): the hull's chain concurrent with the lines
      bool pipelined_lpt = false;    // ... with the line tasks spawned heaviest first
      // The pipelined system as built (§33): SimulateHelpFirstStep of the recorded hull task and its
      // nested phases (help_first), or the chain-first ideal of SimulateOverlappedStep on the same
      // recording (what-if); both optionally with the line tasks spawned heaviest first (what-if).
      bool help_first = false, nested_chain_first = false;
    };
    std::vector<Variant> variants = {{"per_index", tasks::Strategy::kPerIndex, 1},
                                     {"static_blocks", tasks::Strategy::kStaticBlocks, 1},
                                     {"round_robin", tasks::Strategy::kRoundRobin, 1},
                                     {"lpt", tasks::Strategy::kLpt, 1},
                                     {"per_index_split2", tasks::Strategy::kPerIndex, 2}};
    if (hull_phases) {
      variants.push_back({"per_index_whatif_hull_overlapped", tasks::Strategy::kPerIndex, 1, true});
      variants.push_back({"per_index_whatif_pipelined", tasks::Strategy::kPerIndex, 1, false, true});
      variants.push_back({"lpt_order_whatif_pipelined", tasks::Strategy::kPerIndex, 1, false, true, true});
    }
    const tasks::StepProfile typical_help = tasks::TypicalStep(help_prof);
    // The chains the pipelined rows simulate, stage by stage (the what-if's from the classic step's
    // hull phases, the as-built one from the hull task's nested phases): chain_<file>.csv.
    auto write_chain = [&](const tasks::OverlappedStep& ch, const char* source) {
      const std::string cpath = dir + "/chain_" + CouplingLabel(kind) + "_" + std::to_string(n) + "_" + source + ".csv";
      if (std::FILE* fc = std::fopen(cpath.c_str(), "w")) {
        std::fprintf(fc, "stage,serial_before_us,chunks,chunks_sum_us,chunks_max_us\n");
        for (std::size_t k = 0; k < ch.chain.size(); ++k) {
          const auto& c = ch.chain[k].cost_s;
          double sum = 0.0, mx = 0.0;
          for (double x : c) sum += x, mx = std::max(mx, x);
          std::fprintf(fc, "%zu,%.3f,%zu,%.3f,%.3f\n", k, 1e6 * ch.chain[k].serial_before_s, c.size(), 1e6 * sum, 1e6 * mx);
        }
        double lines = 0.0, mx = 0.0;
        for (double x : ch.tasks_s) lines += x, mx = std::max(mx, x);
        std::fprintf(fc, "tail,%.3f,%zu,%.3f,%.3f\n", 1e6 * ch.chain_tail_s, ch.tasks_s.size(), 1e6 * lines, 1e6 * mx);
        std::fprintf(fc, "serial_after,%.3f,0,0,0\n", 1e6 * ch.serial_after_s);
        std::fclose(fc);
      }
    };
    if (hull_phases) write_chain(tasks::OverlapChain(typical, n), "whatif");
    if (!typical_help.phases.empty()) write_chain(tasks::OverlapChain(typical_help, n), "help_first");
    if (!typical_help.phases.empty()) {
      variants.push_back({"pipelined_help_first", tasks::Strategy::kPerIndex, 1, false, true, false, true});
      variants.push_back({"lpt_order_pipelined_help_first", tasks::Strategy::kPerIndex, 1, false, true, true, true});
      variants.push_back(
          {"lpt_order_whatif_pipelined_chain_first", tasks::Strategy::kPerIndex, 1, false, true, true, false, true});
    }
    for (const Variant& v : variants) {
      // optimistic split: a free interface solve
      const tasks::StepProfile p = v.hull_overlapped ? HullOverlappedWhatIf(typical, n)
                                   : v.split > 1   ? tasks::SplitTasks(typical, v.split, 0.0)
                                                   : typical;
      // The pipelined what-if (SimulateOverlappedStep): the recorded hull phases, their serial parts
      // and the RK4's last serial work as one chain running with the line phase's tasks.
      const bool nested = v.help_first || v.nested_chain_first;
      tasks::OverlappedStep overlapped = nested        ? tasks::OverlapChain(typical_help, n)
                                         : v.pipelined ? tasks::OverlapChain(typical, n)
                                                       : tasks::OverlappedStep{};
      // LPT order (the list-scheduling form of LPT): the line tasks spawned in decreasing order of
      // their cost in this typical step (what the runtime's LPT would take from the last K steps).
      if (v.pipelined_lpt) std::sort(overlapped.tasks_s.begin(), overlapped.tasks_s.end(), std::greater<double>());
      auto simulate = [&](const tasks::SimConfig& cfg) {
        if (v.help_first) return tasks::SimulateHelpFirstStep(overlapped, cfg);
        return v.pipelined ? tasks::SimulateOverlappedStep(overlapped, cfg) : tasks::SimulateStep(p, cfg);
      };
      double sp8 = 0, sp32 = 0, sp128 = 0, sim2 = 0, serial_fraction = 0, max_speedup = 0;
      double sp32_nowake = 0, sp128_nowake = 0;
      int half = 0;
      const char* limiter_half = "-";
      for (int P = 1; P <= kMaxCores; ++P) {
        tasks::SimConfig c;
        c.strategy = v.strategy;
        c.cores = P;
        c.overheads = o;
        if (P == 1) c.overheads.per_phase_s = base1;  // no second thread to wake
        const tasks::SimResult r = simulate(c);
        const char* limiter = Limiter(r);
        std::fprintf(f, "%s,%d,%s,%d,%.3f,%.3f,%.4f,%.4f,%.4f,%.3f,%.3f,%.3f,%.3f,%.3f,%.3f,%s,%s\n", CouplingLabel(kind),
                     n, v.name, P, 1e6 * r.makespan_s, 1e6 * r.serial_runner_s, r.speedup, r.efficiency, r.imbalance,
                     1e6 * r.critical_path_s, 1e6 * r.work_bound_s, 1e6 * r.serial_part_s, 1e6 * r.loss_serial_s,
                     1e6 * r.loss_overhead_s, 1e6 * r.loss_idle_s, limiter, SystemLabel(system));
        if (P == 1) serial_fraction = r.serial_part_s / r.serial_runner_s;
        if (P == 2) sim2 = r.makespan_s;
        if (P == 8) sp8 = r.speedup;
        if (P == 32) sp32 = r.speedup;
        if (P == kMaxCores) {
          sp128 = r.speedup;
          max_speedup = r.serial_runner_s / r.critical_path_s;  // the bound at P = ∞, this grain
        }
        if (P == 32 || P == kMaxCores) {
          // Sensitivity to the assumed wake-up latency: the same step with none.
          tasks::SimConfig c0 = c;
          c0.overheads.per_phase_s = base1;
          (P == 32 ? sp32_nowake : sp128_nowake) = simulate(c0).speedup;
        }
        if (half == 0 && r.efficiency < 0.5) {
          half = P;
          limiter_half = limiter;
        }
      }
      std::fprintf(fsum, "%s,%d,%s,%.2f,%+.3f,%.2f,%.2f,%.3f,%.3f,%.3f,%.3f,%d,%s,%.4f,%.0f,%.0f,%.0f,%.0f,%.0f,%.0f,%.2f,%.0f,%.0f,%d,%.2f,%.3f,%.3f,%s\n",
                   CouplingLabel(kind), n, v.name, 1e6 * measured1, 100 * error1, 1e6 * measured2, 1e6 * sim2, sp8,
                   sp32, sp128, max_speedup, half, limiter_half, serial_fraction, 1e9 * base1, 1e9 * wake, 1e9 * o.per_spawn_s,
                   1e9 * o.per_task_s, 1e9 * o.per_index_s, 1e9 * fork_join2, both, 1e9 * graph_empty.per_phase_s,
                   1e9 * graph_empty.per_index_s, typical_of, 1e6 * typical.SerialRunnerSeconds(), sp32_nowake,
                   sp128_nowake, SystemLabel(system));
      if (v.strategy == tasks::Strategy::kPerIndex && v.split == 1) {
        state.counters["measured_1t_us"] = 1e6 * measured1;
        state.counters["sim_1t_err_pct"] = 100 * error1;
        state.counters["measured_2t_us"] = 1e6 * measured2;
        state.counters["simulated_2t_us"] = 1e6 * sim2;
        state.counters["speedup_32"] = sp32;
        state.counters["speedup_128"] = sp128;
        state.counters["half_eff_cores"] = half;
      }
    }
    std::fclose(f);
    std::fclose(fsum);
    state.counters["fork_join2_us"] = 1e6 * fork_join2;
    state.counters["per_task_ns"] = 1e9 * o.per_task_s;
    state.counters["per_spawn_ns"] = 1e9 * o.per_spawn_s;
    state.SetLabel(path);
  }
}

void PredictArgs(benchmark::internal::Benchmark* b) {
  for (int kind : {static_cast<int>(engine::CouplingKind::kWkc), static_cast<int>(engine::CouplingKind::kStcCondensed),
                   static_cast<int>(engine::CouplingKind::kStcGlobal)})
    for (int n : {8, 16, 30, 63}) b->Args({n, kind, 0});
  b->Args({63, static_cast<int>(engine::CouplingKind::kWkc), 1});  // the case study's 63-line model
  b->Args({63, static_cast<int>(engine::CouplingKind::kWkc), 2});  // ... with the pipelined WkC (§28)
  b->ArgNames({"lines", "coupling", "system"})->Unit(benchmark::kMillisecond)->Iterations(1);
}
BENCHMARK(BM_SchedulePredict)->Apply(PredictArgs);

}  // namespace
