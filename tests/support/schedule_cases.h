#pragma once
// Random steps and a set of overheads for the schedule simulators' tests (schedule_overlap_test,
// wavefront_sim_test).
#include <random>

#include "tasks/partition/schedule_sim.h"

namespace fps::test {

// `stages` chain stages of a serial part and `chunks` chunks each (stage `empty_stage` without
// chunks; -1: none), its tail, `tasks` independent tasks and a serial part after; every cost drawn
// uniformly in [1e-6, 1e-4] s, in that order.
inline tasks::OverlappedStep RandomOverlappedStep(std::mt19937& rng, int stages, int chunks, int tasks,
                                                  int empty_stage = -1) {
  std::uniform_real_distribution<double> cost(1e-6, 1e-4);
  tasks::OverlappedStep s;
  for (int k = 0; k < stages; ++k) {
    tasks::StepProfile::Phase st;
    st.serial_before_s = cost(rng);
    const int m = k == empty_stage ? 0 : chunks;
    for (int j = 0; j < m; ++j) st.cost_s.push_back(cost(rng));
    s.chain.push_back(st);
  }
  s.chain_tail_s = cost(rng);
  for (int j = 0; j < tasks; ++j) s.tasks_s.push_back(cost(rng));
  s.serial_after_s = cost(rng);
  return s;
}

// Overheads of the size measured on this machine (µs-scale phase, sub-µs per task).
inline tasks::SimOverheads SomeOverheads() {
  tasks::SimOverheads o;
  o.per_phase_s = 3e-6;
  o.per_task_s = 2e-7;
  o.per_index_s = 5e-8;
  o.per_spawn_s = 1e-7;
  return o;
}

}  // namespace fps::test
