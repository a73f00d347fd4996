#include "engine/hull/wave_excitation.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <fstream>
#include <sstream>
#include <vector>

#include "engine/core/error.h"
#include "engine/environment/airy_waves.h"
#include "engine/hull/wamit_reference_point.h"

namespace fps::engine {
namespace {

const std::string kData = std::string(FPS_SOURCE_DIR) + "/tests/data/wamit/";
constexpr double kRho = 1025.0;
constexpr double kGHams = 9.80665;  // the g of the HAMS files (data READMEs)
constexpr WamitScaling kHams{1.0, kRho, kGHams};
// Effectively infinite depth, as the HAMS runs (kh > 5 at 0.05 rad/s).
constexpr double kDeep_m = 20000.0;

// 7 printed digits in the file: 2e-6 of the largest force component covers them.
constexpr double kPrintedDigitsTol = 2e-6;

std::vector<AiryComponent> Components(std::initializer_list<WaveComponentSpec> specs, double g = kGHams) {
  std::vector<WaveComponentSpec> v(specs);
  AiryWaves w(kDeep_m, g, v, Stretching::kVertical);
  return {w.components().begin(), w.components().end()};
}

WaveComponentSpec Spec(double amplitude_m, double omega, double dir_deg, double phase_deg) {
  WaveComponentSpec c;
  c.height_m = 2.0 * amplitude_m;
  c.period_s = 2.0 * kPi / omega;
  c.direction_deg = dir_deg;
  c.phase_deg = phase_deg;
  return c;
}

// Heave force in long waves tends to the hydrostatic ρ g A_wp η at O (the body rides the wave), in
// phase with the crest. Here the elevation comes from AiryWaves itself, so the phase conventions of
// the wave model and of the excitation must agree; O sits off the origin to make the phase bite.
TEST(WaveExcitation, LongWaveHeaveIsHydrostaticInPhaseWithElevation) {
  struct Case {
    std::string x3, hst;
    double omega;
    double tol;
  };
  // Semisub at 0.05 rad/s: |X3| = 1334 vs A_wp 1351.35 (README), the -1.3 % from the Froude-Krylov
  // decay e^{kz} over the 26 m draft and the -ω² A33 inertia; OC4 HAMS at 0.1 rad/s: 358.7 vs 380.06
  // (-5.6 %, deeper heave plates: kT and ω² A33 / (ρ g A_wp) are larger). Bounds 2 % and 7 % of the
  // amplitude ρ g A_wp a.
  const std::vector<Case> cases = {{"semisub_jacob2012.3", "semisub_jacob2012.hst", 0.05, 0.02},
                                   {"marin_semi_hams.3", "marin_semi.hst", 0.1, 0.07}};
  for (const Case& c : cases) {
    const ExcitationTable t = ReadWamit3(kData + c.x3, kHams);
    const double awp = ReadWamitHst(kData + c.hst, kHams)(2, 2) / (kRho * kGHams);  // Cbar33 = A_wp
    const double a = 1.5, xr = 30.0, yr = -12.0;
    for (double dir : {0.0, 45.0}) {
      const std::vector<WaveComponentSpec> spec = {Spec(a, c.omega, dir, 40.0)};
      AiryWaves waves(kDeep_m, kGHams, spec, Stretching::kVertical);
      WaveExcitation ex(t, waves.components(), Vec3::Zero(), xr, yr);
      double worst = 0.0;
      for (int i = 0; i < 50; ++i) {
        const double time = 2.0 * kPi / c.omega * i / 50.0;
        const double hydrostatic = kRho * kGHams * awp * waves.Elevation(xr, yr, time, 1.0);
        worst = std::max(worst, std::abs(ex.LoadAtReference(time)(2) - hydrostatic));
      }
      const double rel = worst / (kRho * kGHams * awp * a);
      std::printf("  %s at %.2f rad/s, dir %.0f: max|F3 - rho g A_wp eta| / (rho g A_wp a) = %.3e\n",
                  c.x3.c_str(), c.omega, dir, rel);
      EXPECT_LT(rel, c.tol) << c.x3 << " dir " << dir;
    }
  }
}

// Parses the |X| and phase of one row of a .3 file directly.
void RawRow(const std::string& file, double omega, double beta, int mode, double& mod, double& ph) {
  std::ifstream in(file);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream is(line);
    double p, b, m, phase, re, im;
    int i;
    if (!(is >> p >> b >> i >> m >> phase >> re >> im)) continue;
    if (std::abs(2.0 * kPi / p - omega) < 1e-5 * omega && b == beta && i == mode) {
      mod = m;
      ph = phase * kDegToRad;
      return;
    }
  }
  ADD_FAILURE() << "row not found";
}

// A hand-built regular component at a table frequency and heading: F_i(t) = a ρ g |Xbar_i|
// cos(ωt + phase_i - k·x_r - φ) with |Xbar| and phase from the file's own columns, i.e.
// WAMIT's F = Re{A X e^{iωt}} for the elevation a cos(k·x_r - ωt + φ) at O.
TEST(WaveExcitation, RegularWaveTimeSeriesIsModulusAndPhaseOfTheFile) {
  const std::string file = kData + "semisub_jacob2012.3";
  const ExcitationTable t = ReadWamit3(file, kHams);
  const double w = t.omega_rad_s[9];  // 0.5 rad/s
  const double beta = 22.5, a = 2.0, phi = 0.7, xr = -8.0, yr = 5.0;
  AiryComponent c;  // by hand: only these fields are used by the excitation
  c.amplitude_m = a;
  c.omega_rad_s = w;
  c.k_rad_m = w * w / kGHams;
  c.cos_dir = std::cos(beta * kDegToRad);
  c.sin_dir = std::sin(beta * kDegToRad);
  c.kx_rad_m = c.k_rad_m * c.cos_dir;
  c.ky_rad_m = c.k_rad_m * c.sin_dir;
  c.phase_rad = phi;
  const std::vector<AiryComponent> comps = {c};
  WaveExcitation ex(t, comps, Vec3::Zero(), xr, yr);
  double mod[6], ph[6], scale = 0.0;
  for (int i = 0; i < 6; ++i) {
    RawRow(file, w, beta, i + 1, mod[i], ph[i]);
    scale = std::max(scale, a * kRho * kGHams * mod[i]);
  }
  const double kx = c.kx_rad_m * xr + c.ky_rad_m * yr;
  for (double time : {0.0, 1.3, 4.0, 9.9}) {
    const Vec6 f = ex.LoadAtReference(time);
    for (int i = 0; i < 6; ++i) {
      const double expected = a * kRho * kGHams * mod[i] * std::cos(w * time + ph[i] - kx - phi);
      EXPECT_NEAR(f(i), expected, kPrintedDigitsTol * scale) << "mode " << i + 1 << " t " << time;
    }
  }
}

// Interpolation and range rules (LookupExcitation): linear in ω and β between rows, zero above the
// table, the lowest row below it when there is no ω = 0 row, towards the ω = 0 row when there is.
TEST(WaveExcitation, InterpolationAndRangeRules) {
  const ExcitationTable t = ReadWamit3(kData + "semisub_jacob2012.3", kHams);
  const auto& w = t.omega_rad_s;
  // Midway in ω and in β: the mean of the four corner rows (bilinear), to round-off.
  const double wm = 0.5 * (w[10] + w[11]);
  const CVec6 mid = *LookupExcitation(t, wm, 33.75);
  const CVec6 corners = 0.25 * (t.at(10, 1) + t.at(10, 2) + t.at(11, 1) + t.at(11, 2));
  EXPECT_LE((mid - corners).cwiseAbs().maxCoeff(), 1e-12 * corners.cwiseAbs().maxCoeff());
  // Headings shift by whole turns: 360 is 0, 382.5 is 22.5.
  EXPECT_LE((*LookupExcitation(t, w[5], 382.5) - t.at(5, 1)).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_LE((*LookupExcitation(t, w[5], 360.0) - t.at(5, 0)).cwiseAbs().maxCoeff(), 0.0);
  // Outside the 0-90 headings: no value.
  EXPECT_FALSE(LookupExcitation(t, w[5], 180.0).has_value());
  EXPECT_FALSE(LookupExcitation(t, w[5], -10.0).has_value());
  // Above the table: zero; below it: the lowest row.
  EXPECT_EQ(LookupExcitation(t, 2.5, 0.0)->cwiseAbs().maxCoeff(), 0.0);
  EXPECT_LE((*LookupExcitation(t, 0.01, 0.0) - t.at(0, 0)).cwiseAbs().maxCoeff(), 0.0);
  // A periodic table (-180..180) places every heading, and -90 is the file's own -90 row.
  const ExcitationTable p = ReadWamit3(kData + "semisub_jacob2012_allheadings_by_symmetry.3", kHams);
  EXPECT_TRUE(LookupExcitation(p, 0.5, 200.0).has_value());
  EXPECT_LE((*LookupExcitation(p, p.omega_rad_s[3], -90.0) - p.at(3, 4)).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(p.heading_deg[4], -90.0);
  // With an ω = 0 row: linear between it and the lowest finite row.
  const std::string f0 = testing::TempDir() + "zero.3";
  std::ofstream(f0) << "-1 0 3 100 0 100 0\n6.283185307179586 0 3 200 0 200 0\n";
  const ExcitationTable z = ReadWamit3(f0, kHams);
  ASSERT_TRUE(z.has_zero_frequency);
  EXPECT_NEAR(LookupExcitation(z, 0.25, 0.0)->coeff(2).real(), kRho * kGHams * 125.0, 1e-9);

  // Out-of-range headings of a sea are reported, all at once, as input errors.
  const auto comps = Components({Spec(1.0, 0.5, 180.0, 0.0), Spec(1.0, 0.6, 45.0, 0.0), Spec(1.0, 0.7, -30.0, 0.0)});
  try {
    WaveExcitation ex(t, comps, Vec3::Zero(), 0.0, 0.0);
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    ASSERT_EQ(e.problems().size(), 2u) << e.what();
    EXPECT_EQ(e.problems()[0].file, t.source);
    EXPECT_NE(e.problems()[0].path.find("].direction"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("heading 180"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("heading -30"), std::string::npos) << e.what();
  }
}

// ctx.scale.waves multiplies the load; the moment moves to the CG with the current pose.
TEST(WaveExcitation, RampScaleAndTransferToCg) {
  const ExcitationTable t = ReadWamit3(kData + "semisub_jacob2012.3", kHams);
  const auto comps = Components({Spec(1.0, 0.5, 22.5, 10.0), Spec(0.6, 0.8, 45.0, -50.0), Spec(0.3, 2.6, 0.0, 0.0)});
  const Vec3 x_O(0.4, 0.5, 24.0 - 26.0 + 2.0);  // O relative to the CG, body axes
  WaveExcitation ex(t, comps, x_O, 0.0, 0.0);
  RigidBodyState s;
  s.euler = Vec3(0.02, -0.03, 0.1);
  LoadContext ctx;
  ctx.t_s = 17.3;
  ctx.scale.waves = 0.35;
  HullLoads out;
  ex.Add(s, ctx, out);
  const Vec6 f_O = ex.LoadAtReference(ctx.t_s);
  const Vec3 r = ReferenceOffset(s, x_O);
  const double tol = 1e-12 * f_O.norm();
  EXPECT_LE((out.force - 0.35 * f_O.head<3>()).norm(), tol);
  EXPECT_LE((out.moment - 0.35 * (f_O.tail<3>() + r.cross(Vec3(f_O.head<3>())))).norm(), tol * 50.0);
  EXPECT_EQ(out.added_mass.norm(), 0.0);
  // The 2.6 rad/s component is above the table (2.0 rad/s): it adds nothing. Compare with the sea
  // without it.
  const auto two = Components({Spec(1.0, 0.5, 22.5, 10.0), Spec(0.6, 0.8, 45.0, -50.0)});
  WaveExcitation ex2(t, two, x_O, 0.0, 0.0);
  EXPECT_LE((ex2.LoadAtReference(ctx.t_s) - f_O).norm(), 1e-12 * f_O.norm());
}

// Prefetch (weak coupling's look-ahead, HullLoadModel::Prefetch) only fills the memo: over 300 RK4
// steps of the stage times, the model that is asked ahead for the next step's two new times gives
// every Add the raw bits of the model that is not, at random poses and ramp scales.
TEST(WaveExcitation, PrefetchLeavesEveryLoadBitForBit) {
  const ExcitationTable t = ReadWamit3(kData + "semisub_jacob2012.3", kHams);
  const auto comps = Components({Spec(1.0, 0.5, 22.5, 10.0), Spec(0.6, 0.8, 45.0, -50.0), Spec(0.4, 1.1, 60.0, 75.0)});
  const Vec3 x_O(0.4, 0.5, 0.0);
  WaveExcitation plain(t, comps, x_O, 3.0, -2.0), ahead(t, comps, x_O, 3.0, -2.0);
  const double dt = 0.01;
  double time = 11.0;
  int differing = 0;
  for (int step = 0; step < 300; ++step) {
    for (const double ts : {time, time + 0.5 * dt, time + 0.5 * dt, time + dt}) {
      RigidBodyState s;
      s.position = Vec3(std::sin(ts), std::cos(0.7 * ts), 0.1 * std::sin(3.0 * ts));
      s.euler = Vec3(0.02 * std::sin(ts), -0.03 * std::cos(ts), 0.1);
      LoadContext ctx;
      ctx.t_s = ts;
      ctx.scale.waves = std::min(1.0, ts / 13.0);
      HullLoads a, b;
      plain.Add(s, ctx, a);
      ahead.Add(s, ctx, b);
      for (int k = 0; k < 3; ++k) {
        differing += a.force(k) == b.force(k) && std::signbit(a.force(k)) == std::signbit(b.force(k)) ? 0 : 1;
        differing += a.moment(k) == b.moment(k) && std::signbit(a.moment(k)) == std::signbit(b.moment(k)) ? 0 : 1;
      }
    }
    const double t_new = time + dt;
    ahead.Prefetch(t_new + 0.5 * dt);
    ahead.Prefetch(t_new + dt);
    time = t_new;
  }
  EXPECT_EQ(differing, 0);
}

}  // namespace
}  // namespace fps::engine
