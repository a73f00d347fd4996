#pragma once
// Recording helpers shared by the schedule benchmarks (bench/schedule_bench.cc's BM_SchedulePredict,
// bench/wavefront_bench.cc): the driver's clock, medians over steps, recording steps under the
// TaskRecorder, the assumed wake-up latency, the case-study scenario, and the in-situ fit of the
// dispatch overheads from a graph recording and a static-runner recording. Moved from
// schedule_bench.cc unchanged (RecordedTypicalStep is new: BM_SchedulePredict's recording in one
// call, without its 2-thread and fork/join measurements).
#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <string>
#include <vector>

#include "bench/support/taut_spread.h"
#include "engine/coupling/floating_system.h"
#include "engine/io/scenario_loader.h"
#include "tasks/graph/graph_runner.h"
#include "tasks/observe/dispatch_overhead.h"
#include "tasks/observe/task_recorder.h"
#include "tasks/partition/partitioned_runner.h"
#include "tasks/partition/recorded_profile.h"
#include "tasks/partition/schedule_sim.h"

namespace fps::bench {

using ScheduleClock = std::chrono::steady_clock;
inline constexpr double kScheduleDt = 0.01;

inline double ScheduleSeconds(ScheduleClock::time_point a, ScheduleClock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

inline double MedianOf(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// Records `steps` steps of the system on `rec` (BeginStep/EndStep around each); the wall time of
// each step by the driver's clock.
inline std::vector<double> RecordSteps(engine::FloatingSystem* sys, tasks::TaskRecorder* rec, int steps) {
  std::vector<double> wall;
  for (int k = 0; k < steps; ++k) {
    const auto t0 = ScheduleClock::now();
    rec->BeginStep();
    sys->Step(kScheduleDt);
    rec->EndStep();
    wall.push_back(ScheduleSeconds(t0, ScheduleClock::now()));
  }
  return wall;
}

// The wake-up part of a phase's fork/join on P >= 2 cores. On this loaded 2-vCPU machine the second
// thread seldom takes part in time (ForkJoinLatency2 reports how seldom), so its latency cannot be
// measured reliably here; the predictions use DESIGN.md §3's measured ≈ 6 µs per fan-out/fan-in
// unless FPS_SCHEDULE_WAKE_US says otherwise (bench/README.md shows the sensitivity).
inline double WakeSeconds() {
  const char* w = std::getenv("FPS_SCHEDULE_WAKE_US");
  return (w != nullptr && *w != '\0' ? std::atof(w) : 6.0) * 1e-6;
}

// The system of BM_SchedulePredict: 0 the taut spread, 1 the case study's model of n lines, 2 the
// same with the pipelined weak coupling (one phase a step of n + 1 tasks: the hull's RK4 in task 0,
// its members' chunks as the runner's nested phase, §33).
inline engine::Scenario PredictScenario(int n, engine::CouplingKind kind, int system) {
  if (system == 0) return TautSpreadScenario(n, kind);
  const char* d = std::getenv("FPS_CASE_STUDY_DIR");
  const std::string dir = d != nullptr && *d != '\0' ? std::string(d) : std::string("scenarios/case_study");
  engine::Scenario sc = engine::LoadScenarioFile(dir + "/semisub_" + std::to_string(n) + ".yaml");
  sc.analysis.coupling.kind = kind;
  sc.analysis.coupling.pipelined = system == 2;  // docs/performance.md §28
  sc.analysis.dt_s = kScheduleDt;
  return sc;
}

// In situ at one thread, per phase: graph = base + n spawns, static runner = base + 1 spawn
// (one group node); the gaps between tasks: graph = dispatch + per index, static = per index.
// Returns the overheads at P >= 2 (per_phase = base + the wake-up); *base1 = the trigger + join
// alone (P = 1: no second thread to wake).
inline tasks::SimOverheads FitOverheads(const tasks::DispatchOverhead& graph_in_situ,
                                        const tasks::DispatchOverhead& static_in_situ,
                                        const std::vector<tasks::StepProfile>& prof, int n, double* base1_out) {
  tasks::SimOverheads o;
  o.per_index_s = std::max(0.0, static_in_situ.per_index_s);
  o.per_task_s = std::max(0.0, graph_in_situ.per_index_s - static_in_situ.per_index_s);
  // The medians are those of the most common phase: its tasks are the spawns (the case study's WkC
  // step has four hull-strip phases of 16 chunks per line phase of n).
  std::vector<double> sizes;
  for (const tasks::StepProfile& sp : prof)
    for (const auto& ph : sp.phases) sizes.push_back(static_cast<double>(ph.cost_s.size()));
  const int n_phase = sizes.empty() ? n : static_cast<int>(MedianOf(sizes));
  o.per_spawn_s = n_phase > 1
                      ? std::max(0.0, (graph_in_situ.per_phase_s - static_in_situ.per_phase_s) / (n_phase - 1))
                      : 0.0;
  const double base1 = std::max(0.0, static_in_situ.per_phase_s - o.per_spawn_s);  // trigger + join
  const double wake = WakeSeconds();
  o.per_phase_s = base1 + wake;  // P >= 2: plus waking the workers
  *base1_out = base1;
  return o;
}

// BM_SchedulePredict's recording (new here as one call): `steps` steps after `warm` on
// GraphRunner(n, 1) under the TaskRecorder, `steps / 2` on the static runner, the overheads fitted
// from both (FitOverheads), the typical step (TypicalStep). `wall` (optional): the recorded steps'
// wall times.
// For the pipelined weak coupling (analysis.coupling.pipelined) the runners get n + 1 indices (the
// hull's task 0) and `typical_help` is the typical step of RecordedHelpFirstProfiles: the hull task's
// nested phases as a chain (docs/performance.md §33), in the shape OverlapChain reads.
struct TypicalRecording {
  std::vector<tasks::StepProfile> profiles;
  tasks::StepProfile typical;
  tasks::StepProfile typical_help;  // pipelined only
  int typical_of = 0;
  tasks::SimOverheads overheads;  // P >= 2
  double base1 = 0.0;             // per_phase at P = 1
  std::vector<double> wall;
};
inline TypicalRecording RecordTypicalStep(const engine::Scenario& scenario, int n, int warm, int steps) {
  TypicalRecording out;
  tasks::DispatchOverhead graph_in_situ, static_in_situ;
  const int ri = engine::FloatingSystem::RunnerIndices(scenario);
  {
    tasks::GraphRunner graph1(ri, 1);
    tasks::TaskRecorder rec(&graph1, ri, 4096);
    engine::FloatingSystem sys(scenario, &rec);
    sys.StartDynamics();
    for (int k = 0; k < warm; ++k) sys.Step(kScheduleDt);
    const std::int64_t first_phase = rec.phases_started();
    out.wall = RecordSteps(&sys, &rec, steps);
    out.profiles = tasks::RecordedStepProfiles(rec);
    if (scenario.analysis.coupling.pipelined)
      out.typical_help = tasks::TypicalStep(tasks::RecordedHelpFirstProfiles(rec));
    graph_in_situ = tasks::OverheadFromRecording(rec, first_phase, rec.phases_started());
  }
  {
    tasks::PartitionedRunner static1(ri, 1, tasks::PartitionOptions{tasks::Strategy::kStaticBlocks});
    tasks::TaskRecorder rs(&static1, ri, 4096);
    engine::FloatingSystem ss(scenario, &rs);
    ss.StartDynamics();
    for (int k = 0; k < warm; ++k) ss.Step(kScheduleDt);
    const std::int64_t f0 = rs.phases_started();
    RecordSteps(&ss, &rs, steps / 2);
    static_in_situ = tasks::OverheadFromRecording(rs, f0, rs.phases_started());
  }
  out.overheads = FitOverheads(graph_in_situ, static_in_situ, out.profiles, n, &out.base1);
  out.typical = tasks::TypicalStep(out.profiles, &out.typical_of);
  return out;
}

}  // namespace fps::bench
