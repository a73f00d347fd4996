// The case study's sea (JONSWAP Hs 7.16 m, Tp 14.78 s, γ 2, 200 equal-period components, 1800 m) at
// 200 points of a line from the seabed to 20 m below the surface (a quarter of them in the top 100 m,
// as the refined meshes put them): the exact kernel (kinematics_tolerance 0) against the fast one
// (depth cut-off 1e-6, vectorised) on each instruction set this CPU has, side by side in one run.
#include <benchmark/benchmark.h>

#include <vector>

#include "engine/environment/airy_kernels.h"
#include "engine/environment/kinematics_time_grid.h"
#include "engine/environment/ocean.h"

namespace fps::engine {
namespace {

EnvironmentSpec CaseStudySea(double tolerance) {
  EnvironmentSpec env;
  env.depth_m = 1800.0;
  env.kinematics_tolerance = tolerance;
  SeaStateSpec sea;
  sea.Hs_m = 7.16;
  sea.Tp_s = 14.78;
  sea.gamma = 2.0;
  sea.components = 200;
  sea.seed = 2012;
  env.spectra.push_back(sea);
  env.current = {{0.0, 1.23, 0.0}, {1800.0, 0.0, 0.0}};
  return env;
}

std::vector<Vec3> RiserPoints() {
  std::vector<Vec3> p;
  for (int i = 0; i < 50; ++i) p.emplace_back(-30.0 + 0.2 * i, -40.0, -20.0 - 2.0 * i);   // top 100 m
  for (int i = 0; i < 150; ++i) p.emplace_back(50.0 + 7.0 * i, -40.0, -120.0 - 11.2 * i);  // below
  return p;
}

void BM_AiryLine(benchmark::State& state, double tolerance, VectorIsa isa) {
  const VectorIsa best = ActiveVectorIsa();
  if (!SetVectorIsa(isa)) {
    state.SkipWithError("instruction set not supported here");
    return;
  }
  const Ocean ocean(CaseStudySea(tolerance));
  const std::vector<Vec3> p = RiserPoints();
  std::vector<Vec3> u(p.size()), a(p.size());
  double t = 700.0;
  for (auto _ : state) {
    ocean.Kinematics(p, t, FieldScale{}, u, a);
    benchmark::DoNotOptimize(u.data());
    benchmark::ClobberMemory();
    t += 0.01;
  }
  const double work = static_cast<double>(p.size()) * ocean.waves().components().size();
  state.counters["per_point_component"] =
      benchmark::Counter(work, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  SetVectorIsa(best);
}

// The same line's kinematics on a time grid (KinematicsTimeGrid, environment.waves.
// kinematics_interval_s): one step of dt = 0.01 s per iteration, so an iteration averages one
// sampling pass (SampleWaves with the time derivatives) per interval / dt steps plus the per-step
// Hermite and current; interval 0 is the per-step Kinematics above. The points are held still.
void BM_AiryLineTimeGrid(benchmark::State& state, double interval_s) {
  const Ocean ocean(CaseStudySea(1e-6));
  const std::vector<Vec3> p = RiserPoints();
  const std::vector<Vec3> v(p.size(), Vec3::Zero());
  std::vector<Vec3> u(p.size()), a(p.size());
  KinematicsTimeGrid grid(interval_s, p.size());
  double t = 700.0;
  for (auto _ : state) {
    grid.Evaluate(ocean, p, v, t, 0.0, false, u, a);
    benchmark::DoNotOptimize(u.data());
    benchmark::ClobberMemory();
    t += 0.01;
  }
  const double work = static_cast<double>(p.size()) * ocean.waves().components().size();
  state.counters["per_point_component"] =
      benchmark::Counter(work, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK_CAPTURE(BM_AiryLineTimeGrid, interval_0_01, 0.01);  // every step: the sampling pass's own cost
BENCHMARK_CAPTURE(BM_AiryLineTimeGrid, interval_0_05, 0.05);
BENCHMARK_CAPTURE(BM_AiryLineTimeGrid, interval_0_1, 0.1);

BENCHMARK_CAPTURE(BM_AiryLine, exact, 0.0, VectorIsa::kBaseline);
BENCHMARK_CAPTURE(BM_AiryLine, fast_baseline, 1e-6, VectorIsa::kBaseline);
BENCHMARK_CAPTURE(BM_AiryLine, fast_avx2, 1e-6, VectorIsa::kAvx2);
BENCHMARK_CAPTURE(BM_AiryLine, fast_avx512, 1e-6, VectorIsa::kAvx512);

}  // namespace
}  // namespace fps::engine
