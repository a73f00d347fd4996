// LPT in the schedule simulator when a step has phases of different sizes (issue 7: the case study's
// WkC step has four hull-strip phases of 16 chunks before its 63-line phase): each phase's weights
// are the mean over the step's phases of the SAME size, never another phase's indices.
#include <gtest/gtest.h>

#include <cmath>

#include "tasks/partition/schedule_sim.h"

namespace fps::tasks {
namespace {

// Hull-strip chunks costing less with the index, lines costing more: mixing the two per index (what
// the simulator used to do) would put them in the wrong LPT order for both.
StepProfile Phase(int n, double first_s, double last_s, double serial_s) {
  StepProfile p;
  p.phases.resize(1);
  p.phases[0].serial_before_s = serial_s;
  for (int i = 0; i < n; ++i) p.phases[0].cost_s.push_back(first_s + (last_s - first_s) * i / (n - 1));
  return p;
}

TEST(SchedulePhaseShapes, LptWeighsEachPhaseByItsOwnShape) {
  const StepProfile hull = Phase(16, 20e-6, 2e-6, 3e-6);
  const StepProfile lines = Phase(63, 40e-6, 160e-6, 1e-6);
  StepProfile mixed;
  for (int k = 0; k < 4; ++k) mixed.phases.push_back(hull.phases[0]);
  mixed.phases.push_back(lines.phases[0]);
  mixed.serial_after_s = 2e-6;
  SimConfig c;
  c.strategy = Strategy::kLpt;
  c.overheads.per_phase_s = 5e-6;
  c.overheads.per_task_s = 0.2e-6;
  c.overheads.per_spawn_s = 0.05e-6;
  for (int cores : {3, 7, 16}) {
    c.cores = cores;
    // The phases are independent given their weights: the step is the sum of its phases alone.
    const double want = 4.0 * SimulateStep(hull, c).makespan_s + SimulateStep(lines, c).makespan_s + 2e-6;
    const double got = SimulateStep(mixed, c).makespan_s;
    // Sums of the same doubles in another order: a few ulps of a ~1 ms step.
    constexpr double kSumOrder = 1e-15;
    EXPECT_NEAR(got, want, kSumOrder) << cores << " cores";
    // Weights mixed across shapes (the mean per index over all five phases) schedule the lines worse.
    std::vector<double> mixed_weights(63, 0.0);
    for (const auto& p : mixed.phases)
      for (std::size_t i = 0; i < p.cost_s.size(); ++i) mixed_weights[i] += p.cost_s[i] / 5.0;
    SimConfig m = c;
    m.lpt_costs = mixed_weights;
    SimConfig lines_only = m;
    const double lines_mixed = SimulateStep(lines, lines_only).makespan_s;
    EXPECT_GT(lines_mixed, SimulateStep(lines, c).makespan_s + 1e-7) << cores << " cores: the test would not see mixing";
  }
}

}  // namespace
}  // namespace fps::tasks
