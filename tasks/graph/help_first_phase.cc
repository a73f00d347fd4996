#include "tasks/graph/help_first_phase.h"

#include <thread>

#include "engine/core/error.h"

namespace fps::tasks {

namespace {
// The phase whose outer task this thread runs (TaskBegin), and the one whose chain it owns.
thread_local const HelpFirstPhase* tls_in_task = nullptr;
thread_local const HelpFirstPhase* tls_owner = nullptr;
}  // namespace

void HelpFirstPhase::TaskBegin() noexcept { tls_in_task = this; }

void HelpFirstPhase::TaskEnd() noexcept {
  tls_in_task = nullptr;
  if (tls_owner == this) {
    tls_owner = nullptr;
    active_.store(false, std::memory_order_release);
  }
}

void HelpFirstPhase::Yield() noexcept { std::this_thread::yield(); }

void HelpFirstPhase::HelpWhileActive() noexcept {
  // Between the chain's stages (its serial parts, ~1-20 µs) nothing is published: spin, and yield
  // after a while, so that a preempted owner gets the core back on a loaded machine.
  for (int idle = 0; active_.load(std::memory_order_acquire);) {
    if (RunOne(true)) {
      idle = 0;
    } else if (++idle > 512) {
      std::this_thread::yield();
    }
  }
}

bool HelpFirstPhase::RunOne(bool helper) noexcept {
  std::uint64_t v = next_.load(std::memory_order_acquire);
  for (;;) {
    const std::uint32_t k = static_cast<std::uint32_t>(v);
    // The idle word's index exceeds every n, so it needs no test of its own.
    const int n = n_.load(std::memory_order_relaxed);
    if (k >= static_cast<std::uint32_t>(n)) return false;
    const engine::IndexFunctionRef* body = body_.load(std::memory_order_relaxed);
    // Success means next_ still held (g, k): n and body were generation g's (header comment).
    if (next_.compare_exchange_weak(v, v + 1, std::memory_order_acq_rel, std::memory_order_acquire)) {
      try {
        (*body)(static_cast<int>(k));
      } catch (...) {
        if (!failed_.exchange(true, std::memory_order_acq_rel)) error_ = std::current_exception();
      }
      if (helper) helped_.fetch_add(1, std::memory_order_relaxed);
      done_.fetch_add(1, std::memory_order_acq_rel);
      return true;
    }
  }
}

void HelpFirstPhase::ForEach(int n, engine::IndexFunctionRef body) {
  FPS_DEMAND(!in_phase_, "a nested phase started from inside another one");
  if (n <= 0) return;
  in_phase_ = true;
  if (tls_in_task == this && tls_owner != this) {  // inside an outer task: it owns the chain now
    tls_owner = this;
    active_.store(true, std::memory_order_release);
  }
  ++generation_;
  done_.store(0, std::memory_order_relaxed);
  n_.store(n, std::memory_order_relaxed);
  body_.store(&body, std::memory_order_relaxed);
  next_.store(static_cast<std::uint64_t>(generation_) << 32, std::memory_order_release);
  while (RunOne(false)) {
  }
  // Every index is claimed; wait for the ones other threads are running (a chunk is a few µs, but
  // a preempted helper can hold one for a time slice, so yield after a short spin).
  for (int spins = 0; done_.load(std::memory_order_acquire) < n; ++spins)
    if (spins > 256) std::this_thread::yield();
  next_.store((static_cast<std::uint64_t>(generation_) << 32) | kIdleIndex, std::memory_order_release);
  body_.store(nullptr, std::memory_order_relaxed);
  in_phase_ = false;
  if (failed_.load(std::memory_order_acquire)) {
    failed_.store(false, std::memory_order_relaxed);
    std::exception_ptr e = error_;
    error_ = nullptr;
    std::rethrow_exception(e);
  }
}

}  // namespace fps::tasks
