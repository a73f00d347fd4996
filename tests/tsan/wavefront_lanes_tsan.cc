// ThreadSanitizer check of the wavefront lanes' lock-free protocol (tasks/graph/wavefront_lanes.h),
// built only with -DFPS_TSAN_CHECKS=ON (CMakeLists.txt; docs/performance.md §37). No TBB: 4
// std::threads run the 4 lanes of each block at once, so that every ordering the protocol relies
// on is through its own atomics, which TSAN sees (oneTBB is not instrumented). The bodies write
// per-task slots and read their predecessors' (an item its own step before and the chain before,
// a chain the join before and its nested chunks, a join every item of its step): a missing
// happens-before is a reported race, and a wrong order a changed result. 200 blocks, the follow
// rule on in every other one and the cost timing in every third; every block's last join must be
// the first block's (exit 1 otherwise; TSAN exits 66 on a race).
#include <cstdint>
#include <cstdio>
#include <thread>
#include <vector>

#include "tasks/graph/help_first_phase.h"
#include "tasks/graph/wavefront_lanes.h"

namespace {

using namespace fps;

class Body final : public engine::WavefrontBody {
 public:
  Body(int n, int K, engine::ParallelRunner* nested)
      : n_(n), item_(n * K, 0), chain_(K, 0), join_(K, 0), chunk_(kChunks * K, 0), nested_(nested) {}
  void Chain(int k) override {
    const std::int64_t before = k > 0 ? join_[k - 1] : 0;
    nested_->ForEach(kChunks, [&](int c) { chunk_[kChunks * k + c] = 3 * before + c; });
    std::int64_t s = 1;
    for (int c = 0; c < kChunks; ++c) s += chunk_[kChunks * k + c];
    chain_[k] = s % kModulus;
  }
  void Item(int i, int k) override {
    item_[k * n_ + i] = k > 0 ? (7 * item_[(k - 1) * n_ + i] + chain_[k - 1] + i) % kModulus : i + 1;
  }
  void Join(int k) override {
    std::int64_t s = chain_[k];
    for (int i = 0; i < n_; ++i) s = (31 * s + item_[k * n_ + i]) % kModulus;
    join_[k] = s;
  }
  std::int64_t last() const { return join_.back(); }

 private:
  static constexpr int kChunks = 8;
  static constexpr std::int64_t kModulus = 1000000007;
  int n_;
  std::vector<std::int64_t> item_, chain_, join_, chunk_;
  engine::ParallelRunner* nested_;
};

}  // namespace

int main() {
  constexpr int n = 13, K = 40, P = 4, kBlocks = 200;
  tasks::HelpFirstPhase nested(P);
  tasks::WavefrontLanes lanes(P, &nested);
  lanes.Reserve(n, K);
  std::vector<int> order(n);
  for (int j = 0; j < n; ++j) order[j] = (5 * j) % n;  // a permutation (gcd(5, 13) = 1)
  std::vector<std::int64_t> cost(n, 0);
  std::int64_t first = -1;
  for (int b = 0; b < kBlocks; ++b) {
    Body body(n, K, &nested);
    lanes.SetFollow(b % 2 == 0);
    lanes.Begin(n, K, &body, order.data(), n, cost.data(), b % 3 == 0);
    std::vector<std::thread> threads;
    for (int p = 0; p < P; ++p) threads.emplace_back([&lanes, p] { lanes.Run(p); });
    for (std::thread& t : threads) t.join();
    lanes.Finish();
    if (first < 0) first = body.last();
    if (body.last() != first) {
      std::printf("block %d: last join %lld, first block's %lld\n", b, static_cast<long long>(body.last()),
                  static_cast<long long>(first));
      return 1;
    }
  }
  std::printf("%d blocks of %d items x %d steps on %d lanes: the same result, %lld lines adopted\n", kBlocks, n, K, P,
              static_cast<long long>(lanes.adoptions()));
  return 0;
}
