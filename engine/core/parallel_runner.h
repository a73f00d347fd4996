#pragma once
// The seam between the numerics (engine/, no TBB) and the runtime (tasks/): a coupled step calls
// ForEach over its lines; the serial runner loops, the oneTBB runner (tasks/graph/graph_runner.h)
// triggers a flow graph with one node per index, built once per run. Every body writes only its own
// index's slots, and reductions are done by the caller afterwards in index order, so results are
// identical for every runner and thread count.
#include <type_traits>
#include <utility>

namespace fps::engine {

// A non-owning reference to a callable `void(int)`: no allocation, valid while the callable lives.
class IndexFunctionRef {
 public:
  template <class F, class = std::enable_if_t<!std::is_same_v<std::decay_t<F>, IndexFunctionRef>>>
  IndexFunctionRef(F&& f)  // NOLINT(google-explicit-constructor): used like std::function
      : object_(const_cast<void*>(static_cast<const void*>(&f))),
        call_([](void* o, int i) { (*static_cast<std::remove_reference_t<F>*>(o))(i); }) {}
  void operator()(int i) const { call_(object_, i); }

 private:
  void* object_;
  void (*call_)(void*, int);
};

// K consecutive steps of a pipelined scheme as ONE dependency graph, without a barrier per step (the
// wavefront, docs/performance.md §36). Step k (0 <= k < K) has a chain task Chain(k), n item tasks
// Item(i, k) and a join Join(k), with exactly these dependencies:
//   Item(i, k) after Item(i, k − 1) and Chain(k − 1);   Chain(k) after Join(k − 1);
//   Join(k) after Chain(k) and every Item(., k).
// (The pipelined weak coupling: Chain(k) integrates the hull one step ahead, Item(i, k) advances
// line i, Join(k) reduces the line loads the next chain needs: weak_coupling.h.) So item i may run
// step k + 1 while other items are still on step k, and Chain(k) overlaps the items of step k.
// Every task writes only what the ones that depend on it read; the results are those of the serial
// order below for every runner and thread count.
class WavefrontBody {
 public:
  virtual void Chain(int k) = 0;
  virtual void Item(int i, int k) = 0;
  virtual void Join(int k) = 0;

 protected:
  ~WavefrontBody() = default;
};

class ParallelRunner {
 public:
  virtual ~ParallelRunner() = default;
  // Calls body(i) for every i in [0, n), in any order and possibly concurrently; returns when all
  // have finished. n never exceeds the size the runner was built for (see the implementations).
  virtual void ForEach(int n, IndexFunctionRef body) = 0;
  // Threads the runner may use (1 for the serial runner).
  virtual int threads() const = 0;
  // A runner for NESTED phases: its ForEach may be called from inside a body of this runner's
  // ForEach (by one body at a time), and outside any phase, and then runs its indices on the
  // calling thread and on the threads of this runner that start their next task meanwhile (or
  // none: nullptr, and the caller runs such work on a SerialRunner). The pipelined weak coupling's
  // hull runs its members' chunks on it inside the line phase (docs/performance.md §33).
  virtual ParallelRunner* Nested() { return nullptr; }
  // Runs the K-step graph above over n items (1 <= n <= the runner's size, K >= 1) and returns when
  // every task has finished; an exception of a task is rethrown after the graph stopped (tasks that
  // depend on the failed one do not run). The default is the reference order: for each k, Chain(k),
  // Item(0..n−1, k), Join(k), on the calling thread. A runner with a graph of its own (GraphRunner)
  // builds it once per (n, K) in ReserveWavefront, which a caller makes before its time loop so
  // that no step allocates (the first Wavefront call of a new size reserves it otherwise).
  virtual void Wavefront(int n, int K, WavefrontBody& body) {
    for (int k = 0; k < K; ++k) {
      body.Chain(k);
      for (int i = 0; i < n; ++i) body.Item(i, k);
      body.Join(k);
    }
  }
  virtual void ReserveWavefront(int /*n*/, int /*K*/) {}
};

// The reference schedule: index order on the calling thread.
class SerialRunner final : public ParallelRunner {
 public:
  void ForEach(int n, IndexFunctionRef body) override {
    for (int i = 0; i < n; ++i) body(i);
  }
  int threads() const override { return 1; }
};

}  // namespace fps::engine
