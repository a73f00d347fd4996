#pragma once
// ParallelRunner on oneTBB that executes an ASSIGNMENT of indices to tasks (assignment.h): static
// contiguous blocks, round robin, LPT on measured costs, or one task per chunk of `grain` indices
// handed out by work stealing. Like GraphRunner: a broadcast node fans out to one continue_node per
// group slot, built once inside the runner's task_arena and re-triggered by every ForEach;
// wait_for_all is the join. Group g's node runs the group's indices one after another on whichever
// thread picks it up; with the static strategies there are at most P groups (one task per worker).
// The assignment is recomputed only when n changes or, for LPT, at a rebalance — into storage
// reserved at construction, so a step never allocates.
//
// Threads: like GraphRunner it holds a global_control so that `threads` may exceed the cores; oneTBB
// applies the SMALLEST max_allowed_parallelism of all live global_control objects, so a 1-thread
// runner alive at the same time caps a 4-thread one at 1 (keep runners of different sizes apart).
//
// Bodies write their own slots and callers reduce in index order afterwards, so every strategy and
// thread count gives the serial runner's results bit for bit (tests/partitioned_runner_test.cc).
//
// LPT rebalancing: with a cost source (the TaskRecorder that wraps this runner), every
// `rebalance_every` ForEach calls the runner reads the mean per-index cost over the recorder's last
// `cost_window` finished phases OF THE SAME SIZE n and reassigns; a ForEach whose n differs from the
// last one's is assigned from its own size's costs as well (a case-study WkC step runs four phases
// of the hull's 16 strip chunks besides the line phase). Phases, not steps: a WkC step is one phase (the lines'
// advance); a StC step is one phase per PrepareStep plus three per Newton iteration, so to rebalance
// every K StC steps pass K times the phases per step. Until the first costs arrive every index
// costs 1 (with grain 1: round robin).
#include <atomic>
#include <memory>
#include <span>
#include <vector>

#include <oneapi/tbb/flow_graph.h>
#include <oneapi/tbb/global_control.h>
#include <oneapi/tbb/task_arena.h>

#include "engine/core/parallel_runner.h"
#include "tasks/graph/help_first_phase.h"
#include "tasks/observe/task_recorder.h"
#include "tasks/partition/assignment.h"

namespace fps::tasks {

struct PartitionOptions {
  Strategy strategy = Strategy::kPerIndex;
  int grain = 1;             // minimum indices per task (assignment.h), >= 1
  int rebalance_every = 16;  // LPT: ForEach calls between rebalances, >= 1
  int cost_window = 16;      // LPT: finished phases averaged, 1 .. the recorder's capacity
};

class PartitionedRunner final : public engine::ParallelRunner {
 public:
  // max_n: the largest n a ForEach may ask for. threads <= 0: oneTBB's default concurrency.
  PartitionedRunner(int max_n, int threads, PartitionOptions options = {});
  ~PartitionedRunner() override;

  void ForEach(int n, engine::IndexFunctionRef body) override;
  int threads() const override { return threads_; }
  // A HelpFirstPhase that every task serves before each of its indices (help_first_phase.h).
  engine::ParallelRunner* Nested() override { return &nested_; }

  // LPT: measured costs come from `recorder` (nullptr: none). Its max_n must cover this runner's.
  void SetCostSource(const TaskRecorder* recorder);
  // LPT: costs (any unit, >= 0) of indices 0..costs.size()-1, used from the next ForEach until the
  // next rebalance from the cost source (for good without one). Missing indices cost 1.
  void SetCosts(std::span<const double> costs);

  const PartitionOptions& options() const { return options_; }
  // The assignment the last ForEach executed.
  const Assignment& assignment() const { return assignment_; }
  long rebalances() const { return rebalances_; }

 private:
  void Prepare(int n);
  // costs_[0, n) = the source's mean cost per index over its last cost_window finished phases of n
  // indices; false (costs 1) when it holds none.
  bool ShapeCosts(int n);

  int max_n_;
  int threads_;
  HelpFirstPhase nested_{threads_};
  std::atomic<int> started_{0};  // groups of the current ForEach that began
  PartitionOptions options_;
  int max_groups_;
  Assignment assignment_;
  LptAssigner lpt_;
  std::vector<double> costs_;
  IndexCostStats stats_;
  const TaskRecorder* source_ = nullptr;
  int assigned_n_ = -1;
  bool dirty_ = true;
  int since_rebalance_ = 0;
  long rebalances_ = 0;
  const engine::IndexFunctionRef* body_ = nullptr;
  oneapi::tbb::global_control parallelism_;
  oneapi::tbb::task_arena arena_;
  std::unique_ptr<oneapi::tbb::flow::graph> graph_;
  std::unique_ptr<oneapi::tbb::flow::broadcast_node<oneapi::tbb::flow::continue_msg>> start_;
  std::vector<std::unique_ptr<oneapi::tbb::flow::continue_node<oneapi::tbb::flow::continue_msg>>> nodes_;
};

}  // namespace fps::tasks
