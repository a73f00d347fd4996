#pragma once
// Weak coupling (paper §3.1, Fig. 1), one hull step [t_n, t_{n+1}]:
//   1. hull: classical RK4 of the 12 rigid-body ODEs with the hull load models evaluated at every
//      stage and the line loads (force, and moment about the CG) held at their t_n values — the
//      paper's one-step lag;
//   2. prescribe: every fairlead follows the cubic Hermite curve through its positions and
//      velocities at t_n and t_{n+1} (FairleadMotion);
//   3. lines: each line advances with its own implicit integrator in k_i substeps of Δt/k_i (its own
//      time step; subcycling) — independent, the parallel part (ParallelRunner; each line's task
//      also does its own step 2 and the moment of its top force for step 4);
//   4. reduce: line top forces summed in line order into the force and moment about the CG at t_{n+1}.
// Frame lines (frame_line.h) clamped to the hull: the top also turns with the hull, R(t) from
// FairleadRotation (interpolated over the substeps as the position is), and the hull receives the
// line's moment as well: M_CG += r_f × F + top_moment() (top_moment about the top node). A pinned
// top follows the position only (its optional bend-stiffener spring turns with the hull).
// Written as the loop above, the lag is: the hull step uses the line loads of the start of the step.
//
// Pipelined (SetPipelined, analysis.coupling.pipelined): the hull runs one step ahead of the lines.
// Entering step [t_n, t_{n+1}] the hull's s_{n+1} is known already; in ONE parallel phase of n + 1
// tasks the lines advance over [t_n, t_{n+1}] (tasks 1..n; their fairleads as in 2. above, from s_n
// and s_{n+1}) while task 0 integrates the hull over [t_{n+1}, t_{n+2}] (RK4 as in 1.) with the line
// loads extrapolated linearly in time from their values at t_n and t_{n-1} (the runner must be
// built for n + 1 indices: RunnerIndices in floating_system.h):
//   F(t) = F_n + (t − t_n) (F_n − F_{n−1}) / (t_n − t_{n−1})   (force, and moment about the CG),
// then 4. gives F_{n+1}. The held load of the paper's scheme is off by O(Δt) over the step (a
// first-order lag); the extrapolated one by O(Δt²), so the coupling is second order. No phase of
// the hull precedes the lines any more: the hull's RK4 overlaps them (docs/performance.md §28). The
// first step (and a step of another size than the one before) integrates the hull serially first,
// with F_{n−1} = F_n at the start (the held load). The members then run on the runner's nested
// phase inside that task (ParallelRunner::Nested; a serial runner where there is none): same bits,
// no look-ahead.
#include <chrono>
#include <string>
#include <vector>

#include "engine/core/parallel_runner.h"
#include "engine/coupling/fairlead_motion.h"
#include "engine/coupling/hull_model.h"
#include "engine/hull/morison_hull.h"
#include "engine/line/line_solver.h"

