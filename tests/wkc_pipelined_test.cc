// The pipelined weak coupling (WeakCoupling::SetPipelined, analysis.coupling.pipelined): the hull
// one step ahead of the lines, the line loads extrapolated linearly from the two steps before,
// instead of the paper's load held at the start of the step.
// - Convergence order of the coupling, measured: the hull's motion at Δt = 0.04, 0.02, 0.01 s
//   against a reference of the same scheme at Δt = 0.00125 s, the lines stepping at 0.00125 s in
//   every run (substeps), so that only the coupling's error changes with Δt. The held load lags by
//   Δt/2 on average: first order; the extrapolated load is second order.
// - Both schemes converge to the same motion (their references agree far better than either
//   agrees with its Δt = 0.04 s run).
// - The same bits on the serial runner and on the oneTBB runner at 1 and 2 threads; no allocation
//   in the time loop; the loader's key and its error for strong coupling.
#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "bench/support/taut_spread.h"
#include "engine/coupling/floating_system.h"
#include "engine/io/scenario_loader.h"
#include "tasks/graph/graph_runner.h"
#include "tests/support/allocation_counter.h"

namespace fps::engine {
namespace {

// Four taut legs of the case study's line (100 m elements for speed), a regular wave on the lines,
// current; the hull starts from the catenary tops, so it moves from the first step. The lines step
// at kLineDt_s whatever the hull's Δt (line_substeps = Δt / kLineDt_s): the lines' own integration
// error is then the same in every run, and what changes with Δt is the coupling (the hull's RK4 is
// fourth order, the fairleads' cubic Hermite curves too).
constexpr double kLineDt_s = 0.00125;

Scenario FourLegs(double dt, bool pipelined) {
  Scenario sc = bench::TautSpreadScenario(4, CouplingKind::kWkc, 100.0);
  sc.analysis.dt_s = dt;
  sc.analysis.coupling.line_substeps = std::max(1, static_cast<int>(std::lround(dt / kLineDt_s)));
  sc.analysis.coupling.pipelined = pipelined;
  return sc;
}

// The hull's position (surge, sway, heave) at every multiple of kSample_s up to kEnd_s.
constexpr double kEnd_s = 20.0, kSample_s = 0.08;

std::vector<Vec3> HullTrack(double dt, bool pipelined, ParallelRunner* runner) {
  FloatingSystem sys(FourLegs(dt, pipelined), runner);
  sys.StartDynamics();
  const int steps = static_cast<int>(std::lround(kEnd_s / dt));
  const int every = static_cast<int>(std::lround(kSample_s / dt));
  std::vector<Vec3> track;
  for (int k = 1; k <= steps; ++k) {
    const CoupledStepReport r = sys.Step(dt);
    EXPECT_TRUE(r.ok) << "dt " << dt << " step " << k;
    if (!r.ok) break;
    if (k % every == 0) track.push_back(sys.hull_state().position);
  }
  return track;
}

double MaxDifference(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  EXPECT_EQ(a.size(), b.size());
  double m = 0.0;
  for (std::size_t k = 0; k < std::min(a.size(), b.size()); ++k) m = std::max(m, (a[k] - b[k]).cwiseAbs().maxCoeff());
  return m;
}

TEST(WkcPipelined, SecondOrderAgainstTheHeldLoadsFirst) {
  SerialRunner serial;
  const double dts[] = {0.04, 0.02, 0.01};
  double err[2][3];
  std::vector<Vec3> refs[2];
  for (int p = 0; p < 2; ++p) {
    refs[p] = HullTrack(kLineDt_s, p == 1, &serial);
    for (int k = 0; k < 3; ++k) err[p][k] = MaxDifference(HullTrack(dts[k], p == 1, &serial), refs[p]);
  }
  const double order_held = std::log2(err[0][1] / err[0][2]);
  const double order_pipe = std::log2(err[1][1] / err[1][2]);
  std::printf("max |hull position error| [m] at dt 0.04 / 0.02 / 0.01 s: held %.3e %.3e %.3e (order %.2f, %.2f); "
              "extrapolated %.3e %.3e %.3e (order %.2f, %.2f); references apart %.3e\n",
              err[0][0], err[0][1], err[0][2], std::log2(err[0][0] / err[0][1]), order_held, err[1][0], err[1][1],
              err[1][2], std::log2(err[1][0] / err[1][1]), order_pipe, MaxDifference(refs[0], refs[1]));
  // Observed orders from the two finest pairs: first order 1 ± 0.3; second order at least 1.7.
  EXPECT_NEAR(order_held, 1.0, 0.3);
  EXPECT_GE(order_pipe, 1.7);
  for (int k = 0; k < 3; ++k) EXPECT_LT(err[1][k], err[0][k]) << "dt " << dts[k];
  // The same limit: the references (Δt/8) closer to each other than the coarsest runs to them.
  EXPECT_LT(MaxDifference(refs[0], refs[1]), 0.1 * err[0][0]);
}

TEST(WkcPipelined, SameBitsForEveryRunnerAndThreadCount) {
  SerialRunner serial;
  const std::vector<Vec3> a = HullTrack(0.01, true, &serial);
  for (int threads : {1, 2}) {
    tasks::GraphRunner graph(FloatingSystem::RunnerIndices(FourLegs(0.01, true)), threads);
    const std::vector<Vec3> b = HullTrack(0.01, true, &graph);
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t k = 0; k < a.size(); ++k)
      for (int c = 0; c < 3; ++c) ASSERT_EQ(a[k][c], b[k][c]) << "threads " << threads << " sample " << k;
  }
}

TEST(WkcPipelined, NoAllocationInTheTimeLoop) {
  SerialRunner serial;
  FloatingSystem sys(FourLegs(0.01, true), &serial);
  sys.StartDynamics();
  for (int k = 0; k < 5; ++k) sys.Step(0.01);  // the first step integrates the hull serially first
  g_allocations = 0;
  g_counting = true;
  for (int k = 0; k < 20; ++k) sys.Step(0.01);
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 0);
}

