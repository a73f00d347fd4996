// How far StC-condensed's runs end from the root of each step, with either seabed refresh form
// (StcOptions::seabed_refresh_nodes: node blocks into an old line tangent, or a whole new line tangent)
// and the nested line iterations, under the case study's Newton settings (contraction-estimate test,
// kept tangent, linear predictor: scenarios/case_study/semisub_63.yaml). The reference is an
// independent, tightly converged run: full Newton (a new tangent every iteration), the increment test
// at 1e-10 m, the residual test at 1e-9, no nesting, whole line tangents.
//
// What sets the distance (docs/performance.md §44): the residual test. Each run's iterate ends with
// every nodal residual below residual_tolerance × the reference force (3.25 N here); an old element
// tangent converges linearly, so node blocks end just below that, where a fresh tangent's quadratic
// step ends far below it, and a line's top tension balances the sum of its 31 nodes' residuals. So
// the distance must shrink with the residual tolerance: both forms converge to the tight run's root.
#include <algorithm>
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>

#include "engine/coupling/floating_system.h"
#include "engine/coupling/strong_coupling.h"
#include "tests/support/moored_hull_case.h"
#include "tests/support/compare.h"

namespace fps::engine {
namespace {

// The touchdown case of tests/stc_seabed_refresh_test.cc: the four-chain semisub (grounded chains,
// 25 m elements, top tensions up to 414 kN) in a regular swell H = 4 m, T = 14 s ramped in over 5 s,
// condensed StC at 0.05 s, whose touchdown points travel over the chains' nodes.
constexpr double kDt_s = 0.05;
constexpr int kSteps = 300;  // 15 s: the ramp and 10 s of waves

Scenario Tight() {
  Scenario sc = test::MooredSemisubScenario(CouplingKind::kStcCondensed, kDt_s, 25.0, 4.0, 14.0, 5.0);
  sc.analysis.coupling.line_iterations = 0;
  sc.analysis.coupling.seabed_refresh_nodes = false;
  NewtonSpec& n = sc.analysis.newton;
  n.convergence_test = NewtonConvergenceTest::kIncrement;
  n.displacement_tolerance_m = 1e-10;
  n.residual_tolerance = 1e-9;
  n.reuse_contraction = 0.0;  // full Newton
  n.keep_tangent = false;
  return sc;
}

Scenario CaseStudySettings(bool nodes, double residual_tolerance) {
  Scenario sc = test::MooredSemisubScenario(CouplingKind::kStcCondensed, kDt_s, 25.0, 4.0, 14.0, 5.0);
  sc.analysis.coupling.line_iterations = 2;
  sc.analysis.coupling.seabed_refresh_nodes = nodes;
  NewtonSpec& n = sc.analysis.newton;
  n.convergence_test = NewtonConvergenceTest::kContractionEstimate;
  n.residual_tolerance = residual_tolerance;
  n.keep_tangent = true;
  n.predictor = NewtonPredictor::kLinearAcceleration;
  return sc;
}

struct Series {
  std::vector<double> state;  // per step: CG position and Euler angles, then every top tension
  long iterations = 0;
};

Series March(const Scenario& sc) {
  SerialRunner serial;
  FloatingSystem sys(sc, &serial);
  EXPECT_TRUE(sys.SolveStatics().converged);
  sys.StartDynamics();
  Series r;
  for (int n = 0; n < kSteps; ++n) {
    const CoupledStepReport rep = sys.Step(kDt_s);
    EXPECT_TRUE(rep.ok) << "step " << n;
    if (!rep.ok) break;
    r.iterations += rep.newton_iterations;
    test::AppendPoseAndTopTensions(sys, &r.state);
  }
  return r;
}

// Both forms at the case study's residual tolerance (1e-4) and 100× tighter: the CG and Euler angles
// [rad] within 10× the displacement tolerance of the tight run (the bound of the other Newton-matrix
// options, tests/coupling_options_test.cc), and the distance, of the pose and of the top tensions,
// at least kShrink times smaller at 1e-6 than at 1e-4. A distance proportional to the residual
// tolerance shrinks 100×; measured 75-115× (pose) and 210-435× (tensions). A run converging to
// another root, or one whose distance the residual test did not set, would not shrink.
TEST(StcRootDistance, BothSeabedRefreshFormsConvergeToTheTightRoot) {
  const Series ref = March(Tight());
  constexpr double kPose = 1e-5;    // 10× the displacement tolerance, 1e-6 m
  constexpr double kShrink = 20.0;  // a distance at least first order in the tolerance, with margin
  for (bool nodes : {false, true}) {
    const Series loose = March(CaseStudySettings(nodes, 1e-4));
    const Series tight = March(CaseStudySettings(nodes, 1e-6));
    ASSERT_EQ(loose.state.size(), ref.state.size());
    ASSERT_EQ(tight.state.size(), ref.state.size());
    const auto d4 = test::MaxPoseTensionDifference(ref.state, loose.state, kSteps);
    const auto d6 = test::MaxPoseTensionDifference(ref.state, tight.state, kSteps);
    std::printf("seabed_refresh %s: residual tolerance 1e-4: %ld iterations, CG/angles %.3e, top tensions "
                "%.3e N; 1e-6: %ld iterations, %.3e, %.3e N (tight run: %ld iterations; tensions up to "
                "%.3e N)\n",
                nodes ? "nodes" : "line", loose.iterations, d4.pose, d4.tension, tight.iterations, d6.pose,
                d6.tension, ref.iterations, d4.tension_max);
    EXPECT_LE(d4.pose, kPose) << (nodes ? "nodes" : "line");
    EXPECT_LE(d6.pose, kPose) << (nodes ? "nodes" : "line");
    EXPECT_LE(kShrink * d6.pose, d4.pose) << (nodes ? "nodes" : "line");
    EXPECT_LE(kShrink * d6.tension, d4.tension) << (nodes ? "nodes" : "line");
  }
}

}  // namespace
}  // namespace fps::engine
