// Strong coupling's seabed refresh of a reused factorisation (StcOptions::seabed_tangent_refresh,
// engine/coupling/strong_coupling.h): a line whose seabed contact tangent went stale has its stale
// nodes' blocks renewed in its tangent and its factorisation redone from the first of them
// (seabed_refresh_nodes, the default) or gets a whole fresh tangent, in an iteration that would
// otherwise solve with an old factorisation; the global solver updates those blocks in its own
// factor. Only the Newton matrix changes, so the refreshed run converges to the same solution as the
// run without it, within the Newton tolerance, in fewer iterations; it is deterministic over thread
// counts and allocates nothing in the time loop.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>

#include "engine/coupling/floating_system.h"
#include "engine/coupling/strong_coupling.h"
#include "tasks/graph/graph_runner.h"
#include "tests/support/allocation_counter.h"
#include "tests/support/cholmod_allocation_counter.h"
#include "tests/support/moored_hull_case.h"
#include "tests/support/compare.h"

namespace fps::engine {
namespace {

// The four-chain semisub of tests/support/moored_hull_case.h (grounded chains, 25 m elements) in a
// regular swell H = 4 m, T = 14 s ramped in over 5 s, condensed StC at 0.05 s: the chains' touchdown
// points travel over their 25 m nodes, which land on and lift off the seabed every wave (top
// tensions up to 414 kN, never slack; at H = 6 m, T = 12 s the chains snap and two runs that differ
// at round-off level part ways physically, no use for comparing Newton matrices).
constexpr double kDt_s = 0.05;
// nodes: StcOptions::seabed_refresh_nodes (the condensed solver's node blocks, or whole line tangents).
Scenario TouchdownCase(double refresh, CouplingKind kind = CouplingKind::kStcCondensed, bool nodes = false,
                       double friction = 0.0) {
  Scenario sc = test::MooredSemisubScenario(kind, kDt_s, 25.0, 4.0, 14.0, 5.0);
  sc.analysis.coupling.seabed_tangent_refresh = refresh;
  sc.analysis.coupling.seabed_refresh_nodes = nodes;
  sc.environment.seabed.friction_coefficient = friction;
  return sc;
}

struct Series {
  std::vector<double> state;  // per step: CG position and Euler angles, then every top tension
  long iterations = 0;
  long refreshes = 0;
  long blocks = 0;     // node blocks changed (global: in its factor; condensed: in the lines' tangents)
  long tangents = 0;   // whole-system tangents (global: factorisations)
  int cuts = 0;
  double max_axial_stiffness_N_m = 0.0;  // max EA/L0 over the lines' elements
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
    r.cuts += rep.result.cuts;
    test::AppendPoseAndTopTensions(sys, &r.state);
  }
  r.refreshes = sys.strong()->timings().seabed_refreshes;
  r.blocks = sys.strong()->timings().seabed_blocks;
  r.tangents = sys.strong()->timings().tangents;
  EXPECT_EQ(sys.strong()->timings().seabed_block_fallbacks, 0);
  for (int i = 0; i < sys.num_lines(); ++i)
    for (const ElementProps& e : sys.line(i).model().elements)
      r.max_axial_stiffness_N_m = std::max(r.max_axial_stiffness_N_m, e.EA / e.L0);
  return r;
}

constexpr int kSteps = 300;  // 15 s: the ramp and 10 s of waves

// Same root, fewer iterations. The CG and the Euler angles [rad] of the two runs agree to 10× the
// increment tolerance (each run's state is within ~1e-6 m of the root at every step; the same bound
// as the other Newton-matrix options, tests/coupling_options_test.cc); the top tensions to the
// force that 10× that tolerance stretches the stiffest element by (max EA/L0 × 1e-5 m) —
// differences at the Newton tolerance's level, not the physics'.
// Either form of the condensed refresh (node blocks; whole line tangents, the default), and node
// blocks on a seabed with Coulomb friction (0.5: full 3×3 blocks, their symmetric parts).
TEST(StcSeabedRefresh, SameSolutionInFewerIterations) {
  SerialRunner serial;
  for (double friction : {0.0, 0.5}) {
    const Series off = March(TouchdownCase(0.0, CouplingKind::kStcCondensed, true, friction), &serial, kSteps);
    EXPECT_EQ(off.refreshes, 0);
    for (bool nodes : {true, false}) {
      if (friction > 0.0 && !nodes) continue;
      // The default, and looser thresholds (fewer refreshes, docs/performance.md §38): the same root.
      for (double refresh : {StcOptions{}.seabed_tangent_refresh, 0.3, 1.0}) {
        if (friction > 0.0 && refresh != StcOptions{}.seabed_tangent_refresh) continue;
        const Series on = March(TouchdownCase(refresh, CouplingKind::kStcCondensed, nodes, friction), &serial, kSteps);
        ASSERT_EQ(off.state.size(), on.state.size());
        const auto [pos, ten, ten_max] = test::MaxPoseTensionDifference(off.state, on.state, kSteps);
        std::printf("friction %.1f, seabed refresh off vs %.2f (%s), %d steps: Newton iterations %ld vs %ld (%ld line "
                    "refreshes, %ld node blocks), cuts %d vs %d; max CG/angle difference %.3e, max top-tension "
                    "difference %.3e N (bound %.3e N) of %.3e N\n",
                    friction, refresh, nodes ? "nodes" : "line", kSteps, off.iterations, on.iterations, on.refreshes,
                    on.blocks, off.cuts, on.cuts, pos, ten, off.max_axial_stiffness_N_m * 1e-5, ten_max);
        constexpr double kSameRoot_m = 1e-5;  // 10× the increment tolerance (see above)
        const double same_tension_N = off.max_axial_stiffness_N_m * kSameRoot_m;  // (see above)
        const char* what = nodes ? "nodes" : "line";
        EXPECT_LE(pos, kSameRoot_m) << "refresh " << refresh << " " << what << " friction " << friction;
        EXPECT_LE(ten, same_tension_N) << "refresh " << refresh << " " << what << " friction " << friction;
        EXPECT_GT(on.refreshes, 0) << "the case must exercise the refresh " << refresh << " " << what;
        if (nodes)
          EXPECT_GE(on.blocks, on.refreshes) << "every node-block refresh changes a block";
        else
          EXPECT_EQ(on.blocks, 0) << "whole line tangents";
        EXPECT_LT(on.iterations, off.iterations) << "refresh " << refresh << " " << what << " friction " << friction;
      }
    }
  }
}

// The refresh decision is per line (its own nodes), the 6×6 sums and the global solver's block
// updates in line order: the same bits on the graph runner with 1 and 2 threads as serially, for
// either solver and either form of the condensed one.
TEST(StcSeabedRefresh, SameBitsForAnyThreadCount) {
  SerialRunner serial;
  for (const Scenario& sc : {TouchdownCase(0.1), TouchdownCase(0.1, CouplingKind::kStcCondensed, /*nodes=*/true),
                             TouchdownCase(0.1, CouplingKind::kStcGlobal)}) {
    constexpr int kShort = 120;
    const Series ref = March(sc, &serial, kShort);
    ASSERT_GT(ref.refreshes + ref.blocks, 0);
    for (int threads : {1, 2}) {
      tasks::GraphRunner graph(static_cast<int>(sc.lines.size()), threads);
      const Series r = March(sc, &graph, kShort);
      ASSERT_EQ(r.state.size(), ref.state.size());
      EXPECT_EQ(test::DifferingDoubles(r.state, ref.state), 0) << threads << " threads";
      EXPECT_EQ(r.iterations, ref.iterations) << threads << " threads";
      EXPECT_EQ(r.refreshes, ref.refreshes) << threads << " threads";
      EXPECT_EQ(r.blocks, ref.blocks) << threads << " threads";
    }
  }
}

// No heap allocation in time steps that refresh lines (the work arrays are sized at construction).
TEST(StcSeabedRefresh, RefreshingStepsDoNotAllocate) {
  SerialRunner serial;
  for (bool nodes : {false, true}) {
    FloatingSystem sys(TouchdownCase(0.1, CouplingKind::kStcCondensed, nodes), &serial);
    ASSERT_TRUE(sys.SolveStatics().converged);
    sys.StartDynamics();
    for (int n = 0; n < 120; ++n) ASSERT_TRUE(sys.Step(kDt_s).ok);  // into the waves (and lazy sizing)
    const long before = sys.strong()->timings().seabed_refreshes;
    g_allocations = 0;
    g_counting = true;
    for (int n = 0; n < 60; ++n) sys.Step(kDt_s);
    g_counting = false;
    EXPECT_EQ(g_allocations.load(), 0) << (nodes ? "nodes" : "line");
    EXPECT_GT(sys.strong()->timings().seabed_refreshes, before) << "the steps measured must refresh lines";
  }
}

// The global solver's form (rank updates of its LDLᵀ factor at the stale nodes, StcOptions::
// seabed_tangent_refresh): the same root as without it, within the Newton tolerance (the bounds of
// SameSolutionInFewerIterations), in fewer whole-system iterations and factorisations; never for
// the condensed solver, nor with the LLᵀ factor (which CHOLMOD cannot update in place).
TEST(StcSeabedRefresh, GlobalSolverSameSolutionFewerIterationsAndFactorisations) {
  SerialRunner serial;
  const Series off = March(TouchdownCase(0.0, CouplingKind::kStcGlobal), &serial, kSteps);
  const Series on = March(TouchdownCase(0.1, CouplingKind::kStcGlobal), &serial, kSteps);
  ASSERT_EQ(off.state.size(), on.state.size());
  const auto [pos, ten, ten_max] = test::MaxPoseTensionDifference(off.state, on.state, kSteps);
  std::printf("global, seabed refresh off vs 0.1, %d steps: Newton iterations %ld vs %ld, factorisations %ld vs %ld "
              "(%ld node blocks updated), cuts %d vs %d; max CG/angle difference %.3e, max top-tension difference "
              "%.3e N (bound %.3e N) of %.3e N\n",
              kSteps, off.iterations, on.iterations, off.tangents, on.tangents, on.blocks, off.cuts, on.cuts, pos, ten,
              off.max_axial_stiffness_N_m * 1e-5, ten_max);
  constexpr double kSameRoot_m = 1e-5;  // as in SameSolutionInFewerIterations
  EXPECT_LE(pos, kSameRoot_m);
  EXPECT_LE(ten, off.max_axial_stiffness_N_m * kSameRoot_m);
  EXPECT_EQ(off.blocks, 0);
  EXPECT_GT(on.blocks, 0) << "the case must exercise the refresh";
  EXPECT_EQ(on.refreshes, 0) << "the global solver refreshes its factor's blocks, not the lines'";
  EXPECT_LT(on.iterations, off.iterations);
  EXPECT_LT(on.tangents, off.tangents);
  Scenario llt = TouchdownCase(0.1, CouplingKind::kStcGlobal);
  llt.analysis.coupling.factorization = FactorKind::kLlt;
  EXPECT_EQ(March(llt, &serial, 60).blocks, 0);
  EXPECT_EQ(March(TouchdownCase(0.1), &serial, 60).blocks, 0);
}

// No heap allocation in global steps that update blocks: C++'s operator new and CHOLMOD's own
// malloc, calloc and realloc counted (before session 27 every cholmod_solve2 allocated its
// workspace again, 587 kB in the case study: CholmodSolver::Solve).
TEST(StcSeabedRefresh, GlobalSolverUpdatingStepsDoNotAllocate) {
  SerialRunner serial;
  FloatingSystem sys(TouchdownCase(0.1, CouplingKind::kStcGlobal), &serial);
  ASSERT_TRUE(sys.SolveStatics().converged);
  sys.StartDynamics();
  for (int n = 0; n < 120; ++n) ASSERT_TRUE(sys.Step(kDt_s).ok);
  const long before = sys.strong()->timings().seabed_blocks;
  long cholmod_allocations = 0;
  {
    test::CholmodAllocationCounter count;
    g_allocations = 0;
    g_counting = true;
    for (int n = 0; n < 60; ++n) sys.Step(kDt_s);
    g_counting = false;
    cholmod_allocations = count.allocations();
  }
  EXPECT_EQ(g_allocations.load(), 0);
  EXPECT_EQ(cholmod_allocations, 0);
  EXPECT_GT(sys.strong()->timings().seabed_blocks, before) << "the steps measured must update blocks";
}

}  // namespace
}  // namespace fps::engine
