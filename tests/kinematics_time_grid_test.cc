// Wave kinematics of line nodes on a time grid (engine/environment/kinematics_time_grid.h, scenario
// key environment.waves.kinematics_interval_s): the Hermite interpolation of one Airy component at a
// fixed point against the closed form (within the (ωΔ)⁴/384 bound, fourth order in Δ, also under
// Wheeler stretching); the samples' time derivatives (stretching and ramp terms included) against
// central differences of the per-step kernel; interval 0 keeps the per-step path bit for bit; the
// key's validation; and short coupled (WkC, StC-condensed, StC-global) and line-only runs against
// the per-step path, thread-count bit identity and no allocation in the time loop.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "engine/core/error.h"
#include "engine/core/ramp.h"
#include "engine/coupling/floating_system.h"
#include "engine/coupling/line_analysis.h"
#include "engine/environment/airy_kernels.h"
#include "engine/environment/airy_waves.h"
#include "engine/environment/kinematics_time_grid.h"
#include "engine/environment/ocean.h"
#include "engine/environment/sea_state.h"
#include "engine/io/scenario_loader.h"
#include "tasks/graph/graph_runner.h"
#include "tests/support/allocation_counter.h"
#include "tests/support/compare.h"
#include "tests/support/line_cases.h"
#include "tests/support/moored_hull_case.h"

