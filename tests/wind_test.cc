// Wind: gust spectra against their closed-form variances, the realised gust series against its
// variance within sampling error, the profiles by hand, and the wind load on a hull (table
// interpolation, force direction on a rotated body, moments, relative velocity, ramp).
#include "engine/environment/wind.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>

#include "engine/core/rotations.h"
#include "engine/hull/wind_load.h"

namespace fps::engine {
namespace {

constexpr double kPiD = std::numbers::pi;

// ∫ f(x) dx over [a, b] by Simpson in u = ln x (x dx = du), n even.
double LogSimpson(const std::function<double(double)>& f, double a, double b, int n) {
  const double ua = std::log(a), ub = std::log(b), h = (ub - ua) / n;
  auto g = [&](int i) {
    const double x = std::exp(ua + i * h);
    return f(x) * x;
  };
  double s = g(0) + g(n);
  for (int i = 1; i < n; ++i) s += (i % 2 ? 4.0 : 2.0) * g(i);
  return s * h / 3.0;
}

// Log-space Simpson with 40000 intervals over 21 decades: h = 0.0012 in ln f, error ~1e-13. The
// truncated tails are bounded by hand: below f_lo = 1e-9 f_p at most S(0) f_lo = 1e-9 σ², above
// f_hi = 1e12 f_p at most (1.5e12)^{-2/3} σ² = 7.6e-9 σ².
constexpr double kApiIntegralTol = 2e-8;

TEST(ApiWindSpectrum, IntegratesToItsVariance) {
  for (double U : {10.0, 25.0, 40.0}) {
    for (double z : {10.0, 20.0, 45.0}) {
      const double a = 0.025;
      const double fp = a * U / z;
      const double sigma2 = std::pow(ApiTurbulenceIntensity(z) * U, 2);
      const double num = LogSimpson([&](double f) { return ApiWindSpectrum(f, U, z, a); }, 1e-9 * fp, 1e12 * fp, 40000);
      EXPECT_NEAR(num / sigma2, 1.0, kApiIntegralTol) << "U=" << U << " z=" << z;
      EXPECT_NEAR(ApiWindVarianceBetween(0.0, std::numeric_limits<double>::infinity(), U, z, a) / sigma2, 1.0, 1e-15);
      // Band variance in closed form vs the numerical integral.
      const double band = LogSimpson([&](double f) { return ApiWindSpectrum(f, U, z, a); }, 0.1 * fp, 10 * fp, 20000);
      EXPECT_NEAR(ApiWindVarianceBetween(0.1 * fp, 10 * fp, U, z, a) / band, 1.0, 1e-12);
    }
  }
  // Turbulence intensity by hand: 0.15 · 2^{0.125} at 10 m, 0.15 at 20 m, 0.15 · 2^{-0.275} at 40 m.
  EXPECT_NEAR(ApiTurbulenceIntensity(10.0), 0.15 * 1.0905077326652577, 1e-15);
  EXPECT_NEAR(ApiTurbulenceIntensity(20.0), 0.15, 1e-16);
  EXPECT_NEAR(ApiTurbulenceIntensity(40.0), 0.15 * 0.8264503181542117, 1e-15);
}

TEST(NpdWindSpectrum, IntegratesToItsBetaFunctionVariance) {
  // Tails: S → S(0) = 320 (U0/10)² (z/10)^0.45 as f → 0, so below 1e-12 Hz at most 1e-12 S(0)
  // (< 2e-9 σ² here); S ~ f̃^{-5/3} above 1e12 Hz, a tail of (3/2) f̃^{-2/3} / 0.556 relative to the
  // variance, < 2e-9 (f̃ > 7e13).
  for (double U0 : {10.0, 30.0}) {
    for (double z : {10.0, 50.0}) {
      const double num = LogSimpson([&](double f) { return NpdWindSpectrum(f, U0, z); }, 1e-12, 1e12, 80000);
      EXPECT_NEAR(num / NpdWindVariance(U0, z), 1.0, 1e-8) << "U0=" << U0 << " z=" << z;
    }
  }
}

WindSpec GustyWind(GustSpectrum g, uint64_t seed) {
  WindSpec w;
  w.speed_m_s = 20.0;
  w.direction_deg = 30.0;
  w.gust = g;
  w.seed = seed;
  return w;
}

TEST(Wind, ProfilesByHand) {
  WindSpec s;
  s.speed_m_s = 20.0;
  s.direction_deg = 30.0;
  const Wind power(s);
  EXPECT_NEAR(power.MeanSpeed(40.0), 20.0 * std::pow(4.0, 0.12), 1e-13);
  EXPECT_EQ(power.MeanSpeed(10.0), 20.0);
  EXPECT_EQ(power.MeanSpeed(0.2), power.MeanSpeed(kMinWindHeight_m));  // clamped
  s.profile = WindProfile::kLogarithmic;
  const Wind log(s);
  EXPECT_NEAR(log.MeanSpeed(40.0), 20.0 * std::log(40.0 / 1e-4) / std::log(10.0 / 1e-4), 1e-13);
  s.profile = WindProfile::kUniform;
  EXPECT_EQ(Wind(s).MeanSpeed(77.0), 20.0);
  // Direction it blows towards: 30° from +x towards +y; no gust: steady.
  const Vec3 v = power.Velocity(10.0, 123.0);
  EXPECT_NEAR(v.x(), 20.0 * std::cos(kPiD / 6), 1e-13);
  EXPECT_NEAR(v.y(), 20.0 * std::sin(kPiD / 6), 1e-13);
  EXPECT_EQ(v.z(), 0.0);
  EXPECT_EQ(Wind().Velocity(10.0, 0.0), Vec3::Zero());
}

// The discrete variance Σ a²/2 is a stratified sample of ∫ S df: one random f per log bin of ratio
// r = 1000^{1/256} = 1.027. The error per bin is second order in the bin width (the spectrum is
// smooth on that scale): worst of seeds 0..199 0.22 % (API) and 0.16 % (NPD) for the default bins.
constexpr double kGustDiscreteTol = 0.005;

TEST(Wind, RealisedGustVarianceWithinSamplingError) {
  for (GustSpectrum g : {GustSpectrum::kApi, GustSpectrum::kNpd}) {
    double mean = 0.0, worst = 0.0;
    const int seeds = 6;
    for (int seed = 0; seed < seeds; ++seed) {
      const Wind w(GustyWind(g, static_cast<uint64_t>(seed)));
      const double target = w.GustVarianceInRange();
      EXPECT_NEAR(w.RealisedGustVariance() / target, 1.0, kGustDiscreteTol);
      EXPECT_LT(target, w.GustVariance());  // the range truncates the tails
      // Record of 3 h at 0.25 s (f_max = 1 Hz is not resolved at 2 Hz Nyquist, but the variance of
      // a record does not need resolution). Gaussian estimator: Var(σ²_hat) ≈ (1/T) ∫ S² df; 4 σ.
      const double T = 10800.0, dt = 0.25;
      const int n = static_cast<int>(T / dt);
      double s = 0.0, s2 = 0.0;
      for (int i = 0; i < n; ++i) {
        const double u = w.Gust(i * dt);
        s += u;
        s2 += u * u;
      }
      const double var = (s2 - s * s / n) / (n - 1);
      const double s_sq = LogSimpson([&](double f) { return std::pow(w.GustSpectrum(f), 2); },
                                     w.spec().gust_f_min_hz, w.spec().gust_f_max_hz, 4000);
      const double rel_se = std::sqrt(s_sq / T) / w.RealisedGustVariance();
      EXPECT_NEAR(var / w.RealisedGustVariance(), 1.0, 4.0 * rel_se) << "seed " << seed;
      mean += var / w.RealisedGustVariance() / seeds;
      worst = std::max(worst, std::abs(var / w.RealisedGustVariance() - 1.0));
      if (seed == 0)
        std::printf("%s: sigma %.3f m/s (in range %.3f), record rel. s.e. %.4f\n", g == GustSpectrum::kApi ? "API" : "NPD",
                    std::sqrt(w.GustVariance()), std::sqrt(target), rel_se);
    }
    std::printf("  record variance / realised: mean over seeds %.4f, worst |dev| %.4f\n", mean, worst);
  }
  // Same seed, same gust; a sea state with the same seed draws from another stream (XOR key).
  const Wind a(GustyWind(GustSpectrum::kApi, 9)), b(GustyWind(GustSpectrum::kApi, 9));
  EXPECT_EQ(a.Gust(77.7), b.Gust(77.7));
  EXPECT_NE(a.Gust(77.7), Wind(GustyWind(GustSpectrum::kApi, 10)).Gust(77.7));
}

// ---- Wind load ---------------------------------------------------------------------------------

TEST(WindCoefficientTable, PeriodicLinearInterpolation) {
  const WindCoefficientTable t({{0.0, 1.0, 0.0, 0.0}, {90.0, 0.0, 1.0, 0.2}, {180.0, -1.0, 0.0, 0.0},
                                {270.0, 0.0, -1.0, -0.2}});
  EXPECT_DOUBLE_EQ(t.At(45.0).cx, 0.5);
  EXPECT_DOUBLE_EQ(t.At(45.0).cy, 0.5);
  EXPECT_DOUBLE_EQ(t.At(45.0).cmz, 0.1);
  EXPECT_DOUBLE_EQ(t.At(315.0).cx, 0.5);   // between 270 and 360 = the first row
  EXPECT_DOUBLE_EQ(t.At(315.0).cy, -0.5);
  EXPECT_DOUBLE_EQ(t.At(-45.0).cy, -0.5);  // periodic
  EXPECT_DOUBLE_EQ(t.At(765.0).cx, 0.5);
  EXPECT_EQ(t.At(90.0).cy, 1.0);  // rows exactly
  // A table that starts elsewhere and a single row.
  const WindCoefficientTable u({{-30.0, 2.0, 0.0, 0.0}, {30.0, 4.0, 0.0, 0.0}});
  EXPECT_DOUBLE_EQ(u.At(0.0).cx, 3.0);
  EXPECT_DOUBLE_EQ(u.At(180.0).cx, 3.0);  // halfway from 30 back to 330 = -30
  EXPECT_EQ(WindCoefficientTable({{10.0, 0.7, 0.1, 0.0}}).At(200.0).cx, 0.7);
  EXPECT_THROW(WindCoefficientTable({{10.0, 0, 0, 0}, {5.0, 0, 0, 0}}), std::logic_error);
  EXPECT_THROW(WindCoefficientTable({{0.0, 0, 0, 0}, {360.0, 0, 0, 0}}), std::logic_error);
}

WindLoadParams Params() {
  WindLoadParams p;
  p.frontal_area_m2 = 1500.0;
  p.lateral_area_m2 = 2500.0;
  p.reference_length_m = 80.0;
  p.centre_of_pressure_B = Vec3(0.0, 0.0, 20.0);  // 20 m above the CG
  // Coefficients of a box-like deck: pushes along the wind.
  p.coefficients = {{0.0, 1.0, 0.0, 0.0}, {90.0, 0.0, 1.1, 0.05}, {180.0, -1.0, 0.0, 0.0}, {270.0, 0.0, -1.1, -0.05}};
  return p;
}

constexpr double kRhoAir = 1.225;
constexpr double kLoadTol = 1e-9;  // relative to the force scale: a few roundings of q A C

TEST(WindLoad, ForceAndMomentsOnABodyAtRest) {
  WindSpec ws;
  ws.speed_m_s = 25.0;
  ws.profile = WindProfile::kUniform;  // the same speed at every height: q by hand
  const Wind wind(ws);
  WindLoad load(wind, kRhoAir, Params());
  RigidBodyState s;
  s.position = Vec3(5.0, -3.0, 10.0);
  HullLoads out;
  out.force = Vec3(1.0, 2.0, 3.0);  // Add accumulates
  load.Add(s, LoadContext{}, out);
  const double q = 0.5 * kRhoAir * 25.0 * 25.0;
  const double F = q * 1500.0;
  EXPECT_NEAR(out.force.x(), 1.0 + F, kLoadTol * F);
  EXPECT_NEAR(out.force.y(), 2.0, kLoadTol * F);
  EXPECT_NEAR(out.force.z(), 3.0, kLoadTol * F);
  // r_cp × F = (0, 0, 20) × (F, 0, 0) = (0, 20 F, 0); no yaw coefficient at ψ = 0.
  EXPECT_NEAR(out.moment.y(), 20.0 * F, kLoadTol * 20.0 * F);
  EXPECT_NEAR(out.moment.x(), 0.0, kLoadTol * F);
  EXPECT_NEAR(out.moment.z(), 0.0, kLoadTol * F);
  // Ramp factor: half the load; zero: nothing.
  HullLoads half, none;
  LoadContext ctx;
  ctx.wind = 0.5;
  load.Add(s, ctx, half);
  EXPECT_NEAR(half.force.x(), 0.5 * F, kLoadTol * F);
  ctx.wind = 0.0;
  load.Add(s, ctx, none);
  EXPECT_EQ(none.force, Vec3::Zero());
}

TEST(WindLoad, ForceDirectionOnARotatedBody) {
  // Yaw 90°: the body X axis points along global +y. Wind towards global +x is, in body axes, a wind
  // towards -Y (ψ = 270°): the table gives C_Y = -1.1, C_X = 0, C_MZ = -0.05. The force on the body is
  // along body -Y = global +x (downwind), the yaw moment -q A_Y L 0.05 about body Z = global Z.
  WindSpec ws;
  ws.speed_m_s = 25.0;
  ws.profile = WindProfile::kUniform;
  const Wind wind(ws);
  WindLoad load(wind, kRhoAir, Params());
  RigidBodyState s;
  s.euler = Vec3(0.0, 0.0, kPiD / 2);
  HullLoads out;
  load.Add(s, LoadContext{}, out);
  const double q = 0.5 * kRhoAir * 25.0 * 25.0;
  const double Fy = q * 2500.0 * 1.1;
  EXPECT_NEAR(out.force.x(), Fy, kLoadTol * Fy);
  EXPECT_NEAR(out.force.y(), 0.0, kLoadTol * Fy);
  EXPECT_NEAR(out.moment.z(), -q * 2500.0 * 80.0 * 0.05, kLoadTol * Fy * 80.0);
  // Heeling moment from the height of the centre of pressure: r_cp × F in global = (0,0,20) × (Fy,0,0).
  EXPECT_NEAR(out.moment.y(), 20.0 * Fy, kLoadTol * 20.0 * Fy);
  // 45° of yaw: ψ = -45° = 315°, C_X = 0.5, C_Y = -0.55 by interpolation; check against the body-frame
  // loads rotated by hand.
  s.euler = Vec3(0.0, 0.0, kPiD / 4);
  HullLoads o45;
  load.Add(s, LoadContext{}, o45);
  const double fX = q * 1500.0 * 0.5, fY = q * 2500.0 * -0.55;
  const double c = std::cos(kPiD / 4), sn = std::sin(kPiD / 4);
  EXPECT_NEAR(o45.force.x(), c * fX - sn * fY, kLoadTol * Fy);
  EXPECT_NEAR(o45.force.y(), sn * fX + c * fY, kLoadTol * Fy);
}

TEST(WindLoad, RelativeVelocityAndProfileHeight) {
  WindSpec ws;
  ws.speed_m_s = 20.0;  // power law, 10 m reference
  const Wind wind(ws);
  WindLoadParams p = Params();
  WindLoad rel(wind, kRhoAir, p);
  p.relative_velocity = false;
  WindLoad abs(wind, kRhoAir, p);
  RigidBodyState s;
  s.position = Vec3(0.0, 0.0, 10.0);  // centre of pressure at z = 30 m
  const double U = wind.MeanSpeed(30.0);
  // A body drifting with the wind at the centre of pressure feels no relative wind.
  s.velocity = Vec3(U, 0.0, 0.0);
  HullLoads r1, a1;
  rel.Add(s, LoadContext{}, r1);
  abs.Add(s, LoadContext{}, a1);
  EXPECT_NEAR(r1.force.norm(), 0.0, 1e-9);
  const double F = 0.5 * kRhoAir * U * U * 1500.0;  // at the centre of pressure's height
  EXPECT_NEAR(a1.force.x(), F, kLoadTol * F);
  // Rotation adds ω × r_cp: yaw rate about Z does not move a point on the Z axis, pitch rate does:
  // ω_Y = 0.1 rad/s moves the centre of pressure 20 m up at 2 m/s along +x.
  s.velocity.setZero();
  s.omega = Vec3(0.0, 0.1, 0.0);
  HullLoads r2;
  rel.Add(s, LoadContext{}, r2);
  const double Ur = U - 0.1 * 20.0;
  EXPECT_NEAR(r2.force.x(), 0.5 * kRhoAir * Ur * Ur * 1500.0, kLoadTol * F);
}

}  // namespace
}  // namespace fps::engine
