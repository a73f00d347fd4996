#pragma once
// Discrete-event simulation of K consecutive steps of the pipelined weak coupling on P cores,
// scheduled WITHOUT a barrier per step (a "wavefront": one persistent task graph over the K steps;
// issue 7, docs/performance.md §32). No TBB.
//
// Why. At 16 cores one phase costs ≈ 8 µs (trigger + join + the assumed 6 µs wake-up) against
// T₁/16 ≈ 39 µs of work per step, so any schedule with a barrier per step is capped near 82 %
// (SimulateOverlappedStep, schedule_sim.h, is that schedule). The pipelined scheme's true
// dependencies are weaker than a barrier. Per step n (n = 0 .. K−1), with H(n) the hull's chain
// (OverlappedStep::chain's stages, then chain_tail_s: the hull over [t_{n+1}, t_{n+2}]), L(i, n) line
// i over [t_n, t_{n+1}] and R(n) the ordered reduction of the L(., n) (F_{n+1}; serial_after_s):
//   L(i, n+1) needs L(i, n) (its own state) and H(n) (s_{n+2});
//   H(n+1)    needs H(n) and R(n) (F_{n+1}: its extrapolated loads);
//   R(n)      needs every L(., n);   H(0) and the L(., 0) need nothing (s_0, s_1, F_0, F_{−1} known).
// Inside H(n) the stages are as SimulateOverlappedStep's: a stage's serial part, then its chunks
// (spawned by the core that ran the part), the next part waiting for every chunk.
//
// Model (greedy list scheduling, non-preemptive; identical cores). An item is READY when its last
// predecessor has finished. A free core takes the ready item of the best priority (Priority below);
// if none is ready it idles until one is (no item is ever delayed for a better one). Costs:
// - every item (chain part, chunk, line, reduction) pays per_task + per_index on its core;
// - SPAWNED items (the chunks, the lines, and the first items of the graph) become available
//   per_spawn after the previous spawn by the core that readied them: the k-th item that a finishing
//   item readies is available at its end + k·per_spawn, and that core is busy until the last one
//   (as oneTBB's successors are spawned by the thread that finishes the predecessor). The first
//   items (the chain's first part, then the L(., 0) in line order) are spawned by core 0 at t = 0;
// - the chain's later parts, its tail and R(n) are CONTINUATIONS: available when readied, no spawn
//   (SimulateOverlappedStep's rule for the chain's later parts);
// - per_phase (trigger + join + wake-up) once for the K steps: workers only sleep when they find
//   no ready work, which this graph never lacks for long (a simplification: an idle core here
//   wakes for free).
// barrier_per_step = true instead runs each step as ONE phase: per_phase per step, R(n) waits for
// H(n) too and runs after the join as serial_after_s (no task cost: the calling thread's reduction),
// step n+1 starts after it. With kChainFirstIndex that is K SimulateOverlappedStep's in a row,
// exactly, for any overheads (same order, same ties: the lowest free core first, a ready chain item
// before a line, lines in index order). Without the barrier, K = 1 is SimulateOverlappedStep exactly
// when serial_after_s = 0 and per_task = per_index = 0 (R is then an item of no duration); both
// are tests in tests/wavefront_sim_test.cc. "Line order" above is the LPT order under the LPT rules.
//
// Migrations (WavefrontConfig::migration_s) add to the busy time of the item that migrates and are
// counted in loss_overhead (migrations · migration_s / P), so the losses still add up.
//
// Outputs (SimResult): makespan; serial_runner_s = Σ_n OverlappedStep::SerialRunnerSeconds (the
// serial runner's K steps); speedup, efficiency; critical_path_s = the longest path of the K-step
// DAG, each item weighing per_task + per_index + its cost, plus per_spawn for a spawned item (one
// spawn: the fastest it can follow its predecessor), plus per_phase (per step with the barrier,
// where the step's serial_after_s is also on it); work_bound_s = per_phase(s) + serial parts + Σ busy / P.
// Losses, makespan − T₁/P = serial + overhead + idle, each computed on its own (the test checks that
// they add up): serial = the barrier's serial_after_s (1 − 1/P) (none without a barrier: R(n) is a
// graph item); overhead = per_phase(s) + (spawns · per_spawn + items · (per_task + per_index)) / P;
// idle = Σ over the phases (one without barrier) of (span − Σ_c busy_c / P), span = the phase's
// length after its per_phase, busy_c = core c's items with their overheads and spawns.
#include <span>
#include <vector>

