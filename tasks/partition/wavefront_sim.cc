#include "tasks/partition/wavefront_sim.h"

#include <algorithm>
#include <limits>
#include <numeric>
#include <tuple>

#include "engine/core/error.h"

namespace fps::tasks {

namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

struct Node {
  WavefrontItem::Kind kind = WavefrontItem::kLine;
  int step = 0, stage = 0, index = 0;
  double cost = 0.0;
  bool spawned = false;  // available per_spawn after the previous spawn of its readier
  int preds_left = 0;
  std::vector<int> succ;  // in spawn order: the chain's successor first, then the lines
  double ready = 0.0;
};

struct Graph {
  std::vector<Node> nodes;
  std::vector<int> initial;  // no predecessor: spawned by core 0 in this order at the start

  int Add(WavefrontItem::Kind kind, int step, int stage, int index, double cost, bool spawned) {
    Node v;
    v.kind = kind;
    v.step = step;
    v.stage = stage;
    v.index = index;
    v.cost = cost;
    v.spawned = spawned;
    nodes.push_back(std::move(v));
    return static_cast<int>(nodes.size()) - 1;
  }
  void Edge(int from, int to) {
    nodes[from].succ.push_back(to);
    ++nodes[to].preds_left;
  }
};

// Step n's chain into g: its items in order; `first` receives the chain's first item, the return
// value its tail. The first item is a continuation unless it starts the graph (spawned by core 0).
int AddChain(Graph* g, const OverlappedStep& s, int n, bool first_spawned, int* first) {
  int prev_end = -1;  // the item (or -1) the next serial part waits for
  std::vector<int> prev_chunks;
  *first = -1;
  for (int st = 0; st < static_cast<int>(s.chain.size()); ++st) {
    const bool spawned = *first < 0 && first_spawned;
    const int part = g->Add(WavefrontItem::kChainSerial, n, st, 0, s.chain[st].serial_before_s, spawned);
    if (*first < 0) *first = part;
    for (int c : prev_chunks) g->Edge(c, part);
    if (prev_chunks.empty() && prev_end >= 0) g->Edge(prev_end, part);
    prev_chunks.clear();
    for (int j = 0; j < static_cast<int>(s.chain[st].cost_s.size()); ++j) {
      const int c = g->Add(WavefrontItem::kChainChunk, n, st, j, s.chain[st].cost_s[j], true);
      g->Edge(part, c);
      prev_chunks.push_back(c);
    }
    prev_end = part;
  }
  const int tail = g->Add(WavefrontItem::kChainTail, n, static_cast<int>(s.chain.size()), 0, s.chain_tail_s,
                          *first < 0 && first_spawned);
  if (*first < 0) *first = tail;
  for (int c : prev_chunks) g->Edge(c, tail);
  if (prev_chunks.empty() && prev_end >= 0) g->Edge(prev_end, tail);
  return tail;
}

using Key = std::tuple<double, int, int, int, int>;

struct RunStats {
  double span = 0.0;     // max busy_until − t0
  double cp = 0.0;       // longest path from t0 (no per_phase)
  double busy_sum = 0.0, busy_max = 0.0;
  long spawns = 0, items = 0, migrations = 0;
};

// Greedy list scheduling of g from t0 on P cores, every core free at t0.
// last_core[i]: the core of line i's previous item (kept across calls: the barrier's steps).
RunStats Run(Graph& g, int P, const SimOverheads& o, WavefrontPriority prio, std::span<const int> rank, double t0,
             double migration_s, bool follow, bool chain_owner, std::vector<int>& last_core,
             std::vector<WavefrontItem>* schedule) {
  const double tc = o.per_task_s + o.per_index_s, ps = o.per_spawn_s;
  const int N = static_cast<int>(g.nodes.size());
  RunStats r;
  r.items = N;
  // Longest path (creation order is topological: every edge goes to a later node).
  {
    std::vector<double> dist(static_cast<std::size_t>(N), 0.0);  // earliest start, at the fastest
    for (int v : g.initial) dist[v] = ps;                         // one spawn by core 0
    for (int v = 0; v < N; ++v) {
      const double end = dist[v] + tc + g.nodes[v].cost;
      r.cp = std::max(r.cp, end);
      for (int w : g.nodes[v].succ) dist[w] = std::max(dist[w], end + (g.nodes[w].spawned ? ps : 0.0));
    }
  }
  auto key = [&](int v) {
    const Node& x = g.nodes[v];
    const int cls = x.kind == WavefrontItem::kLine ? 1 : 0;
    const int sub = x.kind == WavefrontItem::kReduction || x.kind == WavefrontItem::kLine ? 0 : 1;
    const int idx = x.kind == WavefrontItem::kLine
                        ? (prio == WavefrontPriority::kChainFirstIndex || prio == WavefrontPriority::kFifo ? x.index
                                                                                                          : rank[x.index])
                        : x.index;
    switch (prio) {
      case WavefrontPriority::kStepFirstLpt: return Key{0.0, x.step, cls, sub, idx};
      case WavefrontPriority::kFifo: return Key{x.ready, cls, x.step, sub, idx};
      default: return Key{0.0, cls, x.step, sub, idx};
    }
  };
  // kLanes: the lines not yet assigned per step, the oldest step with one (base), and per core the
  // base lines waiting at the moment of a choice.
  int steps_in = 0;
  for (const Node& x : g.nodes) steps_in = std::max(steps_in, x.step + 1);
  std::vector<int> lines_left(static_cast<std::size_t>(steps_in), 0);
  for (const Node& x : g.nodes)
    if (x.kind == WavefrontItem::kLine) ++lines_left[static_cast<std::size_t>(x.step)];
  int base = 0;
  while (base < steps_in && lines_left[static_cast<std::size_t>(base)] == 0) ++base;
  std::vector<int> waiting(static_cast<std::size_t>(P), 0);
  std::vector<int> last_line(static_cast<std::size_t>(P), -1), last_step(static_cast<std::size_t>(P), -1);  // follow
  int owner_core = 0;  // chain_owner: the core of the chain's last serial item
  auto lanes_key = [&](int v, int c) {
    const Node& x = g.nodes[v];
    if (x.kind != WavefrontItem::kLine) {
      const bool serial = x.kind == WavefrontItem::kChainSerial || x.kind == WavefrontItem::kChainTail;
      return Key{0.0, chain_owner && serial && c != owner_core ? 6 : 0, x.step,
                 x.kind == WavefrontItem::kReduction ? 0 : 1, x.index};
    }
    const int owner = last_core[static_cast<std::size_t>(x.index)];
    const int r = rank[x.index];
    if (follow && x.index == last_line[static_cast<std::size_t>(c)] && x.step == last_step[static_cast<std::size_t>(c)] + 1)
      return Key{0.0, 1, 0, 0, 0};
    if (x.step == base) {
      if (owner == c) return Key{0.0, 2, 0, 0, r};
      if (owner >= 0 && waiting[static_cast<std::size_t>(owner)] >= 2)
        return Key{0.0, 3, -waiting[static_cast<std::size_t>(owner)], owner, r};
    } else if (owner == c) {
      return Key{0.0, 4, x.step, 0, r};
    }
    return Key{0.0, 5, x.step, 0, r};
  };
  std::vector<double> free_at(static_cast<std::size_t>(P), t0), busy(static_cast<std::size_t>(P), 0.0);
  std::vector<int> running(static_cast<std::size_t>(P), -1);
  std::vector<double> run_start(static_cast<std::size_t>(P), 0.0), run_end(static_cast<std::size_t>(P), 0.0);
  std::vector<int> pending;
  pending.reserve(static_cast<std::size_t>(N));
  double last = t0;
  {  // core 0 spawns the first items
    int k = 0;
    for (int v : g.initial) {
      g.nodes[v].ready = t0 + (++k) * ps;
      pending.push_back(v);
    }
    free_at[0] = t0 + k * ps;
    busy[0] = k * ps;
    r.spawns += k;
    last = free_at[0];
  }
  int done = 0;
  while (done < N) {
    // The next event: a completion (first on ties: it may ready an item for that instant), else the
    // lowest idle core.
    int c = 0;
    double tbest = kInfinity;
    bool completion = false;
    for (int k = 0; k < P; ++k) {
      const bool comp = running[k] >= 0;
      const double t = comp ? run_end[k] : free_at[k];
      if (t < tbest || (t == tbest && comp && !completion)) {
        tbest = t;
        c = k;
        completion = comp;
      }
    }
    FPS_DEMAND(tbest < kInfinity, "wavefront: no item ready and none running (" << done << " of " << N << ")");
    if (completion) {
      const int v = running[c];
      const double e = run_end[c];
      int k = 0;
      for (int w : g.nodes[v].succ) {
        if (--g.nodes[w].preds_left > 0) continue;
        g.nodes[w].ready = g.nodes[w].spawned ? e + (++k) * ps : e;
        pending.push_back(w);
      }
      r.spawns += k;
      busy[c] += k * ps;
      free_at[c] = e + k * ps;
      last = std::max(last, free_at[c]);
      running[c] = -1;
      ++done;
      if (schedule != nullptr) {
        const Node& x = g.nodes[v];
        schedule->push_back({x.kind, x.step, x.stage, x.index, c, x.ready, run_start[c], e, free_at[c]});
      }
      continue;
    }
    const double t = free_at[c];
    int best = -1;
    Key kb{};
    double next = kInfinity;
    const bool lanes = prio == WavefrontPriority::kLanes;
    if (lanes) {
      std::fill(waiting.begin(), waiting.end(), 0);
      for (int v : pending) {
        const Node& x = g.nodes[v];
        const int owner = x.kind == WavefrontItem::kLine ? last_core[static_cast<std::size_t>(x.index)] : -1;
        if (x.ready <= t && x.step == base && owner >= 0) ++waiting[static_cast<std::size_t>(owner)];
      }
    }
    for (std::size_t i = 0; i < pending.size(); ++i) {
      const int v = pending[i];
      if (g.nodes[v].ready > t) {
        next = std::min(next, g.nodes[v].ready);
        continue;
      }
      const Key kv = lanes ? lanes_key(v, c) : key(v);
      if (best < 0 || kv < kb) {
        best = static_cast<int>(i);
        kb = kv;
      }
    }
    if (best < 0) {  // idle until an item is available or an item ends
      for (int k = 0; k < P; ++k)
        if (running[k] >= 0) next = std::min(next, run_end[k]);
      free_at[c] = next;
      continue;
    }
    const int v = pending[best];
    pending[best] = pending.back();
    pending.pop_back();
    double cost = tc + g.nodes[v].cost;
    if (g.nodes[v].kind == WavefrontItem::kChainSerial || g.nodes[v].kind == WavefrontItem::kChainTail) owner_core = c;
    if (g.nodes[v].kind == WavefrontItem::kLine) {
      int& lc = last_core[static_cast<std::size_t>(g.nodes[v].index)];
      if (lc != c) {
        cost += migration_s;
        if (migration_s > 0.0) ++r.migrations;
      }
      lc = c;
      last_line[static_cast<std::size_t>(c)] = g.nodes[v].index;
      last_step[static_cast<std::size_t>(c)] = g.nodes[v].step;
      int& left = lines_left[static_cast<std::size_t>(g.nodes[v].step)];
      --left;
      while (base < steps_in && lines_left[static_cast<std::size_t>(base)] == 0) ++base;
    }
    running[c] = v;
    run_start[c] = t;
    run_end[c] = t + cost;
    busy[c] += cost;
  }
  r.span = last - t0;
  for (double b : busy) {
    r.busy_sum += b;
    r.busy_max = std::max(r.busy_max, b);
  }
  return r;
}

}  // namespace

