// The lines' fused per-step fluid path (KinematicsTimeGrid::EvaluateFused: the vectorised Hermite
// rows on every instruction set, FluidField::CompleteKinematicsArrays and Ocean's override,
// CurrentProfile::Velocity with a remembered segment) against the unfused one
// (KinematicsTimeGrid::Evaluate: Hermite into WaveStates with Eigen, then CompleteKinematics), bit
// for bit: points moving through dry crests, the wave zone, the current's blend band and below the
// wave zone, both current references, exact and fast kinematics, the default (per-point)
// CompleteKinematicsArrays, and LineSolver's fluid against an unfused grid fed the same states.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <random>
#include <vector>

#include "engine/core/ramp.h"
#include "engine/environment/airy_kernels.h"
#include "engine/coupling/line_analysis.h"
#include "engine/environment/current_profile.h"
#include "engine/environment/kinematics_time_grid.h"
#include "engine/environment/ocean.h"
#include "tests/support/line_cases.h"

namespace fps::engine {
namespace {

bool SameBits(double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }
int DifferingBits(const Vec3& a, const Vec3& b) {
  return (SameBits(a.x(), b.x()) ? 0 : 1) + (SameBits(a.y(), b.y()) ? 0 : 1) + (SameBits(a.z(), b.z()) ? 0 : 1);
}

constexpr double kDepth_m = 1000.0;
constexpr double kInterval_s = 0.1;
constexpr double kDt_s = 0.01;
constexpr double kRamp_s = 2.0;

// Six current rows (five segments for the remembered-segment lookup to move between; the last one
// reaches below the wave zone's bottom, z_b = -646 m at full scale, so the current varies across
// the blend band above it), or fewer.
const std::vector<CurrentRow> kRows{{0.0, 1.0, 0.0},    {15.0, 0.7, 30.0},   {60.0, 0.4, 60.0},
                                    {150.0, 0.1, 90.0}, {400.0, 0.3, 120.0}, {900.0, 0.05, 180.0}};
EnvironmentSpec Sea(CurrentReference reference, double tolerance, std::size_t rows = kRows.size()) {
  EnvironmentSpec env;
  env.depth_m = kDepth_m;
  env.stretching = Stretching::kWheeler;
  env.kinematics_tolerance = tolerance;
  SeaStateSpec sea;
  sea.Hs_m = 6.0;
  sea.Tp_s = 10.0;
  sea.components = 60;
  sea.seed = 11;
  env.spectra.push_back(sea);
  env.current.assign(kRows.begin(), kRows.begin() + static_cast<std::ptrdiff_t>(rows));
  env.current_reference = reference;
  return env;
}

// A field that forwards to an Ocean but keeps FluidField's default CompleteKinematicsArrays.
class Forwarding final : public FluidField {
 public:
  explicit Forwarding(const Ocean& o) : o_(o) {}
  void Kinematics(std::span<const Vec3> p, double t, FieldScale s, std::span<Vec3> u,
                  std::span<Vec3> a) const override {
    o_.Kinematics(p, t, s, u, a);
  }
  double Elevation(double x, double y, double t, FieldScale s) const override { return o_.Elevation(x, y, t, s); }
  bool SupportsWaveSamples() const override { return true; }
  void SampleWaves(std::span<const Vec3> p, double t, double r, double dr, std::span<WaveSample> out) const override {
    o_.SampleWaves(p, t, r, dr, out);
  }
  void CompleteKinematics(std::span<const Vec3> p, std::span<const WaveState> w, FieldScale s,
                          std::span<Vec3> u, std::span<Vec3> a) const override {
    o_.CompleteKinematics(p, w, s, u, a);
  }

