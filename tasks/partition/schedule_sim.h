#pragma once
// Discrete-event simulation of one coupled step on P cores (issue 7; DESIGN.md §3: speedup beyond
// this 2-vCPU machine is PREDICTED from measured task costs). No TBB.
//
// Model. A step is a sequence of parallel phases (the ForEach calls: per-line advance for WkC; per-line
// assemble/condense and substitutions for StC) separated by serial parts (hull RK4 or hull tangent,
// ordered reductions, the 6×6 or global solve), all measured (recorded_profile.h). Phase k starts
// when the previous serial part ends; it costs
//   per_phase   (trigger + join, on the critical path), then
//   the fan-out: the triggering thread (core 0) spawns the phase's G tasks one after another,
//     per_spawn each, task j becoming available at (j+1)·per_spawn; core 0 joins the work after
//     the last spawn (oneTBB's broadcast_node spawns every successor before the caller waits);
// and the n_k index costs are executed by P identical cores according to the strategy's assignment
// (assignment.h — the same functions the oneTBB runners execute), a task costing per_task, plus
// per_index and the cost of each of its indices:
//   static strategies (blocks, round robin, LPT): group g runs on core (g+1) mod P — so core 0, busy
//     spawning, gets the LAST group, as oneTBB's owner thread takes its newest task (LIFO) — each
//     group starting when its core is free and the group has been spawned;
//   kPerIndex (work stealing): greedy list scheduling (Graham 1966) in index order — each chunk, in
//     turn, starts on the core where it can start first (ties: lowest core). That is what an ideal
//     work-stealing runtime converges to; a real one also pays steal latency, which the measured
//     per_task absorbs.
// The phase ends when its last core finishes (a barrier); the next serial part follows.
// Outputs: makespan, speedup vs the serial runner (serial parts + all costs, no overhead: the
// reference every schedule is compared with), efficiency = speedup / P, load imbalance
// Σ_k max_c busy_kc / Σ_k mean_c busy_kc (mean over all P cores: idle cores count; core 0's
// spawning counts as busy), and two lower bounds every schedule obeys: the critical path (serial
// parts + Σ_k (per_phase + per_spawn + per_task + the heaviest chunk with its per_index): that chunk
// as its own task, spawned first, on its own core — with no fan-out cost it is the P = ∞ makespan at
// this grain) and the work bound (serial parts + Σ_k (per_phase + Σ_c busy_kc / P)). The time lost
// against the ideal T₁/P splits exactly into
//   serial:   serial (1 − 1/P);
//   overhead: Σ per_phase + (spawn, task and index overheads)/P;
//   idle:     Σ_k (span_k − Σ_c busy_kc / P)   (imbalance, including the heaviest-task limit).
#include <span>
#include <vector>

#include "tasks/partition/assignment.h"

namespace fps::tasks {

struct StepProfile {
  struct Phase {
    double serial_before_s = 0.0;  // serial work since the previous phase ended (or the step began)
    std::vector<double> cost_s;    // per index
  };
  std::vector<Phase> phases;
  double serial_after_s = 0.0;  // after the last phase, to the end of the step

