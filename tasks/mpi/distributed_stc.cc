#include "tasks/mpi/distributed_stc.h"

#include "engine/core/error.h"
#include "engine/coupling/line_analysis.h"
#include "tasks/mpi/distributed_wkc.h"

namespace fps::tasks {

DistributedStrongCoupling::DistributedStrongCoupling(engine::FloatingSystem* sys, engine::StcReduction* exchange,
                                                     engine::ParallelRunner* runner)
    : sys_(sys), exchange_(exchange), runner_(runner) {
  FPS_DEMAND(sys_->coupling() == engine::CouplingKind::kStcCondensed && !sys_->prescribed(),
             "the distributed system runs condensed strong coupling of a free hull");
  FPS_DEMAND(exchange_->num_lines() == sys_->num_lines(),
             exchange_->num_lines() << " lines in the exchange, " << sys_->num_lines() << " in the system");
  send_.assign(exchange_->local_lines().size() * 6, 0.0);
  recv_.assign(static_cast<std::size_t>(sys_->num_lines()) * 6, 0.0);
}

DistributedStrongCoupling::~DistributedStrongCoupling() = default;

void DistributedStrongCoupling::Start() {
  const engine::Scenario& sc = sys_->scenario();
  const engine::AnalysisSpec& an = sc.analysis;
  const engine::RigidBodyState hull0 = sys_->hull_state();
  // As FloatingSystem::StartDynamics: models with memory take the initial state as their t = 0
  // sample; the StC options of the scenario (the global solver's ordering does not apply).
  sys_->hull_model().AcceptStep(hull0, 0.0);
  engine::StcOptions opt;
  opt.solver = engine::StcSolver::kCondensed;
  opt.symmetric = an.coupling.symmetric_tangent;
  opt.connection = an.coupling.connection == engine::ConnectionKind::kStiffElement
                       ? engine::StcConnection::kStiffElement
                       : engine::StcConnection::kConstraint;
  opt.connection_stiffness_factor = an.coupling.connection_stiffness_factor;
  opt.hull_jacobian_once_per_step = an.coupling.hull_jacobian_per_step;
  opt.hull_jacobian_interval_steps = an.coupling.hull_jacobian_interval_steps;
  opt.seabed_tangent_refresh = an.coupling.seabed_tangent_refresh;
  opt.line_iterations = an.coupling.line_iterations;
  std::vector<engine::LineSolver*> lines(sys_->num_lines(), nullptr);
  for (int i : exchange_->local_lines()) lines[i] = &sys_->line(i);
  strong_ = std::make_unique<engine::StrongCoupling>(lines, sys_->fairleads_body(), &sys_->hull_model(),
                                                     LoadScheduleOf(sc), opt, runner_,
                                                     std::vector<engine::FrameLineSolver*>{}, Mat3::Identity(), exchange_);
  if (!integrator_.Initialize(strong_.get(), engine::NewmarkParams::FromSpec(an.integrator),
                              engine::NewtonFromSpec(an.newton), strong_->InitialDisplacements(hull0),
                              strong_->InitialVelocities(hull0), 0.0)) {
    NumericalFailure f;
    f.what = "singular coupled mass matrix at the start of the dynamics";
    throw NumericalError(f);
  }
}

engine::CoupledStepReport DistributedStrongCoupling::Step(double dt) {
  // FloatingSystem::Step's StC branch; the failed line is the one whose tangent failed, else the
  // line of the largest residual (system DOF numbering).
  engine::CoupledStepReport rep;
  rep.result = integrator_.Advance(dt);
  rep.ok = rep.result.ok();
  rep.newton_iterations = rep.result.iterations;
  if (!rep.ok) {
    if (strong_->failed_line() >= 0)
      rep.failed_line = strong_->failed_line();
    else if (rep.result.worst_dof >= 0)
      rep.failed_line = strong_->LineOfSystemDof(rep.result.worst_dof, nullptr);
  }
  last_iterations_ = rep.newton_iterations;
  return rep;
}

int DistributedStrongCoupling::FailedNode(const engine::CoupledStepReport& r) const {
  if (r.failed_line < 0 || r.result.worst_dof < 0) return -1;
  int dof = 0;
  if (strong_->LineOfSystemDof(r.result.worst_dof, &dof) != r.failed_line) return -1;
  return sys_->line(r.failed_line).NodeOfDof(dof);
}

engine::RigidBodyState DistributedStrongCoupling::hull_state() const {
  return strong_->HullState(integrator_.d(), integrator_.v());
}

void DistributedStrongCoupling::SampleChannels(double* out) {
  // Slot per line: top position (3), top force (3), from the part holding it.
  const std::vector<int>& mine = exchange_->local_lines();
  for (std::size_t k = 0; k < mine.size(); ++k) {
    const engine::LineSolver& L = sys_->line(mine[k]);
    for (int c = 0; c < 3; ++c) send_[6 * k + c] = L.positions().back()(c), send_[6 * k + 3 + c] = L.top_force()(c);
  }
  exchange_->GatherLines(send_.data(), 6, recv_.data());
  SampleSystemChannels(hull_state(), recv_.data(), 6, 3, 0, sys_->num_lines(), last_iterations_, out);
}

}  // namespace fps::tasks
