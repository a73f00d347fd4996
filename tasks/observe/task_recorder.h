#pragma once
// Per-task wall times of a run (issue 7): a ParallelRunner DECORATOR. It wraps any runner (serial,
// GraphRunner, PartitionedRunner) and records, for every ForEach call — a "phase" — the phase's own
// begin/end on the calling thread and, for every index, its body's start/end (steady_clock, ns from
// the recorder's construction) and the thread slot that ran it. The results of the wrapped runner are
// untouched: the recorder only brackets each body with two clock reads (~20–30 ns each).
//
// Storage is a RING of the last `phase_capacity` phases (and as many steps), each phase holding
// max_n task slots, all allocated at construction: once running, recording never allocates. Older
// phases are overwritten; if a ChromeTraceWriter is attached, every phase is flushed to it before
// its slot is reused, so the trace is complete whatever the run length; without a writer,
// dropped_phases() counts the phases overwritten (they are simply no longer readable).
// Thread safety: within a phase each index writes only its own slot; the phase header, the step
// marks and every reader (statistics, trace flush) run on the calling thread between ForEach calls.
// ForEach is not re-entrant (a body must not call ForEach on the same recorder).
//
// Steps: BeginStep()/EndStep() around a coupled step mark which phases belong to it, so the serial
// parts (hull, reductions, 6×6 solves) are the gaps between phases (schedule_sim.h).
// Labels: SetPhaseLabel("wkc.lines") names the following phases (sticky) for the trace; the default
// is "phase k", k the position of the ForEach within its step (the global phase number outside
// steps).
// Nested phases (ParallelRunner::Nested, docs/performance.md §33): when the wrapped runner has a
// nested runner, Nested() returns a recording wrapper of it. Its phases go to a ring of their own
// (8 per outer phase slot, each up to max(max_n, 64) wide, allocated at construction), each with the outer phase it ran inside
// (-1: outside any), the calling thread's slot, its begin/end and its indices' events. One caller
// at a time (the nested runner's own rule); read them between outer ForEach calls. The Chrome trace
// does not show them (yet).
#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include "engine/core/parallel_runner.h"

namespace fps::tasks {

class ChromeTraceWriter;

struct TaskEvent {
  std::int64_t start_ns = 0;  // body start, ns since the recorder's epoch
  std::int64_t end_ns = -1;   // body end; -1 when the body did not finish (it threw)
  int slot = 0;               // oneTBB thread slot in the arena that ran it; 0 outside any arena
  bool done() const { return end_ns >= 0; }
  std::int64_t duration_ns() const { return end_ns - start_ns; }
};

enum class PhaseState : std::uint8_t { kRunning, kDone, kFailed };

struct PhaseRecord {
  static constexpr int kLabelCapacity = 32;  // bytes including the terminating NUL
  std::int64_t seq = -1;        // 0, 1, 2, ... over the run
  std::int64_t step = -1;       // step it ran in, -1 outside any step
  int index_in_step = 0;        // k-th ForEach of that step (the global seq outside steps)
  int n = 0;                    // indices in this ForEach
  std::int64_t begin_ns = 0;    // ForEach entered (calling thread)
  std::int64_t end_ns = 0;      // ForEach returned or threw
  PhaseState state = PhaseState::kRunning;
  char label[kLabelCapacity] = {};  // "" means the default "phase <index_in_step>"
};

struct NestedPhaseRecord {
  std::int64_t seq = -1;          // 0, 1, 2, ... over the run
  std::int64_t outer_phase = -1;  // the outer phase it ran inside, -1 outside any
  int n = 0;
  int slot = 0;                   // the calling thread's slot
  std::int64_t begin_ns = 0, end_ns = 0;
  PhaseState state = PhaseState::kRunning;
};

struct StepRecord {
  std::int64_t seq = -1;
  std::int64_t begin_ns = 0, end_ns = -1;   // end -1 while the step is open
  std::int64_t first_phase = 0;             // phases [first_phase, end_phase) ran in this step
  std::int64_t end_phase = 0;
  bool done() const { return end_ns >= 0; }
};

// Per-index cost statistics over a window of phases (for LPT). Sized max_n by the recorder.
struct IndexCostStats {
  std::vector<double> mean_ns, max_ns;
  std::vector<int> count;  // phases in the window that ran the index
  int phases = 0;          // complete phases found in the window
};

class TaskRecorder final : public engine::ParallelRunner {
 public:
  // inner: the runner that does the work (outlives this). max_n: largest n a ForEach may ask for.
  // phase_capacity >= 1: phases (and steps) kept in the ring; memory ≈ phase_capacity × max_n × 24 B.
  TaskRecorder(engine::ParallelRunner* inner, int max_n, int phase_capacity = 1024);
  ~TaskRecorder() override;

