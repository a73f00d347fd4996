#pragma once
// ParallelRunner on a oneTBB flow graph, built once (inside the runner's task_arena) and re-triggered
// by every ForEach with the body of the moment; wait_for_all is the join (DESIGN.md §3). ForEach runs
// on lanes (the default since session 26, docs/performance.md §40): a broadcast node fans out to one
// continue_node per thread, and each claims the next index from a shared counter until none is left,
// so a phase of 63 lines costs one task per thread, not 63. SetForEachLanes(false) keeps the graph of
// one continue_node per index (oneTBB's work stealing over the indices) for comparison. Exceptions
// from bodies propagate out of ForEach after the graph is reset. Nested(): a HelpFirstPhase that
// every node serves before each index (help_first_phase.h).
//
// Wavefront (ParallelRunner::Wavefront, docs/performance.md §36): a second graph of K steps × (n
// items + a chain + a join) continue_nodes with the header's edges, built once per size by
// ReserveWavefront (a larger request rebuilds it; a smaller one skips the extra nodes' bodies) and
// re-triggered per block, so a block pays one trigger and one join for its K steps. The schedule
// rule is the one tasks::SimulateWavefront calls step_first_lpt:
// - the chain's nested phases first: every item serves them before its body (Help), and an item
//   that ends while the chain runs and no item is ready (the chain's step c: items of step c whose
//   step c − 1 is done, against those started) serves them until one is or the chain ends;
// - then by node priority (oneTBB orders a graph's ready prioritised tasks): chains and joins
//   first, then items by step, then within a step the heaviest first. Item slot j runs item
//   order[j]: every 8th block times its items (two clock reads each) and the order is re-sorted
//   by those costs after it (heaviest first, ties by index), so priorities follow the measured
//   costs with no graph rebuilt. The order changes only the schedule, never the results.
// SetWavefrontPriorities(false) builds the graph without priorities (oneTBB's own order; for the
// overhead comparison in bench/wavefront_bench.cc).
//
// The default since session 24 is not that graph but its lanes (wavefront_lanes.h, docs §37): a
// graph of one node per thread whose nodes pick the ready tasks themselves, by the same rule plus
// ownership, so that a line stays on its thread from step to step. SetWavefrontLanes(false) runs
// the graph of a node per task above instead (the comparison in bench/wavefront_bench.cc).
#include <atomic>
#include <cstdint>
#include <memory>
#include <vector>

#include <oneapi/tbb/flow_graph.h>
#include <oneapi/tbb/global_control.h>
#include <oneapi/tbb/task_arena.h>

#include "engine/core/parallel_runner.h"
#include "tasks/graph/help_first_phase.h"
#include "tasks/graph/wavefront_lanes.h"

namespace fps::tasks {

class GraphRunner final : public engine::ParallelRunner {
 public:
  // max_n: the largest n a ForEach may ask for (one graph node each). threads <= 0: oneTBB default.
  GraphRunner(int max_n, int threads);
  ~GraphRunner() override;

  void ForEach(int n, engine::IndexFunctionRef body) override;
  // ForEach on lanes (the default since session 26): one node per thread, each claiming indices in
  // ascending order from a shared counter until none is left, so a phase costs one task per thread
  // instead of one per index. false: the graph of a node per index (the comparison in
  // bench/schedule_bench.cc). Either way every index runs once and writes its own slots: the same bits.
  void SetForEachLanes(bool on) { foreach_lanes_on_ = on; }
  bool foreach_lanes() const { return foreach_lanes_on_; }
  int threads() const override { return threads_; }
  engine::ParallelRunner* Nested() override { return &nested_; }
  void Wavefront(int n, int K, engine::WavefrontBody& body) override;
  void ReserveWavefront(int n, int K) override;
  // Before the first ReserveWavefront (or the graph is rebuilt at the next one).
  void SetWavefrontPriorities(bool on);
  // Lanes (the default) or the graph of a node per task; takes effect at the next block.
  void SetWavefrontLanes(bool on) { wave_lanes_on_ = on; }
  bool wavefront_lanes() const { return wave_lanes_on_; }
  // The lanes' diagnostics (wavefront_lanes.h): item i's owner, and the items taken from another lane.
  const WavefrontLanes& lanes() const { return lanes_; }
  // The lanes' follow rule (wavefront_lanes.h; on by default).
  void SetWavefrontFollow(bool on) { lanes_.SetFollow(on); }
  // The wavefront's item order (slot -> item) after the last block: a diagnostic.
  const std::vector<int>& wavefront_order() const { return wave_order_; }
  // Tests: a fixed order (a permutation of the reserved items), kept (no re-sorting by cost).
  void SetWavefrontOrder(const std::vector<int>& order);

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
  bool foreach_lanes_on_ = true;
  std::unique_ptr<oneapi::tbb::flow::broadcast_node<oneapi::tbb::flow::continue_msg>> foreach_start_;
  std::vector<std::unique_ptr<oneapi::tbb::flow::continue_node<oneapi::tbb::flow::continue_msg>>> foreach_lanes_;

  void Trigger(oneapi::tbb::flow::graph& g,
               oneapi::tbb::flow::broadcast_node<oneapi::tbb::flow::continue_msg>& start);
  // The wavefront graph (ReserveWavefront): items k * wave_n_ + j, then the K chains, then the K joins.
  void BuildWavefront(int n, int K);
  void WaveItem(int j, int k);
  void WaveChain(int k);
  int wave_n_ = 0, wave_K_ = 0;  // built for
  bool wave_priorities_ = true, wave_built_priorities_ = true;
  int active_n_ = 0, active_K_ = 0;  // the running block's
  engine::WavefrontBody* wave_body_ = nullptr;
  std::unique_ptr<oneapi::tbb::flow::graph> wave_graph_;
  std::unique_ptr<oneapi::tbb::flow::broadcast_node<oneapi::tbb::flow::continue_msg>> wave_start_;
  std::vector<std::unique_ptr<oneapi::tbb::flow::continue_node<oneapi::tbb::flow::continue_msg>>> wave_nodes_;
  std::unique_ptr<std::atomic<int>[]> wave_started_, wave_done_;  // per step: items begun, items ended
  std::atomic<int> wave_chain_step_{-1};  // the step whose chain runs, -1 none
  std::vector<int> wave_order_;           // slot -> item
  std::vector<std::int64_t> wave_cost_ns_;  // per item, over the timed block
  std::vector<int> wave_sort_scratch_;
  bool wave_timing_ = false;
  bool wave_fixed_order_ = false;
  long wave_blocks_ = 0;
  bool wave_lanes_on_ = true;
  WavefrontLanes lanes_{threads_, &nested_};
  void BuildLanes();
  void GrowOrder(int n);  // the slot order and costs cover n items (identity order when it grows)
  std::unique_ptr<oneapi::tbb::flow::graph> lane_graph_;
  std::unique_ptr<oneapi::tbb::flow::broadcast_node<oneapi::tbb::flow::continue_msg>> lane_start_;
  std::vector<std::unique_ptr<oneapi::tbb::flow::continue_node<oneapi::tbb::flow::continue_msg>>> lane_nodes_;
};

}  // namespace fps::tasks