 private:
  const Ocean& o_;
};

// Points on vertical columns from 10 m above the mean level to 40 m below the wave zone's bottom at
// full scale (z_b; none below it for exact kinematics), each oscillating vertically (amplitude 6 m,
// so they cross crests, z_b, the current's blend band above it and the current's rows) and
// horizontally; velocities are the motion's derivative (they only place the grid samples).
// Three columns of 151: 453 points. Then points at rest exactly at the current's row depths and
// below the last row, 16 of them: 469 points, so that whole four-point blocks of the AVX2 loop lie
// below the last row (a mutation that gives them the first row's current fails) and a scalar
// tail is left.
constexpr int kPointsPerColumn = 151;
const std::vector<double> kRestingZ{-15.0,  -60.0,  -150.0, -400.0, -401.0, -900.0, -905.0, -910.0,
                                    -915.0, -920.0, -925.0, -930.0, -935.0, -940.0, -945.0, -950.0};
constexpr int kColumns = 3;
struct Cloud {
  std::vector<Vec3> x0;
  std::vector<double> phase, amplitude;
  Cloud(int columns, double z_b) {
    const double z_low = std::isfinite(z_b) ? z_b - 40.0 : -150.0;
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u01(0.0, 1.0);
    for (int c = 0; c < columns; ++c)
      for (int j = 0; j < kPointsPerColumn; ++j) {
        const double z = 10.0 + (z_low - 10.0) * j / (kPointsPerColumn - 1);
        x0.emplace_back(37.0 * c + 5.0 * u01(rng), 11.0 * c, z + u01(rng));
        phase.push_back(6.283 * u01(rng));
        amplitude.push_back(6.0);
      }
    for (double z : kRestingZ) {
      x0.emplace_back(3.0, -4.0, z);
      phase.push_back(0.0);
      amplitude.push_back(0.0);
    }
  }
  void At(double t, std::vector<Vec3>* x, std::vector<Vec3>* v) const {
    constexpr double kW = 0.7;
    for (std::size_t i = 0; i < x0.size(); ++i) {
      const double kA = amplitude[i];
      const double s = std::sin(kW * t + phase[i]), c = std::cos(kW * t + phase[i]);
      (*x)[i] = x0[i] + Vec3(0.5 * kA * c, 0.0, kA * s);
      (*v)[i] = Vec3(-0.5 * kA * kW * s, 0.0, kA * kW * c);
    }
  }
};

struct Counts {
  long dry = 0, below_zone = 0, band = 0, wet = 0, compared = 0, differing = 0;
  double z_b = 0.0;  // the wave zone's bottom at full scale
  std::size_t min_active = std::numeric_limits<std::size_t>::max(), max_active = 0;
};

// Runs an unfused grid on `ocean` and a fused one on `fused_field` over the same states: 6 s of
// steps (through the ramp), then a jump back in time (the grid restarts its samples).
Counts Compare(const Ocean& ocean, const FluidField& fused_field, bool ramp_current) {
  const Cloud cloud(kColumns, ocean.waves().WaveZoneBottom(1.0));
  const std::size_t n = cloud.x0.size();
  KinematicsTimeGrid ref(kInterval_s, n), fused(kInterval_s, n);
  std::vector<Vec3> x(n), v(n), u_ref(n), a_ref(n), u(n), a(n);
  Counts c;
  c.z_b = ocean.waves().WaveZoneBottom(1.0);
  auto step = [&](double t) {
    cloud.At(t - kDt_s, &x, &v);  // the last converged state, as LineSolver passes it
    ref.Evaluate(ocean, x, v, t, kRamp_s, ramp_current, u_ref, a_ref);
    fused.EvaluateFused(fused_field, x, v, t, kRamp_s, ramp_current, u, a);
    const double scale = Ramp(t, kRamp_s).r;
    const double z_b = ocean.waves().WaveZoneBottom(scale);
    const double band = Ocean::kCurrentBlendFraction * std::abs(z_b);
    for (std::size_t i = 0; i < n; ++i) {
      c.differing += DifferingBits(u[i], u_ref[i]) + DifferingBits(a[i], a_ref[i]);
      const WaveState& st = ref.states()[i];
      const double z = x[i].z();
      if (!st.eta_known)
        ++c.below_zone;
      else if (z > st.eta_m)
        ++c.dry;
      else if (std::isfinite(z_b) && z < z_b + band)
        ++c.band;
      else
        ++c.wet;
    }
    c.compared += static_cast<long>(n);
    c.min_active = std::min(c.min_active, fused.active_points());
    c.max_active = std::max(c.max_active, fused.active_points());
  };
  const int steps = static_cast<int>(std::lround(6.0 / kDt_s));
  for (int k = 1; k <= steps; ++k) step(k * kDt_s);
  for (int k = 1; k <= 30; ++k) step(3.0 + 0.37 + k * kDt_s);  // a jump back, off the grid
  return c;
}

void Report(const char* what, const Counts& c) {
  std::printf("%s: z_b %.1f m, %ld point-steps (dry %ld, below the wave zone %ld, blend band %ld, wet %ld; active %zu..%zu), "
              "%ld doubles differing\n",
              what, c.z_b, c.compared, c.dry, c.below_zone, c.band, c.wet, c.min_active, c.max_active, c.differing);
}

TEST(KinematicsFusedPath, OceanGivesTheUnfusedBitsInEveryRegime) {
  for (CurrentReference ref : {CurrentReference::kInstantaneousSurface, CurrentReference::kMeanLevel}) {
    const Ocean ocean(Sea(ref, 1e-6));
    for (bool ramp_current : {false, true}) {
      if (ref == CurrentReference::kMeanLevel && ramp_current) continue;  // one of the two suffices
      const Counts c = Compare(ocean, ocean, ramp_current);
      Report(ref == CurrentReference::kMeanLevel ? "mean level" : "instantaneous surface", c);
      EXPECT_EQ(c.differing, 0);
      // Every regime was visited (else the comparison proves less than it claims).
      EXPECT_GT(c.dry, 0);
      EXPECT_GT(c.below_zone, 0);
      EXPECT_GT(c.band, 0);
      EXPECT_GT(c.wet, 0);
      // Some points skipped the interpolation, and some did not.
      EXPECT_GT(c.min_active, 0u);
      EXPECT_LT(c.max_active, kColumns * kPointsPerColumn + kRestingZ.size());
    }
  }
}

TEST(KinematicsFusedPath, ExactKinematicsHaveNoSkippedPointsAndTheSameBits) {
  // Zero tolerance: no wave zone's bottom (z_b = -inf), no blend band, every point interpolated.
  const Ocean ocean(Sea(CurrentReference::kInstantaneousSurface, 0.0));
  const Counts c = Compare(ocean, ocean, false);
  Report("exact kinematics", c);
  EXPECT_EQ(c.differing, 0);
  EXPECT_EQ(c.below_zone, 0);
  EXPECT_GT(c.dry, 0);
  EXPECT_EQ(c.min_active, kColumns * kPointsPerColumn + kRestingZ.size());
}

TEST(KinematicsFusedPath, DefaultInterpolateAndCompleteGivesTheUnfusedBits) {
  const Ocean ocean(Sea(CurrentReference::kInstantaneousSurface, 1e-6));
  const Forwarding field(ocean);
  const Counts c = Compare(ocean, field, false);
  Report("default (per point)", c);
  EXPECT_EQ(c.differing, 0);
  EXPECT_GT(c.below_zone, 0);
  EXPECT_GT(c.dry, 0);
}

TEST(KinematicsFusedPath, EveryInstructionSetGivesTheUnfusedBits) {
  const VectorIsa best = ActiveVectorIsa();
  const Ocean ocean(Sea(CurrentReference::kInstantaneousSurface, 1e-6));
  int variants = 0;
  for (VectorIsa isa : {VectorIsa::kBaseline, VectorIsa::kAvx2, VectorIsa::kAvx512}) {
    if (!SetVectorIsa(isa)) continue;
    ++variants;
    const Counts c = Compare(ocean, ocean, false);
    Report(VectorIsaName(isa), c);
    EXPECT_EQ(c.differing, 0) << VectorIsaName(isa);
  }
  SetVectorIsa(best);
  std::printf("%d instruction sets compared\n", variants);
  EXPECT_GE(variants, 1);
}

TEST(KinematicsFusedPath, ShortCurrentTablesGiveTheUnfusedBits) {
  // One row (constant current) and none: the scalar loop on every instruction set.
  for (std::size_t rows : {std::size_t{1}, std::size_t{0}}) {
    const Ocean ocean(Sea(CurrentReference::kInstantaneousSurface, 1e-6, rows));
    const Counts c = Compare(ocean, ocean, false);
    Report(rows == 1 ? "one current row" : "no current", c);
    EXPECT_EQ(c.differing, 0);
    EXPECT_GT(c.below_zone, 0);
  }
}

TEST(KinematicsFusedPath, StillWaterFusedIsZero) {
  const StillWater still;
  KinematicsTimeGrid grid(kInterval_s, 3);
  const std::vector<Vec3> x{Vec3(0, 0, 1), Vec3(0, 0, -1), Vec3(5, 0, -100)}, v(3, Vec3::Zero());
  std::vector<Vec3> u(3, Vec3::Ones()), a(3, Vec3::Ones());
  grid.EvaluateFused(still, x, v, 0.05, 0.0, false, u, a);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(DifferingBits(u[i], Vec3::Zero()), 0) << i;
    EXPECT_EQ(DifferingBits(a[i], Vec3::Zero()), 0) << i;
  }
}

TEST(KinematicsFusedPath, RememberedSegmentGivesTheSearchedBits) {
  const std::vector<CurrentRow>& rows = kRows;
  const CurrentProfile profile(rows);
  std::mt19937 rng(5);
  std::normal_distribution<double> step(0.0, 8.0);
  // Random walks in depth (crossing rows, above the surface, below the last row), from stale or
  // nonsense hints; also each row's depth exactly (where the segment changes).
  int differing = 0, calls = 0;
  for (std::uint32_t start : {0u, 1u, 3u, 4u, 77u, 0xFFFFFFFFu}) {
    std::uint32_t hint = start;
    double z = -80.0;
    for (int k = 0; k < 2000; ++k) {
      z = std::clamp(z + step(rng), -950.0, 5.0);
      differing += DifferingBits(profile.Velocity(z, &hint), profile.Velocity(z));
      ++calls;
    }
    for (const CurrentRow& r : rows) {
      differing += DifferingBits(profile.Velocity(-r.depth_m, &hint), profile.Velocity(-r.depth_m));
      ++calls;
    }
  }
  std::uint32_t hint = 2;
  EXPECT_EQ(DifferingBits(CurrentProfile().Velocity(-3.0, &hint), Vec3::Zero()), 0);
  std::printf("%d lookups, %d doubles differing\n", calls, differing);
  EXPECT_EQ(differing, 0);
}

// LineSolver's per-step fluid (the fused path) against an unfused grid fed the states PrepareStep
// left, from the third interval on (before that the two grids' first samples were taken at
// different states: the solver's at its first step).
TEST(KinematicsFusedPath, LineSolverFluidIsTheUnfusedGridsBits) {
  Scenario sc = test::SuspendedChainScenario(5.0);
  sc.environment.stretching = Stretching::kWheeler;
  SeaStateSpec sea;
  sea.Hs_m = 4.0;
  sea.Tp_s = 9.0;
  sea.components = 50;
  sea.seed = 7;
  sc.environment.spectra.push_back(sea);
  sc.environment.current = {{0.0, 0.8, 20.0}, {40.0, 0.3, 20.0}, {100.0, 0.0, 20.0}};
  sc.environment.kinematics_interval_s = kInterval_s;
  sc.analysis.ramp_s = 1.0;
  LineAnalysis la(sc);
  ASSERT_TRUE(la.SolveStatics(0).result.converged);
  ASSERT_TRUE(la.StartDynamics(0));
  LineSolver& ls = la.solver(0);
  ASSERT_NE(ls.kinematics_grid(), nullptr);
  const std::size_t nn = ls.positions().size();
  KinematicsTimeGrid ref(kInterval_s, nn);
  const bool ramp_current = ls.ScaleAt(0.5 * sc.analysis.ramp_s).current != 1.0;  // the solver's schedule
  std::vector<Vec3> u(nn), a(nn);
  const double dt = sc.analysis.dt_s;
  std::int64_t first = -1;
  int differing = 0, compared = 0;
  std::size_t min_active = nn;
  for (int n = 0; n < 200; ++n) {
    ASSERT_TRUE(la.StepLine(0, dt).ok());
    const Eigen::VectorXd d = ls.FreeDofs(ls.positions()), v = ls.FreeDofs(ls.velocities());
    const double t_new = ls.time() + dt;
    ls.PrepareStep(t_new, d.data(), v.data());
    ref.Evaluate(la.fluid(), ls.positions(), ls.velocities(), t_new, sc.analysis.ramp_s, ramp_current, u, a);
    const std::int64_t k = ref.IntervalOf(t_new);
    if (first < 0) first = k;
    if (k < first + 2) continue;
    for (std::size_t i = 0; i < nn; ++i) {
      differing += DifferingBits(ls.fluid_velocities()[i], u[i]) + DifferingBits(ls.fluid_accelerations()[i], a[i]);
      ++compared;
    }
    min_active = std::min(min_active, ls.kinematics_grid()->active_points());
  }
  std::printf("%d node-steps compared, %d doubles differing, at least %zu of %zu nodes active\n", compared,
              differing, min_active, nn);
  EXPECT_GT(compared, 0);
  EXPECT_EQ(differing, 0);
}

}  // namespace
}  // namespace fps::engine
