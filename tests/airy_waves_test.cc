#include "engine/environment/airy_waves.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "engine/environment/ocean.h"

namespace fps::engine {
namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();
constexpr double kG = 9.81;

// Relative dispersion residual |g k tanh(kh) - ω²| / ω²: the solve itself is at round-off; evaluating
// the residual adds the roundings of k = y/h, k h, tanh, g k and the product (each <= 1/2 ulp, tanh ~1
// ulp, amplified at most 2x by d ln(y tanh y)/d ln y <= 2), so 8 ulp bounds it with margin.
constexpr double kDispersionResidualTol = 8 * kEps;

// Central differences with a step δ have truncation error ~ (k δ)² / 6 relative to the derivative
// (k ~ 0.05-0.4 rad/m, δ = 1e-3 m → < 3e-8) and round-off ~ eps |f| / δ relative to |f'| ~ k |f|
// (< 1e-12). Tolerances are relative to the derivative's scale (a ω k for velocity gradients).
constexpr double kSpaceStep_m = 1e-3;
constexpr double kFdSpaceTol = 1e-7;
// In time: ω ~ 0.3-1.3 rad/s, δt = 1e-4 s → truncation (ω δt)² / 6 < 3e-9, round-off < 1e-11.
constexpr double kTimeStep_s = 1e-4;
constexpr double kFdTimeTol = 1e-7;

// Summing components in another order (they are stored sorted by k) moves results by a few ulp of
// the largest term.
constexpr double kReorderTol = 16 * kEps;

WaveComponentSpec Component(double height_m, double period_s, double direction_deg, double phase_deg) {
  WaveComponentSpec c;
  c.height_m = height_m;
  c.period_s = period_s;
  c.direction_deg = direction_deg;
  c.phase_deg = phase_deg;
  return c;
}

WavePoint Eval(const AiryWaves& w, const Vec3& p, double t, double scale = 1.0) {
  AiryWaves::Workspace ws(w);
  return w.AtPoint(p, t, scale, ws);
}

// Intermediate-depth components (kh from ~0.8 to ~4) in oblique directions.
constexpr double kDepth_m = 30.0;
std::vector<WaveComponentSpec> TwoComponents() {
  return {Component(3.0, 9.0, 30.0, 20.0), Component(1.0, 5.0, -60.0, 75.0)};
}

// Points well below the deepest possible trough, so every one is wet and unstretched under kVertical.
std::vector<Vec3> InteriorPoints() {
  std::vector<Vec3> p;
  for (double z : {-3.0, -7.5, -15.0, -29.0})
    for (double x : {-12.0, 3.0, 40.0}) p.emplace_back(x, 0.37 * x - 5.0, z);
  return p;
}

// Scale of the velocity amplitude a ω and of its gradients a ω k, summed over components.
double VelocityScale(const AiryWaves& w) {
  double s = 0;
  for (const auto& c : w.components()) s += c.a_omega;
  return s;
}
double GradientScale(const AiryWaves& w) {
  double s = 0;
  for (const auto& c : w.components()) s += c.a_omega * c.k_rad_m;
  return s;
}
double AccelerationScale(const AiryWaves& w) {
  double s = 0;
  for (const auto& c : w.components()) s += c.a_omega2;
  return s;
}

// ---------------------------------------------------------------------------------------------
TEST(Dispersion, ResidualWithinFewUlp) {
  double worst = 0;
  for (double h : {0.3, 2.0, 15.0, 100.0, 1000.0, 8000.0}) {
    for (double T = 0.5; T < 500.0; T *= 1.19) {
      const double omega = 2 * kPi / T;
      const double k = SolveWavenumber(omega, h, kG);
      const double rel = std::abs(kG * k * std::tanh(k * h) - omega * omega) / (omega * omega);
      worst = std::max(worst, rel);
      EXPECT_LE(rel, kDispersionResidualTol) << "h=" << h << " T=" << T << " kh=" << k * h;
    }
  }
  RecordProperty("worst_relative_residual_ulp", std::to_string(worst / kEps));
}

TEST(Dispersion, DeepWaterThresholdIsWhereTanhIsOne) {
  EXPECT_EQ(std::tanh(kDeepWaterKh), 1.0);
  // Beyond the threshold the result is exactly the deep-water wavenumber.
  const double omega = 2 * kPi / 4.0;
  const double h = 1.01 * kDeepWaterKh * kG / (omega * omega);
  EXPECT_EQ(SolveWavenumber(omega, h, kG), omega * omega / kG);
  // Below it Newton runs and must agree with ω² = g k within 1/tanh(kh) - 1 (= 4.1e-9 at kh = 10).
  const double h10 = 10.0 * kG / (omega * omega);
  const double k = SolveWavenumber(omega, h10, kG);
  EXPECT_NEAR(k / (omega * omega / kG), 1.0, 1e-8);
}

TEST(Dispersion, ShallowLimit) {
  // ω = k sqrt(g h) sqrt(tanh(kh)/kh) = k sqrt(g h) (1 - (kh)²/6 + O((kh)⁴)).
  const double h = 2.0;
  for (double T : {200.0, 1000.0, 5000.0}) {
    const double omega = 2 * kPi / T;
    const double k = SolveWavenumber(omega, h, kG);
    const double kh = k * h;
    ASSERT_LT(kh, 0.02);
    const double ratio = omega / (k * std::sqrt(kG * h));
    EXPECT_NEAR(ratio, 1.0, kh * kh / 6 * 1.001 + 1e-15) << "T=" << T;  // the limit itself
    // The next term is 19 (kh)⁴ / 360: a tolerance of (kh)⁴ checks the (kh)²/6 correction too.
    EXPECT_NEAR(ratio, 1.0 - kh * kh / 6, kh * kh * kh * kh + 4 * kEps) << "T=" << T;
  }
}

// ---------------------------------------------------------------------------------------------
TEST(AiryWaves, ComponentsSortedByWavenumber) {
  const auto spec = std::vector<WaveComponentSpec>{Component(1, 4, 0, 0), Component(1, 12, 0, 0),
                                                    Component(1, 7, 0, 0)};
  const AiryWaves w(kDepth_m, kG, spec, Stretching::kVertical);
  ASSERT_EQ(w.components().size(), 3u);
  for (std::size_t j = 1; j < 3; ++j)
    EXPECT_LE(w.components()[j - 1].k_rad_m, w.components()[j].k_rad_m);
}

TEST(AiryWaves, ElevationMatchesDefinition) {
  const auto spec = TwoComponents();
  const AiryWaves w(kDepth_m, kG, spec, Stretching::kVertical);
  const double x = 13.0, y = -4.0, t = 2.7;
  double expected = 0;
  for (const auto& s : spec) {
    const double omega = 2 * kPi / s.period_s;
    const double k = SolveWavenumber(omega, kDepth_m, kG);
    const double b = s.direction_deg * kDegToRad;
    expected += 0.5 * s.height_m *
                std::cos(k * (std::cos(b) * x + std::sin(b) * y) - omega * t + s.phase_deg * kDegToRad);
  }
  EXPECT_NEAR(w.Elevation(x, y, t, 1.0), expected, kReorderTol * 4.0);
}

TEST(AiryWaves, ContinuityAndIrrotationalityBelowMeanLevel) {
  const AiryWaves w(kDepth_m, kG, TwoComponents(), Stretching::kVertical);
  const double tol = kFdSpaceTol * GradientScale(w);
  const double d = kSpaceStep_m;
  for (double t : {0.0, 3.3}) {
    for (const Vec3& p : InteriorPoints()) {
      // J(i, j) = ∂u_i / ∂x_j by central differences.
      Mat3 J;
      for (int j = 0; j < 3; ++j) {
        const Vec3 e = Vec3::Unit(j) * d;
        J.col(j) = (Eval(w, p + e, t).u - Eval(w, p - e, t).u) / (2 * d);
      }
      EXPECT_NEAR(J.trace(), 0.0, tol) << "div u at " << p.transpose();
      EXPECT_NEAR(J(2, 1), J(1, 2), tol) << "curl_x at " << p.transpose();
      EXPECT_NEAR(J(0, 2), J(2, 0), tol) << "curl_y at " << p.transpose();
      EXPECT_NEAR(J(1, 0), J(0, 1), tol) << "curl_z at " << p.transpose();
      // Not a vacuous check: the gradients are of the expected size.
      EXPECT_GT(J.norm(), 1e-3 * GradientScale(w));
    }
  }
}

TEST(AiryWaves, NoFlowThroughSeabed) {
  for (Stretching s : {Stretching::kVertical, Stretching::kExtrapolation}) {
    const AiryWaves w(kDepth_m, kG, TwoComponents(), s);
    for (double x : {-20.0, 0.0, 17.0}) {
      for (double t : {0.0, 1.1, 4.0}) {
        const WavePoint wp = Eval(w, Vec3(x, 2.0, -kDepth_m), t);
        ASSERT_TRUE(wp.wet);
        // S(-h) = sinh(0) = 0 exactly in the expm1 form.
        EXPECT_EQ(wp.u.z(), 0.0);
        EXPECT_EQ(wp.a.z(), 0.0);
        EXPECT_GT(wp.u.head<2>().norm() + wp.a.head<2>().norm(), 0.0);
        // Below the seabed the seabed values hold.
        const WavePoint below = Eval(w, Vec3(x, 2.0, -kDepth_m - 0.5), t);
        EXPECT_EQ(below.u, wp.u);
      }
    }
  }
  // Wheeler maps -h to -h up to one rounding of h (h+η)/(h+η).
  const AiryWaves w(kDepth_m, kG, TwoComponents(), Stretching::kWheeler);
  const WavePoint wp = Eval(w, Vec3(5.0, 1.0, -kDepth_m), 0.7);
  EXPECT_NEAR(wp.u.z(), 0.0, 4 * kEps * kDepth_m * GradientScale(w));
}

TEST(AiryWaves, LinearisedKinematicSurfaceCondition) {
  // ∂η/∂t = w at z = 0. z = 0 is only wet under a crest (η >= 0), so sample where it is.
  const AiryWaves w(kDepth_m, kG, TwoComponents(), Stretching::kVertical);
  const double tol = kFdTimeTol * VelocityScale(w);
  int tested = 0;
  for (double x = -30.0; x < 30.0; x += 2.5) {
    for (double t : {0.4, 2.9}) {
      const double y = 0.5 * x;
      if (w.Elevation(x, y, t, 1.0) < 0.0) continue;
      const double deta_dt =
          (w.Elevation(x, y, t + kTimeStep_s, 1.0) - w.Elevation(x, y, t - kTimeStep_s, 1.0)) /
          (2 * kTimeStep_s);
      const WavePoint wp = Eval(w, Vec3(x, y, 0.0), t);
      ASSERT_TRUE(wp.wet);
      EXPECT_NEAR(wp.u.z(), deta_dt, tol) << "x=" << x << " t=" << t;
      ++tested;
    }
  }
  EXPECT_GE(tested, 10);
}

TEST(AiryWaves, AccelerationIsTimeDerivativeOfVelocity) {
  for (Stretching s : {Stretching::kVertical, Stretching::kExtrapolation}) {
    const AiryWaves w(kDepth_m, kG, TwoComponents(), s);
    const double tol = kFdTimeTol * AccelerationScale(w);
    for (double t : {0.0, 2.2, 7.9}) {
      for (const Vec3& p : InteriorPoints()) {
        const Vec3 dudt =
            (Eval(w, p, t + kTimeStep_s).u - Eval(w, p, t - kTimeStep_s).u) / (2 * kTimeStep_s);
        const Vec3 a = Eval(w, p, t).a;
        for (int i = 0; i < 3; ++i) EXPECT_NEAR(a[i], dudt[i], tol) << p.transpose();
      }
    }
  }
}

TEST(AiryWaves, SuperpositionBelowTroughs) {
  const auto spec = TwoComponents();
  const AiryWaves both(kDepth_m, kG, spec, Stretching::kVertical);
  const AiryWaves first(kDepth_m, kG, std::span(spec).first(1), Stretching::kVertical);
  const AiryWaves second(kDepth_m, kG, std::span(spec).last(1), Stretching::kVertical);
  const double tu = kReorderTol * VelocityScale(both);
  const double ta = kReorderTol * AccelerationScale(both);
  for (double t : {0.0, 5.5}) {
    for (const Vec3& p : InteriorPoints()) {
      const WavePoint s = Eval(both, p, t), a = Eval(first, p, t), b = Eval(second, p, t);
      for (int i = 0; i < 3; ++i) {
        EXPECT_NEAR(s.u[i], a.u[i] + b.u[i], tu);
        EXPECT_NEAR(s.a[i], a.a[i] + b.a[i], ta);
      }
      EXPECT_NEAR(s.eta_m, a.eta_m + b.eta_m, kReorderTol * 4.0);
    }
  }
}

TEST(AiryWaves, DryAboveTheSurface) {
  EnvironmentSpec env;
  env.depth_m = kDepth_m;
  env.waves = {Component(4.0, 8.0, 0.0, 0.0)};
  env.current = {CurrentRow{0.0, 1.0, 0.0}, CurrentRow{30.0, 0.5, 0.0}};
  for (Stretching s : {Stretching::kVertical, Stretching::kWheeler, Stretching::kExtrapolation}) {
    env.stretching = s;
    const Ocean ocean(env);
    const AiryComponent& c = ocean.waves().components()[0];
    const double t = 1.3;
    const double x_crest = c.omega_rad_s * t / c.k_rad_m;  // θ = 0: η = +a
    const double x_trough = x_crest + kPi / c.k_rad_m;     // θ = π: η = -a
    std::vector<Vec3> p = {{x_crest, 0, 2.0 + 1e-9}, {x_crest, 0, 2.0 - 1e-6},
                           {x_trough, 0, 0.0},       {x_trough, 0, -2.0 + 1e-6},
                           {x_trough, 0, -2.0 - 1e-6}};
    std::vector<Vec3> u(p.size()), a(p.size());
    ocean.Kinematics(p, t, FieldScale{}, u, a);
    for (int i : {0, 2, 3}) {
      EXPECT_EQ(u[i], Vec3::Zero()) << "point " << i;  // no wave and no current in the air
      EXPECT_EQ(a[i], Vec3::Zero()) << "point " << i;
    }
    for (int i : {1, 4}) EXPECT_GT(u[i].norm(), 0.1) << "point " << i;
  }
}

TEST(AiryWaves, StretchingAboveMeanLevel) {
  const auto spec = std::vector<WaveComponentSpec>{Component(4.0, 8.0, 25.0, 0.0)};
  const AiryWaves vertical(kDepth_m, kG, spec, Stretching::kVertical);
  const AiryWaves wheeler(kDepth_m, kG, spec, Stretching::kWheeler);
  const AiryWaves extrap(kDepth_m, kG, spec, Stretching::kExtrapolation);
  const AiryComponent& c = vertical.components()[0];
  for (double t : {0.2, 1.0, 2.5, 5.0}) {  // crests and troughs pass x = y = 0
    const double eta = vertical.Elevation(0, 0, t, 1.0);
    const WavePoint at0 = Eval(vertical, Vec3(0, 0, 0), t);
    // Wheeler at the instantaneous surface takes the linear value at z = 0, crest or trough:
    // z' = h (η - η) / (h + η) = 0 exactly, so the arithmetic is the same.
    const WavePoint wh = Eval(wheeler, Vec3(0, 0, eta), t);
    ASSERT_TRUE(wh.wet);
    const WavePoint lin0 = Eval(extrap, Vec3(0, 0, 0), t);  // unstretched z = 0 (wet only if η >= 0)
    if (eta >= 0) {
      EXPECT_EQ(wh.u, at0.u);
      EXPECT_EQ(wh.a, at0.a);
      EXPECT_EQ(lin0.u, at0.u);
      // Vertical: anything in (0, η] takes the z = 0 value.
      EXPECT_EQ(Eval(vertical, Vec3(0, 0, 0.5 * eta), t).u, at0.u);
      EXPECT_EQ(Eval(vertical, Vec3(0, 0, eta), t).u, at0.u);
      // Extrapolation: value at 0 plus z times the z-gradient at 0, the gradient from a one-sided
      // second-order difference below z = 0 (truncation ~ (k δ)² / 3).
      const double d = kSpaceStep_m;
      const Vec3 dudz = (3 * at0.u - 4 * Eval(extrap, Vec3(0, 0, -d), t).u +
                         Eval(extrap, Vec3(0, 0, -2 * d), t).u) / (2 * d);
      const double z = 0.7 * eta;
      const Vec3 ue = Eval(extrap, Vec3(0, 0, z), t).u;
      for (int i = 0; i < 3; ++i)
        EXPECT_NEAR(ue[i], at0.u[i] + z * dudz[i], kFdSpaceTol * c.a_omega * c.k_rad_m * z);
    } else {
      // In a trough Wheeler stretches the column down: the surface value is the z = 0 profile value.
      // C(0) = coth kh, S(0) = 1.
      const double th = -c.omega_rad_s * t;  // x = y = 0, phase 0
      EXPECT_NEAR(wh.u.z(), c.a_omega * std::sin(th), 4 * kEps * c.a_omega);
      EXPECT_NEAR(wh.u.head<2>().norm(), std::abs(c.a_omega * c.coth_kh * std::cos(th)),
                  4 * kEps * c.a_omega * c.coth_kh);
    }
  }
}

TEST(AiryWaves, WheelerCompressesColumnInCrest) {
  // Below the mean level in a crest Wheeler evaluates at a deeper point: z' = h (z - η)/(h + η).
  const auto spec = std::vector<WaveComponentSpec>{Component(4.0, 8.0, 0.0, 0.0)};
  const AiryWaves vertical(kDepth_m, kG, spec, Stretching::kVertical);
  const AiryWaves wheeler(kDepth_m, kG, spec, Stretching::kWheeler);
  const double t = 0.0;  // crest (η = 2) at x = 0
  const double eta = vertical.Elevation(0, 0, t, 1.0);
  const double z = -10.0;
  const double zp = kDepth_m * (z - eta) / (kDepth_m + eta);
  const WavePoint a = Eval(wheeler, Vec3(0, 0, z), t);
  const WavePoint b = Eval(vertical, Vec3(0, 0, zp), t);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(a.u[i], b.u[i], 4 * kEps * VelocityScale(vertical));
}

TEST(AiryWaves, DeepWaterNoOverflowAndCutoff) {
  // kh ≈ 5000: cosh/sinh would overflow; the ratio form gives e^{kz}.
  const double h = 5000.0;
  const auto spec = std::vector<WaveComponentSpec>{Component(2.0, 2.0, 0.0, 0.0)};
  const AiryWaves w(h, kG, spec, Stretching::kVertical);
  const AiryComponent& c = w.components()[0];
  ASSERT_GT(c.k_rad_m * h, 1000.0);
  const double t = 0.3, z = -3.0;
  const WavePoint wp = Eval(w, Vec3(0, 0, z), t);
  const double th = -c.omega_rad_s * t;
  const double e = std::exp(c.k_rad_m * z);
  EXPECT_NEAR(wp.u.x(), c.a_omega * e * std::cos(th), 4 * kEps * c.a_omega);
  EXPECT_NEAR(wp.u.z(), c.a_omega * e * std::sin(th), 4 * kEps * c.a_omega);
  EXPECT_TRUE(wp.u.allFinite() && wp.a.allFinite());
  // Where e^{kz} < kDecayCutoff the component contributes exactly zero.
  const double z_cut = std::log(AiryWaves::kDecayCutoff) / c.k_rad_m;
  EXPECT_EQ(Eval(w, Vec3(0, 0, 1.01 * z_cut), t).u, Vec3::Zero());
  EXPECT_NE(Eval(w, Vec3(0, 0, 0.99 * z_cut), t).u, Vec3::Zero());
}

TEST(AiryWaves, ScaleMultipliesWavesAndElevation) {
  const AiryWaves w(kDepth_m, kG, TwoComponents(), Stretching::kVertical);
  const double s = 0.5;  // a power of two: scaling is exact
  const double t = 1.7;
  EXPECT_EQ(w.Elevation(3, 4, t, s), s * w.Elevation(3, 4, t, 1.0));
  for (const Vec3& p : InteriorPoints()) {
    const WavePoint full = Eval(w, p, t), half = Eval(w, p, t, s);
    EXPECT_EQ(half.u, s * full.u);
    EXPECT_EQ(half.a, s * full.a);
    EXPECT_EQ(half.eta_m, s * full.eta_m);
  }
  // Scale 0: still water, the mean level is the surface.
  EXPECT_FALSE(Eval(w, Vec3(0, 0, 1e-9), t, 0.0).wet);
  const WavePoint calm = Eval(w, Vec3(0, 0, -1), t, 0.0);
  EXPECT_TRUE(calm.wet);
  EXPECT_EQ(calm.u, Vec3::Zero());
}

// ---- Dynamic pressure ----------------------------------------------------------------------------

constexpr double kRho = 1025.0;

double DynP(const AiryWaves& w, const Vec3& p, double t, double scale = 1.0) {
  AiryWaves::Workspace ws(w);
  return w.DynamicPressure(p, t, scale, kRho, ws);
}

// Σ ρ g a: the scale of p_d.
double PressureScale(const AiryWaves& w) {
  double s = 0;
  for (const auto& c : w.components()) s += kRho * kG * c.amplitude_m;
  return s;
}

TEST(AiryWaves, DynamicPressureMatchesClosedForm) {
  // p_d = ρ g Σ a cosh(k(z+h))/cosh(kh) cos θ with k from the dispersion relation and std::cosh:
  // the kernel's e^{kz}(1 + e^{-2k(z+h)}) form differs by a few roundings (kh <= 4 here, no overflow).
  const auto spec = TwoComponents();
  const AiryWaves w(kDepth_m, kG, spec, Stretching::kVertical);
  const double tol = kReorderTol * 4.0 * PressureScale(w);
  for (double t : {0.0, 2.7}) {
    for (const Vec3& p : InteriorPoints()) {
      double expected = 0.0;
      for (const auto& c : spec) {
        const double omega = 2 * kPi / c.period_s;
        const double k = SolveWavenumber(omega, kDepth_m, kG);
        const double b = c.direction_deg * kDegToRad;
        const double theta = k * (std::cos(b) * p.x() + std::sin(b) * p.y()) - omega * t + c.phase_deg * kDegToRad;
        expected += kRho * kG * 0.5 * c.height_m * std::cosh(k * (p.z() + kDepth_m)) / std::cosh(k * kDepth_m) *
                    std::cos(theta);
      }
      EXPECT_NEAR(DynP(w, p, t), expected, tol) << p.transpose();
    }
  }
}

TEST(AiryWaves, DynamicPressureDrivesTheAcceleration) {
  // Linearised Euler equation: ρ ∂u/∂t = -∇p_d (gravity is balanced by the hydrostatic part). An
  // independent check that the pressure's depth profile K agrees with the velocity profiles C and S.
  const AiryWaves w(kDepth_m, kG, TwoComponents(), Stretching::kVertical);
  const double tol = kFdSpaceTol * kRho * AccelerationScale(w);
  const double d = kSpaceStep_m;
  for (double t : {0.0, 3.1}) {
    for (const Vec3& p : InteriorPoints()) {
      const Vec3 a = Eval(w, p, t).a;
      for (int j = 0; j < 3; ++j) {
        const Vec3 e = Vec3::Unit(j) * d;
        const double dpdx = (DynP(w, p + e, t) - DynP(w, p - e, t)) / (2 * d);
        EXPECT_NEAR(kRho * a[j], -dpdx, tol) << "axis " << j << " at " << p.transpose();
      }
    }
  }
}

TEST(AiryWaves, FreeSurfaceIsIsobaricWhereTheStretchingMapsItToZero) {
  // Total pressure -ρ g z + p_d at z = η: zero (to rounding) under Wheeler everywhere and under
  // vertical stretching in crests, where z' = 0 and K = 1, so p_d = ρ g η.
  const double tol = 8 * kReorderTol * PressureScale(AiryWaves(kDepth_m, kG, TwoComponents(), Stretching::kWheeler));
  int crests = 0, troughs = 0;
  for (Stretching st : {Stretching::kWheeler, Stretching::kVertical}) {
    const AiryWaves w(kDepth_m, kG, TwoComponents(), st);
    for (double x = -30.0; x < 30.0; x += 1.7) {
      const double t = 1.9, y = 0.3 * x;
      const double eta = w.Elevation(x, y, t, 1.0);
      if (st == Stretching::kVertical && eta < 0.0) continue;
      (eta >= 0.0 ? crests : troughs) += 1;
      EXPECT_NEAR(-kRho * kG * eta + DynP(w, Vec3(x, y, eta), t), 0.0, tol) << "x=" << x;
      EXPECT_EQ(DynP(w, Vec3(x, y, eta + 1e-6), t), 0.0);  // in the air
    }
  }
  EXPECT_GE(crests, 10);
  EXPECT_GE(troughs, 5);
}

TEST(AiryWaves, DynamicPressureExtrapolationAndScale) {
  const AiryWaves lin(kDepth_m, kG, TwoComponents(), Stretching::kExtrapolation);
  const AiryWaves vert(kDepth_m, kG, TwoComponents(), Stretching::kVertical);
  int tested = 0;
  for (double x = -30.0; x < 30.0; x += 2.3) {
    const double t = 0.8;
    const double eta = lin.Elevation(x, 0.0, t, 1.0);
    if (eta < 0.2) continue;
    // Above z = 0: the value at 0 plus z times the vertical gradient just below 0 (one-sided FD of
    // the unstretched profile, truncation ~ k δ / 2 relative: k <= 0.2 rad/m, δ = 1e-3 m → 1e-4).
    const double d = kSpaceStep_m;
    const double p0 = DynP(vert, Vec3(x, 0, 0.0), t);
    const double grad = (p0 - DynP(vert, Vec3(x, 0, -d), t)) / d;
    const double z = 0.5 * eta;
    EXPECT_NEAR(DynP(lin, Vec3(x, 0, z), t), p0 + z * grad, 1e-4 * PressureScale(lin)) << x;
    ++tested;
  }
  EXPECT_GE(tested, 5);
  // Scale multiplies η (hence dryness) and the pressure.
  const Vec3 p(3.0, 1.0, -5.0);
  EXPECT_NEAR(DynP(vert, p, 1.0, 0.5), 0.5 * DynP(vert, p, 1.0), 1e-15 * PressureScale(vert));
  EXPECT_EQ(DynP(vert, p, 1.0, 0.0), 0.0);
}

TEST(Ocean, ScaleFactorsAndVectorSum) {
  EnvironmentSpec env;
  env.current_reference = CurrentReference::kMeanLevel;  // ocean_test checks the instantaneous one
  env.depth_m = kDepth_m;
  env.stretching = Stretching::kWheeler;
  env.waves = TwoComponents();
  env.current = {CurrentRow{0.0, 0.8, 90.0}, CurrentRow{kDepth_m, 0.2, 90.0}};
  const Ocean ocean(env);
  const CurrentProfile cur(env.current);
  const std::vector<Vec3> p = InteriorPoints();
  std::vector<Vec3> u(p.size()), a(p.size()), uw(p.size()), aw(p.size());
  const double t = 4.4;
  const FieldScale scale{0.75, 0.3};
  ocean.Kinematics(p, t, scale, u, a);
  ocean.waves().Kinematics(p, t, scale.waves, uw, aw);
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Vec3 expected = uw[i] + scale.current * cur.Velocity(p[i].z());
    EXPECT_EQ(u[i], expected);
    EXPECT_EQ(a[i], aw[i]);  // steady current: no acceleration
  }
  EXPECT_EQ(ocean.Elevation(2, 3, t, scale), ocean.waves().Elevation(2, 3, t, 0.75));
  EXPECT_EQ(ocean.depth_m(), kDepth_m);
}

}  // namespace
}  // namespace fps::engine