TEST(WkcPipelined, LoaderKeyAndItsErrorForStrongCoupling) {
  const std::string base = R"(name: p
environment: {depth_m: 100}
line_types:
  - {name: chain, diameter_m: 0.1, mass_per_length_kg_m: 100, EA_N: 1.0e9}
lines:
  - {name: l1, top: [10, 0, -10], anchor: [200, 0, -100], segments: [{type: chain, length_m: 250, element_length_m: 25}]}
hull: {mass_kg: 1.0e6, cg_m: [0, 0, 0], radii_of_gyration_m: [10, 10, 10],
       hydrostatics: {reference_point_m: [0, 0, 0], stiffness_diagonal: [0, 0, 1.0e6, 1.0e8, 1.0e8, 0],
                      displaced_volume_m3: 975.6, buoyancy_centre_m: [0, 0, -5]}}
analysis:
  dt_s: 0.01
  duration_s: 1
)";
  const Scenario ok = LoadScenarioText(base + "  coupling: {type: wkc, pipelined: true}\n", "ok.yaml", "");
  EXPECT_TRUE(ok.analysis.coupling.pipelined);
  EXPECT_FALSE(LoadScenarioText(base, "default.yaml", "").analysis.coupling.pipelined);
  try {
    LoadScenarioText(base + "  coupling: {type: stc-condensed, pipelined: true}\n", "bad.yaml", "");
    ADD_FAILURE() << "no error for pipelined strong coupling";
  } catch (const InputError& e) {
    ASSERT_EQ(e.problems().size(), 1u);
    EXPECT_EQ(e.problems()[0].path, "analysis.coupling.pipelined");
    EXPECT_NE(e.problems()[0].message.find("needs type wkc"), std::string::npos) << e.problems()[0].message;
  }
}

}  // namespace
}  // namespace fps::engine
