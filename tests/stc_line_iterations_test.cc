// Strong coupling's nested line iterations (StcOptions::line_iterations,
// engine/coupling/strong_coupling.h; NewmarkSystem::Refine, engine/integrators/newmark_family.h): a
// line whose own residual still fails after a whole-system correction gets its own Newton
// corrections (top held at the hull's iterate) before the system's convergence test. The converged
// iterate meets the same whole-system residual and displacement tests, so the run converges to the
// same solution as without nesting, within the Newton tolerance, in fewer whole-system iterations;
// it is deterministic over thread counts and allocates nothing in the time loop.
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

// The touchdown case of tests/stc_seabed_refresh_test.cc: the four-chain semisub (grounded chains, 25 m
// elements) in a regular swell H = 4 m, T = 14 s ramped in over 5 s, condensed StC at 0.05 s, whose
// chains' touchdown points travel over their nodes; with the case study's Newton settings for the
// coupled system (contraction-estimate test, residual test at 1e-4, kept tangent, linear predictor:
// scenarios/case_study/semisub_63.yaml), under which a step's first correction often leaves only some
// lines' residual rows above the tolerance.
constexpr double kDt_s = 0.05;
Scenario NestCase(int line_iterations, bool node_blocks = true) {
  Scenario sc = test::MooredSemisubScenario(CouplingKind::kStcCondensed, kDt_s, 25.0, 4.0, 14.0, 5.0);
  sc.analysis.coupling.line_iterations = line_iterations;
  sc.analysis.coupling.seabed_refresh_nodes = node_blocks;  // StcOptions::seabed_refresh_nodes
  NewtonSpec& n = sc.analysis.newton;
  n.convergence_test = NewtonConvergenceTest::kContractionEstimate;
  n.residual_tolerance = 1e-4;  // (the case study's, see above)
  n.keep_tangent = true;
  n.predictor = NewtonPredictor::kLinearAcceleration;
  return sc;
}

struct Series {
  std::vector<double> state;  // per step: CG position and Euler angles, then every top tension
  long iterations = 0;        // whole-system Newton corrections
  long nested_lines = 0, nested_corrections = 0;
  long evaluations = 0;       // whole-system evaluations (every line and the hull)
  // Per step, |Σ_i F_i − F_lines| / Σ_i |F_i|: the lines' own top forces F_i against the sum of the
  // reactions the hull's rows were last formed with (StrongCoupling::line_force, kept up to date by
  // the nesting along with the hull's rows).
  double reaction_mismatch = 0.0;
  double max_axial_stiffness_N_m = 0.0;  // max EA/L0 over the lines' elements
  double max_reference_force_N = 0.0;    // max over the steps of the residual test's reference force
  int max_line_nodes = 0;                // unknown nodes of the longest line
};

Series March(const Scenario& sc, ParallelRunner* runner, int steps) {
  FloatingSystem sys(sc, runner);
  EXPECT_TRUE(sys.SolveStatics().converged);
  sys.StartDynamics();
  Series r;
  for (int n = 0; n < steps; ++n) {
    const CoupledStepReport rep = sys.Step(kDt_s);
    EXPECT_TRUE(rep.ok) << "step " << n;
    if (!rep.ok) break;
    r.iterations += rep.newton_iterations;
    r.max_reference_force_N = std::max(r.max_reference_force_N, sys.strong()->ReferenceForce());
    test::AppendPoseAndTopTensions(sys, &r.state);
    Vec3 sum = Vec3::Zero();
    double scale = 0.0;
    for (int i = 0; i < sys.num_lines(); ++i) sum += sys.line(i).top_force(), scale += sys.line(i).top_force().norm();
    r.reaction_mismatch = std::max(r.reaction_mismatch, (sum - sys.strong()->line_force()).cwiseAbs().maxCoeff() / scale);
  }
  const StcTimings& t = sys.strong()->timings();
  r.nested_lines = t.nested_lines;
  r.nested_corrections = t.nested_corrections;
  r.evaluations = t.evaluations;
  for (int i = 0; i < sys.num_lines(); ++i) {
    r.max_line_nodes = std::max(r.max_line_nodes, sys.line(i).num_dofs() / 3);
    for (const ElementProps& e : sys.line(i).model().elements)
      r.max_axial_stiffness_N_m = std::max(r.max_axial_stiffness_N_m, e.EA / e.L0);
  }
  return r;
}

constexpr int kSteps = 300;  // 15 s: the ramp and 10 s of waves

