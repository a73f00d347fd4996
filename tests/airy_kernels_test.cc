// The fast Airy kernel (AiryWaves with a kinematics tolerance; engine/environment/airy_kernels.h)
// against the exact one (tolerance 0), the vectorised variants against each other, FastExp against
// std::exp, and the current's reference blend in Ocean.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "engine/core/error.h"
#include "engine/core/fast_exp.h"
#include "engine/environment/airy_kernels.h"
#include "engine/environment/airy_waves.h"
#include "engine/environment/ocean.h"
#include "engine/environment/sea_state.h"
#include "engine/environment/wave_spectrum.h"  // SplitMix64
#include "engine/io/scenario_loader.h"

namespace fps::engine {
namespace {

constexpr double kDepth_m = 1800.0;
constexpr double kG = 9.81;
constexpr double kTol = 1e-6;  // the scenario default

// The case study's sea: JONSWAP Hs 7.16 m, Tp 14.78 s, γ 2, 200 equal-period components.
EnvironmentSpec CaseStudySea(double tolerance) {
  EnvironmentSpec env;
  env.depth_m = kDepth_m;
  env.gravity_m_s2 = kG;
  env.kinematics_tolerance = tolerance;
  SeaStateSpec sea;
  sea.type = SpectrumType::kJonswap;
  sea.Hs_m = 7.16;
  sea.Tp_s = 14.78;
  sea.gamma = 2.0;
  sea.components = 200;
  sea.seed = 2012;
  env.spectra.push_back(sea);
  env.current = {{0.0, 1.23, 0.0}, {kDepth_m, 0.0, 0.0}};
  return env;
}

std::string Sci(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3e", v);
  return buf;
}

AiryWaves Waves(const EnvironmentSpec& env) {
  return AiryWaves(env.depth_m, env.gravity_m_s2, EnvironmentWaveComponents(env), env.stretching,
                   env.kinematics_tolerance);
}

// Surface scales of the tolerance (AiryWaves' constructor comment): V0 = Σ a ω coth kh, A0 = Σ a ω².
void SurfaceScales(const AiryWaves& w, double* v0, double* a0) {
  *v0 = *a0 = 0.0;
  for (const AiryComponent& c : w.components()) {
    *v0 += std::abs(c.a_omega) * c.coth_kh;
    *a0 += std::abs(c.a_omega2) * c.coth_kh;
  }
}

// Points from 10 m above the mean level to the seabed, over a few kilometres, at several times.
std::vector<Vec3> SamplePoints(int n, uint64_t seed) {
  SplitMix64 rng(seed);
  std::vector<Vec3> p;
  for (int i = 0; i < n; ++i) {
    const double u = rng.NextUniform01();
    // Half the points in the top 100 m, where the waves are strong and the stretching matters.
    const double z = (i % 2 == 0) ? 10.0 - 110.0 * u : -kDepth_m * u;
    p.emplace_back(4000.0 * (rng.NextUniform01() - 0.5), 400.0 * (rng.NextUniform01() - 0.5), z);
  }
  return p;
}

TEST(FastExp, WithinTwoUlpOfLibmOverTheDecayRange) {
  // Two ulps: the polynomial's rounding and the reduction's, against glibc's (< 1 ulp) exp.
  constexpr double kRelTol = 2 * 2.220446049250313e-16;
  SplitMix64 rng(11);
  double worst = 0.0;
  for (int i = 0; i < 1000000; ++i) {
    const double x = -708.0 * rng.NextUniform01() * (i % 3 == 0 ? 1.0 : 0.05);
    const double ref = std::exp(x);
    worst = std::max(worst, std::abs(FastExpNonPositive(x) - ref) / ref);
  }
  EXPECT_LE(worst, kRelTol);
  EXPECT_EQ(FastExpNonPositive(0.0), 1.0);
  EXPECT_EQ(FastExpNonPositive(-800.0), 0.0);
  EXPECT_EQ(FastExpNonPositive(-std::numeric_limits<double>::infinity()), 0.0);
  RecordProperty("worst_rel_error", Sci(worst));
}

TEST(FastAiry, EveryVectorVariantGivesTheSameBits) {
  const AiryWaves w = Waves(CaseStudySea(kTol));
  const std::vector<Vec3> pts = SamplePoints(400, 3);
  const VectorIsa original = ActiveVectorIsa();
  std::vector<WavePoint> ref;
  ASSERT_TRUE(SetVectorIsa(VectorIsa::kBaseline));
  {
    AiryWaves::Workspace ws(w);
    for (const Vec3& p : pts) ref.push_back(w.AtPoint(p, 321.7, 1.0, ws));
  }
  int variants = 0;
  for (VectorIsa isa : {VectorIsa::kAvx2, VectorIsa::kAvx512}) {
    if (!SetVectorIsa(isa)) continue;
    ++variants;
    AiryWaves::Workspace ws(w);
    for (std::size_t i = 0; i < pts.size(); ++i) {
      const WavePoint q = w.AtPoint(pts[i], 321.7, 1.0, ws);
      ASSERT_EQ(q.eta_m, ref[i].eta_m) << VectorIsaName(isa) << " point " << i;
      for (int d = 0; d < 3; ++d) {
        ASSERT_EQ(q.u[d], ref[i].u[d]) << VectorIsaName(isa) << " point " << i;
        ASSERT_EQ(q.a[d], ref[i].a[d]) << VectorIsaName(isa) << " point " << i;
      }
    }
  }
  SetVectorIsa(original);
  RecordProperty("variants_compared_with_baseline", std::to_string(variants));
}

// A sea along +x (AirySoa::along_x) takes the depth loops without the direction's products and
// without the y sums: the same doubles as the general form, which the same arrays with along_x
// cleared still take, on every instruction set, at every depth from the surface to the seabed,
// with and without the rate of the evaluation depth; the y outputs are +0.
TEST(FastAiry, AlongXDepthSumsAreTheGeneralFormsBits) {
  const AiryWaves w = Waves(CaseStudySea(kTol));
  const AirySoa& along = w.soa();
  ASSERT_TRUE(along.along_x);
  AirySoa general = along;
  general.along_x = false;
  const std::size_t m = along.count;
  std::vector<double> cs(m), sn(m), scratch(6 * m);
  const VectorIsa original = ActiveVectorIsa();
  SplitMix64 rng(29);
  long compared = 0;
  for (VectorIsa isa : {VectorIsa::kBaseline, VectorIsa::kAvx2, VectorIsa::kAvx512}) {
    if (!SetVectorIsa(isa)) continue;
    for (int i = 0; i < 300; ++i) {
      const double x = 4000.0 * (rng.NextUniform01() - 0.5), t = 1200.0 * rng.NextUniform01();
      AiryPhasesAndElevation(along, x, 0.0, t, cs.data(), sn.data());
      const double ze = -kDepth_m * std::pow(rng.NextUniform01(), 3.0);  // most near the surface
      const double zdot = i % 3 == 0 ? 0.0 : 0.2 * (rng.NextUniform01() - 0.5);
      double a6[6], g6[6], a12[12], g12[12];
      AiryDepthSums(along, m, cs.data(), sn.data(), ze, ze + kDepth_m, scratch.data(), a6);
      AiryDepthSums(general, m, cs.data(), sn.data(), ze, ze + kDepth_m, scratch.data(), g6);
      AiryDepthRateSums(along, m, cs.data(), sn.data(), ze, ze + kDepth_m, zdot, scratch.data(), a12);
      AiryDepthRateSums(general, m, cs.data(), sn.data(), ze, ze + kDepth_m, zdot, scratch.data(), g12);
      for (int q = 0; q < 6; ++q)
        ASSERT_EQ(std::bit_cast<std::uint64_t>(a6[q]), std::bit_cast<std::uint64_t>(g6[q]))
            << VectorIsaName(isa) << " point " << i << " sum " << q << ": " << a6[q] << " vs " << g6[q];
      for (int q = 0; q < 12; ++q)
        ASSERT_EQ(std::bit_cast<std::uint64_t>(a12[q]), std::bit_cast<std::uint64_t>(g12[q]))
            << VectorIsaName(isa) << " point " << i << " rate sum " << q << ": " << a12[q] << " vs " << g12[q];
      EXPECT_FALSE(std::signbit(a12[1]) || std::signbit(a12[4]) || std::signbit(a6[1]));
      EXPECT_NE(a12[0], 0.0);  // a real sum was compared, not two zeros
      ++compared;
    }
  }
  SetVectorIsa(original);
  RecordProperty("points_compared", std::to_string(compared));
  // Any component off +x, and the general form it is.
  EnvironmentSpec oblique = CaseStudySea(kTol);
  SeaStateSpec swell = oblique.spectra.front();
  swell.direction_deg = 30.0;
  swell.components = 20;
  oblique.spectra.push_back(swell);
  EXPECT_FALSE(Waves(oblique).soa().along_x);
  EnvironmentSpec head = CaseStudySea(kTol);
  head.spectra.front().direction_deg = 180.0;
  EXPECT_FALSE(Waves(head).soa().along_x);
}

TEST(FastAiry, AgreesWithTheExactKernelWithinTheTolerance) {
  const AiryWaves exact = Waves(CaseStudySea(0.0));
  const AiryWaves fast = Waves(CaseStudySea(kTol));
  double v0, a0;
  SurfaceScales(exact, &v0, &a0);
  AiryWaves::Workspace we(exact), wf(fast);
  double worst_u = 0.0, worst_a = 0.0, worst_eta = 0.0;
  int skipped = 0;
  for (double t : {0.0, 137.3, 901.9}) {
    for (const Vec3& p : SamplePoints(3000, 5)) {
      const WavePoint e = exact.AtPoint(p, t, 1.0, we);
      const WavePoint f = fast.AtPoint(p, t, 1.0, wf);
      ASSERT_EQ(e.wet, f.wet) << p.transpose();
      if (f.eta_known) {
        worst_eta = std::max(worst_eta, std::abs(e.eta_m - f.eta_m));
      } else {
        ++skipped;
      }
      worst_u = std::max(worst_u, (e.u - f.u).cwiseAbs().maxCoeff());
      worst_a = std::max(worst_a, (e.a - f.a).cwiseAbs().maxCoeff());
    }
  }
  // The dropped tail is bounded by tol V0 (tol A0); the summation orders differ besides (lanes vs
  // one running sum), by a few ulps of the sum of the moduli (V0, A0, Σ a): 1e-13 of them.
  constexpr double kOrderSlack = 1e-13;
  EXPECT_LE(worst_u, kTol * v0 + kOrderSlack * v0);
  EXPECT_LE(worst_a, kTol * a0 + kOrderSlack * a0);
  EXPECT_LE(worst_eta, kOrderSlack * fast.max_elevation_m());
  EXPECT_GT(skipped, 0);  // the sample reaches below the wave zone
  RecordProperty("worst_u_over_V0", Sci(worst_u / v0));
  RecordProperty("worst_a_over_A0", Sci(worst_a / a0));
}

TEST(FastAiry, BelowTheWaveZoneEveryComponentIsNegligible) {
  const AiryWaves exact = Waves(CaseStudySea(0.0));
  const AiryWaves fast = Waves(CaseStudySea(kTol));
  double v0, a0;
  SurfaceScales(exact, &v0, &a0);
  const double z_b = fast.WaveZoneBottom(1.0);
  ASSERT_TRUE(std::isfinite(z_b));
  EXPECT_LT(z_b, -fast.max_elevation_m());
  EXPECT_FALSE(std::isfinite(exact.WaveZoneBottom(1.0)));  // exact: no wave zone
  AiryWaves::Workspace we(exact), wf(fast);
  for (double dz : {0.0, 1.0, 50.0, 300.0}) {
    for (double t : {10.0, 500.0}) {
      const Vec3 p(123.0, -45.0, std::max(z_b - dz, -kDepth_m));
      const WavePoint f = fast.AtPoint(p, t, 1.0, wf);
      EXPECT_FALSE(f.eta_known);
      EXPECT_TRUE(f.wet);
      EXPECT_EQ(f.u.norm(), 0.0);
      const WavePoint e = exact.AtPoint(p, t, 1.0, we);
      EXPECT_LE(e.u.cwiseAbs().maxCoeff(), kTol * v0) << p.z();
      EXPECT_LE(e.a.cwiseAbs().maxCoeff(), kTol * a0) << p.z();
    }
  }
  // Just above it the point is evaluated.
  const WavePoint above = fast.AtPoint(Vec3(0.0, 0.0, z_b + 1.0), 10.0, 1.0, wf);
  EXPECT_TRUE(above.eta_known);
}

TEST(FastAiry, ElevationMatchesTheExactSum) {
  const AiryWaves exact = Waves(CaseStudySea(0.0));
  const AiryWaves fast = Waves(CaseStudySea(kTol));
  constexpr double kOrderSlack = 1e-13;  // summation order only (see above)
  for (double x : {-1500.0, 0.0, 37.5, 2200.0})
    EXPECT_NEAR(fast.Elevation(x, 12.0, 333.3, 0.7), exact.Elevation(x, 12.0, 333.3, 0.7),
                kOrderSlack * fast.max_elevation_m());
}

TEST(FastOcean, CurrentReferenceBlendsFromTheMeanLevelBelowTheWaveZone) {
  const EnvironmentSpec env_fast = CaseStudySea(kTol);
  const Ocean fast(env_fast);
  const Ocean exact(CaseStudySea(0.0));
  const double z_b = fast.waves().WaveZoneBottom(1.0);
  const double band = Ocean::kCurrentBlendFraction * std::abs(z_b);
  const double t = 400.0;
  auto current_x = [&](const Ocean& o, double z) {
    std::vector<Vec3> p{Vec3(50.0, 0.0, z)}, u(1), a(1);
    o.Kinematics(p, t, {1.0, 1.0}, u, a);
    return u[0].x();
  };
  auto profile = [&](double depth) { return 1.23 * (1.0 - depth / kDepth_m); };  // the triangle
  // Below the wave zone: the profile at the mean depth, exactly (no waves there).
  for (double z : {z_b - 1.0, z_b - 200.0, -1700.0})
    EXPECT_NEAR(current_x(fast, z), profile(-z), 1e-12) << z;
  // Above the band: the same as the exact ocean (profile at the instantaneous depth) to the
  // kinematics tolerance.
  double v0, a0;
  SurfaceScales(fast.waves(), &v0, &a0);
  for (double z : {z_b + band + 1.0, -100.0, -20.0})
    EXPECT_NEAR(current_x(fast, z), current_x(exact, z), kTol * v0 + 1e-12) << z;
  // Continuous across both edges of the band: a 1 mm step changes it by no more than the profile's
  // slope allows plus the moving weight's share (|η| / band per metre).
  const double slope = 1.23 / kDepth_m + fast.waves().max_elevation_m() * 1.23 / kDepth_m / band;
  for (double z_edge : {z_b, z_b + band}) {
    const double jump = std::abs(current_x(fast, z_edge + 5e-4) - current_x(fast, z_edge - 5e-4));
    EXPECT_LE(jump, 1e-3 * slope * 1.01 + 1e-12) << z_edge;
  }
}

TEST(FastAiry, ScenarioKeyIsValidated) {
  const std::string base =
      "name: k\nenvironment:\n  depth_m: 100\n  waves:\n    kinematics_tolerance: ";
  const std::string rest =
      "\nlines: []\nanalysis:\n  duration_s: 1\n  dt_s: 0.1\n";
  EXPECT_NO_THROW(LoadScenarioText(base + "1e-5" + rest, "k.yaml", ""));
  try {
    LoadScenarioText(base + "0.5" + rest, "k.yaml", "");
    FAIL() << "0.5 accepted";
  } catch (const fps::InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("environment.waves.kinematics_tolerance"), std::string::npos) << what;
    EXPECT_NE(what.find("k.yaml:5"), std::string::npos) << what;
  }
}

}  // namespace
}  // namespace fps::engine
