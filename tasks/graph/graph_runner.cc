#include "tasks/graph/graph_runner.h"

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
  });
}

GraphRunner::~GraphRunner() {
  arena_.execute([&] {
    if (graph_) graph_->wait_for_all();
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
  arena_.execute([&] {
    try {
      start_->try_put(flow::continue_msg());
      graph_->wait_for_all();
    } catch (...) {
      graph_->reset();
      throw;
    }
  });
  body_ = nullptr;
}

}  // namespace fps::tasks
