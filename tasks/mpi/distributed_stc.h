#pragma once
// One coupled system over several processes with condensed strong coupling (paper §3.2; issue 8):
// the lines distributed, the hull's six DOFs replicated. Every part holds the whole FloatingSystem
// (built, and brought to static equilibrium, identically everywhere) but builds its StrongCoupling
// over only the lines its StcReduction gives it plus the hull, and integrates those DOFs with its own
// NewmarkIntegrator. The reductions over lines — the hull's residual and line loads, the condensed
// 6×6 system Σ T_iᵀ S_i T_i, Σ T_iᵀ g_i, Newton's norms — go through the reduction's GatherLines and
// are summed in line order on every part (engine/coupling/stc_reduction.h), so every part takes the
// same Newton iterations, line searches, tangent reuses and step cuts as the single-process
// `fpsflow run --coupling stc-condensed`, and gets its numbers bit for bit (tests/mpi_stc_test.cc).
//
// Collectives per Newton iteration: one gather in the residual evaluation (8 doubles a line), one
// more when the tangent is refreshed (44: the reaction again and the 6×6 block), one for the reduced
// right-hand side (6) and one for the norms (4); one more per line-search halving (8 + 4); and one
// per output sample for the channels (6). Failure: a line whose tangent cannot be factorised, a
// non-finite residual or a Newton failure on any part is seen by every part in the same gather, so
// all stop the same step; the report names the system's line (failed_line) and the node of the
// largest residual (FailedNode).
#include <memory>
#include <vector>

#include "engine/core/parallel_runner.h"
#include "engine/coupling/floating_system.h"
#include "engine/coupling/stc_reduction.h"
#include "engine/coupling/strong_coupling.h"
#include "engine/integrators/newmark_family.h"

namespace fps::tasks {

class DistributedStrongCoupling {
 public:
  // sys: statics done (or a catenary start), StartDynamics NOT called, coupling stc-condensed, a
  // free hull, no line with its own dt. exchange: this part's lines and the gather over every part;
  // runner: for this part's lines. All outlive this.
  DistributedStrongCoupling(engine::FloatingSystem* sys, engine::StcReduction* exchange,
                            engine::ParallelRunner* runner);
  ~DistributedStrongCoupling();

  // Starts the dynamics at t = 0 from the system's hull state and line shapes, as
  // FloatingSystem::StartDynamics does (throws NumericalError when the coupled mass matrix is
  // singular). Collective.
  void Start();
  // One step (FloatingSystem::Step for StC). Collective; the same report on every part, failed_line
  // a system line index (-1: the hull, or the coupled system as a whole).
  engine::CoupledStepReport Step(double dt);
  // The node of a failed step's largest residual when it lies on the failed line, else -1.
  int FailedNode(const engine::CoupledStepReport& r) const;

  double time() const { return integrator_.time(); }
  engine::RigidBodyState hull_state() const;
  // FloatingSystem::SampleChannels (same layout and values). Collective: the lines' top positions
  // and forces are gathered (6 doubles a line).
  void SampleChannels(double* out);
  const engine::StrongCoupling& strong() const { return *strong_; }
  int owned_lines() const { return static_cast<int>(exchange_->local_lines().size()); }

 private:
  engine::FloatingSystem* sys_;
  engine::StcReduction* exchange_;
  engine::ParallelRunner* runner_;
  std::unique_ptr<engine::StrongCoupling> strong_;
  engine::NewmarkIntegrator integrator_;
  std::vector<double> send_, recv_;  // SampleChannels' gather
  int last_iterations_ = 0;
};

}  // namespace fps::tasks