  void ForEach(int n, engine::IndexFunctionRef body) override;
  int threads() const override { return inner_->threads(); }
  // A wavefront block (ParallelRunner::Wavefront) on the inner runner, recorded as K phases of n + 1
  // tasks, one per block step k and labelled "wavefront": index 0 the chain (with its nested
  // phases), 1..n the items, as a pipelined step's phase; each phase's begin and end are its
  // first task's start and its last task's end (the phases overlap; the joins are not recorded).
  // Needs n + 1 <= max_n and K <= phase_capacity.
  void Wavefront(int n, int K, engine::WavefrontBody& body) override;
  void ReserveWavefront(int n, int K) override { inner_->ReserveWavefront(n, K); }
  // The recording wrapper of the inner runner's nested runner (nullptr when it has none).
  engine::ParallelRunner* Nested() override { return nested_inner_ != nullptr ? &nested_ : nullptr; }

  // Sticky label of the following phases (truncated to 31 bytes); "" restores the default.
  void SetPhaseLabel(std::string_view label);
  void BeginStep();
  void EndStep();

  // Attaches a trace writer (nullptr detaches): phases and steps are flushed to it before the ring
  // overwrites them. Flushing the tail at the end of the run is the caller's (writer.Flush(*this)).
  void AttachTrace(ChromeTraceWriter* writer) { trace_ = writer; }

  // --- reading (calling thread, between ForEach calls) ---
  int max_n() const { return max_n_; }
  int phase_capacity() const { return capacity_; }
  std::int64_t phases_started() const { return next_phase_; }
  std::int64_t steps_started() const { return next_step_; }
  // Oldest phase/step still held by the ring.
  std::int64_t oldest_phase() const { return next_phase_ > capacity_ ? next_phase_ - capacity_ : 0; }
  std::int64_t oldest_step() const { return next_step_ > capacity_ ? next_step_ - capacity_ : 0; }
  std::int64_t dropped_phases() const { return dropped_; }
  // nullptr when seq was overwritten or has not started.
  const PhaseRecord* phase(std::int64_t seq) const;
  const StepRecord* step(std::int64_t seq) const;
  // The n events of phase seq (empty when it is not held).
  std::span<const TaskEvent> events(std::int64_t seq) const;
  // Mean and max duration of every index over the last k (1 <= k <= phase_capacity) phases that
  // finished normally (kDone), newest first; an index no phase in the window ran gets 0 and count 0.
  // Writes into stats (resized once to max_n; no allocation after the first call).
  void IndexCosts(int k, IndexCostStats* stats) const;
  // Time on the recorder's clock (ns since its epoch).
  std::int64_t NowNs() const;
  // Nested phases (see the header comment): started so far, the oldest held, a record (nullptr when
  // not held) and its n events.
  std::int64_t nested_started() const { return nested_.next_; }
  std::int64_t oldest_nested() const {
    return nested_.next_ > nested_.capacity_ ? nested_.next_ - nested_.capacity_ : 0;
  }
  const NestedPhaseRecord* nested_phase(std::int64_t seq) const;
  std::span<const TaskEvent> nested_events(std::int64_t seq) const;

 private:
  PhaseRecord& PhaseSlot(std::int64_t seq) { return phases_[static_cast<std::size_t>(seq % capacity_)]; }
  TaskEvent* EventSlots(std::int64_t seq) {
    return events_.data() + static_cast<std::size_t>(seq % capacity_) * static_cast<std::size_t>(max_n_);
  }
  void FlushBeforeOverwrite();

  class NestedRecorder final : public engine::ParallelRunner {
   public:
    void ForEach(int n, engine::IndexFunctionRef body) override;
    int threads() const override { return owner_->threads(); }
    TaskRecorder* owner_ = nullptr;
    int capacity_ = 0;
    int max_n_ = 0;  // widest nested phase: max(the recorder's max_n, 64)
    std::int64_t next_ = 0;
    std::vector<NestedPhaseRecord> phases_;
    std::vector<TaskEvent> events_;  // capacity_ × max_n
  };

  engine::ParallelRunner* inner_;
  engine::ParallelRunner* nested_inner_;
  NestedRecorder nested_;
  int max_n_;
  int capacity_;
  std::int64_t epoch_ns_;
  std::vector<PhaseRecord> phases_;
  std::vector<TaskEvent> events_;
  std::vector<StepRecord> steps_;
  std::int64_t next_phase_ = 0, next_step_ = 0, dropped_ = 0;
  std::int64_t open_step_ = -1;
  int phases_in_step_ = 0;
  char label_[PhaseRecord::kLabelCapacity] = {};
  bool in_for_each_ = false;
  std::int64_t wave_outer_ = -1;  // inside Wavefront: the phase of the chain that runs (its thread's)
  ChromeTraceWriter* trace_ = nullptr;
};

}  // namespace fps::tasks
