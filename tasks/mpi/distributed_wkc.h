#pragma once
// One coupled system over several processes (MPI ranks): weak coupling (paper §3.1) with the lines
// distributed and the hull replicated. Every rank holds the whole FloatingSystem (built and brought
// to static equilibrium identically on every rank), integrates the hull itself (the same RK4 on the
// same numbers, so every rank has the same hull state), but advances only the lines it owns. Per hull
// step there is exactly one exchange: every line's top force (and its top position and step result,
// for output and failure reports) reaches every rank through one sum-reduction (MPI_Allreduce) of a
// per-line slot array, after which every rank reduces the line loads onto the hull IN LINE ORDER,
//   F = Σ_i F_i,   M = Σ_i (x_f,i − x_G) × F_i   (i = 0, 1, ... as in WeakCoupling),
// so the hull sees bit for bit the loads of the single-process run.
//
// Exactness of the exchange: slot values are written only by the owning rank; every other rank
// writes −0.0 there. Under IEEE addition x + (−0) = x for every x (including +0 and −0) and
// (−0) + (−0) = −0, so the sum over ranks, in whatever order MPI applies it, is the owner's value
// exactly, sign of zero included. The result is therefore identical to the serial WkC run (the
// engine's WeakCoupling) for every number of ranks and threads; tests/mpi_system_test.cc checks the
// time series byte for byte.
//
// Each rank advances its lines through a ParallelRunner (its TBB threads). Line ownership: LPT on
// element counts (largest first to the least-loaded rank; ties to the lower rank), deterministic.
// Limits: no prescribed hull motion; statics are replicated (every rank solves them whole). Strong
// coupling over ranks: tasks/mpi/distributed_stc.h.
#include <functional>
#include <vector>

#include "engine/core/parallel_runner.h"
#include "engine/coupling/fairlead_motion.h"
#include "engine/coupling/floating_system.h"
#include "engine/coupling/weak_coupling.h"

namespace fps::tasks {

// LPT partition: part of each line, given its element count, over `parts` parts.
std::vector<int> PartitionLines(const std::vector<int>& elements, int parts);

// The load schedule FloatingSystem gives its couplings: the waves ramped over analysis.ramp_s, the
// current too when the run starts from the catenary rather than from statics.
engine::LoadSchedule LoadScheduleOf(const engine::Scenario& sc);

// FloatingSystem::SampleChannels (same layout and values) from the hull state and per-line slots of
// `stride` doubles holding the line's top force at [force_at, force_at + 3) and its top position at
// [position_at, position_at + 3); the line force on the hull summed in line order.
void SampleSystemChannels(const engine::RigidBodyState& s, const double* slots, int stride, int force_at,
                          int position_at, int num_lines, int newton_iterations, double* out);

class DistributedWeakCoupling {
 public:
  // Per line: top force (3), top position (3), iterations, max iterations, cuts, status,
  // residual norm, increment norm, worst dof.
  static constexpr int kSlot = 13;

  // sys: statics done (or a catenary start), StartDynamics NOT called. owner[i]: the part owning line
  // i; part: this process's. runner: for this part's lines (ForEach over up to num_lines indices).
  DistributedWeakCoupling(engine::FloatingSystem* sys, std::vector<int> owner, int part,
                          engine::ParallelRunner* runner);
  ~DistributedWeakCoupling();

  // Starts the dynamics at t = 0 from the system's current hull state and line shapes; fills the
  // exchange buffer with this part's slots (exchange it, then call Finish()).
  void Start();
  // One hull step, first half: RK4 of the hull with the held line loads, this part's lines advanced
  // over [t, t + dt]; the exchange buffer gets this part's slots (−0.0 elsewhere).
  void StepLocal(double dt);
  // The buffer to sum over all parts (num_lines × kSlot doubles) between StepLocal/Start and Finish.
  std::vector<double>& exchange_buffer() { return buffer_; }
  // Second half, after the exchange: line loads reduced in line order; the step's report (as
  // WeakCoupling::Step's). After Start() it only reduces (the report is empty).
  engine::WkcStepReport Finish();

  double time() const { return t_; }
  const engine::RigidBodyState& state() const { return state_; }
  int num_lines() const { return static_cast<int>(owner_.size()); }
  int owned_lines() const { return static_cast<int>(mine_.size()); }
  // The channels of FloatingSystem::SampleChannels (same layout and values).
  void SampleChannels(double* out) const;

 private:
  class StageLoads;
  engine::LoadContext ContextAt(double t) const;
  void FillBuffer();

  engine::FloatingSystem* sys_;
  std::vector<int> owner_;
  int part_;
  engine::ParallelRunner* runner_;
  std::vector<int> mine_;  // owned line indices, increasing
  std::vector<std::unique_ptr<engine::FairleadMotion>> tops_;     // per owned line
  std::vector<std::unique_ptr<engine::LineSolver>> solvers_;     // per owned line
  std::vector<engine::StepResult> results_;                       // per owned line
  std::vector<int> substeps_;                                     // per line
  engine::LoadSchedule schedule_;
  engine::RigidBodyState state_;
  double t_ = 0.0;
  Vec3 line_force_ = Vec3::Zero(), line_moment_ = Vec3::Zero();
  std::vector<double> buffer_;
  int last_iterations_ = 0;
};

}  // namespace fps::tasks
