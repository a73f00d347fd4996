#include "tasks/graph/graph_runner.h"

#include <algorithm>
#include <chrono>

#include "engine/core/error.h"
#include "tasks/graph/thread_control.h"

namespace fps::tasks {

namespace flow = oneapi::tbb::flow;

GraphRunner::GraphRunner(int max_n, int threads)
    : max_n_(max_n),
      threads_(threads > 0 ? threads : DefaultThreadCount()),
      parallelism_(oneapi::tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads_)),
      arena_(threads_) {
  // A graph attaches to the arena of the thread that constructs it: build it inside ours.
  arena_.execute([&] {
    graph_ = std::make_unique<flow::graph>();
    start_ = std::make_unique<flow::broadcast_node<flow::continue_msg>>(*graph_);
    for (int i = 0; i < max_n_; ++i) {
      nodes_.push_back(std::make_unique<flow::continue_node<flow::continue_msg>>(
          *graph_, [this, i](const flow::continue_msg&) {
            if (i < n_) {
              nested_.Help();  // a published nested phase first (help_first_phase.h)
              const bool last = started_.fetch_add(1, std::memory_order_relaxed) + 1 == n_;
              {
                TaskScope scope(&nested_);
                (*body_)(i);
              }
              // No task left to start (this one was the last, or came after it): serve the chain.
              if (last || started_.load(std::memory_order_relaxed) >= n_) nested_.HelpWhileActive();
            }
            return flow::continue_msg();
          }));
      flow::make_edge(*start_, *nodes_.back());
    }
    // ForEach's lanes (the default): one node per thread, each claiming the next index until none is
    // left, every index's body served as the per-index node above serves it.
    foreach_start_ = std::make_unique<flow::broadcast_node<flow::continue_msg>>(*graph_);
    for (int t = 0; t < std::min(threads_, max_n_); ++t) {
      foreach_lanes_.push_back(std::make_unique<flow::continue_node<flow::continue_msg>>(
          *graph_, [this](const flow::continue_msg&) {
            for (;;) {
              nested_.Help();  // a published nested phase first, before each index
              const int i = started_.fetch_add(1, std::memory_order_relaxed);
              if (i >= n_) break;
              TaskScope scope(&nested_);
              (*body_)(i);
            }
            nested_.HelpWhileActive();  // no index left to start: serve the chain
            return flow::continue_msg();
          }));
      flow::make_edge(*foreach_start_, *foreach_lanes_.back());
    }
  });
}

// One trigger and one join of a graph in the runner's arena; an exception of a body is rethrown
// after the graph is reset (so that the next trigger starts from clean counters).
void GraphRunner::Trigger(flow::graph& g, flow::broadcast_node<flow::continue_msg>& start) {
  arena_.execute([&] {
    try {
      start.try_put(flow::continue_msg());
      g.wait_for_all();
    } catch (...) {
      g.reset();
      throw;
    }
  });
}

GraphRunner::~GraphRunner() {
  arena_.execute([&] {
    if (lane_graph_) lane_graph_->wait_for_all();
    lane_nodes_.clear();
    lane_start_.reset();
    lane_graph_.reset();
    if (wave_graph_) wave_graph_->wait_for_all();
    wave_nodes_.clear();
    wave_start_.reset();
    wave_graph_.reset();
    if (graph_) graph_->wait_for_all();
    foreach_lanes_.clear();
    foreach_start_.reset();
    nodes_.clear();
    start_.reset();
    graph_.reset();
  });
}

void GraphRunner::ForEach(int n, engine::IndexFunctionRef body) {
  FPS_DEMAND(n <= max_n_, "ForEach over " << n << " items on a graph built for " << max_n_);
  if (n <= 0) return;
  n_ = n;
  body_ = &body;
  started_.store(0, std::memory_order_relaxed);
  try {
    Trigger(*graph_, foreach_lanes_on_ ? *foreach_start_ : *start_);
  } catch (...) {
    body_ = nullptr;
    throw;
  }
  body_ = nullptr;
}


namespace {
std::int64_t NowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}
}  // namespace

void GraphRunner::SetWavefrontPriorities(bool on) { wave_priorities_ = on; }

void GraphRunner::SetWavefrontOrder(const std::vector<int>& order) {
  const int m = static_cast<int>(wave_order_.size());
  FPS_DEMAND(static_cast<int>(order.size()) == m, "order of " << order.size() << " for " << m << " items");
  std::vector<int> seen(order.size(), 0);
  for (int i : order) {
    FPS_DEMAND(i >= 0 && i < m && seen[static_cast<std::size_t>(i)] == 0, "not a permutation: item " << i);
    seen[static_cast<std::size_t>(i)] = 1;
  }
  wave_order_ = order;
  wave_fixed_order_ = true;
}

