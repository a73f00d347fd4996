#include "tasks/observe/task_recorder.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>

#include <oneapi/tbb/task_arena.h>

#include "engine/core/error.h"
#include "tasks/observe/chrome_trace_writer.h"

namespace fps::tasks {

namespace {

std::int64_t SteadyNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

// The arena slot of the running thread: 0 is the thread that entered the arena (the caller), workers
// 1..P-1. Outside any arena (serial runner on a thread that never touched oneTBB) oneTBB reports a
// negative value: slot 0.
int ThreadSlot() {
  const int s = oneapi::tbb::this_task_arena::current_thread_index();
  return s < 0 ? 0 : s;
}

}  // namespace

TaskRecorder::TaskRecorder(engine::ParallelRunner* inner, int max_n, int phase_capacity)
    : inner_(inner),
      nested_inner_(inner != nullptr ? inner->Nested() : nullptr),
      max_n_(max_n),
      capacity_(phase_capacity),
      epoch_ns_(SteadyNs()) {
  FPS_DEMAND(inner_ != nullptr, "TaskRecorder needs a runner to wrap");
  FPS_DEMAND(max_n_ >= 1 && capacity_ >= 1, "max_n " << max_n_ << " phase_capacity " << capacity_);
  phases_.resize(static_cast<std::size_t>(capacity_));
  steps_.resize(static_cast<std::size_t>(capacity_));
  events_.resize(static_cast<std::size_t>(capacity_) * static_cast<std::size_t>(max_n_));
  if (nested_inner_ != nullptr) {
    // A pipelined WkC step runs 5 nested phases inside its one outer phase (the accept beside the
    // time-only loads, then the hull's 4 RK4 stages): room for 8.
    constexpr int kNestedPerPhase = 8;
    nested_.owner_ = this;
    // A nested phase may be wider than the outer one (the radiation blocks beside every model).
    constexpr int kNestedMinWidth = 64;
    nested_.capacity_ = kNestedPerPhase * capacity_;
    nested_.max_n_ = std::max(max_n_, kNestedMinWidth);
    nested_.phases_.resize(static_cast<std::size_t>(nested_.capacity_));
    nested_.events_.resize(static_cast<std::size_t>(nested_.capacity_) * static_cast<std::size_t>(nested_.max_n_));
  }
}

// Runs on the thread that calls it (inside an outer body, or between outer phases); each index
// writes its own event slot; the outer join publishes everything to the readers.
void TaskRecorder::NestedRecorder::ForEach(int n, engine::IndexFunctionRef body) {
  TaskRecorder& o = *owner_;
  FPS_DEMAND(n <= max_n_, "nested ForEach over " << n << " items on a recorder built for " << max_n_);
  if (n <= 0) return;
  const std::int64_t seq = next_++;
  NestedPhaseRecord& p = phases_[static_cast<std::size_t>(seq % capacity_)];
  p.seq = seq;
  p.outer_phase = !o.in_for_each_ ? -1 : o.wave_outer_ >= 0 ? o.wave_outer_ : o.next_phase_ - 1;
  p.n = n;
  p.slot = ThreadSlot();
  p.state = PhaseState::kRunning;
  TaskEvent* ev = events_.data() + static_cast<std::size_t>(seq % capacity_) * static_cast<std::size_t>(max_n_);
  std::fill(ev, ev + n, TaskEvent{});
  p.begin_ns = o.NowNs();
  try {
    o.nested_inner_->ForEach(n, [&](int i) {
      TaskEvent& e = ev[i];
      e.slot = ThreadSlot();
      e.start_ns = o.NowNs();
      body(i);
      e.end_ns = o.NowNs();
    });
  } catch (...) {
    p.end_ns = o.NowNs();
    p.state = PhaseState::kFailed;
    throw;
  }
  p.end_ns = o.NowNs();
  p.state = PhaseState::kDone;
}

const NestedPhaseRecord* TaskRecorder::nested_phase(std::int64_t seq) const {
  if (seq < oldest_nested() || seq >= nested_.next_) return nullptr;
  return &nested_.phases_[static_cast<std::size_t>(seq % nested_.capacity_)];
}

std::span<const TaskEvent> TaskRecorder::nested_events(std::int64_t seq) const {
  const NestedPhaseRecord* p = nested_phase(seq);
  if (p == nullptr) return {};
  return std::span<const TaskEvent>(nested_.events_.data() + static_cast<std::size_t>(seq % nested_.capacity_) *
                                                                 static_cast<std::size_t>(nested_.max_n_),
                                    static_cast<std::size_t>(p->n));
}

TaskRecorder::~TaskRecorder() = default;

std::int64_t TaskRecorder::NowNs() const { return SteadyNs() - epoch_ns_; }

void TaskRecorder::SetPhaseLabel(std::string_view label) {
  const std::size_t len = std::min(label.size(), static_cast<std::size_t>(PhaseRecord::kLabelCapacity - 1));
  std::memcpy(label_, label.data(), len);
  label_[len] = '\0';
}

void TaskRecorder::FlushBeforeOverwrite() {
  if (next_phase_ < capacity_) return;
  const std::int64_t victim = next_phase_ - capacity_;
  if (trace_ != nullptr && trace_->next_phase() <= victim) trace_->Flush(*this);
  if (trace_ == nullptr || trace_->next_phase() <= victim) ++dropped_;
}

void TaskRecorder::ForEach(int n, engine::IndexFunctionRef body) {
  FPS_DEMAND(!in_for_each_, "TaskRecorder::ForEach called from inside one of its own bodies");
  FPS_DEMAND(n <= max_n_, "ForEach over " << n << " items on a recorder built for " << max_n_);
  if (n <= 0) return;
  FlushBeforeOverwrite();
  const std::int64_t seq = next_phase_++;
  PhaseRecord& p = PhaseSlot(seq);
  p.seq = seq;
  p.step = open_step_;
  p.index_in_step = open_step_ >= 0 ? phases_in_step_++ : static_cast<int>(std::min<std::int64_t>(seq, 1 << 30));
  p.n = n;
  p.state = PhaseState::kRunning;
  std::memcpy(p.label, label_, sizeof(label_));
  TaskEvent* ev = EventSlots(seq);
  std::fill(ev, ev + n, TaskEvent{});
  in_for_each_ = true;
  p.begin_ns = NowNs();
  try {
    // Each body writes only its own slot ev[i]: no synchronisation needed; the inner runner's join
    // (wait_for_all / end of loop) publishes the writes to this thread.
    inner_->ForEach(n, [&](int i) {
      TaskEvent& e = ev[i];
      e.slot = ThreadSlot();
      e.start_ns = NowNs();
      body(i);
      e.end_ns = NowNs();
    });
  } catch (...) {
    p.end_ns = NowNs();
    p.state = PhaseState::kFailed;
    in_for_each_ = false;
    throw;
  }
  p.end_ns = NowNs();
  p.state = PhaseState::kDone;
  in_for_each_ = false;
}

void TaskRecorder::Wavefront(int n, int K, engine::WavefrontBody& body) {
  FPS_DEMAND(!in_for_each_, "TaskRecorder::Wavefront called from inside one of its own bodies");
  FPS_DEMAND(n + 1 <= max_n_ && K <= capacity_,
             "wavefront of " << n << " items over " << K << " steps on a recorder of " << max_n_ << " x " << capacity_);
  if (n <= 0 || K <= 0) return;
  std::int64_t base = -1;
  for (int k = 0; k < K; ++k) {
    FlushBeforeOverwrite();
    const std::int64_t seq = next_phase_++;
    if (k == 0) base = seq;
    PhaseRecord& p = PhaseSlot(seq);
    p.seq = seq;
    p.step = open_step_;
    p.index_in_step = open_step_ >= 0 ? phases_in_step_++ : static_cast<int>(std::min<std::int64_t>(seq, 1 << 30));
    p.n = n + 1;
    p.state = PhaseState::kRunning;
    std::snprintf(p.label, sizeof p.label, "wavefront");
    TaskEvent* ev = EventSlots(seq);
    std::fill(ev, ev + n + 1, TaskEvent{});
  }
  // Each task writes only its own event slot; Chain(k) sets wave_outer_ on its own thread for the
  // nested phases it starts (chains run one at a time), and the block's join publishes the slots.
  class Recording final : public engine::WavefrontBody {
   public:
    Recording(TaskRecorder* r, engine::WavefrontBody* b, std::int64_t base) : r_(r), b_(b), base_(base) {}
    void Chain(int k) override {
      TaskEvent& e = r_->EventSlots(base_ + k)[0];
      e.slot = ThreadSlot();
      e.start_ns = r_->NowNs();
      r_->wave_outer_ = base_ + k;
      b_->Chain(k);
      r_->wave_outer_ = -1;
      e.end_ns = r_->NowNs();
    }
    void Item(int i, int k) override {
      TaskEvent& e = r_->EventSlots(base_ + k)[i + 1];
      e.slot = ThreadSlot();
      e.start_ns = r_->NowNs();
      b_->Item(i, k);
      e.end_ns = r_->NowNs();
    }
    void Join(int k) override { b_->Join(k); }

   private:
    TaskRecorder* r_;
    engine::WavefrontBody* b_;
    std::int64_t base_;
  } rec(this, &body, base);
  in_for_each_ = true;
  auto close = [&](PhaseState ok) {
    for (int k = 0; k < K; ++k) {
      PhaseRecord& p = PhaseSlot(base + k);
      const TaskEvent* ev = EventSlots(base + k);
      std::int64_t b = -1, e = -1;
      bool all = true;
      for (int i = 0; i <= n; ++i) {
        if (ev[i].start_ns > 0 && (b < 0 || ev[i].start_ns < b)) b = ev[i].start_ns;
        e = std::max(e, ev[i].end_ns);
        all = all && ev[i].done();
      }
      p.begin_ns = b < 0 ? NowNs() : b;
      p.end_ns = e < 0 ? p.begin_ns : e;
      p.state = all && ok == PhaseState::kDone ? PhaseState::kDone : PhaseState::kFailed;
    }
    in_for_each_ = false;
    wave_outer_ = -1;
  };
  try {
    inner_->Wavefront(n, K, rec);
  } catch (...) {
    close(PhaseState::kFailed);
    throw;
  }
  close(PhaseState::kDone);
}

void TaskRecorder::BeginStep() {
  FPS_DEMAND(open_step_ < 0, "BeginStep while step " << open_step_ << " is open");
  if (next_step_ >= capacity_ && trace_ != nullptr && trace_->next_step() <= next_step_ - capacity_)
    trace_->Flush(*this);
  const std::int64_t seq = next_step_++;
  StepRecord& s = steps_[static_cast<std::size_t>(seq % capacity_)];
  s.seq = seq;
  s.first_phase = s.end_phase = next_phase_;
  s.end_ns = -1;
  open_step_ = seq;
  phases_in_step_ = 0;
  s.begin_ns = NowNs();
}

void TaskRecorder::EndStep() {
  FPS_DEMAND(open_step_ >= 0, "EndStep without BeginStep");
  StepRecord& s = steps_[static_cast<std::size_t>(open_step_ % capacity_)];
  s.end_ns = NowNs();
  s.end_phase = next_phase_;
  open_step_ = -1;
}

const PhaseRecord* TaskRecorder::phase(std::int64_t seq) const {
  if (seq < oldest_phase() || seq >= next_phase_) return nullptr;
  return &phases_[static_cast<std::size_t>(seq % capacity_)];
}

const StepRecord* TaskRecorder::step(std::int64_t seq) const {
  if (seq < oldest_step() || seq >= next_step_) return nullptr;
  return &steps_[static_cast<std::size_t>(seq % capacity_)];
}

std::span<const TaskEvent> TaskRecorder::events(std::int64_t seq) const {
  const PhaseRecord* p = phase(seq);
  if (p == nullptr) return {};
  return std::span<const TaskEvent>(
      events_.data() + static_cast<std::size_t>(seq % capacity_) * static_cast<std::size_t>(max_n_),
      static_cast<std::size_t>(p->n));
}

// mean_i = (1/c_i) Σ_{phases p in window, i < n_p} (end − start)_{p,i}, max likewise; the window is
// the k newest phases in state kDone (running or failed phases are skipped, not counted).
void TaskRecorder::IndexCosts(int k, IndexCostStats* stats) const {
  FPS_DEMAND(k >= 1 && k <= capacity_, "cost window " << k << " outside [1, " << capacity_ << "]");
  const std::size_t m = static_cast<std::size_t>(max_n_);
  stats->mean_ns.resize(m);
  stats->max_ns.resize(m);
  stats->count.resize(m);
  std::fill(stats->mean_ns.begin(), stats->mean_ns.end(), 0.0);
  std::fill(stats->max_ns.begin(), stats->max_ns.end(), 0.0);
  std::fill(stats->count.begin(), stats->count.end(), 0);
  stats->phases = 0;
  for (std::int64_t seq = next_phase_ - 1; seq >= oldest_phase() && stats->phases < k; --seq) {
    const PhaseRecord& p = phases_[static_cast<std::size_t>(seq % capacity_)];
    if (p.state != PhaseState::kDone) continue;
    ++stats->phases;
    const std::span<const TaskEvent> ev = events(seq);
    for (int i = 0; i < p.n; ++i) {
      const double d = static_cast<double>(ev[i].duration_ns());
      stats->mean_ns[i] += d;
      stats->max_ns[i] = std::max(stats->max_ns[i], d);
      ++stats->count[i];
    }
  }
  for (std::size_t i = 0; i < m; ++i)
    if (stats->count[i] > 0) stats->mean_ns[i] /= stats->count[i];
}

}  // namespace fps::tasks
