// The depth-adaptive interval of the lines' wave-kinematics grid (KinematicsTimeGrid's second
// constructor; scenario key environment.waves.kinematics_interval_max_s): the multiple chosen at a
// point against the criterion evaluated here directly (the largest m allowed, 2m not), the
// interpolated u, a, η at fixed points against the closed form within the Hermite bound with m Δ and
// within the surface bound with Δ (one component and the case study's 200), fourth order in m Δ,
// a node rising through the depth classes (its intervals shorten; value and slope continuous at every
// interval change; its error within the surface bound), EvaluateFused = Evaluate bit for bit on every
// instruction set, a line-only run against the uniform grid (4ε, no allocation, fewer samples), and
// the key's validation.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "engine/core/error.h"
#include "engine/coupling/line_analysis.h"
#include "engine/environment/airy_kernels.h"
#include "engine/environment/airy_waves.h"
#include "engine/environment/kinematics_time_grid.h"
#include "engine/environment/ocean.h"
#include "engine/environment/sea_state.h"
#include "engine/io/scenario_loader.h"
#include "engine/line/line_builder.h"
#include "tests/support/allocation_counter.h"
#include "tests/support/compare.h"
#include "tests/support/line_cases.h"

namespace fps::engine {
namespace {

using test::RelRms;

constexpr double kG = 9.81;
constexpr double kDg = 0.1;     // Δ, the case study's
constexpr int kMaxMultiple = 8;  // M: 0.8 s
// The samples and AtPoint/the closed form are each exact to a few ulp of the sum of the magnitudes of
// their terms; 1e-12 of that sum is far above it and far below the smallest Hermite bound checked
// (≈ 1e-6 of the local amplitude: ((ω m Δ)⁴/384 with ω m Δ >= 0.15).
constexpr double kRoundoffFraction = 1e-12;

// One regular component (H 2 m, T 8 s) in deep water (1000 m), no current.
EnvironmentSpec OneComponentDeepSea(Stretching st) {
  EnvironmentSpec env;
  env.depth_m = 1000.0;
  env.gravity_m_s2 = kG;
  env.stretching = st;
  env.kinematics_tolerance = 0.0;
  WaveComponentSpec w;
  w.height_m = 2.0;
  w.period_s = 8.0;
  w.phase_deg = 30.0;
  env.waves.push_back(w);
  return env;
}

// The case study's sea (scenarios/case_study: JONSWAP Hs 7.16 m, Tp 14.78 s, γ 2, 200 components,
// 1800 m).
EnvironmentSpec CaseStudySea(double tolerance, Stretching st) {
  EnvironmentSpec env;
  env.depth_m = 1800.0;
  env.gravity_m_s2 = kG;
  env.stretching = st;
  env.kinematics_tolerance = tolerance;
  SeaStateSpec sea;
  sea.type = SpectrumType::kJonswap;
  sea.Hs_m = 7.16;
  sea.Tp_s = 14.78;
  sea.gamma = 2.0;
  sea.components = 200;
  sea.seed = 2012;
  env.spectra.push_back(sea);
  return env;
}

// --- The criterion, evaluated here directly (not through the grid's bisected class depths) ---------
// C(z') = cosh k(z'+h) / sinh kh, by libm where it does not overflow, else e^{kz'} (1 + e^{-2k(z'+h)})
// (1/(1 - e^{-2kh}) is 1 in double there).
double Profile(double k, double ze, double h) {
  if (k * h < 300.0) return std::cosh(k * (ze + h)) / std::sinh(k * h);
  return std::exp(k * ze) * (1.0 + std::exp(-2.0 * k * (ze + h)));
}
struct Scales {
  double hu = 0, ha = 0, du = 0, da = 0;  // Σ a ω⁵ P/384, Σ a ω⁶ P/384, Σ a ω k P, Σ a ω² k P
  double emax = 0, he = 0;                // Σ a, Σ a ω⁴/384
};
// At the highest evaluation depth of a point at z under any |η| <= Σ a (the surface if it can be dry).
Scales ScalesAt(const AiryWaves& w, double z) {
  const double h = w.depth_m(), e = w.max_elevation_m();
  double ze = 0.0;
  if (z <= -e) ze = std::clamp(w.stretching() == Stretching::kWheeler ? h * (z + e) / (h - e) : z, -h, 0.0);
  Scales s;
  for (const AiryComponent& c : w.components()) {
    const double a = std::abs(c.amplitude_m), om = c.omega_rad_s, p = Profile(c.k_rad_m, ze, h);
    s.hu += a * std::pow(om, 5) * p / 384.0;
    s.ha += a * std::pow(om, 6) * p / 384.0;
    s.du += a * om * c.k_rad_m * p;
    s.da += a * om * om * c.k_rad_m * p;
    s.emax += a;
    s.he += a * std::pow(om, 4) / 384.0;
  }
  return s;
}
bool Allowed(const AiryWaves& w, double z, int m) {
  const Scales s = ScalesAt(w, z), r = ScalesAt(w, 0.0);
  const double m2 = static_cast<double>(m) * m, m4 = m2 * m2, L = m * kDg;
  // and wet whatever the interpolated elevation's error
  return s.hu * m4 <= r.hu && s.ha * m4 <= r.ha && s.du * m2 <= r.du && s.da * m2 <= r.da &&
         z <= -r.emax - r.he * std::pow(L, 4);
}
// The class depth used for candidate L = m Δ (kinematics_time_grid.h).
double ClassDepth(double z_start, double z, double vz, int m) {
  const double L = m * kDg;
  return std::max({z_start, z, z + L * vz}) + 0.5 * KinematicsTimeGrid::kAccelerationBound * L * L;
}
int ExpectedMultiple(const AiryWaves& w, double z_start, double z, double vz) {
  for (int m = kMaxMultiple; m > 1; m /= 2)
    if (Allowed(w, ClassDepth(z_start, z, vz, m), m)) return m;
  return 1;
}

// --- (a) Fixed points --------------------------------------------------------------------------------

struct FixedPointResult {
  int m = 0;
  double ux = 0, uz = 0, ax = 0, az = 0, eta = 0;  // max |interpolated - AtPoint| over the run
};
// Evaluate at 16 times per Δ (s = 1/2 of every interval among them) over duration_s, the point at rest.
FixedPointResult FixedPointErrors(const Ocean& ocean, const Vec3& p, double dg, int max_multiple,
                                  double duration_s) {
  KinematicsTimeGrid grid(dg, 1, ocean, max_multiple);
  const std::vector<Vec3> x{p}, v{Vec3::Zero()};
  std::vector<Vec3> u(1), acc(1);
  AiryWaves::Workspace ws(ocean.waves());
  FixedPointResult r;
  const long n = std::lround(duration_s / dg) * 16;
  for (long j = 1; j <= n; ++j) {
    const double t = static_cast<double>(j) * dg / 16.0;
    grid.Evaluate(ocean, x, v, t, 0.0, false, u, acc);
    if (r.m == 0) r.m = grid.multiples()[0];
    EXPECT_EQ(grid.multiples()[0], r.m) << "a point at rest keeps its class";
    const WaveState& st = grid.states()[0];
    const WavePoint ex = ocean.waves().AtPoint(p, t, 1.0, ws);
    r.ux = std::max(r.ux, std::abs(st.u.x() - ex.u.x()));
    r.uz = std::max(r.uz, std::abs(st.u.z() - ex.u.z()));
    r.ax = std::max(r.ax, std::abs(st.a.x() - ex.a.x()));
    r.az = std::max(r.az, std::abs(st.a.z() - ex.a.z()));
    r.eta = std::max(r.eta, std::abs(st.eta_m - ex.eta_m));
  }
  return r;
}

// Vertical stretching: at a fixed point every quantity is a sum of A_j cos(ω_j t + φ_j), so the
// Hermite error over L is at most Σ A_j ω_j⁴ L⁴/384 (A = a ω C for u, a ω² C for a, a for η; |C|,
// |S| <= C at z). The criterion promises more: at most the surface bound with Δ, H(0) Δ⁴.
void CheckFixedPoints(const EnvironmentSpec& env, const std::vector<double>& depths, double duration_s,
                      std::vector<int>* chosen) {
  const Ocean ocean(env);
  const AiryWaves& w = ocean.waves();
  const Scales surf = ScalesAt(w, 0.0);
  for (double z : depths) {
    const Vec3 p(40.0, -15.0, z);
    const FixedPointResult r = FixedPointErrors(ocean, p, kDg, kMaxMultiple, duration_s);
    chosen->push_back(r.m);
    // The multiple: allowed at its class depth, and twice it is not (or it is M).
    EXPECT_EQ(r.m, ExpectedMultiple(w, z, z, 0.0)) << "z " << z;
    if (r.m > 1) {
      EXPECT_TRUE(Allowed(w, ClassDepth(z, z, 0.0, r.m), r.m)) << "z " << z;
    }
    if (r.m < kMaxMultiple) {
      EXPECT_FALSE(Allowed(w, ClassDepth(z, z, 0.0, 2 * r.m), 2 * r.m)) << "z " << z;
    }
    // The point's own Hermite bound with L = m Δ, and the magnitudes for the round-off allowance.
    const double L = r.m * kDg, L4 = std::pow(L, 4);
    double bu = 0, ba = 0, be = 0, mu = 0, ma = 0, me = 0;
    for (const AiryComponent& c : w.components()) {
      const double a = std::abs(c.amplitude_m), om = c.omega_rad_s;
      const double C = Profile(c.k_rad_m, z, w.depth_m());
      bu += a * std::pow(om, 5) * C * L4 / 384.0;
      ba += a * std::pow(om, 6) * C * L4 / 384.0;
      be += a * std::pow(om, 4) * L4 / 384.0;
      mu += a * om * C;
      ma += a * om * om * C;
      me += a;
    }
    const double ru = kRoundoffFraction * mu, ra = kRoundoffFraction * ma, re = kRoundoffFraction * me;
    const double su = surf.hu * std::pow(kDg, 4), sa = surf.ha * std::pow(kDg, 4);
    std::printf("z %8.1f m: m %d  err/own bound u_x %.3f u_z %.3f a_x %.3f a_z %.3f eta %.3f;  "
                "err/surface bound (Δ) u %.3f a %.3f\n",
                z, r.m, r.ux / bu, r.uz / bu, r.ax / ba, r.az / ba, r.eta / be,
                std::max(r.ux, r.uz) / su, std::max(r.ax, r.az) / sa);
    EXPECT_LE(r.ux, bu + ru) << z;
    EXPECT_LE(r.uz, bu + ru) << z;
    EXPECT_LE(r.ax, ba + ra) << z;
    EXPECT_LE(r.az, ba + ra) << z;
    EXPECT_LE(r.eta, be + re) << z;
    EXPECT_LE(std::max(r.ux, r.uz), su + ru) << z;
    EXPECT_LE(std::max(r.ax, r.az), sa + ra) << z;
  }
}

TEST(KinematicsAdaptiveGrid, OneComponentChoosesTheLargestAllowedMultipleWithinTheBound) {
  // k = 0.063 rad/m: the multiple grows by 2 about every 44 m of depth (e^{k z} down by 16).
  std::vector<int> m;
  CheckFixedPoints(OneComponentDeepSea(Stretching::kVertical), {-5.0, -30.0, -60.0, -100.0, -150.0, -300.0},
                   40.0, &m);
  EXPECT_EQ(m.front(), 1);  // near the surface
  EXPECT_EQ(m.back(), kMaxMultiple);
  EXPECT_TRUE(std::find(m.begin(), m.end(), 2) != m.end() && std::find(m.begin(), m.end(), 4) != m.end());
}

TEST(KinematicsAdaptiveGrid, CaseStudySeaChoosesTheLargestAllowedMultipleWithinTheBound) {
  const EnvironmentSpec env = CaseStudySea(0.0, Stretching::kVertical);
  const double e = Ocean(env).waves().max_elevation_m();
  std::printf("case-study sea: Σ a = %.2f m\n", e);
  std::vector<int> m;
  CheckFixedPoints(env, {-e - 5.0, -e - 40.0, -e - 100.0, -300.0, -500.0, -900.0}, 60.0, &m);
  EXPECT_EQ(m.back(), kMaxMultiple);
  EXPECT_GT(std::count_if(m.begin(), m.end(), [](int q) { return q > 1 && q < kMaxMultiple; }), 0);
}

// The closed form of one component (OneComponentDeepSea) at p, t, with libm's cosh/sinh.
struct Exact {
  double eta, ux, uz, ax, az;
};
Exact ClosedForm(const Vec3& p, double t, Stretching st) {
  const double a = 1.0, om = 2.0 * kPi / 8.0, h = 1000.0;
  const double k = SolveWavenumber(om, h, kG);
  const double th = k * p.x() - om * t + 30.0 * kDegToRad;
  const double eta = a * std::cos(th);
  double ze = std::min(p.z(), 0.0);
  if (st == Stretching::kWheeler) ze = h * (p.z() - eta) / (h + eta);
  const double C = std::cosh(k * (ze + h)) / std::sinh(k * h), S = std::sinh(k * (ze + h)) / std::sinh(k * h);
  return {eta, a * om * C * std::cos(th), a * om * S * std::sin(th), a * om * om * C * std::sin(th),
          -a * om * om * S * std::cos(th)};
}

TEST(KinematicsAdaptiveGrid, ErrorIsFourthOrderInTheLongInterval) {
  // Δ = 0.1, 0.05, 0.025 s with M = 8 at 150 m depth, where every one of them takes m = 8: the
  // point's interval is 0.8, 0.4, 0.2 s and its error must fall 16-fold per halving. Tolerance as
  // kinematics_time_grid_test's: the next term is (ωL)² ≈ 0.4 relative at L = 0.8 s (so 0.25 in the
  // order), and an order-3 or slope-less scheme is far outside.
  constexpr double kOrderTolerance = 0.25;
  const Vec3 p(30.0, 5.0, -150.0);
  for (Stretching st : {Stretching::kVertical, Stretching::kWheeler}) {
    const Ocean ocean(OneComponentDeepSea(st));
    std::vector<std::array<double, 5>> err;
    for (double dg : {0.1, 0.05, 0.025}) {
      KinematicsTimeGrid grid(dg, 1, ocean, kMaxMultiple);
      const std::vector<Vec3> x{p}, v{Vec3::Zero()};
      std::vector<Vec3> u(1), acc(1);
      std::array<double, 5> e{};
      const double L = kMaxMultiple * dg;
      const long n = std::lround(24.0 / L) * 16;  // 16 times per interval L, 24 s
      for (long j = 1; j <= n; ++j) {
        const double t = static_cast<double>(j) * L / 16.0;
        grid.Evaluate(ocean, x, v, t, 0.0, false, u, acc);
        ASSERT_EQ(grid.multiples()[0], kMaxMultiple) << dg;
        const WaveState& s = grid.states()[0];
        const Exact ex = ClosedForm(p, t, st);
        const double d[5] = {s.u.x() - ex.ux, s.u.z() - ex.uz, s.a.x() - ex.ax, s.a.z() - ex.az, s.eta_m - ex.eta};
        for (int q = 0; q < 5; ++q) e[q] = std::max(e[q], std::abs(d[q]));
      }
      err.push_back(e);
    }
    for (int q = 0; q < 5; ++q) {
      const double o1 = std::log2(err[0][q] / err[1][q]), o2 = std::log2(err[1][q] / err[2][q]);
      std::printf("%s quantity %d (u_x u_z a_x a_z eta): errors %.3e %.3e %.3e, orders %.3f %.3f\n",
                  st == Stretching::kWheeler ? "Wheeler " : "vertical", q, err[0][q], err[1][q], err[2][q], o1, o2);
      EXPECT_NEAR(o1, 4.0, kOrderTolerance);
      EXPECT_NEAR(o2, 4.0, kOrderTolerance);
    }
  }
}

// --- (b) A point rising through the depth classes ----------------------------------------------------

TEST(KinematicsAdaptiveGrid, RisingPointShortensItsIntervalAndStaysC1AndWithinTheSurfaceBound) {
  // One component, vertical stretching; the point moves on the straight line x(t) = x0 + v t (so the
  // predicted positions are exact) from 220 m depth to 20 m. Evaluated at every step (dt = Δ/10) and
  // at T_k ± δ around every grid time, the state passed being the one at the grid time T_k that
  // starts the interval holding t (what the integrators pass).
  const Ocean ocean(OneComponentDeepSea(Stretching::kVertical));
  const AiryWaves& w = ocean.waves();
  const Vec3 x0(0.0, 0.0, -220.0), vel(0.6, 0.0, 1.0);
  auto path = [&](double t) { return Vec3(x0 + t * vel); };
  constexpr double kDelta = 1e-4;  // δ: > kGridSnap Δ = 1e-5 s, << Δ
  const double dt = kDg / 10.0, duration = 200.0;
  const long grid_times = std::lround(duration / kDg);
  enum Tag { kStep, kMinus, kAt, kPlus };
  struct When {
    double t;
    Tag tag;
  };
  std::vector<When> times;
  for (long k = 1; k <= grid_times; ++k) {
    const double tk = static_cast<double>(k) * kDg;
    for (int j = 1; j < 10; ++j) times.push_back({tk - kDg + j * dt, kStep});
    times.push_back({tk - kDelta, kMinus});
    times.push_back({tk, kAt});
    times.push_back({tk + kDelta, kPlus});
  }
  KinematicsTimeGrid grid(kDg, 1, ocean, kMaxMultiple);
  std::vector<Vec3> x(1), v{vel}, u(1), acc(1);
  std::vector<double> storage(AiryWaves::kRateWorkspacePerComponent * w.padded_components());
  const Scales surf = ScalesAt(w, 0.0);
  const double om = 2.0 * kPi / 8.0, k_w = SolveWavenumber(om, 1000.0, kG);
  // The surface bound with Δ at this speed (a_max = 0 on a straight path): the criterion promises it
  // everywhere on the path.
  const double surface_bound = surf.hu * std::pow(kDg, 4) + surf.du * vel.norm() * kDg / 4.0;
  double worst_ratio = 0.0, worst_slope = 0.0;
  std::vector<int> seen;
  std::int64_t last_start = -1;
  int last_m = kMaxMultiple;
  double f_minus = 0, f_at = 0;  // u_x at T - δ and at T
  int boundaries = 0, switches = 0;
  for (const When& when : times) {
    const double t = when.t;
    const std::int64_t k = grid.IntervalOf(t);
    x[0] = path(static_cast<double>(k) * kDg);
    grid.Evaluate(ocean, x, v, t, 0.0, false, u, acc);
    const int m = grid.multiples()[0];
    const std::int64_t start = grid.interval_starts()[0];
    const double fx = grid.states()[0].u.x();
    if (when.tag == kMinus) f_minus = fx;
    if (when.tag == kAt) f_at = fx;
    if (start != last_start) {  // entered an interval at T_a
      const double ta = static_cast<double>(start) * kDg;
      EXPECT_EQ(m, ExpectedMultiple(w, path(ta).z(), path(ta).z(), vel.z())) << "t " << ta;
      EXPECT_LE(m, last_m) << "rising: the interval never lengthens, t " << ta;
      if (seen.empty() || seen.back() != m) seen.push_back(m);
      // C¹ at the boundary T_a (t = T_a + δ now): both one-sided slopes against the sample's exact
      // du/dt at T_a. Each deviates by at most δ max|p''| / 2 with the cubic's |p''| <= |∂²u/∂t²|
      // plus 6 |f1 - f0 - L d| / L² from the motion, bounded by a ω³ C + 6 |v| k a ω C / L (C at the
      // boundary's depth + 1 m, L the shorter interval); plus the quotients' round-off. (A slope that
      // jumps, e.g. a start sample re-taken at another position, is off by ≈ |v| k a ω C: ~70x this.)
      if (when.tag == kPlus && start == k && last_start >= 0) {
        ASSERT_NEAR(ta, t - kDelta, 1e-12);
        const WaveSample s = w.SampleAt(path(ta), ta, 1.0, 0.0, storage);
        const double C = Profile(k_w, path(ta).z() + 1.0, 1000.0);
        const double p2 = om * om * om * C + 6.0 * vel.norm() * k_w * om * C / (std::min(m, last_m) * kDg);
        const double tol = kDelta * p2 + 8.0 * 2.2e-16 * om * C / kDelta;
        const double left = (f_at - f_minus) / kDelta, right = (fx - f_at) / kDelta;
        EXPECT_NEAR(left, s.du_dt.x(), tol) << "t " << ta;
        EXPECT_NEAR(right, s.du_dt.x(), tol) << "t " << ta;
        worst_slope = std::max(worst_slope, std::max(std::abs(left - s.du_dt.x()), std::abs(right - s.du_dt.x())) / tol);
        ++boundaries;
        if (m != last_m) ++switches;
      }
      last_m = m;
      last_start = start;
    }
    const Exact ex = ClosedForm(path(t), t, Stretching::kVertical);
    const double err = std::max(std::abs(grid.states()[0].u.x() - ex.ux), std::abs(grid.states()[0].u.z() - ex.uz));
    worst_ratio = std::max(worst_ratio, err / surface_bound);
  }
  std::printf("rising point: multiples");
  for (int m : seen) std::printf(" %d", m);
  std::printf("; C¹ checked at %d interval boundaries (%d of them changing the multiple), worst slope "
              "deviation / tolerance %.3f; worst error / surface bound %.3f\n",
              boundaries, switches, worst_slope, worst_ratio);
  EXPECT_EQ(seen, (std::vector<int>{8, 4, 2, 1}));
  EXPECT_EQ(switches, 3);
  EXPECT_GT(boundaries, 100);
  EXPECT_LE(worst_ratio, 1.0);
}

// --- (c) EvaluateFused = Evaluate, on every instruction set -------------------------------------------

TEST(KinematicsAdaptiveGrid, FusedPathIsEvaluateBitForBitOnEveryInstructionSet) {
  // The case study's sea with its tolerance (so the deep points are below the wave zone) and
  // stretching, a two-row current read below the instantaneous surface; 90 points from 8 m above
  // the mean level to 1700 m deep, oscillating ±6 m vertically and ±3 m horizontally; 600 steps
  // with a jump back in time at step 300.
  EnvironmentSpec env = CaseStudySea(1e-6, Stretching::kWheeler);
  env.current = {{0.0, 0.9, 10.0}, {300.0, 0.3, 10.0}, {1800.0, 0.0, 10.0}};
  env.current_reference = CurrentReference::kInstantaneousSurface;
  const Ocean ocean(env);
  constexpr std::size_t kPoints = 90;
  std::vector<Vec3> base(kPoints);
  for (std::size_t i = 0; i < kPoints; ++i)
    base[i] = Vec3(25.0 * static_cast<double>(i % 3), 7.0, 8.0 - 1708.0 * std::pow(static_cast<double>(i) / (kPoints - 1), 1.5));
  auto state = [&](double t, std::vector<Vec3>* x, std::vector<Vec3>* v) {
    for (std::size_t i = 0; i < kPoints; ++i) {
      const double ph = 0.3 * static_cast<double>(i), wz = 2.0 * kPi / 20.0, wx = 2.0 * kPi / 13.0;
      (*x)[i] = base[i] + Vec3(3.0 * std::sin(wx * t + ph), 0.0, 6.0 * std::sin(wz * t + ph));
      (*v)[i] = Vec3(3.0 * wx * std::cos(wx * t + ph), 0.0, 6.0 * wz * std::cos(wz * t + ph));
    }
  };
  const VectorIsa best = ActiveVectorIsa();
  std::vector<double> reference;
  int variants = 0;
  for (VectorIsa isa : {VectorIsa::kBaseline, VectorIsa::kAvx2, VectorIsa::kAvx512}) {
    if (!SetVectorIsa(isa)) continue;
    ++variants;
    KinematicsTimeGrid plain(kDg, kPoints, ocean, kMaxMultiple), fused(kDg, kPoints, ocean, kMaxMultiple);
    std::vector<Vec3> x(kPoints), v(kPoints), u1(kPoints), a1(kPoints), u2(kPoints), a2(kPoints);
    std::vector<double> got;
    long differing = 0;
    for (int n = 1; n <= 600; ++n) {
      const int step = n <= 300 ? n : n - 250;  // back to step 50 after 300
      const double t = step * 0.01;
      state(static_cast<double>(plain.IntervalOf(t)) * kDg, &x, &v);
      plain.Evaluate(ocean, x, v, t, 5.0, true, u1, a1);
      fused.EvaluateFused(ocean, x, v, t, 5.0, true, u2, a2);
      for (std::size_t i = 0; i < kPoints; ++i) {
        for (int c = 0; c < 3; ++c) {
          differing += u1[i][c] != u2[i][c];
          differing += a1[i][c] != a2[i][c];
          got.push_back(u2[i][c]);
          got.push_back(a2[i][c]);
        }
      }
    }
    const auto entries = fused.class_entries();
    std::printf("%s: %ld differing doubles; intervals entered by multiple 1/2/4/8: %lld %lld %lld %lld\n",
                VectorIsaName(isa), differing, static_cast<long long>(entries[0]), static_cast<long long>(entries[1]),
                static_cast<long long>(entries[2]), static_cast<long long>(entries[3]));
    EXPECT_EQ(differing, 0);
    for (std::int64_t e : entries) EXPECT_GT(e, 0);  // every class exercised
    if (reference.empty()) reference = got;
    ASSERT_EQ(got.size(), reference.size());
    long across = 0;
    for (std::size_t j = 0; j < got.size(); ++j) across += got[j] != reference[j];
    EXPECT_EQ(across, 0) << VectorIsaName(isa);
  }
  SetVectorIsa(best);
  EXPECT_GE(variants, 1);
}

// --- (d) A line-only run -------------------------------------------------------------------------------

// The bound of kinematics_time_grid.h with Δ at the surface relative to V0 (as
// kinematics_time_grid_test): (ω_max Δ)⁴/384 + K (Δ |v|/4 + a_max Δ²/2 + dt |v|).
double KinematicsBound(const Scenario& sc, double interval_s, double v_max, double a_max) {
  const EnvironmentSpec& env = sc.environment;
  const AiryWaves w(env.depth_m, env.gravity_m_s2, EnvironmentWaveComponents(env), env.stretching, 0.0);
  double v0 = 0, kv = 0, wmax = 0;
  for (const AiryComponent& c : w.components()) {
    v0 += std::abs(c.a_omega) * c.coth_kh;
    kv += std::abs(c.a_omega) * c.coth_kh * c.k_rad_m;
    wmax = std::max(wmax, c.omega_rad_s);
  }
  const double K = kv / v0;
  return std::pow(wmax * interval_s, 4) / 384.0 +
         K * (0.25 * interval_s * v_max + 0.5 * a_max * interval_s * interval_s + sc.analysis.dt_s * v_max);
}

TEST(KinematicsAdaptiveGrid, DeepLineOnlyRunAgreesWithTheUniformGridAndDoesNotAllocate) {
  // The deep-water taut leg (1800 m, fairlead fixed at 20 m depth) in the case study's sea: top
  // tension with max = 4Δ and 8Δ against the uniform Δ = 0.1 s. Tolerance 4 ε with ε the bound with Δ
  // at the surface (the criterion keeps every node within it; the factor 4 as in
  // kinematics_time_grid_test: 2 for drag quadratic in the relative velocity, 2 for std >= amplitude/2).
  constexpr double kDuration_s = 30.0, kDt_s = 0.01;
  auto scenario = [](double max_s) {
    Scenario sc = test::DeepWaterTautScenario(50.0);
    sc.environment = CaseStudySea(1e-6, Stretching::kWheeler);
    sc.environment.current = {{0.0, 0.8, 0.0}, {200.0, 0.2, 0.0}, {1800.0, 0.0, 0.0}};
    sc.analysis.ramp_s = 8.0;
    sc.analysis.dt_s = kDt_s;
    sc.environment.kinematics_interval_s = kDg;
    sc.environment.kinematics_interval_max_s = max_s;
    return sc;
  };
  std::vector<double> tension[3];
  std::int64_t samples[3] = {0, 0, 0};
  double v_max = 0;
  const double max_s[3] = {0.0, 4 * kDg, 8 * kDg};
  for (int which = 0; which < 3; ++which) {
    const Scenario sc = scenario(max_s[which]);
    LineAnalysis la(sc);
    ASSERT_TRUE(la.SolveStatics(0).result.converged);
    ASSERT_TRUE(la.StartDynamics(0));
    const int n = static_cast<int>(std::lround(kDuration_s / kDt_s));
    tension[which].reserve(n);
    for (int k = 0; k < n; ++k) {
      if (k == 20) {
        g_allocations = 0;
        g_counting = true;
      }
      const StepResult r = la.StepLine(0, kDt_s);
      if (k == n - 1) g_counting = false;
      ASSERT_TRUE(r.ok()) << k;
      tension[which].push_back(la.solver(0).top_force().norm());
      for (const Vec3& vv : la.solver(0).velocities()) v_max = std::max(v_max, vv.norm());
    }
    g_counting = false;
    EXPECT_EQ(g_allocations.load(), 0) << "max " << max_s[which];
    const KinematicsTimeGrid* g = la.solver(0).kinematics_grid();
    ASSERT_NE(g, nullptr);
    EXPECT_EQ(g->max_multiple(), which == 0 ? 1 : (which == 1 ? 4 : 8));
    samples[which] = which == 0 ? static_cast<std::int64_t>(la.solver(0).positions().size()) * g->sample_passes()
                                : g->point_samples();
    if (which > 0) {
      // Node-time at each multiple: an interval entered with m lasts m Δ.
      double all = 0;
      for (std::size_t j = 0; j < g->class_entries().size(); ++j) all += static_cast<double>(g->class_entries()[j] << j);
      std::printf("max %.1f s: %zu nodes, node-time by multiple:", max_s[which], la.solver(0).positions().size());
      for (std::size_t j = 0; j < g->class_entries().size(); ++j)
        std::printf(" %d: %.1f %%", 1 << j, 100.0 * static_cast<double>(g->class_entries()[j] << j) / all);
      std::printf("; point samples %lld\n", static_cast<long long>(samples[which]));
    }
  }
  const Scenario sc = scenario(0.0);
  double wmax = 0;
  for (const auto& c : EnvironmentWaveComponents(sc.environment)) wmax = std::max(wmax, 2 * kPi / c.period_s);
  const double tol = 4.0 * KinematicsBound(sc, kDg, v_max, wmax * v_max);
  for (int which = 1; which < 3; ++which) {
    const double d = RelRms(tension[0], tension[which]);
    std::printf("max %.1f s vs uniform: top tension RMS diff / std %.4e (tolerance %.2e, node speed up to %.3f m/s); "
                "point samples %lld vs %lld (%.2fx fewer)\n",
                max_s[which], d, tol, v_max, static_cast<long long>(samples[which]), static_cast<long long>(samples[0]),
                static_cast<double>(samples[0]) / static_cast<double>(samples[which]));
    EXPECT_LE(d, tol);
    EXPECT_GT(d, 0.0);  // the longer intervals are in use
    EXPECT_LT(samples[which], samples[0]);
  }
  EXPECT_LT(samples[2], samples[1]);
}

// --- (e) The key ---------------------------------------------------------------------------------------

std::string ScenarioText(const std::string& waves_lines) {
  return "name: k\nenvironment:\n  depth_m: 100\n  waves:\n" + waves_lines +
         "    components:\n      - {height_m: 1, period_s: 8}\n"
         "line_types:\n  - {name: c, diameter_m: 0.1, mass_per_length_kg_m: 100, EA_N: 1e8, Cdn: 1, Can: 1}\n"
         "lines:\n  - {name: l, anchor: [0, 0, -100], top: [200, 0, -5], "
         "segments: [{type: c, length_m: 250, element_length_m: 25}]}\n"
         "analysis:\n  dt_s: 0.01\n";
}

TEST(KinematicsAdaptiveGrid, ScenarioKeyIsAPowerOfTwoMultipleOfTheInterval) {
  const std::string iv = "    kinematics_interval_s: 0.1\n";
  const Scenario none = LoadScenarioText(ScenarioText(iv), "k.yaml", "");
  EXPECT_EQ(none.environment.kinematics_interval_max_s, 0.0);
  EXPECT_EQ(ExpandedScenarioYaml(none).find("kinematics_interval_max_s"), std::string::npos);
  for (const char* ok : {"0.1", "0.2", "0.4", "0.8", "1.6"}) {
    const Scenario s = LoadScenarioText(ScenarioText(iv + "    kinematics_interval_max_s: " + ok + "\n"), "k.yaml", "");
    EXPECT_EQ(s.environment.kinematics_interval_max_s, std::stod(ok));
    EXPECT_NE(ExpandedScenarioYaml(s).find("kinematics_interval_max_s"), std::string::npos);
    EXPECT_EQ(BuildLine(s, s.lines[0]).model.kinematics_interval_max_s, std::stod(ok));
    // The expanded scenario reads back to the same key.
    EXPECT_EQ(LoadScenarioText(ExpandedScenarioYaml(s), "e.yaml", "").environment.kinematics_interval_max_s,
              std::stod(ok));
  }
  struct Bad {
    std::string lines, expect;
  };
  for (const Bad& b : {Bad{iv + "    kinematics_interval_max_s: 0.3\n", "power-of-two multiple"},
                       Bad{iv + "    kinematics_interval_max_s: 0.05\n", "power-of-two multiple"},
                       Bad{iv + "    kinematics_interval_max_s: 0.4000001\n", "power-of-two multiple"},
                       Bad{iv + "    kinematics_interval_max_s: -0.4\n", "> 0"},
                       Bad{iv + "    kinematics_interval_max_s: 0\n", "> 0"},
                       Bad{"    kinematics_interval_max_s: 0.4\n", "needs environment.waves.kinematics_interval_s > 0"}}) {
    try {
      LoadScenarioText(ScenarioText(b.lines), "k.yaml", "");
      ADD_FAILURE() << b.lines << " accepted";
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("environment.waves.kinematics_interval_max_s"), std::string::npos) << what;
      EXPECT_NE(what.find(b.expect), std::string::npos) << what;
      EXPECT_NE(what.find("k.yaml"), std::string::npos) << what;
    }
  }
  // All problems at once: a bad interval and a bad maximum are both reported.
  try {
    LoadScenarioText(ScenarioText("    kinematics_interval_s: 0.015\n    kinematics_interval_max_s: 0.04\n"), "k.yaml", "");
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("multiple of analysis.dt_s"), std::string::npos) << what;
    EXPECT_NE(what.find("power-of-two multiple"), std::string::npos) << what;
  }
}

}  // namespace
}  // namespace fps::engine
