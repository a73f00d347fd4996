// StC-condensed against WkC on the case study's 63-line model, one thread (issue 7,
// docs/performance.md section 9): where the strong coupling's extra cost per step goes.
//
// BM_StcCostBreakdown/coupling — the case study (scenarios/case_study/semisub_63.yaml, read from
//   $FPS_CASE_STUDY_DIR, default scenarios/case_study: run from the source tree) from the catenary on
//   the serial runner, 20 steps to warm up, then kSteps steps timed by the thread's CPU clock. WkC and
//   StC-condensed alternate in blocks of kBlock steps (two systems side by side, so the machine's
//   drifts hit both) when coupling = 0; coupling = 1 runs StC-condensed alone with its counters.
//   Counters per step: cpu_us (each coupling), ratio (StC / WkC), Newton iterations (StC: of the
//   system; WkC: summed over the 63 lines, and per line), StC evaluations, tangent evaluations, hull
//   loads taken from the memo, hull Jacobian refreshes, and the StC phase times (line evaluate, hull,
//   solve) per step.
#include <benchmark/benchmark.h>

#include <ctime>
#include <cmath>
#include <cstdlib>
#include <exception>
#include <memory>
#include <string>

#include "engine/coupling/floating_system.h"
#include "engine/io/scenario_loader.h"

namespace {

using namespace fps;

double ThreadCpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

engine::Scenario CaseStudy63(engine::CouplingKind kind) {
  const char* d = std::getenv("FPS_CASE_STUDY_DIR");
  const std::string dir = d != nullptr && *d != '\0' ? std::string(d) : std::string("scenarios/case_study");
  engine::Scenario sc = engine::LoadScenarioFile(dir + "/semisub_63.yaml");
  sc.analysis.coupling.kind = kind;
  return sc;
}

void BM_StcCostBreakdown(benchmark::State& state) {
  constexpr int kWarm = 20, kSteps = 100, kBlock = 10;
  const bool side_by_side = state.range(0) == 0;
  std::unique_ptr<engine::FloatingSystem> wkc, stc;
  engine::SerialRunner serial_w, serial_s;
  try {
    if (side_by_side) wkc = std::make_unique<engine::FloatingSystem>(CaseStudy63(engine::CouplingKind::kWkc), &serial_w);
    stc = std::make_unique<engine::FloatingSystem>(CaseStudy63(engine::CouplingKind::kStcCondensed), &serial_s);
  } catch (const std::exception& e) {
    state.SkipWithError((std::string("cannot load the case study (run from the source tree): ") + e.what()).c_str());
    for (auto _ : state) {
    }
    return;
  }
  const double dt = stc->scenario().analysis.dt_s;
  if (wkc) wkc->StartDynamics();
  stc->StartDynamics();
  for (int k = 0; k < kWarm; ++k) {
    if (wkc) wkc->Step(dt);
    stc->Step(dt);
  }
  for (auto _ : state) {
    const engine::StcTimings t0 = stc->strong()->timings();
    double cpu_w = 0.0, cpu_s = 0.0;
    long it_w = 0, it_s = 0;
    for (int b = 0; b < kSteps / kBlock; ++b) {
      if (wkc) {
        const double c0 = ThreadCpuSeconds();
        for (int k = 0; k < kBlock; ++k) it_w += wkc->Step(dt).newton_iterations;
        cpu_w += ThreadCpuSeconds() - c0;
      }
      const double c0 = ThreadCpuSeconds();
      for (int k = 0; k < kBlock; ++k) {
        const engine::CoupledStepReport r = stc->Step(dt);
        if (!r.ok) state.SkipWithError("StC step failed");
        it_s += r.newton_iterations;
      }
      cpu_s += ThreadCpuSeconds() - c0;
    }
    const engine::StcTimings& t1 = stc->strong()->timings();
    const double n = kSteps;
    state.counters["stc_cpu_us"] = 1e6 * cpu_s / n;
    state.counters["stc_iterations"] = it_s / n;
    state.counters["stc_evaluations"] = (t1.evaluations - t0.evaluations) / n;
    state.counters["stc_tangents"] = (t1.tangents - t0.tangents) / n;
    state.counters["stc_hull_loads_reused"] = (t1.hull_loads_reused - t0.hull_loads_reused) / n;
    state.counters["stc_hull_jacobians"] = (t1.hull_jacobians - t0.hull_jacobians) / n;
    state.counters["stc_line_eval_us"] = 1e6 * (t1.line_evaluate - t0.line_evaluate) / n;
    state.counters["stc_hull_us"] = 1e6 * (t1.hull - t0.hull) / n;
    state.counters["stc_solve_us"] = 1e6 * (t1.solve - t0.solve) / n;
    if (wkc) {
      state.counters["wkc_cpu_us"] = 1e6 * cpu_w / n;
      state.counters["wkc_line_iterations"] = it_w / n;
      state.counters["wkc_iterations_per_line"] = it_w / n / wkc->num_lines();
      state.counters["ratio"] = cpu_s / cpu_w;
    }
  }
}
BENCHMARK(BM_StcCostBreakdown)->Arg(0)->Arg(1)->ArgName("stc_only")->Iterations(1)->Unit(benchmark::kMillisecond);

}  // namespace

