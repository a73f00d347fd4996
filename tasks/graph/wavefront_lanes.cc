#include "tasks/graph/wavefront_lanes.h"

#include <chrono>
#include <climits>
#include <thread>

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#endif

#include "engine/core/error.h"

namespace fps::tasks {

namespace {
std::int64_t NowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}
inline void CpuRelax() {
#if defined(__x86_64__) || defined(__i386__)
  _mm_pause();
#endif
}
}  // namespace

void WavefrontLanes::Reserve(int n, int K) {
  FPS_DEMAND(lanes_ >= 1 && lanes_ <= 256, "wavefront lanes " << lanes_ << " (1 to 256)");
  FPS_DEMAND(K < (1 << (32 - kStepShift)) - 1, "wavefront of " << K << " steps");
  if (n > reserved_n_) {
    line_ = std::make_unique<std::atomic<std::uint32_t>[]>(static_cast<std::size_t>(n));
    // First owners: round robin in item order (re-dealt by the lanes' own adoptions from then on).
    for (int i = 0; i < n; ++i) line_[static_cast<std::size_t>(i)].store(static_cast<std::uint32_t>(i % lanes_));
    reserved_n_ = n;
  }
  scratch_.resize(static_cast<std::size_t>(2 * lanes_ * lanes_));
  if (K > reserved_K_) {
    pending_ = std::make_unique<std::atomic<int>[]>(static_cast<std::size_t>(K));
    reserved_K_ = K;
  }
}

void WavefrontLanes::Begin(int n, int K, engine::WavefrontBody* body, const int* order, int order_n,
                           std::int64_t* cost_ns, bool timing) {
  FPS_DEMAND(n >= 1 && n <= reserved_n_ && n <= order_n && K >= 1 && K <= reserved_K_,
             "wavefront block of " << n << " items, " << K << " steps on lanes reserved for " << reserved_n_ << ", "
                                   << reserved_K_);
  n_ = n;
  K_ = K;
  body_ = body;
  order_ = order;
  order_n_ = order_n;
  cost_ns_ = cost_ns;
  timing_ = timing;
  for (int i = 0; i < reserved_n_; ++i) {  // steps done 0, not running, the owner kept
    auto& w = line_[static_cast<std::size_t>(i)];
    w.store(w.load(std::memory_order_relaxed) & 0xffu, std::memory_order_relaxed);
  }
  for (int k = 0; k < K; ++k) pending_[static_cast<std::size_t>(k)].store(n + 1, std::memory_order_relaxed);
  chains_claimed_.store(0, std::memory_order_relaxed);
  chains_done_.store(0, std::memory_order_relaxed);
  abort_.store(false, std::memory_order_relaxed);
  failed_.store(false, std::memory_order_relaxed);
  error_ = nullptr;
  // The lanes start from the runner's trigger (a flow graph's try_put: a release for what is above).
  joins_done_.store(0, std::memory_order_release);
}

void WavefrontLanes::Fail() noexcept {
  if (!failed_.exchange(true, std::memory_order_acq_rel)) error_ = std::current_exception();
  abort_.store(true, std::memory_order_release);
}

void WavefrontLanes::Done(int s) {
  if (pending_[static_cast<std::size_t>(s)].fetch_sub(1, std::memory_order_acq_rel) != 1) return;
  body_->Join(s);
  joins_done_.store(s + 1, std::memory_order_release);
}

bool WavefrontLanes::TryChain(int lane) {
  (void)lane;
  int c = chains_claimed_.load(std::memory_order_acquire);
  if (c >= K_ || joins_done_.load(std::memory_order_acquire) < c) return false;
  if (!chains_claimed_.compare_exchange_strong(c, c + 1, std::memory_order_acq_rel)) return false;
  {
    TaskScope scope(nested_);  // the chain's nested ForEach makes it the owner until it ends
    body_->Chain(c);
  }
  chains_done_.store(c + 1, std::memory_order_release);
  Done(c);
  return true;
}

void WavefrontLanes::RunItem(int i, int s, int lane) {
  const std::int64_t t0 = timing_ ? NowNs() : 0;
  {
    TaskScope scope(nested_);
    body_->Item(i, s);
  }
  if (timing_) cost_ns_[i] += NowNs() - t0;  // line i's own slot: its items never overlap
  line_[static_cast<std::size_t>(i)].store((static_cast<std::uint32_t>(s + 1) << kStepShift) | static_cast<std::uint32_t>(lane),
                                           std::memory_order_release);
  Done(s);
}

