#pragma once
// A nested phase that the runner's threads serve FIRST (issue 7, docs/performance.md §33): the
// ParallelRunner::Nested() of GraphRunner and PartitionedRunner.
//
// Why not a second flow graph. A phase started from inside a task (the pipelined weak coupling's
// hull, whose RK4 evaluates the Morison members in 16 chunks at each of its four stages) is on the
// step's critical path, and the line tasks beside it are not: the 16-core schedule of §27 needs a
// free core to take a ready chunk BEFORE another line task. oneTBB has no priority between the
// tasks of one arena (a flow graph's node priorities order only that graph's own tasks), and a
// stolen task is taken from a random victim. So the chunks are published here, and every task of
// the outer runner first serves what is published before it starts its own body (Help): a core
// between two line tasks takes the chain's chunks first, the list-scheduling rule that
// tasks::SimulateOverlappedStep assumes. The caller of ForEach claims chunks itself and, once none
// is left to claim, waits for the ones others are running (a chunk is a few µs). A task that ends
// when no outer task is left to start serves the chain until it is over (HelpWhileActive): the
// chain is active from the first nested ForEach inside an outer task until that task ends
// (TaskBegin/TaskEnd, called by the outer runner around each body). tasks::SimulateHelpFirstStep
// simulates this schedule.
//
// Protocol (no lock, no allocation): next_ = (generation << 32) | the next index to claim. ForEach
// writes n_ and body_, then publishes next_ = (g << 32) | 0 (release); a helper loads next_
// (acquire), reads n_ and body_, and claims index k by a compare-exchange of next_ from (g, k) to
// (g, k + 1), so the fields it read belong to generation g whenever the claim succeeds: between
// phases next_ holds the idle word (g, 0xffffffff), stored BEFORE the next phase's fields are
// written, so a helper that read another generation's fields fails its compare-exchange. Each
// claimed index counts done_ after its body; ForEach returns when done_ == n and then stores the
// idle word. An exception of a body (on any thread) is kept, the other indices still run, and
// ForEach rethrows the first one.
//
// Results: every index runs exactly once per ForEach on some thread and writes only its own slots
// (the ParallelRunner contract), so the bits are those of the serial runner.
#include <atomic>
#include <cstdint>
#include <exception>

#include "engine/core/parallel_runner.h"

namespace fps::tasks {

class HelpFirstPhase final : public engine::ParallelRunner {
 public:
  explicit HelpFirstPhase(int threads) : threads_(threads) {}
  HelpFirstPhase(const HelpFirstPhase&) = delete;
  HelpFirstPhase& operator=(const HelpFirstPhase&) = delete;

  // Publishes the phase, runs claimable indices, waits for the claimed ones; one caller at a time.
  void ForEach(int n, engine::IndexFunctionRef body) override;
  int threads() const override { return threads_; }

  // Any thread: runs indices of the published phase until none is left to claim (one atomic load
  // when nothing is published).
  void Help() noexcept {
    if (static_cast<std::uint32_t>(next_.load(std::memory_order_acquire)) == kIdleIndex) return;
    while (RunOne(true)) {
    }
  }

  // The outer runner, around each task's body on its thread (TaskScope below): a nested ForEach
  // inside makes that task the chain's owner until it ends.
  void TaskBegin() noexcept;
  void TaskEnd() noexcept;
  // Serves published phases while an owner task runs (a task that found no outer task left to
  // start: otherwise it would take one, which serves them first anyway).
  void HelpWhileActive() noexcept;
  // The same while keep() also holds (checked between indices): a task of a wavefront graph serves
  // the chain while no outer task is ready (GraphRunner::Wavefront).
  template <class Keep>
  void HelpWhileActiveAnd(Keep keep) noexcept {
    for (int idle = 0; active_.load(std::memory_order_acquire) && keep();) {
      if (RunOne(true)) {
        idle = 0;
      } else if (++idle > 512) {
        Yield();
      }
    }
  }
  bool chain_active() const { return active_.load(std::memory_order_acquire); }

  // Indices run by Help() (not by the ForEach caller's own claims) over the runner's life: a
  // diagnostic for tests that the chunks did reach the outer runner's tasks.
  std::int64_t helped() const { return helped_.load(std::memory_order_relaxed); }

 private:
  static constexpr std::uint32_t kIdleIndex = 0xffffffffu;
  // Claims and runs one index; false when none is left to claim in the published phase.
  bool RunOne(bool helper) noexcept;
  static void Yield() noexcept;

  int threads_;
  std::atomic<std::uint64_t> next_{kIdleIndex};  // generation 0, idle
  std::atomic<int> n_{0};
  std::atomic<const engine::IndexFunctionRef*> body_{nullptr};
  std::atomic<int> done_{0};
  std::atomic<bool> failed_{false};
  std::exception_ptr error_;  // written by the thread that set failed_, read by ForEach after done_
  std::atomic<std::int64_t> helped_{0};
  std::atomic<bool> active_{false};  // an owner task runs (TaskBegin/TaskEnd)
  std::uint32_t generation_ = 0;  // ForEach caller only
  bool in_phase_ = false;         // ForEach caller only
};

// TaskBegin/TaskEnd as a scope, so that a body's exception still ends the chain (or helpers would
// serve it for ever).
class TaskScope {
 public:
  explicit TaskScope(HelpFirstPhase* p) noexcept : p_(p) { p_->TaskBegin(); }
  ~TaskScope() { p_->TaskEnd(); }
  TaskScope(const TaskScope&) = delete;
  TaskScope& operator=(const TaskScope&) = delete;

 private:
  HelpFirstPhase* p_;
};

}  // namespace fps::tasks
