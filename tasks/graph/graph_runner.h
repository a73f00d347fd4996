#pragma once
// ParallelRunner on a oneTBB flow graph: a broadcast node fans out to one continue_node per index,
// built once (inside the runner's task_arena) and re-triggered by every ForEach with the body of the
// moment; wait_for_all is the join (DESIGN.md §3). Exceptions from bodies propagate out of ForEach
// after the graph is reset. Nested(): a HelpFirstPhase that every node serves before its own body
// (help_first_phase.h).
#include <atomic>
#include <memory>
#include <vector>

#include <oneapi/tbb/flow_graph.h>
#include <oneapi/tbb/global_control.h>
#include <oneapi/tbb/task_arena.h>

#include "engine/core/parallel_runner.h"
#include "tasks/graph/help_first_phase.h"

namespace fps::tasks {

class GraphRunner final : public engine::ParallelRunner {
 public:
  // max_n: the largest n a ForEach may ask for (one graph node each). threads <= 0: oneTBB default.
  GraphRunner(int max_n, int threads);
  ~GraphRunner() override;

  void ForEach(int n, engine::IndexFunctionRef body) override;
  int threads() const override { return threads_; }
  engine::ParallelRunner* Nested() override { return &nested_; }

 private:
  int max_n_;
  int threads_;
  HelpFirstPhase nested_{threads_};
  std::atomic<int> started_{0};  // tasks of the current ForEach that began
  int n_ = 0;
  const engine::IndexFunctionRef* body_ = nullptr;
  oneapi::tbb::global_control parallelism_;
  oneapi::tbb::task_arena arena_;
  std::unique_ptr<oneapi::tbb::flow::graph> graph_;
  std::unique_ptr<oneapi::tbb::flow::broadcast_node<oneapi::tbb::flow::continue_msg>> start_;
  std::vector<std::unique_ptr<oneapi::tbb::flow::continue_node<oneapi::tbb::flow::continue_msg>>> nodes_;
};

}  // namespace fps::tasks
