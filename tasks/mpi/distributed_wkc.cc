#include "tasks/mpi/distributed_wkc.h"

#include <algorithm>
#include <numeric>

#include "engine/core/error.h"
#include "engine/core/ramp.h"
#include "engine/coupling/line_analysis.h"
#include "engine/hull/rigid_body.h"

namespace fps::tasks {

using engine::RigidBodyState;

std::vector<int> PartitionLines(const std::vector<int>& elements, int parts) {
  FPS_DEMAND(parts >= 1, "parts " << parts);
  std::vector<int> order(elements.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return elements[a] > elements[b]; });
  std::vector<long> load(parts, 0);
  std::vector<int> owner(elements.size(), 0);
  for (int i : order) {
    const int p = static_cast<int>(std::min_element(load.begin(), load.end()) - load.begin());
    owner[i] = p;
    load[p] += elements[i];
  }
  return owner;
}

engine::LoadSchedule LoadScheduleOf(const engine::Scenario& sc) {
  engine::LoadSchedule s;
  s.ramp_s = sc.analysis.ramp_s;
  s.ramp_current = sc.analysis.start == engine::StartMode::kCatenary;
  return s;
}

void SampleSystemChannels(const RigidBodyState& s, const double* slots, int stride, int force_at, int position_at,
                          int num_lines, int newton_iterations, double* out) {
  for (int k = 0; k < 3; ++k) {
    out[k] = s.position(k);
    out[3 + k] = s.euler(k) / kDegToRad;
    out[6 + k] = s.velocity(k);
    out[9 + k] = s.omega(k) / kDegToRad;
  }
  auto force = [&](int i) {
    const double* f = slots + static_cast<std::size_t>(i) * stride + force_at;
    return Vec3(f[0], f[1], f[2]);
  };
  Vec3 F = Vec3::Zero();
  for (int i = 0; i < num_lines; ++i) F += force(i);
  for (int k = 0; k < 3; ++k) out[12 + k] = F(k);
  out += 15;
  for (int i = 0; i < num_lines; ++i) {
    const double* x = slots + static_cast<std::size_t>(i) * stride + position_at;
    const Vec3 f = force(i);
    out[0] = x[0];
    out[1] = x[1];
    out[2] = x[2];
    out[3] = f.norm();
    out[4] = f.x();
    out[5] = f.y();
    out[6] = f.z();
    out += 7;
  }
  out[0] = newton_iterations;
}

// RK4 stage loads: the hull models at the stage state plus the held line loads (as WeakCoupling).
class DistributedWeakCoupling::StageLoads final : public engine::RigidBodyLoads {
 public:
  explicit StageLoads(DistributedWeakCoupling* w) : w_(w) {}
  void Evaluate(const RigidBodyState& s, double t_s, engine::HullLoads& out) override {
    w_->sys_->hull_model().Loads(s, w_->ContextAt(t_s), &out);
    out.force += w_->line_force_;
    out.moment += w_->line_moment_;
  }

 private:
  DistributedWeakCoupling* w_;
};

DistributedWeakCoupling::DistributedWeakCoupling(engine::FloatingSystem* sys, std::vector<int> owner, int part,
                                                 engine::ParallelRunner* runner)
    : sys_(sys), owner_(std::move(owner)), part_(part), runner_(runner) {
  const engine::Scenario& sc = sys_->scenario();
  FPS_DEMAND(static_cast<int>(owner_.size()) == sys_->num_lines(), owner_.size() << " owners, " << sys_->num_lines()
                                                                                 << " lines");
  FPS_DEMAND(sys_->coupling() == engine::CouplingKind::kWkc && !sys_->prescribed(),
             "the distributed system runs weak coupling of a free hull");
  schedule_ = LoadScheduleOf(sc);
  std::vector<double> dts;
  std::vector<std::string> names;
  for (const auto& l : sc.lines) {
    dts.push_back(l.dt_s > 0.0 ? l.dt_s : sc.analysis.dt_s / std::max(1, sc.analysis.coupling.line_substeps));
    names.push_back(l.name);
  }
  substeps_ = engine::LineSubstepsFromDt(sc.analysis.dt_s, dts, names);
  for (int i = 0; i < num_lines(); ++i)
    if (owner_[i] == part_) mine_.push_back(i);
  buffer_.assign(static_cast<std::size_t>(num_lines()) * kSlot, -0.0);
}

DistributedWeakCoupling::~DistributedWeakCoupling() = default;

engine::LoadContext DistributedWeakCoupling::ContextAt(double t) const {
  const double r = Ramp(t, schedule_.ramp_s).r;
  engine::LoadContext c;
  c.t_s = t;
  c.scale = {r, schedule_.ramp_current ? r : 1.0};
  c.wind = schedule_.ramp_current ? r : 1.0;
  return c;
}