namespace fps::engine {

struct WkcTimings {
  double hull = 0.0;       // RK4 (hull loads at 4 stages)
  double lines = 0.0;      // the parallel line phase
  double reduction = 0.0;  // fairlead loads summed
  long steps = 0;
};

struct WkcStepReport {
  bool ok = true;
  int failed_line = -1;       // first failing line (in line order)
  StepResult worst;           // the failing line's result, or the one with most iterations
  int newton_iterations = 0;  // summed over lines and substeps
};

// StepBlock's K steps: the steps that completed (K, or the index of the failed step: steps before it
// completed), the report of the last step run (the failed one, or step K − 1), and the per-step
// quantities a driver accumulates, summed (or the max) over the steps run, the failed one included.
struct WkcBlockReport {
  int steps = 0;
  WkcStepReport last;
  long newton_iterations = 0;  // Σ over steps of WkcStepReport::newton_iterations
  int max_iterations = 0;      // max over steps of worst.max_iterations
  long cuts = 0;               // Σ over steps of worst.cuts
};

// Per-line time steps (the spec: "hull and line Δt set independently, and each line may have its own
// Δt"): line i takes k_i = hull_dt / line_dt[i] substeps per hull step, so line_dt[i] must divide
// the hull step: |k_i line_dt[i] − hull_dt| <= 1e-9 hull_dt with k_i = round(hull_dt / line_dt[i]) >= 1.
// line_dt[i] <= 0 means "the hull step" (k_i = 1). Throws InputError listing every line that breaks
// the rule, at path "<path_prefix>[i].dt_s" (e.g. "lines[2].dt_s"), with names[i] in the message.
// Advances one line by dt in k equal substeps (stopping at the first failed one): the iterations
// summed, the worst iteration count and cut count, and the last substep's status and norms.
StepResult AdvanceInSubsteps(LineSolver& line, double dt, int k);
StepResult AdvanceInSubsteps(FrameLineSolver& line, double dt, int k);

std::vector<int> LineSubstepsFromDt(double hull_dt_s, const std::vector<double>& line_dt_s,
                                    const std::vector<std::string>& names,
                                    const std::string& path_prefix = "lines");

class WeakCoupling {
 public:
  // tops[i] is the TopMotionSource line i was built with. substeps[i] >= 1: line i advances in
  // substeps[i] steps of dt/substeps[i] per hull step dt, each with its own Newmark/Newton solve
  // (LineSubstepsFromDt converts per-line time steps). All pointers outlive this.
  // frames (empty, or one per line): frames[i] != nullptr runs line i as that frame line (lines[i] is
  // then ignored and may be null), with its top position from tops[i] and its top rotation from
  // rotations[i] (the sources it was built with).
  WeakCoupling(std::vector<LineSolver*> lines, std::vector<FairleadMotion*> tops,
               std::vector<Vec3> fairleads_body, std::vector<int> substeps, HullModel* hull,
               LoadSchedule schedule, ParallelRunner* runner, std::vector<FrameLineSolver*> frames = {},
               std::vector<FairleadRotation*> rotations = {});

  // Holds every fairlead at the hull pose s0 (call before the lines' statics / StartDynamics).
  void PlaceFairleads(const RigidBodyState& s0);
  // Starts at t0 from hull state s0; the lines must have been started (StartDynamics) at t0 with
  // the fairleads placed, so their top forces are current.
  void Start(const RigidBodyState& s0, double t0);
  // Advances the whole system by dt. On a line failure the hull and the other lines have advanced;
  // the report names the first failing line (the run stops there).
  WkcStepReport Step(double dt);
  // The hull's Morison members (one of hull's models, or nullptr): each step then evaluates them
  // for the next step's first RK4 stage (the accepted state s_{n+1} at t_{n+1}) inside the line
  // phase, chunk c in line task (c + 1) mod n (MorisonHull::BeginAhead): one hull phase fewer per
  // step, the same bits. Needs members->chunks() <= the number of lines.
  void SetLookahead(MorisonHull* members);
  // The pipelined scheme above (call before Start; off by default). Not with a look-ahead.
  void SetPipelined(bool on);
  bool pipelined() const { return pipelined_; }
  // The pipelined scheme's K steps of dt as ONE wavefront graph (ParallelRunner::Wavefront): Chain(k)
  // is the hull's task of step k (its state one step ahead, with its nested phases), Item(i, k)
  // advances line i, Join(k) reduces the line loads. No barrier per step: line i may start step
  // k + 1 as soon as its own step k and the hull's state s_{k+2} are done. The same bits as K calls
  // of Step(dt) (each task computes what that step's task computed, from the same inputs; the
  // per-step values that a line may overwrite before the join reads them are kept in rings). A step
  // whose line fails ends the block there: the report is that step's (Step's report), the tasks of
  // later steps do not run or are discarded, and the state is then only good for reporting. A
  // first step (or a new dt) runs as Step first. Pipelined only; ReserveBlock(K) before the time
  // loop allocates the rings and the runner's graph (else the first block of a new K does).
  WkcBlockReport StepBlock(double dt, int K);
  void ReserveBlock(int K);