void WavefrontLanes::Run(int lane) noexcept {
  const auto me = static_cast<std::uint32_t>(lane);
  const int n = n_, K = K_;
  int idle = 0;
  int last = -1;  // the line this lane ran last (follow_)
  try {
    while (joins_done_.load(std::memory_order_acquire) < K && !abort_.load(std::memory_order_acquire)) {
      nested_->Help();  // 1. a published nested phase first (help_first_phase.h)
      if (TryChain(lane)) {  // 2.
        idle = 0;
        continue;
      }
      if (follow_ && last >= 0) {  // the line just run, its next step, while its state is in cache
        const int i = last;
        last = -1;
        auto& word = line_[static_cast<std::size_t>(i)];
        std::uint32_t w = word.load(std::memory_order_acquire);
        const int s = static_cast<int>(w >> kStepShift);
        if (!(w & kRunning) && (w & 0xffu) == me && s < K && s <= chains_done_.load(std::memory_order_acquire) &&
            word.compare_exchange_strong(w, w | kRunning, std::memory_order_acq_rel)) {
          idle = 0;
          RunItem(i, s, lane);  // (its step after is not ready: it needs the chain after the next join)
          continue;
        }
      }
      // 3. to 6.: one pass over the slots. Ready steps are the oldest unjoined one (base) or the
      // next: a step s item needs Chain(s − 1), which needs Join(s − 2).
      const int chains = chains_done_.load(std::memory_order_acquire);
      const int base = joins_done_.load(std::memory_order_acquire);
      int own_base = -1, own_later = -1, other = -1, other_s = INT_MAX;
      std::uint32_t other_w = 0;
      int* const count = scratch_.data() + static_cast<std::size_t>(2 * lanes_ * lane);  // base items per lane
      int* const first = count + lanes_;                                                   // and its first
      for (int q = 0; q < lanes_; ++q) count[q] = 0;
      for (int j = 0; j < order_n_; ++j) {
        const int i = order_[j];
        if (i >= n) continue;
        const std::uint32_t w = line_[static_cast<std::size_t>(i)].load(std::memory_order_acquire);
        if (w & kRunning) continue;
        const int s = static_cast<int>(w >> kStepShift);
        if (s >= K || s > chains) continue;  // done, or waits for Chain(s − 1)
        const int o = static_cast<int>(w & 0xffu);
        if (o == lane) {
          if (s == base) {
            own_base = i;
            break;  // 3. wins
          }
          if (own_later < 0) own_later = i;
        } else {
          if (s == base && count[o]++ == 0) first[o] = i;
          if (s < other_s) other = i, other_s = s, other_w = w;
        }
      }
      int i = -1, s = base;
      std::uint32_t w = 0;
      if (own_base >= 0) {  // 3.
        i = own_base;
        w = (static_cast<std::uint32_t>(base) << kStepShift) | me;
      } else {
        int victim = -1;  // 4.: the lane with the most base items waiting, at least 2 of them
        for (int q = 0; q < lanes_; ++q)
          if (q != lane && count[q] >= 2 && (victim < 0 || count[q] > count[victim])) victim = q;
        if (victim >= 0) {
          i = first[victim];
          w = (static_cast<std::uint32_t>(base) << kStepShift) | static_cast<std::uint32_t>(victim);
        } else if (own_later >= 0) {  // 5.
          i = own_later;
          s = base + 1;
          w = (static_cast<std::uint32_t>(s) << kStepShift) | me;
        } else if (other >= 0) {  // 6.
          i = other, s = other_s, w = other_w;
        }
      }
      if (i < 0) {  // 7.
        if (++idle > 512) {
          std::this_thread::yield();
        } else {
          CpuRelax();
        }
        continue;
      }
      auto& word = line_[static_cast<std::size_t>(i)];
      if (!word.compare_exchange_strong(w, (static_cast<std::uint32_t>(s) << kStepShift) | kRunning | me,
                                        std::memory_order_acq_rel))
        continue;  // another lane took it first
      idle = 0;
      if ((w & 0xffu) != me) adoptions_.fetch_add(1, std::memory_order_relaxed);
      RunItem(i, s, lane);
      last = i;
    }
  } catch (...) {
    Fail();
  }
}

void WavefrontLanes::Finish() {
  body_ = nullptr;
  if (failed_.load(std::memory_order_acquire)) {
    std::exception_ptr e = error_;
    error_ = nullptr;
    std::rethrow_exception(e);
  }
}

}  // namespace fps::tasks