void DistributedWeakCoupling::Start() {
  const engine::Scenario& sc = sys_->scenario();
  const auto params = engine::NewmarkParams::FromSpec(sc.analysis.integrator);
  const auto newton = engine::NewtonFromSpec(engine::LineNewton(sc.analysis));  // the lines' own steps
  state_ = sys_->hull_state();
  t_ = 0.0;
  // Models with memory take the initial state as their t = 0 sample (FloatingSystem::StartDynamics).
  sys_->hull_model().AcceptStep(state_, 0.0);
  // This part's lines: solvers of the system's meshes, driven by fairlead motions of our own, started
  // from the system's line shapes (statics or catenary) with the fairleads held at the start pose.
  for (int i : mine_) {
    engine::LineSolver& src = sys_->line(i);
    tops_.push_back(std::make_unique<engine::FairleadMotion>());
    tops_.back()->Hold(engine::BodyPointPosition(state_, sys_->fairleads_body()[i]));
    solvers_.push_back(std::make_unique<engine::LineSolver>(src.model(), &sys_->fluid(), tops_.back().get(), schedule_));
    solvers_.back()->SetPositions(src.positions());
    if (!solvers_.back()->StartDynamics(params, newton, 0.0)) {
      NumericalFailure f;
      f.line = src.model().name;
      f.what = "singular mass matrix at the start of the dynamics";
      throw NumericalError(f);
    }
  }
  results_.assign(mine_.size(), engine::StepResult{});
  FillBuffer();
}

void DistributedWeakCoupling::FillBuffer() {
  std::fill(buffer_.begin(), buffer_.end(), -0.0);
  for (std::size_t k = 0; k < mine_.size(); ++k) {
    double* s = buffer_.data() + static_cast<std::size_t>(mine_[k]) * kSlot;
    const engine::LineSolver& L = *solvers_[k];
    const engine::StepResult& r = results_[k];
    for (int c = 0; c < 3; ++c) s[c] = L.top_force()(c), s[3 + c] = L.positions().back()(c);
    s[6] = r.iterations, s[7] = r.max_iterations, s[8] = r.cuts, s[9] = static_cast<double>(r.status);
    s[10] = r.residual_norm, s[11] = r.increment_norm, s[12] = r.worst_dof;
  }
}

void DistributedWeakCoupling::StepLocal(double dt) {
  const RigidBodyState s0 = state_;
  StageLoads stage(this);
  const RigidBodyState s1 = engine::Rk4Step(sys_->hull_model().properties(), s0, t_, dt, stage);
  const double t_new = t_ + dt;
  auto point = [](const RigidBodyState& s, const Vec3& X) {
    engine::PointMotion p;
    p.x = engine::BodyPointPosition(s, X);
    p.v = engine::BodyPointVelocity(s, X);
    return p;
  };
  for (std::size_t k = 0; k < mine_.size(); ++k) {
    const Vec3& X = sys_->fairleads_body()[mine_[k]];
    tops_[k]->SetSegment(t_, point(s0, X), t_new, point(s1, X));
  }
  runner_->ForEach(static_cast<int>(mine_.size()), [&](int k) {
    results_[k] = engine::AdvanceInSubsteps(*solvers_[k], dt, substeps_[mine_[k]]);
  });
  state_ = s1;
  t_ = t_new;
  sys_->hull_model().AcceptStep(state_, t_);
  FillBuffer();
}

engine::WkcStepReport DistributedWeakCoupling::Finish() {
  // WeakCoupling::ReduceLineLoads, over the exchanged forces, in line order.
  line_force_.setZero();
  line_moment_.setZero();
  engine::WkcStepReport rep;
  for (int i = 0; i < num_lines(); ++i) {
    const double* s = buffer_.data() + static_cast<std::size_t>(i) * kSlot;
    const Vec3 F(s[0], s[1], s[2]);
    const Vec3 r = engine::BodyPointPosition(state_, sys_->fairleads_body()[i]) - state_.position;
    line_force_ += F;
    line_moment_ += r.cross(F);
    engine::StepResult res;
    res.iterations = static_cast<int>(s[6]);
    res.max_iterations = static_cast<int>(s[7]);
    res.cuts = static_cast<int>(s[8]);
    res.status = static_cast<engine::StepResult::Status>(static_cast<int>(s[9]));
    res.residual_norm = s[10];
    res.increment_norm = s[11];
    res.worst_dof = static_cast<int>(s[12]);
    rep.newton_iterations += res.iterations;
    if (!res.ok() && rep.ok) {
      rep.ok = false;
      rep.failed_line = i;
      rep.worst = res;
    } else if (rep.ok && res.max_iterations >= rep.worst.max_iterations) {
      rep.worst = res;
    }
  }
  last_iterations_ = rep.newton_iterations;
  return rep;
}

void DistributedWeakCoupling::SampleChannels(double* out) const {
  SampleSystemChannels(state_, buffer_.data(), kSlot, 0, 3, num_lines(), last_iterations_, out);
}

}  // namespace fps::tasks