// Same root, fewer whole-system iterations. Each run's state is within the Newton tolerance (1e-6 m
// on the estimated error) of the step's root, so the CG and the Euler angles [rad] of the two runs
// agree to 10× that (the bound of the other Newton-matrix options, tests/coupling_options_test.cc and
// tests/stc_seabed_refresh_test.cc). The top tensions: see the two tests below.
void ExpectSameSolutionInFewerSystemIterations(bool node_blocks) {
  SerialRunner serial;
  const Series off = March(NestCase(0, node_blocks), &serial, kSteps);
  const Series on = March(NestCase(2, node_blocks), &serial, kSteps);
  ASSERT_EQ(off.state.size(), on.state.size());
  const auto [pos, ten, ten_max] = test::MaxPoseTensionDifference(off.state, on.state, kSteps);
  constexpr double kSameRoot_m = 1e-5;  // 10× the displacement tolerance (see above)
  const double displacement_N = off.max_axial_stiffness_N_m * kSameRoot_m;
  const double residual_N =  // one node's residual the residual test admits
      NestCase(0).analysis.newton.residual_tolerance * std::max(off.max_reference_force_N, on.max_reference_force_N);
  const double same_tension_N = node_blocks ? displacement_N + 2.0 * off.max_line_nodes * residual_N : displacement_N;
  std::printf("seabed_refresh %s, line iterations off vs on, %d steps: system iterations %ld vs %ld, system "
              "evaluations %ld vs %ld; %ld line refinements (%ld line corrections); max CG/angle difference "
              "%.3e, max top-tension difference %.3e N (bound %.3e N) of %.3e N\n",
              node_blocks ? "nodes" : "line", kSteps, off.iterations, on.iterations, off.evaluations, on.evaluations,
              on.nested_lines, on.nested_corrections, pos, ten, same_tension_N, ten_max);
  // The same four forces summed in another grouping: round-off only (a few ulps of the sum); a
  // nested line whose reaction change the hull's rows missed would leave that change here.
  constexpr double kSameReactions = 1e-13;
  std::printf("reaction mismatch (relative): off %.3e, on %.3e\n", off.reaction_mismatch, on.reaction_mismatch);
  EXPECT_LE(on.reaction_mismatch, kSameReactions);
  EXPECT_LE(off.reaction_mismatch, kSameReactions);
  EXPECT_LE(pos, kSameRoot_m);
  EXPECT_LE(ten, same_tension_N);
  EXPECT_EQ(off.nested_lines, 0);
  EXPECT_GT(on.nested_lines, 0) << "the case must exercise the nesting";
  EXPECT_LT(on.iterations, off.iterations);
  EXPECT_LT(on.evaluations, off.evaluations);
}

// With whole line tangents (seabed_refresh: line): the top tensions agree to the force that 10× the
// displacement tolerance stretches the stiffest element by (max EA/L0 × 1e-5 m).
TEST(StcLineIterations, SameSolutionInFewerSystemIterations) { ExpectSameSolutionInFewerSystemIterations(false); }

// With node blocks (the default): the old element tangents end their iterations just below the
// residual tolerance (tests/stc_root_distance_test.cc: the distance from a tight run shrinks with the
// residual tolerance, docs/performance.md §44), so the bound adds, for each of the two runs, the
// line's nodal residuals the residual test leaves, each up to residual_tolerance × the reference
// force, which the top's reaction balances (n nodes × that: 31 × 3.25 N here).
TEST(StcLineIterations, SameSolutionInFewerSystemIterationsWithNodeBlocks) {
  ExpectSameSolutionInFewerSystemIterations(true);
}

// Each line's nesting depends on its own rows, the hull's update is summed in line order: the same
// bits on the graph runner with 1 and 2 threads as serially.
TEST(StcLineIterations, SameBitsForAnyThreadCount) {
  SerialRunner serial;
  const Scenario sc = NestCase(2);
  constexpr int kShort = 120;
  const Series ref = March(sc, &serial, kShort);
  ASSERT_GT(ref.nested_lines, 0);
  for (int threads : {1, 2}) {
    tasks::GraphRunner graph(static_cast<int>(sc.lines.size()), threads);
    const Series r = March(sc, &graph, kShort);
    ASSERT_EQ(r.state.size(), ref.state.size());
    EXPECT_EQ(test::DifferingDoubles(r.state, ref.state), 0) << threads << " threads";
    EXPECT_EQ(r.iterations, ref.iterations) << threads << " threads";
    EXPECT_EQ(r.nested_corrections, ref.nested_corrections) << threads << " threads";
  }
}

// No heap allocation in time steps that nest (the work arrays are sized at construction).
TEST(StcLineIterations, NestingStepsDoNotAllocate) {
  SerialRunner serial;
  FloatingSystem sys(NestCase(2), &serial);
  ASSERT_TRUE(sys.SolveStatics().converged);
  sys.StartDynamics();
  for (int n = 0; n < 120; ++n) ASSERT_TRUE(sys.Step(kDt_s).ok);  // into the waves (and lazy sizing)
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
