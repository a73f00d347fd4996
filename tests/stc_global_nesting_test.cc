// Strong coupling's nested line iterations (StcOptions::line_iterations) with the GLOBAL solver
// (docs/performance.md §25): a line whose own rows fail after a whole-system correction, with the
// hull's rows passing, is corrected alone with its own block LDLᵀ (top held at the hull's iterate)
// while the CHOLMOD factor of the last tangent stays the next whole-system correction's. Checked as
// tests/stc_line_iterations_test.cc checks the condensed solver's: on against off (the same root
// within the Newton tolerance, fewer whole-system iterations), global against condensed with the
// nesting on (two solvers of one system), the same bits on 1 and 2 threads, no allocation; and the
// global solver's LDLᵀ factor against its LLᵀ on the same run.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>

#include "engine/coupling/floating_system.h"
#include "engine/coupling/strong_coupling.h"
#include "tasks/graph/graph_runner.h"
#include "tests/support/allocation_counter.h"
#include "tests/support/moored_hull_case.h"
#include "tests/support/compare.h"

namespace fps::engine {
namespace {

// The touchdown case of tests/stc_line_iterations_test.cc (the four-chain semisub on grounded chains
// of 25 m elements in a 4 m, 14 s swell ramped over 5 s, 0.05 s steps) with the case study's coupled
// Newton settings (contraction-estimate test, residual test 1e-4, kept tangent, linear predictor),
// under which a step's first correction often leaves only some lines' rows above the tolerance.
constexpr double kDt_s = 0.05;
Scenario GlobalCase(CouplingKind kind, int line_iterations, FactorKind factor = FactorKind::kLlt) {
  Scenario sc = test::MooredSemisubScenario(kind, kDt_s, 25.0, 4.0, 14.0, 5.0);
  sc.analysis.coupling.line_iterations = line_iterations;
  sc.analysis.coupling.factorization = factor;
  NewtonSpec& n = sc.analysis.newton;
  n.convergence_test = NewtonConvergenceTest::kContractionEstimate;
  n.residual_tolerance = 1e-4;
  n.keep_tangent = true;
  n.predictor = NewtonPredictor::kLinearAcceleration;
  return sc;
}

struct GlobalRun {
  std::vector<double> state;  // per step: CG position, Euler angles, then every top tension
  long iterations = 0;        // whole-system Newton corrections
  long evaluations = 0, solves = 0;
  long nested_lines = 0, nested_corrections = 0, seabed_refreshes = 0;
  double reaction_mismatch = 0.0;  // max over steps of |Σ F_i − line_force| / Σ |F_i|
  double max_axial_stiffness_N_m = 0.0;
};

GlobalRun March(const Scenario& sc, ParallelRunner* runner, int steps) {
  FloatingSystem sys(sc, runner);
  EXPECT_TRUE(sys.SolveStatics().converged);
  sys.StartDynamics();
  GlobalRun r;
  for (int n = 0; n < steps; ++n) {
    const CoupledStepReport rep = sys.Step(kDt_s);
    EXPECT_TRUE(rep.ok) << "step " << n;
    if (!rep.ok) break;
    r.iterations += rep.newton_iterations;
    const RigidBodyState& s = sys.hull_state();
    for (int k = 0; k < 3; ++k) r.state.push_back(s.position[k]);
    for (int k = 0; k < 3; ++k) r.state.push_back(s.euler[k]);
    Vec3 sum = Vec3::Zero();
    double scale = 0.0;
    for (int i = 0; i < sys.num_lines(); ++i) {
      const Vec3& F = sys.line(i).top_force();
      r.state.push_back(F.norm());
      sum += F;
      scale += F.norm();
    }
    r.reaction_mismatch = std::max(r.reaction_mismatch, (sum - sys.strong()->line_force()).cwiseAbs().maxCoeff() / scale);
  }
  const StcTimings& t = sys.strong()->timings();
  r.evaluations = t.evaluations;
  r.solves = t.solves;
  r.nested_lines = t.nested_lines;
  r.nested_corrections = t.nested_corrections;
  r.seabed_refreshes = t.seabed_refreshes;
  for (int i = 0; i < sys.num_lines(); ++i)
    for (const ElementProps& e : sys.line(i).model().elements)
      r.max_axial_stiffness_N_m = std::max(r.max_axial_stiffness_N_m, e.EA / e.L0);
  return r;
}

// Max differences of the CG/angles and of the top tensions between two runs of the same steps.
struct Difference {
  double pose = 0.0, tension_N = 0.0;
};
Difference Compare(const GlobalRun& a, const GlobalRun& b, int steps) {
  EXPECT_EQ(a.state.size(), b.state.size());
  Difference d;
  if (a.state.size() != b.state.size() || a.state.empty()) return d;
  const int per_step = static_cast<int>(a.state.size()) / steps;
  for (std::size_t k = 0; k < a.state.size(); ++k) {
    const double x = std::abs(a.state[k] - b.state[k]);
    if (static_cast<int>(k) % per_step < 6)
      d.pose = std::max(d.pose, x);
    else
      d.tension_N = std::max(d.tension_N, x);
  }
  return d;
}

constexpr int kSteps = 300;  // 15 s: the ramp and 10 s of waves
// Each run's state is within the Newton tolerance (1e-6 m on the estimated error) of the step's
// root: two runs that solve the same equations with different Newton paths agree to 10× that on the
// CG and the Euler angles [rad], and on the top tensions to the force 10× that stretches the
// stiffest element (max EA/L0 × 1e-5 m): the bounds of tests/stc_line_iterations_test.cc and of the
// other Newton-matrix options (tests/coupling_options_test.cc, tests/stc_seabed_refresh_test.cc).
constexpr double kSameRoot_m = 1e-5;
// The hull's rows' line force against the lines' own top forces: the same forces summed in another
// grouping, round-off only (a few ulps of the sum); a nested line whose reaction change the hull's
// rows missed would leave that change here.
constexpr double kSameReactions = 1e-13;

TEST(StcGlobalNesting, SameSolutionInFewerSystemIterations) {
  SerialRunner serial;
  const GlobalRun off = March(GlobalCase(CouplingKind::kStcGlobal, 0), &serial, kSteps);
  const GlobalRun on = March(GlobalCase(CouplingKind::kStcGlobal, 2), &serial, kSteps);
  const Difference d = Compare(off, on, kSteps);
  const double same_tension_N = off.max_axial_stiffness_N_m * kSameRoot_m;
  std::printf("global, line iterations off vs on, %d steps: system iterations %ld vs %ld, global solves %ld vs %ld, "
              "system evaluations %ld vs %ld; %ld line refinements (%ld corrections); max CG/angle difference "
              "%.3e, max top-tension difference %.3e N (bound %.3e N); reaction mismatch %.3e / %.3e\n",
              kSteps, off.iterations, on.iterations, off.solves, on.solves, off.evaluations, on.evaluations,
              on.nested_lines, on.nested_corrections, d.pose, d.tension_N, same_tension_N, off.reaction_mismatch,
              on.reaction_mismatch);
  EXPECT_LE(d.pose, kSameRoot_m);
  EXPECT_LE(d.tension_N, same_tension_N);
  EXPECT_LE(on.reaction_mismatch, kSameReactions);
  EXPECT_LE(off.reaction_mismatch, kSameReactions);
  EXPECT_EQ(off.nested_lines, 0);
  EXPECT_GT(on.nested_lines, 0) << "the case must exercise the nesting";
  EXPECT_LT(on.iterations, off.iterations);
  EXPECT_LT(on.solves, off.solves);
  // The seabed refresh stays off inside the global nesting (it would change the global matrix).
  EXPECT_EQ(on.seabed_refreshes, 0);
}

// Two solvers of one system, both nesting (the condensed one with its seabed refresh, as by default):
// different Newton matrices and paths, the same roots.
TEST(StcGlobalNesting, GlobalAgreesWithCondensed) {
  SerialRunner serial;
  const GlobalRun global = March(GlobalCase(CouplingKind::kStcGlobal, 2), &serial, kSteps);
  const GlobalRun condensed = March(GlobalCase(CouplingKind::kStcCondensed, 2), &serial, kSteps);
  const Difference d = Compare(global, condensed, kSteps);
  const double same_tension_N = global.max_axial_stiffness_N_m * kSameRoot_m;
  std::printf("nesting on, global vs condensed: system iterations %ld vs %ld; max CG/angle difference %.3e, "
              "max top-tension difference %.3e N (bound %.3e N)\n",
              global.iterations, condensed.iterations, d.pose, d.tension_N, same_tension_N);
  EXPECT_GT(global.nested_lines, 0);
  EXPECT_GT(condensed.nested_lines, 0);
  EXPECT_LE(d.pose, kSameRoot_m);
  EXPECT_LE(d.tension_N, same_tension_N);
}

// CHOLMOD's LDLᵀ against its LLᵀ in the whole run: the corrections differ by round-off only, so the
// Newton paths and roots agree (at most a borderline convergence test decided the other way: the
// bound of two Newton paths above).
TEST(StcGlobalNesting, LdltFactorGivesTheLltSolution) {
  SerialRunner serial;
  constexpr int kShort = 160;
  const GlobalRun llt = March(GlobalCase(CouplingKind::kStcGlobal, 2, FactorKind::kLlt), &serial, kShort);
  const GlobalRun ldlt = March(GlobalCase(CouplingKind::kStcGlobal, 2, FactorKind::kLdlt), &serial, kShort);
  const Difference d = Compare(llt, ldlt, kShort);
  std::printf("global LLᵀ vs LDLᵀ, %d steps: system iterations %ld vs %ld; max CG/angle difference %.3e, "
              "max top-tension difference %.3e N\n",
              kShort, llt.iterations, ldlt.iterations, d.pose, d.tension_N);
  EXPECT_LE(d.pose, kSameRoot_m);
  EXPECT_LE(d.tension_N, llt.max_axial_stiffness_N_m * kSameRoot_m);
}

// Each line's nesting depends on its own rows and the hull's update is summed in line order; the
// global factorisation is one serial call: the same bits on the graph runner with 1 and 2 threads
// as serially.
TEST(StcGlobalNesting, SameBitsForAnyThreadCount) {
  SerialRunner serial;
  const Scenario sc = GlobalCase(CouplingKind::kStcGlobal, 2);
  constexpr int kShort = 120;
  const GlobalRun ref = March(sc, &serial, kShort);
  ASSERT_GT(ref.nested_lines, 0);
  for (int threads : {1, 2}) {
    tasks::GraphRunner graph(static_cast<int>(sc.lines.size()), threads);
    const GlobalRun r = March(sc, &graph, kShort);
    ASSERT_EQ(r.state.size(), ref.state.size());
    EXPECT_EQ(test::DifferingDoubles(r.state, ref.state), 0) << threads << " threads";
    EXPECT_EQ(r.iterations, ref.iterations) << threads << " threads";
    EXPECT_EQ(r.nested_corrections, ref.nested_corrections) << threads << " threads";
  }
}

// No heap allocation in global steps that nest (the lines' factorisations and the nesting's work
// arrays are sized at construction, CHOLMOD's at its first factorisation).
TEST(StcGlobalNesting, NestingStepsDoNotAllocate) {
  SerialRunner serial;
  FloatingSystem sys(GlobalCase(CouplingKind::kStcGlobal, 2), &serial);
  ASSERT_TRUE(sys.SolveStatics().converged);
  sys.StartDynamics();
  for (int n = 0; n < 120; ++n) ASSERT_TRUE(sys.Step(kDt_s).ok);
  const long before = sys.strong()->timings().nested_corrections;
  g_allocations = 0;
  g_counting = true;
  for (int n = 0; n < 60; ++n) sys.Step(kDt_s);
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 0);
  EXPECT_GT(sys.strong()->timings().nested_corrections, before) << "the steps measured must nest";
}

}  // namespace
}  // namespace fps::engine