#include "tasks/partition/schedule_sim.h"

namespace fps::tasks {

// Which ready item a free core takes: the smallest key, compared in the order given. "Chain" =
// H(n)'s items and R(n) (the cycle H(n−1) → L(., n) → R(n) → H(n+1) runs through both); within a
// step's chain R(n) comes before H(n)'s items, those in (stage, chunk) order. At most one stage of
// a step's chain is ready at a time, so the keys never tie.
enum class WavefrontPriority {
  kChainFirstIndex,  // (chain before line, step, line index)
  kChainFirstLpt,    // (chain before line, step, line's LPT rank: the heaviest first)
  kStepFirstLpt,     // (step, chain before line, LPT rank): drain the oldest step first
  kFifo,             // (available time, then as kChainFirstIndex): a plain queue
  // GraphRunner's lanes (tasks/graph/wavefront_lanes.h, docs/performance.md §37): the core takes
  // (1) a chain item (as kChainFirstLpt), else (2) the first (LPT rank) of its own lines of the
  // oldest step with a line not yet run (base), else (3) a base line of the core with the most of
  // them waiting, at least 2 (the first by rank), else (4) its own next-step line, else (5) any
  // line (lowest step, then rank). A line's owner is the core that ran its last step; at the start
  // line i's is core i % P (the lanes' deal).
  kLanes,
};
const char* WavefrontPriorityName(WavefrontPriority p);

struct WavefrontConfig {
  int cores = 1;
  SimOverheads overheads;
  WavefrontPriority priority = WavefrontPriority::kChainFirstIndex;
  bool barrier_per_step = false;
  // LPT weights per line (kChainFirstLpt, kStepFirstLpt; also the order in which the first lines
  // are spawned). Empty: each line's mean cost over the K steps (what a runtime's LPT takes from the
  // recent past).
  std::vector<double> line_weights;
  // >= 0: H(n) also waits for L(a, n), a = chain_after_line (its first item is then readied by that
  // line, not spawned). The recorded classic WkC step runs the hull's acceptance of s_{n+1} (the
  // radiation memory's AcceptStep) inside line 0's task; in the pipelined scheme H(n)'s RK4 needs
  // it, so a = 0 is the conservative model of that recording (the whole of line 0's task before the
  // chain), −1 the optimistic one (the acceptance as if free of the chain).
  int chain_after_line = -1;
  // A line's item run on another core than the line's previous item costs this much more (its
  // state from the other core's cache; §37 measured ≈ 3.9 µs on this machine's two vCPUs when they
  // did not share a cache). Every rule; the owner of kLanes is that previous core. 0: no such cost.
  double migration_s = 0.0;
  // kLanes with the follow rule (WavefrontLanes::SetFollow): after a line item the core takes that
  // line's next step first when it is ready (after a chain item, before its other lines). Costs
  // unchanged: the cache the rule keeps warm is not modelled, only what the order does to the
  // schedule.
  bool lanes_follow = false;
  // kLanes, a what-if (not the runtime): the chain's serial parts and tail go to the core that ran
  // the chain's last serial item (at first core 0) whenever it is free; another core takes one only
  // when it has nothing else to do. Its chunks and the reductions stay anyone's, first.
  bool lanes_chain_owner = false;
};

// One executed item of the schedule (for tests and replays).
struct WavefrontItem {
  enum Kind { kChainSerial, kChainChunk, kChainTail, kLine, kReduction };
  Kind kind = kLine;
  int step = 0;
  int stage = 0;   // kChainSerial / kChainChunk: the chain's stage
  int index = 0;   // kChainChunk: the chunk; kLine: the line
  int core = 0;    // -1: the barrier's serial reduction (no core of the graph)
  double ready_s = 0.0;  // when it could start (readied + its spawn delay)
  double start_s = 0.0, end_s = 0.0;  // its overheads and cost (end: readies its successors)
  double busy_until_s = 0.0;          // end + the spawns it made
};

// K = steps.size() consecutive steps (every step with the same number of lines; the chain's shape
// may differ). `schedule` (optional) receives every item in the order of assignment.
SimResult SimulateWavefront(std::span<const OverlappedStep> steps, const WavefrontConfig& config,
                            std::vector<WavefrontItem>* schedule = nullptr);
// The same step repeated K times (the recorded typical step).
SimResult SimulateWavefront(const OverlappedStep& step, int K, const WavefrontConfig& config,
                            std::vector<WavefrontItem>* schedule = nullptr);

}  // namespace fps::tasks
