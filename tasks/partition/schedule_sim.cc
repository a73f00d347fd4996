#include "tasks/partition/schedule_sim.h"

#include <algorithm>
#include <limits>
#include <map>
#include <utility>

#include "engine/core/error.h"

namespace fps::tasks {

namespace {
constexpr double kInfinity = std::numeric_limits<double>::infinity();
}  // namespace

double StepProfile::SerialPartSeconds() const {
  double s = serial_after_s;
  for (const Phase& p : phases) s += p.serial_before_s;
  return s;
}

double StepProfile::WorkSeconds() const {
  double s = 0.0;
  for (const Phase& p : phases)
    for (double c : p.cost_s) s += c;
  return s;
}

namespace {

// One group as a task: dispatch once, then its indices in order.
double GroupTime(std::span<const double> cost_s, std::span<const int> group, const SimOverheads& o) {
  double t = o.per_task_s;
  for (int i : group) t += o.per_index_s + cost_s[i];
  return t;
}

Assignment AssignmentFor(const SimConfig& c, int n, std::span<const double> lpt_costs) {
  return MakeAssignment(c.strategy, n, c.cores, c.grain, c.strategy == Strategy::kLpt ? lpt_costs : std::span<const double>{});
}

}  // namespace

double SimulatePhase(std::span<const double> cost_s, const Assignment& a, bool pinned, int cores,
                     const SimOverheads& o, std::vector<double>* busy_s) {
  FPS_DEMAND(cores >= 1, "cores " << cores);
  const int G = a.groups();
  std::vector<double>& busy = *busy_s;
  busy.assign(static_cast<std::size_t>(cores), 0.0);
  std::vector<double> free_at(static_cast<std::size_t>(cores), 0.0);
  // Core 0 spawns every task first (task j available at (j+1)·per_spawn).
  free_at[0] = busy[0] = G * o.per_spawn_s;
  double end = free_at[0];
  for (int g = 0; g < G; ++g) {
    const double release = (g + 1) * o.per_spawn_s;
    const double t = GroupTime(cost_s, a.group(g), o);
    int core = (g + 1) % cores;
    if (!pinned) {
      // Where the task can start first, lowest core on ties.
      core = 0;
      for (int c = 1; c < cores; ++c)
        if (std::max(free_at[c], release) < std::max(free_at[core], release)) core = c;
    }
    const double start = std::max(free_at[core], release);
    free_at[core] = start + t;
    busy[core] += t;
    end = std::max(end, free_at[core]);
  }
  return end;
}

SimResult SimulateSteps(std::span<const StepProfile> steps, const SimConfig& c) {
  FPS_DEMAND(c.cores >= 1 && c.grain >= 1, "cores " << c.cores << " grain " << c.grain);
  const SimOverheads& o = c.overheads;
  SimResult r;
  std::vector<double> busy;
  std::map<std::size_t, std::pair<std::vector<double>, int>> mean_by_n;  // n -> (mean cost per index, phases)
  for (const StepProfile& step : steps) {
    // LPT weights: given, or per phase the step's mean cost per index over its phases of the same
    // size n (the runtime's LPT sees the recent past of the same phase shape: a WkC step of the case
    // study has four hull-strip phases of 16 chunks besides its line phase, whose indices are other
    // work).
    if (c.strategy == Strategy::kLpt && c.lpt_costs.empty()) {
      mean_by_n.clear();
      for (const auto& p : step.phases) {
        auto& [mean, count] = mean_by_n[p.cost_s.size()];
        mean.resize(p.cost_s.size(), 0.0);
        for (std::size_t i = 0; i < p.cost_s.size(); ++i) mean[i] += p.cost_s[i];
        ++count;
      }
      for (auto& [n, mc] : mean_by_n)
        for (double& m : mc.first) m /= mc.second;
    }
    const bool pinned = c.strategy != Strategy::kPerIndex;
    double t = 0.0, cp = 0.0, wb = 0.0;
    for (const auto& p : step.phases) {
      const int n = static_cast<int>(p.cost_s.size());
      t += p.serial_before_s + o.per_phase_s;
      cp += p.serial_before_s + o.per_phase_s;
      wb += p.serial_before_s + o.per_phase_s;
      r.serial_part_s += p.serial_before_s;
      r.loss_overhead_s += o.per_phase_s;
      if (n == 0) continue;
      std::span<const double> lpt(c.lpt_costs);
      if (c.strategy == Strategy::kLpt && c.lpt_costs.empty()) lpt = mean_by_n.at(p.cost_s.size()).first;
      const std::span<const double> weights =
          c.strategy == Strategy::kLpt ? lpt.subspan(0, std::min(lpt.size(), static_cast<std::size_t>(n)))
                                       : std::span<const double>{};
      FPS_DEMAND(c.strategy != Strategy::kLpt || static_cast<int>(weights.size()) == n,
                 "LPT weights for " << weights.size() << " indices, phase has " << n);
      const Assignment a = AssignmentFor(c, n, weights);
      const double span = SimulatePhase(p.cost_s, a, pinned, c.cores, o, &busy);
      t += span;
      double total_busy = 0.0;
      for (double b : busy) total_busy += b;
      const double mean_busy = total_busy / c.cores;
      r.sum_max_busy_s += *std::max_element(busy.begin(), busy.end());
      r.sum_mean_busy_s += mean_busy;
      double task_overheads = a.groups() * o.per_spawn_s;
      for (int g = 0; g < a.groups(); ++g) task_overheads += o.per_task_s + o.per_index_s * a.group(g).size();
      r.loss_overhead_s += task_overheads / c.cores;
      r.loss_idle_s += span - mean_busy;
      wb += mean_busy;
      // Critical path at this grain: the heaviest chunk as a task of its own, spawned first, on a
      // core of its own (no schedule of any strategy can finish the phase sooner).
      const int chunks = NumChunks(n, c.grain);
      double heaviest = 0.0;
      for (int j = 0; j < chunks; ++j) {
        double s = o.per_spawn_s + o.per_task_s;
        for (int i = ChunkBegin(n, chunks, j); i < ChunkBegin(n, chunks, j + 1); ++i) s += o.per_index_s + p.cost_s[i];
        heaviest = std::max(heaviest, s);
      }
      cp += heaviest;
    }
    t += step.serial_after_s;
    cp += step.serial_after_s;
    wb += step.serial_after_s;
    r.serial_part_s += step.serial_after_s;
    r.makespan_s += t;
    r.critical_path_s += cp;
    r.work_bound_s += wb;
    r.serial_runner_s += step.SerialRunnerSeconds();
  }
  r.loss_serial_s = r.serial_part_s * (1.0 - 1.0 / c.cores);
  r.speedup = r.makespan_s > 0.0 ? r.serial_runner_s / r.makespan_s : 0.0;
  r.efficiency = r.speedup / c.cores;
  r.imbalance = r.sum_mean_busy_s > 0.0 ? r.sum_max_busy_s / r.sum_mean_busy_s : 1.0;
  return r;
}

SimResult SimulateStep(const StepProfile& profile, const SimConfig& config) {
  return SimulateSteps(std::span<const StepProfile>(&profile, 1), config);
}

double OverlappedStep::SerialRunnerSeconds() const {
  double s = chain_tail_s + serial_after_s;
  for (const StepProfile::Phase& st : chain) {
    s += st.serial_before_s;
    for (double c : st.cost_s) s += c;
  }
  for (double c : tasks_s) s += c;
  return s;
}

namespace {
// The parts of an overlapped step's result that do not depend on how it was scheduled: T₁, the
// makespan (one per_phase, the phase's span, the serial part after), busy times and the work bound.
SimResult OverlappedResult(const OverlappedStep& step, const SimOverheads& o, double span,
                           const std::vector<double>& busy) {
  SimResult r;
  r.serial_runner_s = step.SerialRunnerSeconds();
  r.serial_part_s = step.serial_after_s;
  r.makespan_s = o.per_phase_s + span + step.serial_after_s;
  double total_busy = 0.0;
  for (double b : busy) total_busy += b;
  r.sum_max_busy_s = *std::max_element(busy.begin(), busy.end());
  r.sum_mean_busy_s = total_busy / static_cast<double>(busy.size());
  r.imbalance = r.sum_mean_busy_s > 0.0 ? r.sum_max_busy_s / r.sum_mean_busy_s : 1.0;
  r.work_bound_s = o.per_phase_s + r.sum_mean_busy_s + step.serial_after_s;
  return r;
}
}  // namespace

SimResult SimulateOverlappedStep(const OverlappedStep& step, const SimConfig& c) {
  FPS_DEMAND(c.cores >= 1, "cores " << c.cores);
  const SimOverheads& o = c.overheads;
  const int P = c.cores;
  const int n = static_cast<int>(step.tasks_s.size());
  const int stages = static_cast<int>(step.chain.size());
  const double task_cost = o.per_task_s + o.per_index_s;  // every item is a task of one index
  std::vector<double> free_at(static_cast<std::size_t>(P), 0.0), busy(static_cast<std::size_t>(P), 0.0);
  // Core 0 spawns the chain's first serial part, then the n tasks.
  free_at[0] = busy[0] = (n + 1) * o.per_spawn_s;
  auto task_release = [&](int j) { return (j + 2) * o.per_spawn_s; };
  // The chain's state: stage s (s == stages: the tail), its serial part pending (serial_ready) or
  // its chunks being released (chunk_next of the stage's, chunk j available at chunk_release(j)).
  int s = 0, next_task = 0, chunk_next = 0;
  bool serial_pending = true, chain_done = false;
  double serial_ready = o.per_spawn_s, chunks_from = 0.0, chunks_end = 0.0, makespan = free_at[0];
  auto chain_serial = [&](int st) { return st < stages ? step.chain[st].serial_before_s : step.chain_tail_s; };
  auto stage_chunks = [&](int st) { return st < stages ? static_cast<int>(step.chain[st].cost_s.size()) : 0; };
  auto chain_ready = [&]() {  // when the chain's next item can start (+inf: none left)
    if (chain_done) return kInfinity;
    if (serial_pending) return serial_ready;
    return chunks_from + (chunk_next + 1) * o.per_spawn_s;
  };
  while (!chain_done || next_task < n) {
    int core = 0;
    for (int k = 1; k < P; ++k)
      if (free_at[k] < free_at[core]) core = k;
    const double t = free_at[core];
    const double rc = chain_ready(), rl = next_task < n ? task_release(next_task) : kInfinity;
    if (rc <= t) {
      if (serial_pending) {
        const int m = stage_chunks(s);
        const double end = t + task_cost + chain_serial(s);
        free_at[core] = end + m * o.per_spawn_s;  // the core spawns the stage's chunks
        busy[core] += free_at[core] - t;
        if (s == stages) {
          chain_done = true;
        } else if (m == 0) {
          serial_ready = end;
          ++s;
        } else {
          serial_pending = false;
          chunks_from = end;
          chunks_end = end;
          chunk_next = 0;
        }
      } else {
        const double start = std::max(t, rc);
        free_at[core] = start + task_cost + step.chain[s].cost_s[chunk_next];
        busy[core] += free_at[core] - start;
        chunks_end = std::max(chunks_end, free_at[core]);
        if (++chunk_next == stage_chunks(s)) {
          serial_pending = true;
          serial_ready = chunks_end;
          ++s;
        }
      }
    } else if (rl <= t) {
      free_at[core] = t + task_cost + step.tasks_s[next_task++];
      busy[core] += free_at[core] - t;
    } else {
      free_at[core] = std::min(rc, rl);  // idle until the next item is ready
      continue;
    }
    makespan = std::max(makespan, free_at[core]);
  }
  SimResult r = OverlappedResult(step, o, makespan, busy);
  double chain_cp = o.per_spawn_s + task_cost + step.chain_tail_s, heaviest = 0.0;
  for (const StepProfile::Phase& st : step.chain) {
    chain_cp += task_cost + st.serial_before_s;
    if (!st.cost_s.empty())
      chain_cp += o.per_spawn_s + task_cost + *std::max_element(st.cost_s.begin(), st.cost_s.end());
  }
  // (the heaviest task as if spawned first: one spawn)
  heaviest = n > 0 ? o.per_spawn_s + task_cost + *std::max_element(step.tasks_s.begin(), step.tasks_s.end()) : 0.0;
  r.critical_path_s = o.per_phase_s + std::max(chain_cp, heaviest) + step.serial_after_s;
  r.loss_serial_s = r.serial_part_s * (1.0 - 1.0 / P);
  int spawns = n + 1, items = n + 1;
  for (const StepProfile::Phase& st : step.chain) {
    spawns += static_cast<int>(st.cost_s.size());
    items += 1 + static_cast<int>(st.cost_s.size());
  }
  r.loss_overhead_s = o.per_phase_s + (spawns * o.per_spawn_s + items * task_cost) / P;
  r.loss_idle_s = r.makespan_s - r.serial_runner_s / P - r.loss_serial_s - r.loss_overhead_s;
  r.speedup = r.makespan_s > 0.0 ? r.serial_runner_s / r.makespan_s : 0.0;
  r.efficiency = r.speedup / P;
  return r;
}

SimResult SimulateHelpFirstStep(const OverlappedStep& step, const SimConfig& c) {
  FPS_DEMAND(c.cores >= 1, "cores " << c.cores);
  const SimOverheads& o = c.overheads;
  const int P = c.cores;
  const int n = static_cast<int>(step.tasks_s.size());
  const int stages = static_cast<int>(step.chain.size());
  const double task_cost = o.per_task_s + o.per_index_s;
  std::vector<double> free_at(static_cast<std::size_t>(P), 0.0), busy(static_cast<std::size_t>(P), 0.0);
  std::vector<bool> retired(static_cast<std::size_t>(P), false);
  free_at[0] = busy[0] = (n + 1) * o.per_spawn_s;  // core 0 spawns task 0, then the n line tasks
  auto release = [&](int j) { return (j + 1) * o.per_spawn_s; };  // task j in 0..n (0 = the hull)
  auto stage_chunks = [&](int st) { return st < stages ? static_cast<int>(step.chain[st].cost_s.size()) : 0; };
  auto chain_serial = [&](int st) { return st < stages ? step.chain[st].serial_before_s : step.chain_tail_s; };
  // The chain: stage s; in_serial while the hull core runs its serial part (ending at its free_at);
  // else the stage's chunks are published: next_chunk to claim, chunks_end the latest end so far.
  int next_task = 0, hull_core = -1, s = 0, next_chunk = 0;
  bool in_serial = true, chain_done = false;
  double chunks_end = 0.0, makespan = free_at[0];
  auto chunks_open = [&]() { return hull_core >= 0 && !chain_done && !in_serial && next_chunk < stage_chunks(s); };
  auto claim = [&](int core, double t) {
    free_at[core] = t + o.per_index_s + step.chain[s].cost_s[next_chunk++];
    busy[core] += free_at[core] - t;
    chunks_end = std::max(chunks_end, free_at[core]);
  };
  // The hull core at time t after its serial part of stage s ended: publish the chunks (or, for the
  // tail or a stage without chunks, go on).
  auto after_serial = [&](int core, double t) {
    for (;;) {
      if (s == stages) {  // the tail ended
        chain_done = true;
        return;
      }
      if (stage_chunks(s) > 0) {
        in_serial = false;
        next_chunk = 0;
        chunks_end = t;
        claim(core, t);
        return;
      }
      ++s;
      free_at[core] = t + chain_serial(s);
      busy[core] += free_at[core] - t;
      if (free_at[core] > t) return;  // its serial part ends later
    }
  };
  for (;;) {
    int core = -1;
    for (int k = 0; k < P; ++k)  // the earliest; on a tie the hull core (a waiting core then sees its move)
      if (!retired[k] && (core < 0 || free_at[k] < free_at[core] || (free_at[k] == free_at[core] && k == hull_core)))
        core = k;
    if (core < 0) break;
    const double t = free_at[core];
    makespan = std::max(makespan, t);
    if (core == hull_core && !chain_done) {
      if (in_serial) {
        after_serial(core, t);
      } else if (next_chunk < stage_chunks(s)) {
        claim(core, t);
      } else {
        // Every chunk claimed: wait for the last, then the next serial part.
        const double t0 = std::max(t, chunks_end);
        ++s;
        in_serial = true;
        free_at[core] = t0 + chain_serial(s);
        busy[core] += free_at[core] - t0;
      }
      continue;
    }
    if (chunks_open()) {
      claim(core, t);
      continue;
    }
    if (next_task <= n) {
      const double r = release(next_task);
      if (r > t) {
        free_at[core] = r;  // idle until the next task is spawned
        continue;
      }
      if (next_task == 0) {
        hull_core = core;
        free_at[core] = t + task_cost + chain_serial(0);
      } else {
        free_at[core] = t + task_cost + step.tasks_s[next_task - 1];
      }
      busy[core] += free_at[core] - t;
      ++next_task;
      continue;
    }
    if (hull_core >= 0 && !chain_done) {
      // No line task left: serve the chain until it ends (HelpWhileActive), waiting for its next move.
      free_at[core] = std::max(t, free_at[hull_core]);
      continue;
    }
    retired[core] = true;  // nothing left to take: done for the step
  }
  SimResult r = OverlappedResult(step, o, makespan, busy);
  double chain_cp = o.per_spawn_s + task_cost + step.chain_tail_s;
  int chunks = 0;
  for (const StepProfile::Phase& st : step.chain) {
    chain_cp += st.serial_before_s;
    chunks += static_cast<int>(st.cost_s.size());
    if (!st.cost_s.empty()) chain_cp += o.per_index_s + *std::max_element(st.cost_s.begin(), st.cost_s.end());
  }
  const double heaviest =
      n > 0 ? 2 * o.per_spawn_s + task_cost + *std::max_element(step.tasks_s.begin(), step.tasks_s.end()) : 0.0;
  r.critical_path_s = o.per_phase_s + std::max(chain_cp, heaviest) + step.serial_after_s;
  r.loss_serial_s = r.serial_part_s * (1.0 - 1.0 / P);
  r.loss_overhead_s = o.per_phase_s + ((n + 1) * (o.per_spawn_s + task_cost) + chunks * o.per_index_s) / P;
  r.loss_idle_s = r.makespan_s - r.serial_runner_s / P - r.loss_serial_s - r.loss_overhead_s;
  r.speedup = r.makespan_s > 0.0 ? r.serial_runner_s / r.makespan_s : 0.0;
  r.efficiency = r.speedup / P;
  return r;
}

OverlappedStep OverlapChain(const StepProfile& profile, int tasks) {
  OverlappedStep out;
  out.serial_after_s = profile.serial_after_s;
  bool found = false;
  for (const StepProfile::Phase& ph : profile.phases) {
    if (static_cast<int>(ph.cost_s.size()) != tasks) {
      FPS_DEMAND(!found, "a phase of " << ph.cost_s.size() << " after the phase of " << tasks
                                       << " tasks: not a chain before one phase");
      out.chain.push_back(ph);
      continue;
    }
    FPS_DEMAND(!found, "two phases of " << tasks << " tasks");
    found = true;
    out.chain_tail_s = ph.serial_before_s;
    out.tasks_s = ph.cost_s;
  }
  FPS_DEMAND(found, "no phase of " << tasks << " tasks");
  return out;
}

StepProfile SplitTasks(const StepProfile& profile, int parts, double interface_s) {
  FPS_DEMAND(parts >= 1 && interface_s >= 0.0, "parts " << parts << " interface " << interface_s);
  StepProfile out;
  double carry = 0.0;  // interface solve of the previous phase, serial before the next one
  for (const auto& p : profile.phases) {
    StepProfile::Phase q;
    q.serial_before_s = p.serial_before_s + carry;
    q.cost_s.reserve(p.cost_s.size() * parts);
    for (double c : p.cost_s)
      for (int k = 0; k < parts; ++k) q.cost_s.push_back(c / parts);
    out.phases.push_back(std::move(q));
    carry = parts > 1 ? interface_s : 0.0;
  }
  out.serial_after_s = profile.serial_after_s + carry;
  return out;
}

}  // namespace fps::tasks
