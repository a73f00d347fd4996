#include "tasks/partition/partitioned_runner.h"

#include <algorithm>

#include "engine/core/error.h"
#include "tasks/graph/thread_control.h"

namespace fps::tasks {

namespace flow = oneapi::tbb::flow;

namespace {
int ResolveThreads(int threads) { return threads > 0 ? threads : DefaultThreadCount(); }
}  // namespace

PartitionedRunner::PartitionedRunner(int max_n, int threads, PartitionOptions options)
    : max_n_(max_n),
      threads_(ResolveThreads(threads)),
      options_(options),
      // One node per possible group: every node is spawned by every ForEach, so no spare ones.
      max_groups_(options.strategy == Strategy::kPerIndex ? NumChunks(std::max(1, max_n), std::max(1, options.grain))
                                                          : std::min(max_n, ResolveThreads(threads))),
      lpt_(max_n, std::max(1, ResolveThreads(threads))),
      parallelism_(oneapi::tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads_)),
      arena_(threads_) {
  FPS_DEMAND(max_n_ >= 1, "max_n " << max_n_);
  FPS_DEMAND(options_.grain >= 1 && options_.rebalance_every >= 1 && options_.cost_window >= 1,
             "grain " << options_.grain << " rebalance_every " << options_.rebalance_every << " cost_window "
                      << options_.cost_window);
  assignment_.Reserve(max_n_, max_groups_);
  costs_.assign(static_cast<std::size_t>(max_n_), 1.0);
  // A graph attaches to the arena of the thread that constructs it: build it inside ours.
  arena_.execute([&] {
    graph_ = std::make_unique<flow::graph>();
    start_ = std::make_unique<flow::broadcast_node<flow::continue_msg>>(*graph_);
    for (int g = 0; g < max_groups_; ++g) {
      nodes_.push_back(std::make_unique<flow::continue_node<flow::continue_msg>>(
          *graph_, [this, g](const flow::continue_msg&) {
            const int groups = assignment_.groups();
            if (g < groups) {
              started_.fetch_add(1, std::memory_order_relaxed);
              for (int i : assignment_.group(g)) {
                nested_.Help();  // a published nested phase first (help_first_phase.h)
                TaskScope scope(&nested_);
                (*body_)(i);
              }
              // No group left to start: serve the chain while it runs.
              if (started_.load(std::memory_order_relaxed) >= groups) nested_.HelpWhileActive();
            }
            return flow::continue_msg();
          }));
      flow::make_edge(*start_, *nodes_.back());
    }
  });
}

PartitionedRunner::~PartitionedRunner() {
  arena_.execute([&] {
    if (graph_) graph_->wait_for_all();
    nodes_.clear();
    start_.reset();
    graph_.reset();
  });
}

void PartitionedRunner::SetCostSource(const TaskRecorder* recorder) {
  FPS_DEMAND(recorder == nullptr || recorder->max_n() >= max_n_,
             "cost source records " << recorder->max_n() << " indices, runner takes " << max_n_);
  FPS_DEMAND(recorder == nullptr || options_.cost_window <= recorder->phase_capacity(),
             "cost window " << options_.cost_window << " exceeds the recorder's " << recorder->phase_capacity()
                            << " phases");
  source_ = recorder;
  if (source_ != nullptr) {
    // Size the statistics now, so the first rebalance does not allocate mid-run.
    const std::size_t m = static_cast<std::size_t>(source_->max_n());
    stats_.mean_ns.resize(m);
    stats_.max_ns.resize(m);
    stats_.count.resize(m);
  }
  since_rebalance_ = 0;
}

void PartitionedRunner::SetCosts(std::span<const double> costs) {
  FPS_DEMAND(static_cast<int>(costs.size()) <= max_n_, costs.size() << " costs for a runner of " << max_n_);
  std::fill(costs_.begin(), costs_.end(), 1.0);
  std::copy(costs.begin(), costs.end(), costs_.begin());
  dirty_ = true;
}

bool PartitionedRunner::ShapeCosts(int n) {
  // The mean body time per index over the recorder's last cost_window finished phases of n indices
  // (newest first): a step may run phases of other sizes (the hull's strip chunks besides the
  // lines), whose indices are other work. No allocation: costs_ holds max_n values.
  int found = 0;
  std::fill(costs_.begin(), costs_.begin() + n, 0.0);
  for (std::int64_t seq = source_->phases_started() - 1; seq >= source_->oldest_phase() && found < options_.cost_window;
       --seq) {
    const PhaseRecord* p = source_->phase(seq);
    if (p == nullptr || p->state != PhaseState::kDone || p->n != n) continue;
    const std::span<const TaskEvent> ev = source_->events(seq);
    for (int i = 0; i < n; ++i) costs_[i] += static_cast<double>(ev[i].duration_ns());
    ++found;
  }
  if (found == 0) {
    std::fill(costs_.begin(), costs_.begin() + n, 1.0);
    return false;
  }
  for (int i = 0; i < n; ++i) costs_[i] /= found;
  return true;
}

void PartitionedRunner::Prepare(int n) {
  const bool lpt = options_.strategy == Strategy::kLpt;
  const bool rebalance_due = since_rebalance_ >= options_.rebalance_every;
  if (lpt && source_ != nullptr && (rebalance_due || n != assigned_n_)) {
    // A rebalance, or a phase of another size than the last: its own shape's costs.
    if (ShapeCosts(n) && rebalance_due) ++rebalances_;
    dirty_ = true;
    if (rebalance_due) since_rebalance_ = 0;
  } else if (lpt && source_ != nullptr && rebalance_due) {
    since_rebalance_ = 0;
  }
  ++since_rebalance_;
  if (!dirty_ && n == assigned_n_) return;
  switch (options_.strategy) {
    case Strategy::kPerIndex: AssignPerIndex(n, options_.grain, &assignment_); break;
    case Strategy::kStaticBlocks: AssignStaticBlocks(n, threads_, options_.grain, &assignment_); break;
    case Strategy::kRoundRobin: AssignRoundRobin(n, threads_, options_.grain, &assignment_); break;
    case Strategy::kLpt:
      lpt_.Assign(std::span<const double>(costs_).first(static_cast<std::size_t>(n)), threads_, options_.grain,
                  &assignment_);
      break;
  }
  FPS_DEMAND(assignment_.groups() <= max_groups_, assignment_.groups() << " groups, " << max_groups_ << " nodes");
  assigned_n_ = n;
  dirty_ = false;
}

void PartitionedRunner::ForEach(int n, engine::IndexFunctionRef body) {
  FPS_DEMAND(n <= max_n_, "ForEach over " << n << " items on a runner built for " << max_n_);
  if (n <= 0) return;
  Prepare(n);
  body_ = &body;
  started_.store(0, std::memory_order_relaxed);
  arena_.execute([&] {
    try {
      start_->try_put(flow::continue_msg());
      graph_->wait_for_all();
    } catch (...) {
      graph_->reset();
      body_ = nullptr;
      throw;
    }
  });
  body_ = nullptr;
}

}  // namespace fps::tasks