namespace fps::engine {
namespace {

using test::RelRms;
using test::Std;

// ---------------------------------------------------------------------------------------------------
// (a) One component at a fixed point.

constexpr double kDepth_m = 100.0;
constexpr double kG = 9.81;
constexpr double kHeight_m = 2.0;
constexpr double kPeriod_s = 8.0;
constexpr double kPhase_deg = 30.0;
const Vec3 kPoint(30.0, 5.0, -10.0);
// Samples per interval: j Δ / 16, j = 1..16, so s = 1/2 (where s²(1 - s)², the error's shape, peaks)
// and the grid time itself (s = 1) are both among them.
constexpr int kSamplesPerInterval = 16;
// The grid's samples and the closed form are each exact to a few ulp of the amplitude; 1e-12 of it
// is far above that and far below the smallest Hermite bound checked (1.6e-6 of it).
constexpr double kRoundoffFraction = 1e-12;

EnvironmentSpec OneComponentSea(Stretching stretching, double tolerance) {
  EnvironmentSpec env;
  env.depth_m = kDepth_m;
  env.gravity_m_s2 = kG;
  env.stretching = stretching;
  env.kinematics_tolerance = tolerance;
  WaveComponentSpec w;
  w.height_m = kHeight_m;
  w.period_s = kPeriod_s;
  w.phase_deg = kPhase_deg;
  env.waves.push_back(w);
  return env;  // no current
}

// The closed form at p (eta and the stretched evaluation depth for Wheeler), with libm's cosh/sinh.
struct Exact {
  double eta, ux, uz, ax, az;
};
Exact ClosedForm(const Vec3& p, double t, Stretching stretching) {
  const double a = 0.5 * kHeight_m, w = 2.0 * kPi / kPeriod_s, h = kDepth_m;
  const double k = SolveWavenumber(w, h, kG);
  const double th = k * p.x() - w * t + kPhase_deg * kDegToRad;
  const double eta = a * std::cos(th);
  double ze = std::min(p.z(), 0.0);
  if (stretching == Stretching::kWheeler) ze = h * (p.z() - eta) / (h + eta);
  const double C = std::cosh(k * (ze + h)) / std::sinh(k * h), S = std::sinh(k * (ze + h)) / std::sinh(k * h);
  return {eta, a * w * C * std::cos(th), a * w * S * std::sin(th), a * w * w * C * std::sin(th),
          -a * w * w * S * std::cos(th)};
}

struct MaxErrors {
  double eta = 0, ux = 0, uz = 0, ax = 0, az = 0;
};
MaxErrors InterpolationErrors(const Ocean& ocean, double interval_s, Stretching stretching) {
  KinematicsTimeGrid grid(interval_s, 1);
  const std::vector<Vec3> x{kPoint}, v{Vec3::Zero()};
  std::vector<Vec3> u(1), acc(1);
  MaxErrors e;
  const int intervals = static_cast<int>(std::lround(3.0 * kPeriod_s / interval_s));
  for (int n = 0; n < intervals; ++n) {
    for (int j = 1; j <= kSamplesPerInterval; ++j) {
      const double t = (n + static_cast<double>(j) / kSamplesPerInterval) * interval_s;
      grid.Evaluate(ocean, x, v, t, 0.0, false, u, acc);
      const Exact ex = ClosedForm(kPoint, t, stretching);
      e.ux = std::max(e.ux, std::abs(u[0].x() - ex.ux));
      e.uz = std::max(e.uz, std::abs(u[0].z() - ex.uz));
      e.ax = std::max(e.ax, std::abs(acc[0].x() - ex.ax));
      e.az = std::max(e.az, std::abs(acc[0].z() - ex.az));
      // The elevation is interpolated too (the current's reference and the wet test use it).
      e.eta = std::max(e.eta, std::abs(grid.states()[0].eta_m - ex.eta));
    }
  }
  return e;
}

TEST(KinematicsTimeGrid, OneComponentAtAFixedPointIsWithinTheHermiteBound) {
  // Vertical stretching: at a fixed point every quantity is A cos(ω t + φ), |f''''| = A ω⁴, and the
  // Hermite error is at most A ω⁴ Δ⁴ / 384 (max of s²(1-s)² Δ⁴ / 4! at s = 1/2).
  for (double tol : {0.0, 1e-6}) {
    const Ocean ocean(OneComponentSea(Stretching::kVertical, tol));
    const double a = 0.5 * kHeight_m, w = 2.0 * kPi / kPeriod_s, h = kDepth_m;
    const double k = SolveWavenumber(w, h, kG);
    const double C = std::cosh(k * (kPoint.z() + h)) / std::sinh(k * h);
    const double S = std::sinh(k * (kPoint.z() + h)) / std::sinh(k * h);
    for (double dg : {0.8, 0.4, 0.2}) {
      const MaxErrors e = InterpolationErrors(ocean, dg, Stretching::kVertical);
      const double b = std::pow(w * dg, 4) / 384.0;
      const double amp_ux = a * w * C, amp_uz = a * w * S, amp_ax = a * w * w * C, amp_az = a * w * w * S;
      std::printf("tol %g  Δ %.2f s  ωΔ %.3f  err/bound: ux %.3f uz %.3f ax %.3f az %.3f eta %.3f  (bound %.2e of the amplitude)\n",
                  tol, dg, w * dg, e.ux / (amp_ux * b), e.uz / (amp_uz * b), e.ax / (amp_ax * b),
                  e.az / (amp_az * b), e.eta / (a * b), b);
      EXPECT_LE(e.eta, a * (b + kRoundoffFraction));
      EXPECT_LE(e.ux, amp_ux * (b + kRoundoffFraction));
      EXPECT_LE(e.uz, amp_uz * (b + kRoundoffFraction));
      EXPECT_LE(e.ax, amp_ax * (b + kRoundoffFraction));
      EXPECT_LE(e.az, amp_az * (b + kRoundoffFraction));
    }
  }
}

TEST(KinematicsTimeGrid, ErrorIsFourthOrderInTheIntervalAlsoUnderWheelerStretching) {
  // Halving Δ divides the leading error term by 16. The next term is (ωΔ)² smaller relative to it,
  // ≈ 0.1 at the coarsest Δ here (ωΔ = 0.31), which moves log2 of the ratio by < 0.15; 0.25 allows
  // that and still rejects order 3 (and Wheeler slopes missing ∂u/∂z' ż', which give order 1).
  constexpr double kOrderTolerance = 0.25;
  for (Stretching st : {Stretching::kVertical, Stretching::kWheeler}) {
    const Ocean ocean(OneComponentSea(st, 0.0));
    MaxErrors prev;
    for (double dg : {0.4, 0.2, 0.1}) {
      const MaxErrors e = InterpolationErrors(ocean, dg, st);
      if (dg < 0.4) {
        const double pux = std::log2(prev.ux / e.ux), puz = std::log2(prev.uz / e.uz);
        const double pax = std::log2(prev.ax / e.ax), paz = std::log2(prev.az / e.az);
        std::printf("%s  Δ %.2f -> %.2f s: order ux %.3f uz %.3f ax %.3f az %.3f (err ux %.2e m/s)\n",
                    st == Stretching::kWheeler ? "wheeler " : "vertical", 2 * dg, dg, pux, puz, pax, paz,
                    e.ux);
        EXPECT_NEAR(pux, 4.0, kOrderTolerance);
        EXPECT_NEAR(puz, 4.0, kOrderTolerance);
        EXPECT_NEAR(pax, 4.0, kOrderTolerance);
        EXPECT_NEAR(paz, 4.0, kOrderTolerance);
      }
      prev = e;
    }
  }
}

// ---------------------------------------------------------------------------------------------------
// The samples' derivatives: the case study's sea (200 components, Wheeler, tolerance 1e-6) at points
// in the top 60 m, against central differences of AtPoint in time, mid-ramp (so r' matters).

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

TEST(KinematicsTimeGrid, SampleDerivativesMatchCentralDifferencesWithStretchingAndRamp) {
  constexpr double kRamp_s = 50.0, kT_s = 20.0;
  // Central difference step: truncation h² f'''/6 ≈ 2e-7 ω_max³ f relative (ω_max ≈ 1.5 rad/s here:
  // 6e-7), round-off eps f / h ≈ 2e-13: the difference is good to ~1e-6 of each quantity's scale.
  constexpr double kH_s = 1e-3;
  // Allowed: 1e-5 of the scale (V0 = Σ a ω coth kh for η̇, A0 = Σ a ω² coth kh for du/dt, J0 = Σ a ω³
  // coth kh for da/dt), ten times the difference quotient's own error.
  constexpr double kFdTolerance = 1e-5;
  for (double tol : {0.0, 1e-6}) {
    for (Stretching st : {Stretching::kWheeler, Stretching::kVertical, Stretching::kExtrapolation}) {
      const EnvironmentSpec env = CaseStudySea(tol, st);
      const AiryWaves waves(env.depth_m, env.gravity_m_s2, EnvironmentWaveComponents(env), st, tol);
      double v0 = 0, a0 = 0, j0 = 0;
      for (const AiryComponent& c : waves.components()) {
        v0 += std::abs(c.a_omega) * c.coth_kh;
        a0 += std::abs(c.a_omega2) * c.coth_kh;
        j0 += std::abs(c.a_omega2 * c.omega_rad_s) * c.coth_kh;
      }
      std::vector<double> storage(AiryWaves::kRateWorkspacePerComponent * waves.padded_components());
      AiryWaves::Workspace ws(waves);
      double worst_u = 0, worst_a = 0, worst_eta = 0, largest_stretch_term = 0;
      int wet = 0;
      for (int i = 0; i < 40; ++i) {
        const Vec3 p(37.0 * i - 700.0, 3.0 * i, 4.0 - 1.6 * i);  // from 4 m above the mean level down to -58 m
        const RampValue r = Ramp(kT_s, kRamp_s);
        const WaveSample s = waves.SampleAt(p, kT_s, r.r, r.dr, storage);
        const WavePoint now = waves.AtPoint(p, kT_s, r.r, ws);
        const WavePoint hi = waves.AtPoint(p, kT_s + kH_s, Ramp(kT_s + kH_s, kRamp_s).r, ws);
        const WavePoint lo = waves.AtPoint(p, kT_s - kH_s, Ramp(kT_s - kH_s, kRamp_s).r, ws);
        EXPECT_NEAR(s.eta_m, now.eta_m, 1e-12 * v0) << i;
        worst_eta = std::max(worst_eta, std::abs(s.deta_dt - (hi.eta_m - lo.eta_m) / (2 * kH_s)) / v0);
        if (!(now.wet && hi.wet && lo.wet)) continue;  // across the surface: no derivative
        ++wet;
        if (tol > 0.0) {  // the same kernels: u, a and η bit for bit
          EXPECT_EQ(s.u, now.u) << i;
          EXPECT_EQ(s.a, now.a) << i;
          EXPECT_EQ(s.eta_m, now.eta_m) << i;
        } else {
          EXPECT_LE((s.u - now.u).norm(), 1e-12 * v0) << i;
          EXPECT_LE((s.a - now.a).norm(), 1e-12 * a0) << i;
        }
        worst_u = std::max(worst_u, (s.du_dt - (hi.u - lo.u) / (2 * kH_s)).norm() / a0);
        worst_a = std::max(worst_a, (s.da_dt - (hi.a - lo.a) / (2 * kH_s)).norm() / j0);
        // What the stretching and the ramp add to the local acceleration (what this test guards).
        largest_stretch_term = std::max(largest_stretch_term, (s.du_dt - s.a).norm() / a0);
        if (st != Stretching::kWheeler) {  // z' fixed: after the ramp du/dt is a, bit for bit
          const WaveSample full = waves.SampleAt(p, kRamp_s + kT_s, 1.0, 0.0, storage);
          EXPECT_EQ(full.du_dt, full.a) << i;
        }
      }
      std::printf("tol %g stretching %d: %d wet points; |du/dt - FD|/A0 %.2e, |da/dt - FD|/J0 %.2e, "
                  "|deta/dt - FD|/V0 %.2e; |du/dt - a|/A0 up to %.2e\n",
                  tol, static_cast<int>(st), wet, worst_u, worst_a, worst_eta, largest_stretch_term);
      EXPECT_GE(wet, 30);
      EXPECT_LE(worst_u, kFdTolerance);
      EXPECT_LE(worst_a, kFdTolerance);
      EXPECT_LE(worst_eta, kFdTolerance);
      // The test can tell: the terms beyond the local acceleration are far above its tolerance.
      EXPECT_GT(largest_stretch_term, 100 * kFdTolerance);
    }
  }
}

TEST(KinematicsTimeGrid, SamplesAreTheSameBitsOnEveryInstructionSet) {
  // AiryDepthRateSums is compiled for SSE2, AVX2 and AVX-512F like the other kernels and must give
  // the same bits on each (same operations, lane-ordered sums, no contraction).
  const EnvironmentSpec env = CaseStudySea(1e-6, Stretching::kWheeler);
  const AiryWaves waves(env.depth_m, env.gravity_m_s2, EnvironmentWaveComponents(env), env.stretching, 1e-6);
  std::vector<double> storage(AiryWaves::kRateWorkspacePerComponent * waves.padded_components());
  const VectorIsa best = ActiveVectorIsa();
  std::vector<WaveSample> ref;
  int variants = 0;
  for (VectorIsa isa : {VectorIsa::kBaseline, VectorIsa::kAvx2, VectorIsa::kAvx512}) {
    if (!SetVectorIsa(isa)) continue;
    ++variants;
    std::vector<WaveSample> got;
    for (int i = 0; i < 30; ++i)
      got.push_back(waves.SampleAt(Vec3(50.0 * i, -3.0 * i, 2.0 - 12.0 * i), 321.0 + 0.7 * i, 0.8, 0.01, storage));
    if (ref.empty()) ref = got;
    for (std::size_t i = 0; i < got.size(); ++i) {
      EXPECT_EQ(got[i].u, ref[i].u) << VectorIsaName(isa) << " " << i;
      EXPECT_EQ(got[i].a, ref[i].a) << VectorIsaName(isa) << " " << i;
      EXPECT_EQ(got[i].du_dt, ref[i].du_dt) << VectorIsaName(isa) << " " << i;
      EXPECT_EQ(got[i].da_dt, ref[i].da_dt) << VectorIsaName(isa) << " " << i;
      EXPECT_EQ(got[i].deta_dt, ref[i].deta_dt) << VectorIsaName(isa) << " " << i;
    }
  }
  SetVectorIsa(best);
  std::printf("%d instruction sets compared\n", variants);
  EXPECT_GE(variants, 1);
}

// ---------------------------------------------------------------------------------------------------
// (b) Interval 0: the per-step path, untouched.

TEST(KinematicsTimeGrid, IntervalZeroIsThePerStepPathBitForBit) {
  Scenario sc = test::SuspendedChainScenario(10.0);
  sc.environment.stretching = Stretching::kWheeler;
  SeaStateSpec sea;
  sea.Hs_m = 4.0;
  sea.Tp_s = 9.0;
  sea.components = 50;
  sea.seed = 7;
  sc.environment.spectra.push_back(sea);
  sc.environment.current = {{0.0, 0.8, 20.0}, {100.0, 0.0, 20.0}};
  sc.analysis.ramp_s = 5.0;
  ASSERT_EQ(sc.environment.kinematics_interval_s, 0.0);  // the default
  LineAnalysis la(sc);
  ASSERT_TRUE(la.SolveStatics(0).result.converged);
  ASSERT_TRUE(la.StartDynamics(0));
  LineSolver& ls = la.solver(0);
  EXPECT_EQ(ls.kinematics_grid(), nullptr);
  const double dt = sc.analysis.dt_s;
  std::vector<Vec3> u(ls.positions().size()), a(ls.positions().size());
  for (int n = 0; n < 300; ++n) {
    ASSERT_TRUE(la.StepLine(0, dt).ok());
    // PrepareStep from the converged state, as the integrator calls it: the fluid it leaves must be
    // Kinematics at those positions (top at its old position) and t_{n+1}, summed now.
    const Eigen::VectorXd d = ls.FreeDofs(ls.positions()), v = ls.FreeDofs(ls.velocities());
    const double t_new = ls.time() + dt;
    ls.PrepareStep(t_new, d.data(), v.data());
    la.fluid().Kinematics(ls.positions(), t_new, ls.ScaleAt(t_new), u, a);
    for (std::size_t i = 0; i < u.size(); ++i) {
      ASSERT_EQ(ls.fluid_velocities()[i], u[i]) << "step " << n << " node " << i;
      ASSERT_EQ(ls.fluid_accelerations()[i], a[i]) << "step " << n << " node " << i;
    }
  }
}

// ---------------------------------------------------------------------------------------------------
// The key: validation, and absent = 0 leaves the expanded scenario (and its hash) as it was.

std::string ScenarioText(const std::string& interval_line) {
  return "name: k\nenvironment:\n  depth_m: 100\n  waves:\n" + interval_line +
         "    components:\n      - {height_m: 1, period_s: 8}\n"
         "line_types:\n  - {name: c, diameter_m: 0.1, mass_per_length_kg_m: 100, EA_N: 1e8, Cdn: 1, Can: 1}\n"
         "lines:\n  - {name: l, anchor: [0, 0, -100], top: [200, 0, -5], "
         "segments: [{type: c, length_m: 250, element_length_m: 25}]}\n"
         "analysis:\n  dt_s: 0.01\n";
}

TEST(KinematicsTimeGrid, ScenarioKeyIsValidatedAgainstTheStep) {
  const Scenario none = LoadScenarioText(ScenarioText(""), "k.yaml", "");
  EXPECT_EQ(none.environment.kinematics_interval_s, 0.0);
  const Scenario zero = LoadScenarioText(ScenarioText("    kinematics_interval_s: 0\n"), "k.yaml", "");
  EXPECT_EQ(ScenarioHash(none), ScenarioHash(zero));
  EXPECT_EQ(ExpandedScenarioYaml(none).find("kinematics_interval_s"), std::string::npos);
  for (const char* ok : {"0.01", "0.05", "0.1", "0.3"}) {
    const Scenario s = LoadScenarioText(ScenarioText(std::string("    kinematics_interval_s: ") + ok + "\n"), "k.yaml", "");
    EXPECT_EQ(s.environment.kinematics_interval_s, std::stod(ok));
    EXPECT_NE(ExpandedScenarioYaml(s).find("kinematics_interval_s"), std::string::npos);
    EXPECT_EQ(BuildLine(s, s.lines[0]).model.kinematics_interval_s, std::stod(ok));
  }
  for (const char* bad : {"0.015", "0.005", "-0.1", "0.1000001"}) {
    try {
      LoadScenarioText(ScenarioText(std::string("    kinematics_interval_s: ") + bad + "\n"), "k.yaml", "");
      ADD_FAILURE() << bad << " accepted";
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("environment.waves.kinematics_interval_s"), std::string::npos) << what;
      if (std::stod(bad) > 0) {
        EXPECT_NE(what.find("multiple of analysis.dt_s"), std::string::npos) << what;
        char num[40];  // the loader prints values with max_digits10 digits
        std::snprintf(num, sizeof num, "got %.17g", std::stod(bad));
        EXPECT_NE(what.find(num), std::string::npos) << what;
      }
    }
  }
}

// ---------------------------------------------------------------------------------------------------
// (c) System level: the moored semisub of the coupling tests (four suspended chains in 100 m, so the
// waves reach the whole of every line) in an irregular sea with a current, Wheeler stretching and the
// current read below the instantaneous surface (the case study's conventions), per step vs Δ.

constexpr double kSysDt_s = 0.01;
constexpr double kSysDuration_s = 30.0;
constexpr double kSysRamp_s = 8.0;
constexpr double kHs_m = 4.0, kTp_s = 9.0;

Scenario SemisubInASea(CouplingKind kind, double interval_s) {
  Scenario sc = test::MooredSemisubScenario(kind, kSysDt_s, 25.0, 1.0, 10.0, kSysRamp_s);
  test::UseSuspendedChains(&sc);
  sc.environment.waves.clear();
  SeaStateSpec sea;
  sea.Hs_m = kHs_m;
  sea.Tp_s = kTp_s;
  sea.gamma = 2.0;
  sea.components = 80;
  sea.seed = 2012;
  sc.environment.spectra.push_back(sea);
  sc.environment.current = {{0.0, 0.8, 0.0}, {100.0, 0.0, 0.0}};
  sc.environment.current_reference = CurrentReference::kInstantaneousSurface;
  sc.environment.stretching = Stretching::kWheeler;
  sc.environment.kinematics_interval_s = interval_s;
  return sc;
}

struct RunSeries {
  std::vector<double> surge, heave, pitch;
  std::vector<std::vector<double>> tension;  // per line
  std::vector<double> channels;
  double max_node_speed = 0.0, max_node_accel = 0.0;
  // max over steps and nodes of |u_f - u_f,per-step|: the nodes' fluid velocity against Kinematics
  // at the same start-of-step positions and time (what the per-step path would have used).
  double max_kinematics_diff = 0.0;
  bool ok = true;
};

RunSeries Simulate(const Scenario& sc, double duration_s, ParallelRunner* runner) {
  FloatingSystem sys(sc, runner);
  const CoupledStaticsReport st = sys.SolveStatics();
  EXPECT_TRUE(st.converged) << st.message;
  sys.StartDynamics();
  RunSeries r;
  r.tension.resize(sys.num_lines());
  std::vector<double> ch(sys.num_channels());
  std::vector<std::vector<Vec3>> v_prev(sys.num_lines());
  std::vector<std::vector<Vec3>> u_ref(sys.num_lines()), a_ref(sys.num_lines());
  const int n = static_cast<int>(std::lround(duration_s / sc.analysis.dt_s));
  for (int k = 0; k < n; ++k) {
    for (int i = 0; i < sys.num_lines(); ++i) {  // the per-step path's fluid for this step
      const std::vector<Vec3>& x = sys.line(i).positions();
      u_ref[i].resize(x.size());
      a_ref[i].resize(x.size());
      const double t_new = sys.time() + sc.analysis.dt_s;
      sys.fluid().Kinematics(x, t_new, sys.line(i).ScaleAt(t_new), u_ref[i], a_ref[i]);
    }
    const CoupledStepReport rep = sys.Step(sc.analysis.dt_s);
    if (!rep.ok) {
      ADD_FAILURE() << "step " << k << " failed, line " << rep.failed_line;
      r.ok = false;
      break;
    }
    const RigidBodyState s = sys.hull_state();
    r.surge.push_back(s.position.x());
    r.heave.push_back(s.position.z());
    r.pitch.push_back(s.euler.y());
    for (int i = 0; i < sys.num_lines(); ++i) {
      for (std::size_t j = 0; j < u_ref[i].size(); ++j)
        r.max_kinematics_diff = std::max(r.max_kinematics_diff, (sys.line(i).fluid_velocities()[j] - u_ref[i][j]).norm());
      r.tension[i].push_back(sys.line_top_force(i).norm());
      const std::vector<Vec3>& v = sys.line(i).velocities();
      for (std::size_t j = 0; j < v.size(); ++j) {
        r.max_node_speed = std::max(r.max_node_speed, v[j].norm());
        if (!v_prev[i].empty())
          r.max_node_accel = std::max(r.max_node_accel, (v[j] - v_prev[i][j]).norm() / sc.analysis.dt_s);
      }
      v_prev[i] = v;
    }
    sys.SampleChannels(ch.data());
    r.channels.insert(r.channels.end(), ch.begin(), ch.end());
  }
  return r;
}


// The bound of kinematics_time_grid.h on the wave velocity's change, relative to the sea's surface
// velocity scale V0 = Σ a ω coth kh: Hermite (ω_max Δ)⁴/384, plus the motion terms with the
// amplitude-weighted wavenumber K = Σ a ω k coth kh / V0 (|∇u| <= K V0 at the surface): the slopes
// at fixed points (Δ/4) v_max K, the predicted positions (a_max Δ²/2) K, and the per-step path's
// own lag, dt v_max K (the two paths' errors add in their difference).
double SurfaceVelocityScale(const Scenario& sc) {
  const EnvironmentSpec& env = sc.environment;
  const AiryWaves w(env.depth_m, env.gravity_m_s2, EnvironmentWaveComponents(env), env.stretching, 0.0);
  double v0 = 0;
  for (const AiryComponent& c : w.components()) v0 += std::abs(c.a_omega) * c.coth_kh;
  return v0;
}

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

TEST(KinematicsTimeGrid, CoupledRunsAgreeWithThePerStepPath) {
  // Tolerance, from the bound, not from the result: the responses are driven by the line fluid
  // loads (and by the hull members' wave loads, on the same grid since §7b), the drag among them quadratic in
  // the relative velocity, so a relative change ε V0 of the fluid velocity changes a line's fluid
  // load by at most ≈ 2ε of its scale, and a response linear in the loads by as much relative to its
  // amplitude; its std is at least half its amplitude over these runs (a sinusoid: 1/√2), so
  // RMS(δy)/std(y) <= 4 ε. (The per-step path's own error is the dt term inside ε.)
  constexpr double kLoadFactor = 2.0, kStdFactor = 2.0;
  SerialRunner serial;
  const Scenario ref_sc = SemisubInASea(CouplingKind::kWkc, 0.0);
  const RunSeries ref = Simulate(ref_sc, kSysDuration_s, &serial);
  ASSERT_TRUE(ref.ok);
  std::printf("node speed up to %.3f m/s, acceleration up to %.3f m/s²\n", ref.max_node_speed, ref.max_node_accel);
  struct Case {
    CouplingKind kind;
    double interval_s;
  };
  for (const Case c : {Case{CouplingKind::kWkc, 0.05}, Case{CouplingKind::kWkc, 0.1},
                       Case{CouplingKind::kStcCondensed, 0.1}, Case{CouplingKind::kStcGlobal, 0.1}}) {
    const RunSeries base = c.kind == CouplingKind::kWkc ? ref : Simulate(SemisubInASea(c.kind, 0.0), kSysDuration_s, &serial);
    const RunSeries r = Simulate(SemisubInASea(c.kind, c.interval_s), kSysDuration_s, &serial);
    ASSERT_TRUE(base.ok && r.ok);
    ASSERT_EQ(r.surge.size(), base.surge.size());
    const double eps = KinematicsBound(ref_sc, c.interval_s, ref.max_node_speed, ref.max_node_accel);
    const double tol = kLoadFactor * kStdFactor * eps;
    const double d_surge = RelRms(base.surge, r.surge), d_heave = RelRms(base.heave, r.heave);
    const double d_pitch = RelRms(base.pitch, r.pitch);
    double d_tension = 0;
    for (std::size_t i = 0; i < r.tension.size(); ++i) d_tension = std::max(d_tension, RelRms(base.tension[i], r.tension[i]));
    const double kin = r.max_kinematics_diff / SurfaceVelocityScale(ref_sc);
    std::printf("coupling %d Δ %.2f s: RMS diff / std: surge %.2e heave %.2e pitch %.2e top tension (worst line) %.2e; "
                "bound ε %.2e, tolerance %.2e; node fluid velocity vs per-step max %.2e of V0 (final surge %.12g m)\n",
                static_cast<int>(c.kind), c.interval_s, d_surge, d_heave, d_pitch, d_tension, eps, tol, kin,
                base.surge.back());
    // The kinematics themselves, against the bound they are derived from (no load argument).
    EXPECT_LE(kin, eps);
    EXPECT_EQ(base.max_kinematics_diff, 0.0);  // the per-step runs are the per-step path exactly
    EXPECT_LE(d_surge, tol);
    EXPECT_LE(d_heave, tol);
    EXPECT_LE(d_pitch, tol);
    EXPECT_LE(d_tension, tol);
    // And the time grid did change something (it is in use).
    EXPECT_GT(d_tension, 0.0);
  }
}

TEST(KinematicsTimeGrid, BitIdenticalForAnyThreadCount) {
  for (CouplingKind kind : {CouplingKind::kWkc, CouplingKind::kStcCondensed}) {
    const Scenario sc = SemisubInASea(kind, 0.1);
    SerialRunner serial;
    const RunSeries ref = Simulate(sc, 3.0, &serial);
    for (int threads : {1, 2}) {
      tasks::GraphRunner graph(static_cast<int>(sc.lines.size()), threads);
      const RunSeries r = Simulate(sc, 3.0, &graph);
      ASSERT_EQ(r.channels.size(), ref.channels.size());
      for (std::size_t j = 0; j < r.channels.size(); ++j)
        ASSERT_EQ(r.channels[j], ref.channels[j]) << "coupling " << static_cast<int>(kind) << " threads " << threads
                                                  << " value " << j;
    }
  }
}

// Line-only: a suspended chain in the same kind of sea; top force per step vs Δ = 0.1 s, and no
// allocation in the time loop once the first grid sample has warmed the thread's buffer.
TEST(KinematicsTimeGrid, LineOnlyRunAgreesAndDoesNotAllocate) {
  auto scenario = [](double interval_s) {
    Scenario sc = test::SuspendedChainScenario(10.0);
    sc.environment.stretching = Stretching::kWheeler;
    SeaStateSpec sea;
    sea.Hs_m = kHs_m;
    sea.Tp_s = kTp_s;
    sea.components = 80;
    sea.seed = 2012;
    sc.environment.spectra.push_back(sea);
    sc.environment.current = {{0.0, 0.8, 0.0}, {100.0, 0.0, 0.0}};
    sc.analysis.ramp_s = kSysRamp_s;
    sc.analysis.dt_s = kSysDt_s;
    sc.environment.kinematics_interval_s = interval_s;
    return sc;
  };
  std::vector<double> tension[2];
  double v_max = 0;
  for (int which = 0; which < 2; ++which) {
    const Scenario sc = scenario(which == 0 ? 0.0 : 0.1);
    LineAnalysis la(sc);
    ASSERT_TRUE(la.SolveStatics(0).result.converged);
    ASSERT_TRUE(la.StartDynamics(0));
    const int n = static_cast<int>(std::lround(kSysDuration_s / kSysDt_s));
    tension[which].reserve(n);
    for (int k = 0; k < n; ++k) {
      if (k == 20) {
        g_allocations = 0;
        g_counting = true;
      }
      const StepResult r = la.StepLine(0, kSysDt_s);
      if (k == n - 1) g_counting = false;
      ASSERT_TRUE(r.ok()) << k;
      tension[which].push_back(la.solver(0).top_force().norm());
      for (const Vec3& v : la.solver(0).velocities()) v_max = std::max(v_max, v.norm());
    }
    g_counting = false;
    EXPECT_EQ(g_allocations.load(), 0) << "interval " << sc.environment.kinematics_interval_s;
    if (which == 1) {
      ASSERT_NE(la.solver(0).kinematics_grid(), nullptr);
      // One sampling pass per grid time (plus the start), not per step.
      EXPECT_EQ(la.solver(0).kinematics_grid()->sample_passes(), static_cast<long>(std::lround(kSysDuration_s / 0.1)) + 2);
    }
  }
  // The fixed top: the chain's own motion is small, so the bound is dominated by (ω_max Δ)⁴/384 and
  // the motion terms with this run's speeds (acceleration bounded by ω_max v_max); same factors as
  // the coupled test.
  const Scenario sc = scenario(0.1);
  double wmax = 0;
  for (const auto& c : EnvironmentWaveComponents(sc.environment)) wmax = std::max(wmax, 2 * kPi / c.period_s);
  const double tol = 4.0 * KinematicsBound(sc, 0.1, v_max, wmax * v_max);
  const double d = RelRms(tension[0], tension[1]);
  std::printf("line-only Δ 0.1 s: top tension RMS diff / std %.2e (tolerance %.2e, node speed up to %.3f m/s)\n", d, tol, v_max);
  EXPECT_LE(d, tol);
  EXPECT_GT(d, 0.0);
}

}  // namespace
}  // namespace fps::engine