const char* WavefrontPriorityName(WavefrontPriority p) {
  switch (p) {
    case WavefrontPriority::kChainFirstIndex: return "chain_first_index";
    case WavefrontPriority::kChainFirstLpt: return "chain_first_lpt";
    case WavefrontPriority::kStepFirstLpt: return "step_first_lpt";
    case WavefrontPriority::kFifo: return "fifo";
    case WavefrontPriority::kLanes: return "lanes";
  }
  return "?";
}

SimResult SimulateWavefront(std::span<const OverlappedStep> steps, const WavefrontConfig& config,
                            std::vector<WavefrontItem>* schedule) {
  const int P = config.cores, K = static_cast<int>(steps.size());
  FPS_DEMAND(P >= 1 && K >= 1, "cores " << P << " steps " << K);
  const int lines = static_cast<int>(steps[0].tasks_s.size());
  FPS_DEMAND(lines >= 1, "a step without lines");
  for (const OverlappedStep& s : steps)
    FPS_DEMAND(static_cast<int>(s.tasks_s.size()) == lines, "steps of " << lines << " and " << s.tasks_s.size() << " lines");
  const SimOverheads& o = config.overheads;
  // LPT rank of each line: 0 = the heaviest (ties: the lower index).
  std::vector<double> w = config.line_weights;
  if (w.empty()) {
    w.assign(static_cast<std::size_t>(lines), 0.0);
    for (const OverlappedStep& s : steps)
      for (int i = 0; i < lines; ++i) w[i] += s.tasks_s[i] / K;
  }
  FPS_DEMAND(static_cast<int>(w.size()) == lines, "LPT weights for " << w.size() << " of " << lines << " lines");
  std::vector<int> order(static_cast<std::size_t>(lines)), rank(static_cast<std::size_t>(lines));
  std::iota(order.begin(), order.end(), 0);
  const bool lpt = config.priority == WavefrontPriority::kChainFirstLpt || config.priority == WavefrontPriority::kStepFirstLpt ||
                   config.priority == WavefrontPriority::kLanes;
  if (lpt) std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return w[a] > w[b]; });
  for (int k = 0; k < lines; ++k) rank[order[k]] = k;

  const int a = config.chain_after_line;
  FPS_DEMAND(a < lines, "chain_after_line " << a << " of " << lines << " lines");
  SimResult r;
  for (const OverlappedStep& s : steps) r.serial_runner_s += s.SerialRunnerSeconds();
  long spawns = 0, items = 0, migrations = 0;
  double per_phase_total = 0.0, idle = 0.0;
  FPS_DEMAND(config.migration_s >= 0.0, "migration cost " << config.migration_s);
  std::vector<int> last_core(static_cast<std::size_t>(lines));
  for (int i = 0; i < lines; ++i) last_core[static_cast<std::size_t>(i)] = i % P;  // the lanes' deal
  if (config.barrier_per_step) {
    double T = 0.0;
    for (int n = 0; n < K; ++n) {
      // The lines first (creation order must be topological for the longest path: the chain may
      // wait for a line), the chain's first part spawned first unless it waits for a line.
      Graph g;
      std::vector<int> line(static_cast<std::size_t>(lines));
      for (int k = 0; k < lines; ++k) {
        const int i = order[k];
        line[i] = g.Add(WavefrontItem::kLine, n, 0, i, steps[n].tasks_s[i], true);
      }
      int first = -1;
      AddChain(&g, steps[n], n, a < 0, &first);
      if (a < 0) g.initial.push_back(first);
      else g.Edge(line[a], first);
      for (int k = 0; k < lines; ++k) g.initial.push_back(line[order[k]]);
      const double t0 = T + o.per_phase_s;
      const RunStats rs = Run(g, P, o, config.priority, rank, t0, config.migration_s, config.lanes_follow, config.lanes_chain_owner, last_core, schedule);
      const double R = steps[n].serial_after_s;
      if (schedule != nullptr) {
        const double e = t0 + rs.span;
        schedule->push_back({WavefrontItem::kReduction, n, 0, 0, -1, e, e, e + R, e + R});
      }
      T = t0 + rs.span + R;
      per_phase_total += o.per_phase_s;
      r.serial_part_s += R;
      r.critical_path_s += o.per_phase_s + rs.cp + R;
      r.work_bound_s += o.per_phase_s + R + rs.busy_sum / P;
      r.sum_max_busy_s += rs.busy_max;
      r.sum_mean_busy_s += rs.busy_sum / P;
      idle += rs.span - rs.busy_sum / P;
      spawns += rs.spawns;
      items += rs.items;
      migrations += rs.migrations;
    }
    r.makespan_s = T;
  } else {
    Graph g;
    std::vector<int> prev_line(static_cast<std::size_t>(lines), -1);
    int prev_tail = -1, prev_red = -1;
    for (int n = 0; n < K; ++n) {
      // Created in a topological order (the longest path relies on it): the L(., n) after H(n−1)
      // and L(., n−1), H(n) after H(n−1), R(n−1) and the L(., n) (chain_after_line), R(n) last.
      std::vector<int> line_n(static_cast<std::size_t>(lines));
      for (int k = 0; k < lines; ++k) {
        const int i = order[k];
        const int v = g.Add(WavefrontItem::kLine, n, 0, i, steps[n].tasks_s[i], true);
        if (n == 0) {
          g.initial.push_back(v);
        } else {
          g.Edge(prev_tail, v);
          g.Edge(prev_line[i], v);
        }
        line_n[i] = v;
      }
      int first = -1;
      const int tail = AddChain(&g, steps[n], n, n == 0 && a < 0, &first);
      if (n == 0 && a < 0) {
        g.initial.insert(g.initial.begin(), first);  // spawned before the lines
      } else if (n > 0) {
        g.Edge(prev_tail, first);
        g.Edge(prev_red, first);
      }
      if (a >= 0) g.Edge(line_n[a], first);
      prev_line = line_n;
      const int red = g.Add(WavefrontItem::kReduction, n, 0, 0, steps[n].serial_after_s, false);
      for (int i = 0; i < lines; ++i) g.Edge(prev_line[i], red);
      prev_tail = tail;
      prev_red = red;
    }
    const RunStats rs = Run(g, P, o, config.priority, rank, o.per_phase_s, config.migration_s, config.lanes_follow, config.lanes_chain_owner, last_core, schedule);
    per_phase_total = o.per_phase_s;
    r.makespan_s = o.per_phase_s + rs.span;
    r.critical_path_s = o.per_phase_s + rs.cp;
    r.work_bound_s = o.per_phase_s + rs.busy_sum / P;
    r.sum_max_busy_s = rs.busy_max;
    r.sum_mean_busy_s = rs.busy_sum / P;
    idle = rs.span - rs.busy_sum / P;
    spawns = rs.spawns;
    items = rs.items;
    migrations = rs.migrations;
  }
  r.loss_serial_s = r.serial_part_s * (1.0 - 1.0 / P);
  r.loss_overhead_s =
      per_phase_total + (spawns * o.per_spawn_s + items * (o.per_task_s + o.per_index_s) + migrations * config.migration_s) / P;
  r.loss_idle_s = idle;
  r.migrations = migrations;
  r.speedup = r.makespan_s > 0.0 ? r.serial_runner_s / r.makespan_s : 0.0;
  r.efficiency = r.speedup / P;
  r.imbalance = r.sum_mean_busy_s > 0.0 ? r.sum_max_busy_s / r.sum_mean_busy_s : 1.0;
  return r;
}

SimResult SimulateWavefront(const OverlappedStep& step, int K, const WavefrontConfig& config,
                            std::vector<WavefrontItem>* schedule) {
  FPS_DEMAND(K >= 1, "steps " << K);
  const std::vector<OverlappedStep> steps(static_cast<std::size_t>(K), step);
  return SimulateWavefront(std::span<const OverlappedStep>(steps), config, schedule);
}

}  // namespace fps::tasks