  double SerialPartSeconds() const;
  double WorkSeconds() const;
  // The serial runner's step time: serial parts + every cost.
  double SerialRunnerSeconds() const { return SerialPartSeconds() + WorkSeconds(); }
};

struct SimOverheads {
  double per_phase_s = 0.0;  // trigger + join of one parallel phase (and waking workers, P > 1)
  double per_task_s = 0.0;   // dispatch of one task (a group of chunks), on the core that runs it
  double per_index_s = 0.0;  // per index inside a task (call, recording), on the core that runs it
  double per_spawn_s = 0.0;  // fan-out: spawning one task, on core 0, in task order
};

struct SimConfig {
  Strategy strategy = Strategy::kPerIndex;
  int cores = 1;
  int grain = 1;
  SimOverheads overheads;
  // Per-index weights for kLpt (every phase). Empty: per phase, the profile's mean cost per index over
  // its phases of the same n (what the runtime's LPT sees: the measured costs of the recent past of
  // that phase shape; a case-study WkC step has hull-strip phases besides the line phase).
  std::vector<double> lpt_costs;
};

struct SimResult {
  double makespan_s = 0.0;
  double serial_runner_s = 0.0;
  double speedup = 0.0;
  double efficiency = 0.0;
  double imbalance = 1.0;
  double critical_path_s = 0.0;
  double work_bound_s = 0.0;
  double serial_part_s = 0.0;
  double loss_serial_s = 0.0, loss_overhead_s = 0.0, loss_idle_s = 0.0;  // sum: makespan − T₁/P
  double sum_max_busy_s = 0.0, sum_mean_busy_s = 0.0;                      // imbalance = ratio
  long migrations = 0;  // SimulateWavefront: line items run on another core than their last (migration_s > 0)
};

// One step; several steps (sums of times, ratios of sums).
SimResult SimulateStep(const StepProfile& profile, const SimConfig& config);
SimResult SimulateSteps(std::span<const StepProfile> steps, const SimConfig& config);

// One phase with an explicit assignment (for tests and replays): pinned = group g on core
// (g+1) mod cores, one after another; otherwise greedy list scheduling of the groups in order; the
// groups are spawned by core 0 as above. Returns the phase span (excluding per_phase) and fills
// busy_s (size cores) with each core's busy time (core 0's includes the spawning).
double SimulatePhase(std::span<const double> cost_s, const Assignment& a, bool pinned, int cores,
                     const SimOverheads& o, std::vector<double>* busy_s);

// What-if for the 16-core target (issue 7; bench/README.md, "Schedules"): a step whose chain of
// hull phases runs CONCURRENTLY with one phase of independent tasks. That is the schedule of a
// pipelined weak coupling, in which the lines of step n advance while the hull integrates step n+1
// with line loads extrapolated from the steps before (analysis.coupling.pipelined; the engine runs
// the hull's RK4 there as one task, this simulates it as the parallel chain). The chain is a sequence of stages, each a serial part and
// then its chunks (any core), the next stage's serial part waiting for every chunk of the one
// before; then the chain's tail (serial). The independent tasks are spawned by core 0 after the
// chain's start, one per_spawn each. Greedy list scheduling as kPerIndex (ideal work stealing),
// the chain first: a free core takes a ready chain item (serial part or chunk) before a line task,
// and otherwise idles until the next item is ready. Each task (chain serial part, chunk, line) pays
// per_task + per_index; the core that ends a serial part spawns its stage's chunks (per_spawn
// each, chunk j available at the part's end + (j+1)·per_spawn). One per_phase for the whole step,
// then serial_after_s. T₁ (serial_runner_s) is every cost with no overhead; serial_part_s is
// serial_after_s alone (the chain's serial parts overlap the tasks); the losses split the same way
// as SimulateSteps' (idle = the rest). critical_path_s: per_phase + the longer of the chain's
// length (one spawn, its parts and for each stage its heaviest chunk, with their overheads) and one
// spawn plus the heaviest task; + serial_after_s.
struct OverlappedStep {
  std::vector<StepProfile::Phase> chain;  // per stage: serial_before_s, then cost_s (its chunks)
  double chain_tail_s = 0.0;               // serial, after the last stage's chunks
  std::vector<double> tasks_s;             // the independent tasks (the lines), in spawn order
  double serial_after_s = 0.0;             // after both (the reduction of the lines' loads)
  double SerialRunnerSeconds() const;
};
SimResult SimulateOverlappedStep(const OverlappedStep& step, const SimConfig& config);

// The same step as the engine runs it (docs/performance.md §33): the pipelined weak coupling on a
// runner whose nested phase is served first (tasks/graph/help_first_phase.h). Core 0 spawns the
// hull's task (task 0) and then the n line tasks, per_spawn each, and joins the work; the cores
// take the tasks in spawn order (greedy, as kPerIndex). The core that takes task 0 (the hull core)
// runs the whole chain: a stage's serial part, then it publishes the stage's chunks (no spawn) and
// claims them one after another itself; every other core, whenever it becomes free, first claims
// a published chunk if one is left and only then takes the next line task (HelpFirstPhase::Help at
// a task's start); once every chunk is claimed the hull core waits for the last one to end, then
// runs the next serial part; after the tail it takes line tasks like the others. A chunk costs
// per_index + its cost (a claim, no task), a task per_task + per_index + its cost. A core that
// finds no line task left serves the chain (HelpFirstPhase::HelpWhileActive: it claims each
// stage's chunks as they are published) until the chain ends, and is then done for the step.
// serial_after_s follows the phase; one per_phase. T₁ as SimulateOverlappedStep's; the
// losses split the same way (the hull core's waits are idle). critical_path_s: per_phase + the
// longer of (one spawn, task 0's cost, every serial part and each stage's heaviest chunk with its
// per_index, the tail) and (two spawns and the heaviest task) + serial_after_s.
// tasks_s is in spawn order (index order for GraphRunner).
SimResult SimulateHelpFirstStep(const OverlappedStep& step, const SimConfig& config);

// The overlapped step from a recorded one: every phase whose size is not `tasks` becomes a chain
// stage (with its serial_before_s), the first phase of size `tasks` gives the independent tasks and
// its serial_before_s becomes the chain's tail (the hull's last serial work before the lines), and
// a later phase of that size (there is none in a WkC step) is demanded absent.
OverlappedStep OverlapChain(const StepProfile& profile, int tasks);

// Every task of cost c becomes `parts` tasks of c/parts (index i -> i*parts .. i*parts+parts-1), with
// interface_s added to the serial part after each phase (the subdomains' interface solve): what
// splitting each line into subdomains would buy (DESIGN.md §2's condensation applied inside a line).
StepProfile SplitTasks(const StepProfile& profile, int parts, double interface_s);

}  // namespace fps::tasks
