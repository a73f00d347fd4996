#pragma once
// The wavefront's lanes (ParallelRunner::Wavefront on GraphRunner, docs/performance.md §37): the K
// steps' tasks run by P lanes, one per thread, each a node of a flow graph of P nodes, that pick
// ready tasks themselves, instead of one graph node per task ordered by oneTBB's priority queue.
//
// Why (measured, §37): with a node per task, a line's next step runs on whichever thread takes the
// node from the queue, so at 2 threads a line changed threads between two steps 47.5 % of the time
// (2 % in the per-step phases, whose deques keep a line on its thread), and a line step that
// changed threads took 12.6 µs against 8.7 (its ~150 kB of state from the other core's cache).
// That was the intermittent 2-thread loss of §36. A lane runs the lines it owns, and a line changes
// owner only when an idle lane takes it (it then owns it): the affinity of the phases with the
// wavefront's lack of a barrier.
//
// A lane's rule, each time it looks for work (the simulator's chain_first_lpt: chains first, then
// by step, then slot order, heaviest first; with ownership). The ready items are of the oldest
// unjoined step (base: its join, and so the next chain, waits for them) or of the next one:
//   1. the chain's published nested chunks (HelpFirstPhase::Help);
//   2. the next chain, once the join before it is done;
//   2b. (the follow rule, on by default: SetFollow) the next step of the line it ran last, when
//      that is ready: the line's ≈ 150 kB of state is still in this core's cache. A line can run
//      two steps so (step k + 1 needs Chain(k), and Chain(k + 1) needs every line's step k), so at
//      one thread each line runs its steps in pairs. Measured (docs/performance.md §37): 0.93–0.97×
//      the time without it at one thread, 0.955–0.970× at two; simulated at 16 cores it changes
//      E(16) by ≤ 0.1 point (the cache it keeps warm is not modelled);
//   3. its own first base item in slot order (the runner re-sorts the slots by measured cost);
//   4. else another lane's first base item, from the lane with the most of them waiting, if that is
//      at least 2 (its owner will take one next: a lane does not move a line for nothing); the lane
//      then owns that line;
//   5. else its own first item of the next step;
//   6. else any other lane's ready item (the lowest step first), which it then owns: so that a lane
//      whose thread does not run loses its lines rather than holding the block;
//   7. nothing: spin, and yield after a while (a preempted lane on a loaded machine).
// An item (i, s) is ready when line i has done s steps, none of it runs, and the chain of step s − 1
// is done. Join(s) runs on the thread that finishes the last of the n + 1 tasks it waits for (the
// step's n items and its chain), in line with the header's dependencies, which are therefore held:
//   Item(i, k) after Item(i, k − 1) (the line's state word) and Chain(k − 1) (chains_done);
//   Chain(k) after Join(k − 1) (joins_done); Join(k) after Chain(k) and every Item(., k) (pending).
// Progress needs no lane but one: every lane can run every task, so a lane whose thread never
// starts (or starts after the block) only loses its lines to the others.
//
// Protocol (no lock, no allocation in a block): line i's word = (steps done << 9) | (running << 8)
// | owner lane; a lane claims an item by a compare-exchange of the word from (s, 0, any) to (s, 1,
// itself), and ends it by storing (s + 1, 0, itself) (release: the next claimer's acquire sees the
// step's writes). Chains are claimed by a compare-exchange of chains_claimed from k to k + 1.
// An exception of a task stops every lane at its next look (tasks that depend on the failed one
// never become ready) and is rethrown by the runner after the graph.
#include <atomic>
#include <cstdint>
#include <exception>
#include <memory>
#include <vector>

#include "engine/core/parallel_runner.h"
#include "tasks/graph/help_first_phase.h"

namespace fps::tasks {

class WavefrontLanes {
 public:
  WavefrontLanes(int lanes, HelpFirstPhase* nested) : lanes_(lanes), nested_(nested) {}
  WavefrontLanes(const WavefrontLanes&) = delete;
  WavefrontLanes& operator=(const WavefrontLanes&) = delete;

  // Sizes for n items and K steps (allocates; before the time loop).
  void Reserve(int n, int K);
  // One block: n <= reserved n, K <= reserved K; order[0, order_n): slot -> item, a permutation of
  // [0, order_n) with order_n >= n (items >= n are skipped); cost_ns: per item, added to when timing. Then Run(p) for p in [0, lanes) on any
  // threads, then Finish (rethrows a task's exception).
  void Begin(int n, int K, engine::WavefrontBody* body, const int* order, int order_n, std::int64_t* cost_ns,
             bool timing);
  void Run(int lane) noexcept;
  void Finish();

  int lanes() const { return lanes_; }
  // After an item, the same line's next step first when it is ready (its state still in cache).
  void SetFollow(bool on) { follow_ = on; }
  // Item i's owner lane after the last block (a diagnostic for tests).
  int owner(int i) const { return static_cast<int>(line_[static_cast<std::size_t>(i)].load() & 0xffu); }
  // Items taken from another lane over the runner's life (a diagnostic: how often lines moved).
  std::int64_t adoptions() const { return adoptions_.load(std::memory_order_relaxed); }

 private:
  static constexpr std::uint32_t kRunning = 1u << 8;
  static constexpr int kStepShift = 9;
  bool TryChain(int lane);
  // Runs claimed item (i, s) on this lane and ends it.
  void RunItem(int i, int s, int lane);
  // Ends one of the tasks Join(s) waits for; the last one runs it.
  void Done(int s);
  void Fail() noexcept;

  int lanes_;
  HelpFirstPhase* nested_;
  int reserved_n_ = 0, reserved_K_ = 0;
  int n_ = 0, K_ = 0;
  engine::WavefrontBody* body_ = nullptr;
  const int* order_ = nullptr;
  int order_n_ = 0;
  std::int64_t* cost_ns_ = nullptr;
  bool timing_ = false;
  bool follow_ = true;
  std::unique_ptr<std::atomic<std::uint32_t>[]> line_;  // per item: the word above
  std::unique_ptr<std::atomic<int>[]> pending_;         // per step: tasks Join(s) still waits for
  alignas(64) std::atomic<int> chains_claimed_{0};
  alignas(64) std::atomic<int> chains_done_{0};
  alignas(64) std::atomic<int> joins_done_{0};
  alignas(64) std::atomic<bool> abort_{false};
  std::atomic<bool> failed_{false};
  std::exception_ptr error_;  // written by the thread that set failed_, read by Finish
  std::atomic<std::int64_t> adoptions_{0};
  std::vector<int> scratch_;  // per lane: base items per lane and the first of them (Run's pass)
};

}  // namespace fps::tasks
