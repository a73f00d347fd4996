// Coupling options of issue 5: each line with its own time step in weak coupling (subcycling inside
// the hull step), and the paper's stiff connection elements in strong coupling beside the exact
// kinematic constraint (engine/coupling/weak_coupling.h, strong_coupling.h).
#include <bit>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <vector>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include "engine/coupling/floating_system.h"
#include "engine/coupling/strong_coupling.h"
#include "engine/coupling/weak_coupling.h"
#include "engine/hull/rigid_body.h"
#include "tests/support/moored_hull_case.h"

namespace fps::engine {
namespace {

using test::BuildMooredHullParts;
using test::MooredHullParts;
using test::MooredHullScenario;
using test::MooredSemisubScenario;

constexpr double kElement_m = 25.0;

PointMotion PointOf(const RigidBodyState& s, const Vec3& X) {
  PointMotion p;
  p.x = BodyPointPosition(s, X);
  p.v = BodyPointVelocity(s, X);
  return p;
}

double MaxAbsDifference(const std::vector<double>& a, const std::vector<double>& b) {
  const std::size_t n = std::min(a.size(), b.size());
  double m = 0.0;
  for (std::size_t k = 0; k < n; ++k) m = std::max(m, std::abs(a[k] - b[k]));
  return m;
}

double Range(const std::vector<double>& a) {
  const auto [lo, hi] = std::minmax_element(a.begin(), a.end());
  return *hi - *lo;
}

// Least-squares slope of log(y) against log(x).
double LogLogSlope(const std::vector<double>& x, const std::vector<double>& y) {
  const int n = static_cast<int>(x.size());
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (int i = 0; i < n; ++i) {
    const double lx = std::log(x[i]), ly = std::log(y[i]);
    sx += lx;
    sy += ly;
    sxx += lx * lx;
    sxy += lx * ly;
  }
  return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

// ---------------------------------------------------------------------------------------------------
// Weak coupling: per-line time steps.

struct WkcSeries {
  int cuts = 0;
  std::vector<double> surge;
  std::vector<std::vector<double>> tension;  // per line, top tension per hull step
};

// Runs WeakCoupling directly (FloatingSystem gives every line the same substep count) with
// substeps[i] for line i, from the coupled statics of `sc`.
WkcSeries RunWkc(const Scenario& sc, const std::vector<int>& substeps, double duration_s,
                 const NewtonSettings& newton) {
  SerialRunner serial;
  FloatingSystem solved(sc, &serial);
  const CoupledStaticsReport st = solved.SolveStatics();
  EXPECT_TRUE(st.converged) << st.message;
  MooredHullParts p = BuildMooredHullParts(sc, solved);
  WeakCoupling wkc(p.line_ptrs(), p.top_ptrs(), p.fairleads_body, substeps, p.hull, p.schedule, &serial);
  wkc.PlaceFairleads(p.hull0);
  const NewmarkParams params = NewmarkParams::FromSpec(sc.analysis.integrator);
  for (auto& L : p.lines) EXPECT_TRUE(L->StartDynamics(params, newton, 0.0));
  wkc.Start(p.hull0, 0.0);
  WkcSeries r;
  r.tension.resize(p.lines.size());
  const int n = static_cast<int>(std::lround(duration_s / sc.analysis.dt_s));
  for (int s = 0; s < n; ++s) {
    const WkcStepReport rep = wkc.Step(sc.analysis.dt_s);
    EXPECT_TRUE(rep.ok) << "step " << s << " line " << rep.failed_line;
    if (!rep.ok) break;
    r.surge.push_back(wkc.state().position.x());
    for (const StepResult& lr : wkc.line_results()) r.cuts += lr.cuts;
    for (std::size_t i = 0; i < p.lines.size(); ++i) r.tension[i].push_back(p.lines[i]->top_force().norm());
  }
  return r;
}

TEST(WeakCouplingLineSteps, LineSubstepsFromDtAcceptsDivisorsAndRejectsTheRest) {
  // 0.1/0.025 is not exactly 4 in binary: the check must accept round-off.
  const std::vector<int> k = LineSubstepsFromDt(0.1, {0.025, 0.05, 0.0, 0.1, 0.1 / 3.0}, {"a", "b", "c", "d", "e"});
  EXPECT_EQ(k, (std::vector<int>{4, 2, 1, 1, 3}));
  try {
    LineSubstepsFromDt(0.1, {0.03, 0.05, 0.2}, {"a", "b", "c"});
    FAIL() << "0.03 s and 0.2 s do not divide 0.1 s";
  } catch (const InputError& e) {
    ASSERT_EQ(e.problems().size(), 2u);
    EXPECT_EQ(e.problems()[0].path, "lines[0].dt_s");
    EXPECT_EQ(e.problems()[1].path, "lines[2].dt_s");
    EXPECT_NE(e.problems()[0].message.find("'a'"), std::string::npos) << e.problems()[0].message;
    EXPECT_NE(e.problems()[1].message.find("must divide the hull step"), std::string::npos);
  }
}

// The wave case of these tests: the four-chain semisub (tests/support/moored_hull_case.h) in a
// regular swell H = 2 m, T = 16 s along the in-line chains, ramped in over 5 s, from the coupled
// statics: surge ~3 m, pitch ±3.6°, top tensions 40–380 kN (never slack); StC at 0.05 s takes no
// Newton step cuts.
constexpr double kWaveHeight_m = 2.0, kWavePeriod_s = 16.0, kRamp_s = 5.0;

Scenario WaveCase(CouplingKind kind, double dt_s) {
  return MooredSemisubScenario(kind, dt_s, kElement_m, kWaveHeight_m, kWavePeriod_s, kRamp_s);
}

// Tight Newton tolerances, so time-step and connection errors stand out of the solver's own: the
// default 1e-6 m increment leaves ~EA/L0 × 1e-6 m = 24 N of noise in a chain tension. The residual
// floor of a stiff connection spring is eps k_c |x| ~ 2e-7 f N for factor f (|x| ~ 40 m): 1e-7 of
// the 32 kN node weight (3 mN) keeps f <= 1e3 above it.
NewtonSettings TightNewton() {
  NewtonSettings n;
  n.displacement_tolerance = 1e-10;
  n.residual_tolerance = 1e-7;
  return n;
}

// Line i with k_i substeps inside the coupled step must be exactly the same line stepped alone with
// Δt/k_i under the same Hermite top motion (built from the hull states the coupled run produced):
// the substeps, their time step, the top motion and the independence of the lines are all checked.
TEST(WeakCouplingLineSteps, SubcycledLineEqualsTheLineSteppedAloneBitForBit) {
  SerialRunner serial;
  constexpr double kHullDt_s = 0.2;
  const Scenario sc = WaveCase(CouplingKind::kWkc, kHullDt_s);
  FloatingSystem solved(sc, &serial);
  ASSERT_TRUE(solved.SolveStatics().converged);
  const std::vector<int> substeps = {1, 2, 3, 5};
  const NewmarkParams params = NewmarkParams::FromSpec(sc.analysis.integrator);
  const NewtonSettings newton = NewtonFromSpec(sc.analysis.newton);

  MooredHullParts c = BuildMooredHullParts(sc, solved);
  WeakCoupling wkc(c.line_ptrs(), c.top_ptrs(), c.fairleads_body, substeps, c.hull, c.schedule, &serial);
  wkc.PlaceFairleads(c.hull0);
  for (auto& L : c.lines) ASSERT_TRUE(L->StartDynamics(params, newton, 0.0));
  wkc.Start(c.hull0, 0.0);

  MooredHullParts a = BuildMooredHullParts(sc, solved);
  const int nl = static_cast<int>(a.lines.size());
  for (int i = 0; i < nl; ++i) ASSERT_TRUE(a.lines[i]->StartDynamics(params, newton, 0.0));
  std::vector<double> t_min(nl, 1e300), t_max(nl, 0.0);
  double t = 0.0;
  for (int n = 0; n < 100; ++n) {  // 20 s
    const RigidBodyState s0 = wkc.state();
    ASSERT_TRUE(wkc.Step(kHullDt_s).ok) << "step " << n;
    const RigidBodyState s1 = wkc.state();
    const double t1 = t + kHullDt_s;
    for (int i = 0; i < nl; ++i) {
      const Vec3& X = a.fairleads_body[i];
      a.tops[i]->SetSegment(t, PointOf(s0, X), t1, PointOf(s1, X));
      for (int j = 0; j < substeps[i]; ++j) ASSERT_TRUE(a.lines[i]->Advance(kHullDt_s / substeps[i]).ok());
      ASSERT_EQ(a.lines[i]->time(), c.lines[i]->time()) << "line " << i << " step " << n;
      ASSERT_EQ(a.lines[i]->positions(), c.lines[i]->positions()) << "line " << i << " step " << n;
      ASSERT_EQ(a.lines[i]->velocities(), c.lines[i]->velocities()) << "line " << i << " step " << n;
      ASSERT_EQ(a.lines[i]->top_force(), c.lines[i]->top_force()) << "line " << i << " step " << n;
      const double T = c.lines[i]->top_force().norm();
      t_min[i] = std::min(t_min[i], T);
      t_max[i] = std::max(t_max[i], T);
    }
    t = t1;
  }
  // Not a trivial identity: the wave moves every top and swings the tensions.
  std::printf("top tension swing over 20 s per line: %.1f %.1f %.1f %.1f kN\n", 1e-3 * (t_max[0] - t_min[0]),
              1e-3 * (t_max[1] - t_min[1]), 1e-3 * (t_max[2] - t_min[2]), 1e-3 * (t_max[3] - t_min[3]));
  for (int i = 0; i < nl; ++i) EXPECT_GT(t_max[i] - t_min[i], 1e4) << "line " << i;
}

std::vector<double> After(const std::vector<double>& a, std::size_t first) {
  return std::vector<double>(a.begin() + std::min(first, a.size()), a.end());
}

// Mixed line steps (k = m·{1, 2, 1, 2} substeps of a 0.1 s hull step, m = 1, 2, 4) against the
// all-fine run (k = 32 for every line, 3.1 ms), on the wave case with fully suspended chains (seabed
// impacts of a coarse grounded chain ring its stiff contact mode and mask any step dependence). The
// errors must fall with every halving of the coarse lines' steps, at an observed order >= 1.2:
// HHT is second order, but the lines' fluid kinematics are frozen at the last converged positions
// (first order, LineSolver::PrepareStep) and the chains' axial modes (~150 rad/s) are not resolved
// by these steps, so the measured orders are 1.4–1.7, not 2. And inside one mixed run each line's
// error is its own step's: the lines at 0.05 s beside lines at 0.1 s are as accurate as when every
// line runs at 0.05 s.
TEST(WeakCouplingLineSteps, MixedLineStepsConvergeToTheAllFineAnswer) {
  constexpr double kHullDt_s = 0.1, kDuration_s = 40.0;
  constexpr std::size_t kSettled = 100;  // compare after the first 10 s (ramp and start-up)
  Scenario sc = WaveCase(CouplingKind::kWkc, kHullDt_s);
  test::UseSuspendedChains(&sc);
  const WkcSeries ref = RunWkc(sc, {32, 32, 32, 32}, kDuration_s, TightNewton());
  auto line_error = [&](const WkcSeries& r, int i) {
    return MaxAbsDifference(After(r.tension[i], kSettled), After(ref.tension[i], kSettled));
  };
  std::vector<double> coarse_dt, err_T;
  std::vector<WkcSeries> runs;
  for (int m : {1, 2, 4}) {
    runs.push_back(RunWkc(sc, {m, 2 * m, m, 2 * m}, kDuration_s, TightNewton()));
    EXPECT_EQ(runs.back().cuts, 0);
    double e = 0.0;
    for (int i = 0; i < 4; ++i) e = std::max(e, line_error(runs.back(), i));
    coarse_dt.push_back(kHullDt_s / m);
    err_T.push_back(e);
  }
  const double order = LogLogSlope(coarse_dt, err_T);
  const WkcSeries uniform = RunWkc(sc, {2, 2, 2, 2}, kDuration_s, TightNewton());
  std::printf("mixed line steps (coarsest 0.1/0.05/0.025 s) vs all 3.125 ms: max top-tension error %.3e %.3e %.3e N, "
              "observed order %.2f\n",
              err_T[0], err_T[1], err_T[2], order);
  for (int j = 0; j + 1 < 3; ++j) EXPECT_LT(err_T[j + 1], 0.5 * err_T[j]) << "halving " << j;
  constexpr double kMinOrder = 1.2;
  EXPECT_GT(order, kMinOrder);
  // Lines 2 and 4 (k = 2, 0.05 s) in the m = 1 mixed run vs every line at 0.05 s: the same error up
  // to the hull's response to the coarser lines 1 and 3 (measured 0.2 %).
  constexpr double kOwnStep = 0.02;
  for (int i : {1, 3}) {
    const double mixed = line_error(runs[0], i), alone = line_error(uniform, i);
    std::printf("line %d at 0.05 s: max top-tension error %.3e N beside lines at 0.1 s, %.3e N with all at 0.05 s\n",
                i + 1, mixed, alone);
    EXPECT_NEAR(mixed / alone, 1.0, kOwnStep) << "line " << i + 1;
  }
}

// ---------------------------------------------------------------------------------------------------
// Strong coupling: stiff connection elements vs the exact constraint.

struct StcSeries {
  std::vector<double> surge, pitch, tension;  // tension: line 1's top tension
  long iterations = 0;
  int steps = 0, cuts = 0;
  double min_rcond = 1.0;       // global solver: smallest CHOLMOD estimate over the run
  double max_top_offset_m = 0;  // connection elements: largest |x_t − x_f| of line 1
};

// The wave case with 0.05 s steps, driven through StrongCoupling directly (the connection option is
// not a scenario key), from the coupled statics.
StcSeries RunStc(StcOptions opt, double duration_s, NewtonSettings newton) {
  SerialRunner serial;
  constexpr double kDt_s = 0.05;
  const Scenario sc = WaveCase(CouplingKind::kStcCondensed, kDt_s);
  FloatingSystem solved(sc, &serial);
  const CoupledStaticsReport st = solved.SolveStatics();
  EXPECT_TRUE(st.converged) << st.message;
  MooredHullParts p = BuildMooredHullParts(sc, solved);
  StrongCoupling stc(p.line_ptrs(), p.fairleads_body, p.hull, p.schedule, opt, &serial);
  NewmarkIntegrator integ;
  EXPECT_TRUE(integ.Initialize(&stc, NewmarkParams::FromSpec(sc.analysis.integrator), newton,
                               stc.InitialDisplacements(p.hull0), stc.InitialVelocities(p.hull0), 0.0));
  StcSeries r;
  const int n = static_cast<int>(std::lround(duration_s / kDt_s));
  for (int s = 0; s < n; ++s) {
    const StepResult res = integ.Advance(kDt_s);
    EXPECT_TRUE(res.ok()) << "step " << s << ": " << ToString(res.status);
    if (!res.ok()) break;
    const RigidBodyState h = stc.HullState(integ.d(), integ.v());
    r.surge.push_back(h.position.x());
    r.pitch.push_back(h.euler.y());
    r.tension.push_back(p.lines[0]->top_force().norm());
    r.iterations += res.iterations;
    r.cuts += res.cuts;
    ++r.steps;
    if (opt.solver == StcSolver::kGlobal) r.min_rcond = std::min(r.min_rcond, stc.global_rcond());
    if (p.lines[0]->top_free())
      r.max_top_offset_m = std::max(r.max_top_offset_m, (p.lines[0]->positions().back() -
                                                         BodyPointPosition(h, p.fairleads_body[0])).norm());
  }
  return r;
}


TEST(StrongCouplingConnection, ConnectionElementsConvergeToTheConstraintAsOneOverTheStiffness) {
  constexpr double kDuration_s = 20.0;
  constexpr std::size_t kSettled = 100;  // samples after the first 5 s (start-up transient)
  StcOptions opt;
  opt.solver = StcSolver::kGlobal;
  const StcSeries exact = RunStc(opt, kDuration_s, TightNewton());
  EXPECT_EQ(exact.cuts, 0);
  const double range_x = Range(exact.surge), range_T = Range(exact.tension);
  std::printf("constraint: %.2f Newton iterations/step, %d cuts, CHOLMOD rcond >= %.2e; surge range %.3f m, "
              "tension range %.1f kN\n",
              double(exact.iterations) / exact.steps, exact.cuts, exact.min_rcond, range_x, 1e-3 * range_T);
  std::vector<double> factors, err_x, err_p, err_T, late_T;
  for (double f : {10.0, 100.0, 1000.0}) {
    opt.connection = StcConnection::kStiffElement;
    opt.connection_stiffness_factor = f;
    const StcSeries r = RunStc(opt, kDuration_s, TightNewton());
    ASSERT_EQ(r.surge.size(), exact.surge.size());
    EXPECT_EQ(r.cuts, 0);
    factors.push_back(f);
    err_x.push_back(MaxAbsDifference(r.surge, exact.surge));
    err_p.push_back(MaxAbsDifference(r.pitch, exact.pitch));
    err_T.push_back(MaxAbsDifference(r.tension, exact.tension));
    late_T.push_back(MaxAbsDifference(After(r.tension, kSettled), After(exact.tension, kSettled)));
    std::printf("connection factor %5.0f: %.2f Newton iterations/step, %d cuts, CHOLMOD rcond >= %.2e, top offset "
                "%.2e m; max diff surge %.3e m, pitch %.3e rad, tension %.3e N (after 5 s: %.3e N)\n",
                f, double(r.iterations) / r.steps, r.cuts, r.min_rcond, r.max_top_offset_m, err_x.back(),
                err_p.back(), err_T.back(), late_T.back());
  }
  const double sx = LogLogSlope(factors, err_x), sp = LogLogSlope(factors, err_p);
  const double sT = LogLogSlope(factors, err_T), sL = LogLogSlope(factors, late_T);
  std::printf("log-log slopes vs k_c: surge %.3f, pitch %.3f, tension %.3f (after 5 s: %.3f)\n", sx, sp, sT, sL);
  // A spring in series with the line: the error is O(1/k_c), slope −1.
  constexpr double kSlopeTolerance = 0.15;
  EXPECT_NEAR(sx, -1.0, kSlopeTolerance);
  EXPECT_NEAR(sp, -1.0, kSlopeTolerance);
  EXPECT_NEAR(sT, -1.0, kSlopeTolerance);
  EXPECT_NEAR(sL, -1.0, kSlopeTolerance);
  // And small in absolute terms at the default factor (1e3).
  EXPECT_LT(err_x.back(), 1e-5 * range_x);
  EXPECT_LT(err_T.back(), 1e-2 * range_T);
}

// The price of the stiff connection: the Newton matrix's 2-norm condition number (dense symmetric
// eigenvalues of the global matrix at the start of the wave case, HHT weights at Δt = 0.05 s), for
// the constraint and for connection factors 10 … 1e5. Once k_c dominates every other stiffness,
// the largest eigenvalue is ~2 k_c (the top node against the hull through the spring), so the
// condition number grows in proportion to k_c.
TEST(StrongCouplingConnection, ConditionNumberGrowsWithTheConnectionStiffness) {
  SerialRunner serial;
  const Scenario sc = WaveCase(CouplingKind::kStcGlobal, 0.05);
  FloatingSystem solved(sc, &serial);
  ASSERT_TRUE(solved.SolveStatics().converged);
  auto condition = [&](StcOptions opt) {
    opt.solver = StcSolver::kGlobal;
    MooredHullParts p = BuildMooredHullParts(sc, solved);
    StrongCoupling stc(p.line_ptrs(), p.fairleads_body, p.hull, p.schedule, opt, &serial);
    const Eigen::VectorXd d = stc.InitialDisplacements(p.hull0), v = stc.InitialVelocities(p.hull0);
    const int n = stc.num_dofs();
    Eigen::VectorXd abar = Eigen::VectorXd::Zero(n), in(n), f(n);
    TangentWeights w;
    const double dt = 0.05, beta = 0.3025, gamma = 0.6, af = 0.1;  // HHT α = −0.1
    w.mass = 1.0 / (beta * dt * dt);
    w.inertia_x = 1.0;
    w.force_x = 1.0 - af;
    w.force_v = (1.0 - af) * gamma / (beta * dt);
    stc.PrepareStep(dt, d.data(), v.data());
    EXPECT_TRUE(stc.Evaluate(d.data(), v.data(), abar.data(), in.data(), f.data(), &w));
    const Eigen::VectorXd ev =
        Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(stc.global_solver()->DenseMatrix(), Eigen::EigenvaluesOnly)
            .eigenvalues();
    EXPECT_GT(ev.minCoeff(), 0.0);
    return ev.maxCoeff() / ev.minCoeff();
  };
  const double k_constraint = condition(StcOptions{});
  std::printf("Newton matrix condition number: constraint %.3e", k_constraint);
  std::vector<double> factors = {10.0, 100.0, 1000.0, 1e4, 1e5}, kappa;
  for (double fct : factors) {
    StcOptions opt;
    opt.connection = StcConnection::kStiffElement;
    opt.connection_stiffness_factor = fct;
    kappa.push_back(condition(opt));
    std::printf("; factor %.0f: %.3e", fct, kappa.back());
  }
  std::printf("\n");
  const double slope = std::log(kappa[4] / kappa[3]) / std::log(factors[4] / factors[3]);
  std::printf("slope of log(condition) vs log(k_c) between factors 1e4 and 1e5: %.3f\n", slope);
  // Proportional to k_c at large k_c (slope 1; the band allows the other stiffnesses' share). Below
  // a factor ~1e2 the hull's mass term 2.6e10 N/m dominates the top of the spectrum and the springs
  // cost nothing; at the default 1e3 the condition number is already a few times the constraint's.
  constexpr double kSlopeTolerance = 0.1;
  EXPECT_NEAR(slope, 1.0, kSlopeTolerance);
  EXPECT_LT(kappa[0], 1.1 * k_constraint);
  EXPECT_GT(kappa[2], 2.0 * k_constraint);
}

// The global CHOLMOD and the condensed solvers must still solve the same Newton system with
// connection elements: one matrix at a perturbed state, then whole time series.
TEST(StrongCouplingConnection, GlobalAndCondensedSolversAgreeWithConnectionElements) {
  SerialRunner serial;
  const Scenario sc = WaveCase(CouplingKind::kStcCondensed, 0.05);
  FloatingSystem solved(sc, &serial);
  ASSERT_TRUE(solved.SolveStatics().converged);
  StcOptions oc, og;
  oc.connection = og.connection = StcConnection::kStiffElement;
  og.solver = StcSolver::kGlobal;
  MooredHullParts pc = BuildMooredHullParts(sc, solved), pg = BuildMooredHullParts(sc, solved);
  StrongCoupling a(pc.line_ptrs(), pc.fairleads_body, pc.hull, pc.schedule, oc, &serial);
  StrongCoupling b(pg.line_ptrs(), pg.fairleads_body, pg.hull, pg.schedule, og, &serial);
  ASSERT_EQ(a.num_dofs(), b.num_dofs());
  Eigen::VectorXd d = a.InitialDisplacements(pc.hull0), v = a.InitialVelocities(pc.hull0);
  ASSERT_EQ((d - b.InitialDisplacements(pg.hull0)).cwiseAbs().maxCoeff(), 0.0);
  const int n = a.num_dofs();
  for (int k = 0; k < n; ++k) d(k) += 0.01 * std::sin(0.7 * k);  // off equilibrium, every DOF
  Eigen::VectorXd abar = Eigen::VectorXd::Zero(n), in(n), f(n);
  TangentWeights w;
  const double dt = 0.05, beta = 0.3025, gamma = 0.6, af = 0.1;  // HHT α = −0.1
  w.mass = 1.0 / (beta * dt * dt);
  w.inertia_x = 1.0;
  w.force_x = 1.0 - af;
  w.force_v = (1.0 - af) * gamma / (beta * dt);
  a.PrepareStep(dt, d.data(), v.data());
  b.PrepareStep(dt, d.data(), v.data());
  ASSERT_TRUE(a.Evaluate(d.data(), v.data(), abar.data(), in.data(), f.data(), &w));
  Eigen::VectorXd ra = -(in + f);
  ASSERT_TRUE(b.Evaluate(d.data(), v.data(), abar.data(), in.data(), f.data(), &w));
  Eigen::VectorXd rb = -(in + f);
  ASSERT_EQ((ra - rb).cwiseAbs().maxCoeff(), 0.0) << "same residual from both systems";
  a.Solve(ra.data());
  b.Solve(rb.data());
  // Two direct factorisations of one SPD matrix differ by round-off times its condition number; the
  // connection springs (1e3 × EA/L0 = 2.4e10 N/m against ~1e6 N/m of line inertia) raise it, so
  // the constraint's 1e-9 (coupling_test) is relaxed to 1e-8.
  constexpr double kSameSolution = 1e-8;
  const double diff = (ra - rb).cwiseAbs().maxCoeff(), size = ra.cwiseAbs().maxCoeff();
  std::printf("connection elements, global vs condensed increment: max diff %.3e, max increment %.3e, CHOLMOD "
              "rcond %.2e (reduced 6x6 rcond %.2e)\n",
              diff, size, b.global_rcond(), a.reduced_rcond());
  EXPECT_LE(diff, kSameSolution * size);
  EXPECT_GT(size, 1e-6);

  const StcSeries sc_c = RunStc(oc, 20.0, NewtonSettings{}), sc_g = RunStc(og, 20.0, NewtonSettings{});
  ASSERT_EQ(sc_c.surge.size(), sc_g.surge.size());
  // Newton stops at its tolerance (1e-6 m) from slightly different round-off, so the series agree
  // to well below that tolerance, not to the last bit.
  constexpr double kSeriesAgreement_m = 1e-7;
  EXPECT_LE(MaxAbsDifference(sc_c.surge, sc_g.surge), kSeriesAgreement_m);
  EXPECT_LE(MaxAbsDifference(sc_c.pitch, sc_g.pitch), kSeriesAgreement_m / 40.0);  // over a 40 m lever
  std::printf("connection elements, global vs condensed 20 s series: surge %.3e m, pitch %.3e rad, Newton "
              "iterations %ld vs %ld\n",
              MaxAbsDifference(sc_c.surge, sc_g.surge), MaxAbsDifference(sc_c.pitch, sc_g.pitch), sc_c.iterations,
              sc_g.iterations);
  // The condensed solver's nonsymmetric (block LU) tangent: another Newton path to the same
  // converged steps, so the series agree to the Newton tolerance (1e-6 m), not to round-off.
  StcOptions lu = oc;
  lu.symmetric = false;
  const StcSeries sc_lu = RunStc(lu, 20.0, NewtonSettings{});
  ASSERT_EQ(sc_lu.surge.size(), sc_c.surge.size());
  constexpr double kNewtonTolerance_m = 1e-6;
  std::printf("connection elements, nonsymmetric vs symmetric condensed tangent: surge %.3e m, Newton iterations "
              "%ld vs %ld\n",
              MaxAbsDifference(sc_lu.surge, sc_c.surge), sc_lu.iterations, sc_c.iterations);
  EXPECT_LE(MaxAbsDifference(sc_lu.surge, sc_c.surge), kNewtonTolerance_m);
}

}  // namespace
}  // namespace fps::engine

// ---- StC hull load Jacobian once per step ----------------------------------------------------------

namespace fps::engine {
namespace {

// Reusing the hull block's central-difference load Jacobian within a step changes only the Newton
// matrix, not the residual: both settings converge to the same solution within the Newton
// tolerance (default 1e-6 m increments: a converged state is within ~1e-6 m of the exact root), and
// the per-step setting computes one Jacobian per step instead of one per iteration.
TEST(StrongCouplingHullJacobian, OncePerStepGivesThePerIterationSolutionWithFewerHullEvaluations) {
  SerialRunner serial;
  Scenario per_step = WaveCase(CouplingKind::kStcCondensed, 0.05);
  per_step.analysis.newton.reuse_contraction = 0.0;  // a tangent at every iteration: one Jacobian each
  Scenario per_iter = per_step;
  per_step.analysis.coupling.hull_jacobian_per_step = true;
  per_step.analysis.coupling.hull_jacobian_interval_steps = 1;
  per_iter.analysis.coupling.hull_jacobian_per_step = false;
  FloatingSystem a(per_step, &serial), b(per_iter, &serial);
  ASSERT_TRUE(a.SolveStatics().converged);
  ASSERT_TRUE(b.SolveStatics().converged);
  a.StartDynamics();
  b.StartDynamics();
  constexpr int kSteps = 200;  // 10 s, through the wave's ramp
  double worst = 0.0;
  long iters_a = 0, iters_b = 0;
  for (int n = 0; n < kSteps; ++n) {
    const CoupledStepReport ra = a.Step(0.05), rb = b.Step(0.05);
    ASSERT_TRUE(ra.ok && rb.ok) << "step " << n;
    iters_a += ra.newton_iterations;
    iters_b += rb.newton_iterations;
    worst = std::max(worst, (a.hull_state().position - b.hull_state().position).cwiseAbs().maxCoeff());
  }
  // 10× the increment tolerance: each run's state sits within ~1e-6 m of the root at every step.
  constexpr double kSameRoot_m = 1e-5;
  EXPECT_LE(worst, kSameRoot_m);
  const StcTimings& ta = a.strong()->timings();
  const StcTimings& tb = b.strong()->timings();
  EXPECT_EQ(ta.hull_jacobians, kSteps);      // one per step (no step was cut)
  EXPECT_EQ(tb.hull_jacobians, iters_b);     // one per Newton iteration
  EXPECT_LT(ta.hull_jacobians, tb.hull_jacobians);
  std::printf("hull Jacobian per step vs per iteration: max CG difference %.3e m; Newton iterations %ld vs %ld; "
              "Jacobians %ld vs %ld\n",
              worst, iters_a, iters_b, ta.hull_jacobians, tb.hull_jacobians);
}

// Reusing it over several steps (modified Newton on the hull block across steps) again changes only
// the Newton matrix: the same root within the Newton tolerance, one Jacobian per interval.
TEST(StrongCouplingHullJacobian, ReuseOverTenStepsGivesTheSameSolution) {
  SerialRunner serial;
  Scenario every = WaveCase(CouplingKind::kStcCondensed, 0.05);
  Scenario tenth = every;
  every.analysis.coupling.hull_jacobian_interval_steps = 1;
  tenth.analysis.coupling.hull_jacobian_interval_steps = 10;
  FloatingSystem a(every, &serial), b(tenth, &serial);
  ASSERT_TRUE(a.SolveStatics().converged);
  ASSERT_TRUE(b.SolveStatics().converged);
  a.StartDynamics();
  b.StartDynamics();
  constexpr int kSteps = 200;
  double worst = 0.0;
  long iters_a = 0, iters_b = 0;
  for (int n = 0; n < kSteps; ++n) {
    const CoupledStepReport ra = a.Step(0.05), rb = b.Step(0.05);
    ASSERT_TRUE(ra.ok && rb.ok) << "step " << n;
    iters_a += ra.newton_iterations;
    iters_b += rb.newton_iterations;
    worst = std::max(worst, (a.hull_state().position - b.hull_state().position).cwiseAbs().maxCoeff());
  }
  constexpr double kSameRoot_m = 1e-5;  // as above
  EXPECT_LE(worst, kSameRoot_m);
  EXPECT_EQ(a.strong()->timings().hull_jacobians, kSteps);
  EXPECT_EQ(b.strong()->timings().hull_jacobians, kSteps / 10);
  std::printf("hull Jacobian every step vs every 10 steps: max CG difference %.3e m; Newton iterations %ld vs %ld\n",
              worst, iters_a, iters_b);
}

// Reusing the last factorisation in an iteration whose residual contracted tenfold
// (analysis.newton.reuse_contraction) changes the Newton path, not the converged state: the same
// root within the Newton tolerance, in weak and strong coupling.
TEST(NewtonTangentReuse, ContractingIterationsKeepTheFactorisationAndFindTheSameRoot) {
  for (CouplingKind kind : {CouplingKind::kWkc, CouplingKind::kStcCondensed}) {
    SerialRunner serial;
    Scenario full = WaveCase(kind, 0.05);
    Scenario reuse = full;
    full.analysis.newton.reuse_contraction = 0.0;
    reuse.analysis.newton.reuse_contraction = 0.1;
    FloatingSystem a(full, &serial), b(reuse, &serial);
    ASSERT_TRUE(a.SolveStatics().converged);
    ASSERT_TRUE(b.SolveStatics().converged);
    a.StartDynamics();
    b.StartDynamics();
    double worst = 0.0;
    for (int n = 0; n < 200; ++n) {
      const CoupledStepReport ra = a.Step(0.05), rb = b.Step(0.05);
      ASSERT_TRUE(ra.ok && rb.ok) << "step " << n;
      worst = std::max(worst, (a.hull_state().position - b.hull_state().position).cwiseAbs().maxCoeff());
    }
    constexpr double kSameRoot_m = 1e-5;  // 10x the increment tolerance, as above
    EXPECT_LE(worst, kSameRoot_m) << static_cast<int>(kind);
    std::printf("tangent reuse (coupling %d): max CG difference %.3e m\n", static_cast<int>(kind), worst);
  }
}

// The contraction-estimate convergence test (analysis.newton.convergence_test) and strong coupling's
// hull rows in force and length units (StrongCoupling::Norms) stop Newton earlier, not elsewhere:
// 200 steps of the moored semisubmersible in waves, in weak and condensed strong coupling, stay within
// the Newton tolerance's reach of the same run converged tightly (TightNewton), as the default test
// does, and in fewer iterations.
TEST(NewtonConvergenceTest, ContractionEstimateFindsTheTightRootInFewerIterations) {
  for (CouplingKind kind : {CouplingKind::kWkc, CouplingKind::kStcCondensed}) {
    SerialRunner serial;
    Scenario tight = WaveCase(kind, 0.05);
    tight.analysis.newton.displacement_tolerance_m = 1e-10;
    tight.analysis.newton.residual_tolerance = 1e-9;
    Scenario plain = WaveCase(kind, 0.05);
    Scenario estimate = plain;
    estimate.analysis.newton.convergence_test = NewtonConvergenceTest::kContractionEstimate;
    FloatingSystem t(tight, &serial), a(plain, &serial), b(estimate, &serial);
    for (FloatingSystem* f : {&t, &a, &b}) {
      ASSERT_TRUE(f->SolveStatics().converged);
      f->StartDynamics();
    }
    double worst[2] = {0.0, 0.0}, worst_rad[2] = {0.0, 0.0};
    long iterations[2] = {0, 0};
    for (int n = 0; n < 200; ++n) {
      ASSERT_TRUE(t.Step(0.05).ok) << "step " << n;
      int k = 0;
      for (FloatingSystem* f : {&a, &b}) {
        const CoupledStepReport r = f->Step(0.05);
        ASSERT_TRUE(r.ok) << "step " << n;
        iterations[k] += r.newton_iterations;
        worst[k] = std::max(worst[k], (f->hull_state().position - t.hull_state().position).cwiseAbs().maxCoeff());
        worst_rad[k] = std::max(worst_rad[k], (f->hull_state().euler - t.hull_state().euler).cwiseAbs().maxCoeff());
        ++k;
      }
    }
    std::printf("coupling %d vs tight: increment test %.3e m %.3e rad (%ld iterations), contraction "
                "estimate %.3e m %.3e rad (%ld iterations)\n", static_cast<int>(kind), worst[0], worst_rad[0],
                iterations[0], worst[1], worst_rad[1], iterations[1]);
    constexpr double kSameRoot_m = 1e-5;  // 10x the increment tolerance, as above
    // The same at a fairlead 30 m from the CG (this hull's columns are 20-40 m out).
    constexpr double kSameRoot_rad = kSameRoot_m / 30.0;
    for (int k = 0; k < 2; ++k) {
      EXPECT_LE(worst[k], kSameRoot_m) << static_cast<int>(kind) << " test " << k;
      EXPECT_LE(worst_rad[k], kSameRoot_rad) << static_cast<int>(kind) << " test " << k;
    }
    // Never later than the increment test (by construction); in weak coupling, where the line steps'
    // increment test binds, clearly fewer (StC's Newton is held by its residual test instead).
    EXPECT_LE(iterations[1], iterations[0]) << static_cast<int>(kind);
    if (kind == CouplingKind::kWkc) {
      EXPECT_LT(iterations[1], 0.8 * iterations[0]);
    }
  }
}

// The extrapolating Newton predictor (analysis.newton.predictor) changes where Newton starts, not
// where it ends: the same 200 steps as above with the contraction-estimate test, in weak and condensed
// strong coupling, stay within the Newton tolerance's reach of the tightly converged run with both
// predictors. (The iteration counts are printed, not asserted: at this coarse 0.05 s step the linear
// extrapolation saved iterations in StC-condensed, 405 against 424, and cost some in WkC, 911
// against 900.)
TEST(NewtonPredictor, ExtrapolatedStartFindsTheTightRoot) {
  for (CouplingKind kind : {CouplingKind::kWkc, CouplingKind::kStcCondensed}) {
    SerialRunner serial;
    Scenario tight = WaveCase(kind, 0.05);
    tight.analysis.newton.displacement_tolerance_m = 1e-10;
    tight.analysis.newton.residual_tolerance = 1e-9;
    Scenario constant = WaveCase(kind, 0.05);
    constant.analysis.newton.convergence_test = NewtonConvergenceTest::kContractionEstimate;
    Scenario linear = constant;
    linear.analysis.newton.predictor = NewtonPredictor::kLinearAcceleration;
    FloatingSystem t(tight, &serial), a(constant, &serial), b(linear, &serial);
    for (FloatingSystem* f : {&t, &a, &b}) {
      ASSERT_TRUE(f->SolveStatics().converged);
      f->StartDynamics();
    }
    double worst[2] = {0.0, 0.0};
    long iterations[2] = {0, 0};
    for (int n = 0; n < 200; ++n) {
      ASSERT_TRUE(t.Step(0.05).ok) << "step " << n;
      int k = 0;
      for (FloatingSystem* f : {&a, &b}) {
        const CoupledStepReport r = f->Step(0.05);
        ASSERT_TRUE(r.ok) << "step " << n;
        iterations[k] += r.newton_iterations;
        worst[k] = std::max(worst[k], (f->hull_state().position - t.hull_state().position).cwiseAbs().maxCoeff());
        ++k;
      }
    }
    std::printf("coupling %d vs tight: constant acceleration %.3e m (%ld iterations), linear "
                "acceleration %.3e m (%ld iterations)\n", static_cast<int>(kind), worst[0], iterations[0],
                worst[1], iterations[1]);
    constexpr double kSameRoot_m = 1e-5;  // 10x the increment tolerance, as above
    for (int k = 0; k < 2; ++k) EXPECT_LE(worst[k], kSameRoot_m) << static_cast<int>(kind) << " predictor " << k;
  }
}


// analysis.newton.lines reaches every line's own Newton iteration in weak coupling (the same bits as
// setting the keys in analysis.newton itself, which WkC's lines read too), and nothing in strong
// coupling, whose lines have no Newton iteration of their own (the same bits as without it).
TEST(LineNewton, WeakCouplingLinesUseItAndStrongCouplingIgnoresIt) {
  auto run = [](const Scenario& sc, int steps, std::vector<Vec3>* hull, long* iterations) {
    SerialRunner serial;
    FloatingSystem f(sc, &serial);
    ASSERT_TRUE(f.SolveStatics().converged);
    f.StartDynamics();
    for (int n = 0; n < steps; ++n) {
      const CoupledStepReport r = f.Step(0.05);
      ASSERT_TRUE(r.ok) << "step " << n;
      *iterations += r.newton_iterations;
      hull->push_back(f.hull_state().position);
    }
  };
  auto same_bits = [](const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
    if (a.size() != b.size()) return false;
    for (std::size_t i = 0; i < a.size(); ++i)
      for (int c = 0; c < 3; ++c)
        if (std::bit_cast<std::uint64_t>(a[i](c)) != std::bit_cast<std::uint64_t>(b[i](c))) return false;
    return true;
  };
  constexpr int kSteps = 60;
  for (CouplingKind kind : {CouplingKind::kWkc, CouplingKind::kStcCondensed}) {
    SCOPED_TRACE(static_cast<int>(kind));
    Scenario base = WaveCase(kind, 0.05);
    base.analysis.newton.convergence_test = NewtonConvergenceTest::kContractionEstimate;
    Scenario top = base, lines = base;
    top.analysis.newton.keep_tangent = true;
    top.analysis.newton.predictor = NewtonPredictor::kQuadraticAcceleration;
    lines.analysis.line_newton.keep_tangent = true;
    lines.analysis.line_newton.predictor = NewtonPredictor::kQuadraticAcceleration;
    std::vector<Vec3> h_base, h_top, h_lines;
    long it_base = 0, it_top = 0, it_lines = 0;
    run(base, kSteps, &h_base, &it_base);
    run(top, kSteps, &h_top, &it_top);
    run(lines, kSteps, &h_lines, &it_lines);
    // The settings must change the run (where Newton starts), else this test proves nothing.
    EXPECT_FALSE(same_bits(h_top, h_base)) << "the two keys changed nothing";
    if (kind == CouplingKind::kWkc) {
      EXPECT_TRUE(same_bits(h_lines, h_top)) << "WkC lines did not take analysis.newton.lines";
      EXPECT_EQ(it_lines, it_top);
    } else {
      EXPECT_TRUE(same_bits(h_lines, h_base)) << "StC changed with analysis.newton.lines";
      EXPECT_EQ(it_lines, it_base);
    }
  }
}

}  // namespace
}  // namespace fps::engine