void GraphRunner::ReserveWavefront(int n, int K) {
  FPS_DEMAND(n >= 1 && n <= max_n_ && K >= 1, "wavefront of " << n << " items (runner of " << max_n_
                                                                << ") over " << K << " steps");
  GrowOrder(n);
  if (wave_lanes_on_) {
    if (!lane_graph_) BuildLanes();
    lanes_.Reserve(n, K);  // no work unless the size is new
    return;
  }
  if (wave_graph_ && n <= wave_n_ && K <= wave_K_ && wave_built_priorities_ == wave_priorities_) return;
  BuildWavefront(std::max(n, wave_n_), std::max(K, wave_K_));
}

void GraphRunner::GrowOrder(int n) {
  if (n <= static_cast<int>(wave_order_.size())) return;
  wave_order_.resize(static_cast<std::size_t>(n));
  for (int j = 0; j < n; ++j) wave_order_[static_cast<std::size_t>(j)] = j;
  wave_cost_ns_.assign(static_cast<std::size_t>(n), 0);
  wave_sort_scratch_.resize(static_cast<std::size_t>(n));
  wave_fixed_order_ = false;
}

void GraphRunner::BuildLanes() {
  arena_.execute([&] {
    lane_graph_ = std::make_unique<flow::graph>();
    lane_start_ = std::make_unique<flow::broadcast_node<flow::continue_msg>>(*lane_graph_);
    for (int p = 0; p < threads_; ++p) {
      lane_nodes_.push_back(std::make_unique<flow::continue_node<flow::continue_msg>>(
          *lane_graph_, [this, p](const flow::continue_msg&) {
            lanes_.Run(p);
            return flow::continue_msg();
          }));
      flow::make_edge(*lane_start_, *lane_nodes_.back());
    }
  });
}

void GraphRunner::BuildWavefront(int n, int K) {
  arena_.execute([&] {
    if (wave_graph_) wave_graph_->wait_for_all();
    wave_nodes_.clear();
    wave_start_.reset();
    wave_graph_ = std::make_unique<flow::graph>();
    wave_start_ = std::make_unique<flow::broadcast_node<flow::continue_msg>>(*wave_graph_);
    using Node = flow::continue_node<flow::continue_msg>;
    const bool prio = wave_priorities_;
    // Higher runs first: chains and joins above every item, items of earlier steps above later
    // ones, within a step slot 0 (the heaviest item) first.
    const auto top = static_cast<flow::node_priority_t>(1 + static_cast<std::size_t>(K) * n);
    auto item_priority = [&](int j, int k) {
      return static_cast<flow::node_priority_t>(1 + static_cast<std::size_t>(K - 1 - k) * n + (n - 1 - j));
    };
    auto make = [&](auto body, flow::node_priority_t p) {
      return prio ? std::make_unique<Node>(*wave_graph_, body, p) : std::make_unique<Node>(*wave_graph_, body);
    };
    wave_nodes_.reserve(static_cast<std::size_t>(K) * (n + 2));
    for (int k = 0; k < K; ++k)
      for (int j = 0; j < n; ++j)
        wave_nodes_.push_back(make(
            [this, j, k](const flow::continue_msg&) {
              WaveItem(j, k);
              return flow::continue_msg();
            },
            item_priority(j, k)));
    for (int k = 0; k < K; ++k)
      wave_nodes_.push_back(make(
          [this, k](const flow::continue_msg&) {
            WaveChain(k);
            return flow::continue_msg();
          },
          top));
    for (int k = 0; k < K; ++k)
      wave_nodes_.push_back(make(
          [this, k](const flow::continue_msg&) {
            if (k < active_K_) wave_body_->Join(k);
            return flow::continue_msg();
          },
          top));
    auto item = [&](int j, int k) -> Node& { return *wave_nodes_[static_cast<std::size_t>(k) * n + j]; };
    auto chain = [&](int k) -> Node& { return *wave_nodes_[static_cast<std::size_t>(K) * n + k]; };
    auto join = [&](int k) -> Node& { return *wave_nodes_[static_cast<std::size_t>(K) * (n + 1) + k]; };
    flow::make_edge(*wave_start_, chain(0));
    for (int k = 0; k < K; ++k) {
      for (int j = 0; j < n; ++j) {
        if (k == 0) {
          flow::make_edge(*wave_start_, item(j, 0));
        } else {
          flow::make_edge(item(j, k - 1), item(j, k));
          flow::make_edge(chain(k - 1), item(j, k));
        }
        flow::make_edge(item(j, k), join(k));
      }
      flow::make_edge(chain(k), join(k));
      if (k + 1 < K) flow::make_edge(join(k), chain(k + 1));
    }
  });
  wave_n_ = n;
  wave_K_ = K;
  wave_built_priorities_ = wave_priorities_;
  wave_started_ = std::make_unique<std::atomic<int>[]>(static_cast<std::size_t>(K));
  wave_done_ = std::make_unique<std::atomic<int>[]>(static_cast<std::size_t>(K));
  GrowOrder(n);
}