namespace {

// BM_CouplingRatio/coupling — the measured ratio of issue 7's targets (StC-condensed ≤ 1.0× WkC,
// StC-global ≤ 2×) in one process, side by side, on the waves at full height: the case study with
// its ramp shortened to 5 s (as the 30 s copies of docs/performance.md), WkC and StC (coupling 1:
// condensed, 2: global) each from the catenary, both warmed up over the first warm_s seconds (5: the
// ramp only; 100: past the start's transients as well), then kSteps steps alternated in blocks of kBlock, each block timed by the thread's CPU clock. The
// machine's speed drifts by several per cent within minutes (docs/performance.md), so a ratio of two
// separate runs carries that drift; blocks of 0.5 s alternated put both couplings under the same.
// Counters: cpu per step of each, ratio = StC / WkC, Newton iterations per step (StC: of the
// system; WkC: per line-step).
void BM_CouplingRatio(benchmark::State& state) {
  constexpr int kSteps = 2500, kBlock = 50;
  const auto kind = state.range(0) == 2 ? engine::CouplingKind::kStcGlobal : engine::CouplingKind::kStcCondensed;
  std::unique_ptr<engine::FloatingSystem> wkc, stc;
  engine::SerialRunner serial_w, serial_s;
  try {
    engine::Scenario sw = CaseStudy63(engine::CouplingKind::kWkc), ss = CaseStudy63(kind);
    sw.analysis.ramp_s = ss.analysis.ramp_s = 5.0;
    wkc = std::make_unique<engine::FloatingSystem>(sw, &serial_w);
    stc = std::make_unique<engine::FloatingSystem>(ss, &serial_s);
  } catch (const std::exception& e) {
    state.SkipWithError((std::string("cannot load the case study (run from the source tree): ") + e.what()).c_str());
    for (auto _ : state) {
    }
    return;
  }
  const double dt = stc->scenario().analysis.dt_s;
  const int warm = static_cast<int>(std::lround(state.range(1) / dt));
  wkc->StartDynamics();
  stc->StartDynamics();
  for (int k = 0; k < warm; ++k) {
    wkc->Step(dt);
    stc->Step(dt);
  }
  for (auto _ : state) {
    double cpu_w = 0.0, cpu_s = 0.0;
    long it_w = 0, it_s = 0;
    for (int b = 0; b < kSteps / kBlock; ++b) {
      // Alternate which coupling goes first, so neither always follows the other's cache state.
      for (int turn = 0; turn < 2; ++turn) {
        const bool w_now = (turn == 0) == (b % 2 == 0);
        const double c0 = ThreadCpuSeconds();
        for (int k = 0; k < kBlock; ++k) {
          const engine::CoupledStepReport r = w_now ? wkc->Step(dt) : stc->Step(dt);
          if (!r.ok) state.SkipWithError(w_now ? "WkC step failed" : "StC step failed");
          (w_now ? it_w : it_s) += r.newton_iterations;
        }
        (w_now ? cpu_w : cpu_s) += ThreadCpuSeconds() - c0;
      }
    }
    const double n = kSteps;
    state.counters["wkc_cpu_us"] = 1e6 * cpu_w / n;
    state.counters["stc_cpu_us"] = 1e6 * cpu_s / n;
    state.counters["ratio"] = cpu_s / cpu_w;
    state.counters["stc_iterations"] = it_s / n;
    state.counters["wkc_iterations_per_line"] = it_w / n / wkc->num_lines();
  }
}
BENCHMARK(BM_CouplingRatio)
    ->Args({1, 5})
    ->Args({2, 5})
    ->Args({1, 100})
    ->Args({2, 100})
    ->ArgNames({"coupling", "warm_s"})
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);

}  // namespace
