// The depth-adaptive grid's per-run interpolation (KinematicsTimeGrid::Run, EvaluateFused with
// M > 1): the points of a line that share their interval [T_a, T_a + m Δ] come in runs, and the
// fused path computes s and the Hermite weights once per run. Checked here on a point set built to
// give every kind of run: runs of each class, neighbouring runs of one class with different starts
// (points crossing a class depth at different phases), single-point runs (an active point between
// two below the wave zone; a point of another class between deep ones), runs broken by points below
// the wave zone, and dry points (above the surface, active, m = 1):
//  - the runs are the definition's: they cover exactly the active points, each run's points share
//    a_i and m_i (and T_a = a_i Δ, L = m_i Δ bit for bit), touching runs differ in (a_i, m_i), and the
//    points between runs have the state of a point below the wave zone;
//  - EvaluateFused gives Evaluate's (per-point s and weights) u and a bit for bit, on every
//    instruction set, and the same bits on each;
//  - no allocation in EvaluateFused after the first call.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdio>
#include <vector>

#include "engine/environment/airy_kernels.h"
#include "engine/environment/kinematics_time_grid.h"
#include "engine/environment/ocean.h"
#include "engine/environment/sea_state.h"
#include "tests/support/allocation_counter.h"

namespace fps::engine {
namespace {

constexpr double kDg = 0.1;      // Δ, the case study's
constexpr int kMaxMultiple = 8;  // M: 0.8 s
constexpr double kDt = 0.01;     // the case study's step

// The case study's sea (JONSWAP Hs 7.16 m, Tp 14.78 s, γ 2, 200 components, 1800 m, Wheeler) with its
// tolerance 1e-6 (the wave zone ends near -1415 m), and a three-row current read below the
// instantaneous surface (so the completion's blend band and moving reference are used).
EnvironmentSpec Sea() {
  EnvironmentSpec env;
  env.depth_m = 1800.0;
  env.gravity_m_s2 = 9.81;
  env.stretching = Stretching::kWheeler;
  env.kinematics_tolerance = 1e-6;
  SeaStateSpec sea;
  sea.type = SpectrumType::kJonswap;
  sea.Hs_m = 7.16;
  sea.Tp_s = 14.78;
  sea.gamma = 2.0;
  sea.components = 200;
  sea.seed = 2012;
  env.spectra.push_back(sea);
  env.current = {{0.0, 1.23, 0.0}, {300.0, 0.4, 10.0}, {1800.0, 0.0, 10.0}};
  env.current_reference = CurrentReference::kInstantaneousSurface;
  return env;
}

// A point's mean depth, vertical oscillation amplitude [m] and phase [rad].
struct PointSpec {
  double z, dz, phase;
};

// Index order as along a line from the anchor; the class depths of this sea are near -45.7, -112.2
// and -248.8 m (Z_2, Z_4, Z_8, kinematics_adaptive_grid_test), the wave zone's bottom near -1415 m.
std::vector<PointSpec> Points() {
  std::vector<PointSpec> p;
  auto add = [&](double z, double dz, double phase) { p.push_back({z, dz, phase}); };
  for (int i = 0; i < 4; ++i) add(-1650.0 + 10.0 * i, 6.0, 0.4 * i);    // below the wave zone: a gap first
  for (int i = 0; i < 8; ++i) add(-900.0 + 75.0 * i, 6.0, 0.3 * i);     // m = 8
  add(-1650.0, 6.0, 0.0);                                                // below
  add(-700.0, 6.0, 1.0);                                                 // a single active point
  add(-1650.0, 6.0, 2.0);                                                // below
  for (int i = 0; i < 4; ++i) add(-450.0 + 20.0 * i, 6.0, 0.5 * i);     // m = 8
  add(-60.0, 2.0, 0.0);                                                  // m = 2 between m = 8 points
  for (int i = 0; i < 4; ++i) add(-380.0 + 20.0 * i, 6.0, 0.5 * i);     // m = 8
  for (int i = 0; i < 12; ++i) add(-250.0 + 2.0 * i, 8.0, 0.55 * i);    // crossing Z_8: 4 and 8
  for (int i = 0; i < 12; ++i) add(-113.0 + 1.0 * i, 8.0, 0.55 * i);    // crossing Z_4: 2 and 4
  for (int i = 0; i < 12; ++i) add(-47.0 + 0.5 * i, 6.0, 0.55 * i);     // crossing Z_2: 1 and 2
  for (int i = 0; i < 8; ++i) add(-30.0 + 3.5 * i, 6.0, 0.7 * i);       // m = 1, the upper ones dry at times
  for (int i = 0; i < 4; ++i) add(3.0 + 1.5 * i, 2.0, 0.9 * i);         // m = 1, mostly dry
  return p;
}

TEST(KinematicsGridRuns, RunsAreTheDefinitionsAndFusedIsEvaluateBitForBitOnEveryInstructionSet) {
  const Ocean ocean(Sea());
  const std::vector<PointSpec> spec = Points();
  const std::size_t n = spec.size();
  // Positions along +x (so the samples differ from point to point); the vertical oscillation has a
  // 17 s period, the horizontal ±3 m one 11 s.
  auto state = [&](double t, std::vector<Vec3>* x, std::vector<Vec3>* v) {
    const double wz = 2.0 * kPi / 17.0, wx = 2.0 * kPi / 11.0;
    for (std::size_t i = 0; i < n; ++i) {
      const PointSpec& s = spec[i];
      (*x)[i] = Vec3(12.0 * static_cast<double>(i) + 3.0 * std::sin(wx * t + s.phase), -4.0,
                     s.z + s.dz * std::sin(wz * t + s.phase));
      (*v)[i] = Vec3(3.0 * wx * std::cos(wx * t + s.phase), 0.0, s.dz * wz * std::cos(wz * t + s.phase));
    }
  };
  const VectorIsa best = ActiveVectorIsa();
  std::vector<double> reference;
  int variants = 0;
  for (VectorIsa isa : {VectorIsa::kBaseline, VectorIsa::kAvx2, VectorIsa::kAvx512}) {
    if (!SetVectorIsa(isa)) continue;
    ++variants;
    KinematicsTimeGrid plain(kDg, n, ocean, kMaxMultiple), fused(kDg, n, ocean, kMaxMultiple);
    std::vector<Vec3> x(n), v(n), u1(n), a1(n), u2(n), a2(n);
    std::vector<double> got;
    long differing = 0, bad_runs = 0, allocations = 0;
    long single = 0, same_class_new_start = 0, class_change = 0, gaps = 0, dry = 0, checks = 0;
    std::vector<long> run_points_by_class(4, 0);
    for (int step = 1; step <= 800; ++step) {
      const int k = step <= 400 ? step : step - 300;  // back to step 100 after 400: a jump in time
      const double t = k * kDt;
      state(static_cast<double>(plain.IntervalOf(t)) * kDg, &x, &v);
      plain.Evaluate(ocean, x, v, t, 5.0, true, u1, a1);
      g_allocations = 0;
      g_counting = step > 1;
      fused.EvaluateFused(ocean, x, v, t, 5.0, true, u2, a2);
      g_counting = false;
      allocations += g_allocations.load();
      for (std::size_t i = 0; i < n; ++i)
        for (int c = 0; c < 3; ++c) {
          differing += u1[i][c] != u2[i][c];
          differing += a1[i][c] != a2[i][c];
          got.push_back(u2[i][c]);
          got.push_back(a2[i][c]);
        }
      for (std::size_t i = 0; i < n; ++i) dry += x[i].z() > 0.0 && u1[i].isZero(0.0);
      // The runs against the definition (they change at grid times only; checked every step).
      const auto runs = fused.runs();
      const auto starts = fused.interval_starts();
      const auto mults = fused.multiples();
      const auto states = plain.states();
      std::size_t covered = 0, prev_end = 0;
      for (std::size_t r = 0; r < runs.size(); ++r) {
        const KinematicsTimeGrid::Run& run = runs[r];
        ++checks;
        bad_runs += run.begin >= run.end || run.begin < prev_end || run.end > n;
        if (run.begin >= run.end || run.end > n) continue;
        covered += run.end - run.begin;
        bad_runs += run.start_s != static_cast<double>(starts[run.begin]) * kDg;
        bad_runs += run.length_s != static_cast<double>(mults[run.begin]) * kDg;
        for (std::size_t i = run.begin; i < run.end; ++i)
          bad_runs += starts[i] != starts[run.begin] || mults[i] != mults[run.begin];
        // The points between the previous run and this one: a below-the-wave-zone state.
        for (std::size_t i = prev_end; i < run.begin; ++i) {
          const WaveState& w = states[i];
          bad_runs += w.eta_known || !w.u.isZero(0.0) || !w.a.isZero(0.0);
        }
        if (r > 0 && runs[r - 1].end == run.begin) {  // touching runs: a different interval
          const std::size_t j = run.begin - 1;
          if (starts[j] == starts[run.begin] && mults[j] == mults[run.begin]) ++bad_runs;
          (mults[j] == mults[run.begin] ? same_class_new_start : class_change) += 1;
        } else if (r > 0) {
          ++gaps;
        }
        single += run.end - run.begin == 1;
        run_points_by_class[static_cast<std::size_t>(std::countr_zero(static_cast<unsigned>(mults[run.begin])))] +=
            run.end - run.begin;
        prev_end = run.end;
      }
      bad_runs += covered != fused.active_points();
    }
    std::printf("%s: %ld differing doubles; %ld runs checked, %ld bad; single-point %ld, touching with "
                "the same multiple and another start %ld, with another multiple %ld, after a gap %ld; "
                "run point-steps at m = 1/2/4/8: %ld %ld %ld %ld; dry point-steps %ld; allocations %ld\n",
                VectorIsaName(isa), differing, checks, bad_runs, single, same_class_new_start, class_change,
                gaps, run_points_by_class[0], run_points_by_class[1], run_points_by_class[2],
                run_points_by_class[3], dry, allocations);
    EXPECT_EQ(differing, 0) << VectorIsaName(isa);
    EXPECT_EQ(bad_runs, 0) << VectorIsaName(isa);
    EXPECT_EQ(allocations, 0) << VectorIsaName(isa);
    // Every kind of run occurred.
    EXPECT_GT(single, 0);
    EXPECT_GT(same_class_new_start, 0);
    EXPECT_GT(class_change, 0);
    EXPECT_GT(gaps, 0);
    EXPECT_GT(dry, 0);
    for (long c : run_points_by_class) EXPECT_GT(c, 0);
    if (reference.empty()) reference = got;
    ASSERT_EQ(got.size(), reference.size());
    long across = 0;
    for (std::size_t j = 0; j < got.size(); ++j) across += got[j] != reference[j];
    EXPECT_EQ(across, 0) << VectorIsaName(isa);
  }
  SetVectorIsa(best);
  EXPECT_GE(variants, 1);
}

}  // namespace
}  // namespace fps::engine