void GraphRunner::WaveItem(int j, int k) {
  if (k >= active_K_) return;
  const int i = wave_order_[static_cast<std::size_t>(j)];
  if (i >= active_n_) {  // an item beyond this block's n: counts as begun and ended at once
    wave_started_[k].fetch_add(1, std::memory_order_relaxed);
    wave_done_[k].fetch_add(1, std::memory_order_acq_rel);
    return;
  }
  nested_.Help();  // a published nested phase first (help_first_phase.h)
  wave_started_[k].fetch_add(1, std::memory_order_relaxed);
  const std::int64_t t0 = wave_timing_ ? NowNs() : 0;
  {
    TaskScope scope(&nested_);
    wave_body_->Item(i, k);
  }
  if (wave_timing_) wave_cost_ns_[static_cast<std::size_t>(i)] += NowNs() - t0;  // item i's own slot
  wave_done_[k].fetch_add(1, std::memory_order_acq_rel);
  // While the chain of step c runs, the ready items are those of step c whose step c − 1 is done:
  // serve the chain as long as every one of them has begun.
  const int n = wave_n_;
  nested_.HelpWhileActiveAnd([this, n] {
    const int c = wave_chain_step_.load(std::memory_order_acquire);
    if (c < 0) return false;
    const int released = c == 0 ? n : wave_done_[c - 1].load(std::memory_order_acquire);
    return released <= wave_started_[c].load(std::memory_order_acquire);
  });
}

void GraphRunner::WaveChain(int k) {
  if (k >= active_K_) return;
  wave_chain_step_.store(k, std::memory_order_release);
  struct Clear {
    std::atomic<int>* step;
    ~Clear() { step->store(-1, std::memory_order_release); }
  } clear{&wave_chain_step_};
  TaskScope scope(&nested_);  // the chain's nested ForEach makes it the owner until it ends
  wave_body_->Chain(k);
}

void GraphRunner::Wavefront(int n, int K, engine::WavefrontBody& body) {
  if (n <= 0 || K <= 0) return;
  ReserveWavefront(n, K);  // no work unless the size, the mode or the priority setting is new
  wave_timing_ = !wave_fixed_order_ && wave_blocks_++ % 8 == 0;
  if (wave_lanes_on_) {
    lanes_.Begin(n, K, &body, wave_order_.data(), static_cast<int>(wave_order_.size()), wave_cost_ns_.data(),
                 wave_timing_);
    Trigger(*lane_graph_, *lane_start_);  // the lanes keep a task's exception: Finish rethrows it
    lanes_.Finish();
  } else {
    active_n_ = n;
    active_K_ = K;
    wave_body_ = &body;
    for (int k = 0; k < wave_K_; ++k) {
      wave_started_[k].store(0, std::memory_order_relaxed);
      wave_done_[k].store(0, std::memory_order_relaxed);
    }
    wave_chain_step_.store(-1, std::memory_order_relaxed);
    try {
      Trigger(*wave_graph_, *wave_start_);
    } catch (...) {
      wave_body_ = nullptr;
      throw;
    }
    wave_body_ = nullptr;
  }
  if (wave_timing_) {
    // Heaviest first, ties by index; items beyond n keep their cost 0 and sort last.
    auto& o = wave_sort_scratch_;
    const int m = static_cast<int>(wave_order_.size());
    for (int j = 0; j < m; ++j) o[static_cast<std::size_t>(j)] = j;
    std::sort(o.begin(), o.end(), [this](int a, int b) {
      const std::int64_t ca = wave_cost_ns_[static_cast<std::size_t>(a)], cb = wave_cost_ns_[static_cast<std::size_t>(b)];
      return ca != cb ? ca > cb : a < b;
    });
    wave_order_.swap(o);
    std::fill(wave_cost_ns_.begin(), wave_cost_ns_.end(), 0);
  }
}

}  // namespace fps::tasks