  const RigidBodyState& state() const { return state_; }
  double time() const { return t_; }
  const Vec3& line_force() const { return line_force_; }
  const Vec3& line_moment() const { return line_moment_; }
  const WkcTimings& timings() const { return timings_; }
  const std::vector<int>& substeps() const { return substeps_; }
  const std::vector<StepResult>& line_results() const { return results_; }
  bool is_frame(int i) const { return !frames_.empty() && frames_[i] != nullptr; }
  // The hull loads (without the lines) at the last RK4 stage evaluation, at t_{n+1} (pipelined: at
  // t_{n+2}, the step ahead) (diagnostic).
  const HullLoads& last_hull_loads() const { return last_loads_; }

 private:
  class StageLoads;
  LoadContext ContextAt(double t) const;
  void ReduceLineLoads();
  WkcStepReport Report() const;
  // The line loads the hull's RK4 sees at time t: held (the paper's scheme), or extrapolated.
  void LineLoadsAt(double t, Vec3* force, Vec3* moment) const;
  WkcStepReport StepPipelined(double dt);
  // Line i's task over [t0, t0 + dt]; writes results_[i] and line_moments_[i] (or the given slots).
  void AdvanceLine(int i, double t0, double dt, const RigidBodyState& s0, const RigidBodyState& s1,
                   const BodyPointFrame& f0, const BodyPointFrame& f1);
  void AdvanceLine(int i, double t0, double dt, const RigidBodyState& s0, const RigidBodyState& s1,
                   const BodyPointFrame& f0, const BodyPointFrame& f1, StepResult* result, Vec3* force,
                   Vec3* moment);
  // Task 0 of the pipelined phase: accepts s1 at t1 into the hull models and integrates the hull over
  // [t1, t1 + dt] with the extrapolated line loads into *s2.
  void HullAhead(const RigidBodyState& s1, double t1, double dt, RigidBodyState* s2);
  WkcStepReport ReportOf(const StepResult* results) const;
  class BlockBody;

  std::vector<LineSolver*> lines_;
  std::vector<FairleadMotion*> tops_;
  std::vector<FrameLineSolver*> frames_;      // empty, or per line (null: a truss line)
  std::vector<FairleadRotation*> rotations_;  // as frames_
  std::vector<Vec3> fairleads_;
  std::vector<int> substeps_;
  HullModel* hull_;
  MorisonHull* ahead_ = nullptr;  // SetLookahead
  LoadSchedule schedule_;
  ParallelRunner* runner_;
  RigidBodyState state_;
  double t_ = 0.0;
  Vec3 line_force_ = Vec3::Zero(), line_moment_ = Vec3::Zero();
  std::vector<StepResult> results_;
  std::vector<Vec3> line_moments_;  // per line: its top force's moment about the CG (ReduceLineLoads)
  HullLoads last_loads_;
  WkcTimings timings_;
  // Pipelined: the hull's state at t_ + ahead_dt_ (hull_ahead_, have_ahead_), and the line loads of the step
  // before (prev_*, at t_prev_loads_; have_prev_) for the extrapolation; line_force_ is at t_.
  bool pipelined_ = false, have_ahead_ = false, have_prev_ = false;
  RigidBodyState hull_ahead_;
  double ahead_dt_ = 0.0, t_prev_loads_ = 0.0;
  Vec3 prev_force_ = Vec3::Zero(), prev_moment_ = Vec3::Zero();
  // StepBlock's rings (ReserveBlock): the hull's states and frames by step mod kStateRing, the step
  // times, and each line's result, top force and moment by step mod 2 (the ring sizes: wavefront
  // order, weak_coupling.cc).
  static constexpr int kStateRing = 4;
  std::vector<RigidBodyState> block_states_;
  std::vector<BodyPointFrame> block_frames_;
  std::vector<double> block_times_;                   // t at the start of each block step, and its end
  std::vector<StepResult> block_results_[2];
  std::vector<Vec3> block_forces_[2], block_moments_[2];
  int block_capacity_ = 0;
};

}  // namespace fps::engine
