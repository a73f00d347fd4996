#include "engine/coupling/floating_system.h"

#include <cmath>

#include "engine/core/error.h"
#include "engine/environment/ocean.h"
#include "engine/hull/constant_coefficients.h"
#include "engine/hull/linear_hydrostatics.h"

namespace fps::engine {

namespace {

RigidBodyState InitialHullState(const HullSpec& h) {
  RigidBodyState s;
  s.position = h.cg_m;
  s.euler = h.euler_deg * kDegToRad;
  return s;
}

SparseOrdering ToOrdering(OrderingKind k) {
  switch (k) {
    case OrderingKind::kNatural: return SparseOrdering::kNatural;
    case OrderingKind::kAmd: return SparseOrdering::kAmd;
    case OrderingKind::kMetis: return SparseOrdering::kMetis;
  }
  return SparseOrdering::kAmd;
}

}  // namespace

std::unique_ptr<HullModel> BuildHullModel(const Scenario& sc, const FluidField* /*fluid*/) {
  const HullSpec& h = sc.hull;
  const EnvironmentSpec& env = sc.environment;
  RigidBodyProperties props;
  props.mass_kg = h.mass_kg;
  props.inertia_body_kg_m2 = h.mass_kg * h.radii_of_gyration_m.cwiseAbs2().asDiagonal().toDenseMatrix();
  auto model = std::make_unique<HullModel>(props);
  model->AddModel(std::make_unique<GravityLoad>(h.mass_kg, env.gravity_m_s2));
  if (h.hydrostatics.present) {
    // The restoring is centred on the UPRIGHT hull with its CG at cg_m (body axes parallel to the
    // global ones): a run may start heeled (euler_deg) for a decay test, and the restoring must still
    // pull it back to upright.
    const LinearHydrostaticsSpec& hs = h.hydrostatics;
    LinearHydrostaticsParams p;
    p.reference_point_body_m = hs.reference_point_m - h.cg_m;
    p.reference_position_m = hs.reference_point_m;
    p.reference_euler_rad = Vec3::Zero();
    p.stiffness = hs.stiffness;
    p.buoyancy_N = env.water_density_kg_m3 * env.gravity_m_s2 * hs.displaced_volume_m3;
    p.buoyancy_centre_body_m = hs.buoyancy_centre_m - h.cg_m;
    model->AddModel(std::make_unique<LinearHydrostatics>(p));
  }
  if (!h.added_mass.isZero() || !h.damping.isZero())
    model->AddModel(std::make_unique<ConstantHullCoefficients>(h.added_mass, h.damping));
  return model;
}

FloatingSystem::FloatingSystem(const Scenario& sc, ParallelRunner* runner) : scenario_(sc), runner_(runner) {
  FPS_DEMAND(scenario_.hull.present, "FloatingSystem needs a hull");
  fluid_ = std::make_unique<Ocean>(scenario_.environment);
  schedule_.ramp_s = scenario_.analysis.ramp_s;
  schedule_.ramp_current = scenario_.analysis.start == StartMode::kCatenary;
  hull0_ = InitialHullState(scenario_.hull);
  const Mat3 A0 = GlobalToBody(hull0_.euler);
  for (const auto& spec : scenario_.lines) {
    built_.push_back(std::make_unique<BuiltLine>(BuildLine(scenario_, spec)));
    tops_.push_back(std::make_unique<FairleadMotion>());
    tops_.back()->Hold(spec.top);
    solvers_.push_back(std::make_unique<LineSolver>(built_.back()->model, fluid_.get(), tops_.back().get(),
                                                    schedule_));
    solvers_.back()->SetPositions(built_.back()->x0);
    fairleads_.push_back(A0 * (spec.top - hull0_.position));
  }
  hull_ = BuildHullModel(scenario_, fluid_.get());
}

FloatingSystem::~FloatingSystem() = default;

void FloatingSystem::PlaceTops(const RigidBodyState& s) {
  for (int i = 0; i < num_lines(); ++i) tops_[i]->Hold(BodyPointPosition(s, fairleads_[i]));
}

std::vector<LineStaticsReport> FloatingSystem::SolveLineStatics() {
  PlaceTops(hull0_);
  std::vector<LineStaticsReport> out;
  for (int i = 0; i < num_lines(); ++i) {
    LineSolver& L = *solvers_[i];
    LineStaticsReport r;
    r.name = L.model().name;
    r.num_nodes = L.model().num_nodes();
    r.catenary = built_[i]->catenary;
    r.result = L.SolveStatics(scenario_.analysis.statics, 0.0);
    r.top_force_N = L.top_force();
    r.anchor_force_N = L.anchor_force();
    const Vec3 t = -r.top_force_N;
    r.H_N = std::hypot(t.x(), t.y());
    r.V_N = t.z();
    r.T_N = t.norm();
    r.angle_deg = std::atan2(r.V_N, r.H_N) / kDegToRad;
    out.push_back(r);
  }
  return out;
}

// Static generalized residual at hull pose s: [F; M] of everything on the hull (global, moment about
// the CG) with the lines in static equilibrium at their fairleads — zero at equilibrium.
Vec6 FloatingSystem::StaticResidual(const RigidBodyState& s, bool* ok, std::string* msg) {
  PlaceTops(s);
  *ok = true;
  Vec3 F = Vec3::Zero(), M = Vec3::Zero();
  for (int i = 0; i < num_lines(); ++i) {
    const LineStaticsResult r = solvers_[i]->SolveStatics(scenario_.analysis.statics, 0.0);
    if (!r.converged) {
      *ok = false;
      *msg = "line '" + solvers_[i]->model().name + "': " + r.message;
    }
    const Vec3 f = solvers_[i]->top_force();
    F += f;
    M += (BodyPointPosition(s, fairleads_[i]) - s.position).cross(f);
  }
  LoadContext ctx;
  ctx.t_s = 0.0;
  ctx.scale = {0.0, 1.0};
  ctx.wind = 1.0;
  HullLoads loads;
  hull_->Loads(s, ctx, &loads);
  Vec6 r;
  r.head<3>() = loads.force + F;
  r.tail<3>() = loads.moment + M;
  return r;
}

CoupledStaticsReport FloatingSystem::SolveStatics() {
  CoupledStaticsReport rep;
  const StaticsSpec& spec = scenario_.analysis.statics;
  std::vector<int> free_dofs;
  for (int j = 0; j < 6; ++j) {
    bool fixed = false;
    for (int f : scenario_.hull.statics_fixed_dofs) fixed = fixed || f == j;
    if (!fixed) free_dofs.push_back(j);
  }
  // Force scale: the hull's weight. Converged when every free component of the residual is below
  // tolerance × weight (forces in N, moments in N m per metre of lever).
  const double W = hull_->properties().mass_kg * scenario_.environment.gravity_m_s2;
  const double tol = std::max(spec.tolerance, 1e-12) * W;
  RigidBodyState s = hull0_;
  auto dof = [](RigidBodyState& st, int j) -> double& {
    return j < 3 ? st.position(j) : st.euler(j - 3);
  };
  bool ok = true;
  std::string msg;
  Vec6 r = StaticResidual(s, &ok, &msg);
  const int nf = static_cast<int>(free_dofs.size());
  for (int it = 0; ok; ++it) {
    double rmax = 0.0;
    for (int j : free_dofs) rmax = std::max(rmax, std::abs(r(j)));
    rep.residual_N = rmax;
    rep.iterations = it;
    if (rmax <= tol) {
      rep.converged = true;
      break;
    }
    if (it >= spec.max_iterations || nf == 0) break;
    // Jacobian columns by central differences (line statics re-solved, warm-started, at each pose).
    Eigen::MatrixXd J(nf, nf);
    for (int c = 0; c < nf; ++c) {
      const int j = free_dofs[c];
      const double h = j < 3 ? 1e-3 : 1e-5;
      RigidBodyState sp = s, sm = s;
      dof(sp, j) += h;
      dof(sm, j) -= h;
      const Vec6 rp = StaticResidual(sp, &ok, &msg);
      const Vec6 rm = StaticResidual(sm, &ok, &msg);
      for (int rr = 0; rr < nf; ++rr) J(rr, c) = (rp(free_dofs[rr]) - rm(free_dofs[rr])) / (2 * h);
    }
    Eigen::VectorXd b(nf);
    for (int rr = 0; rr < nf; ++rr) b(rr) = -r(free_dofs[rr]);
    const Eigen::VectorXd dx = J.colPivHouseholderQr().solve(b);
    if (!dx.allFinite()) {
      msg = "hull statics: singular stiffness (a free DOF without restoring? hold it with statics_fixed_dofs)";
      ok = false;
      break;
    }
    // Backtracking on the residual's max-norm; steps capped at 10 m / 0.1 rad.
    double scale = 1.0;
    for (int c = 0; c < nf; ++c) {
      const double cap = free_dofs[c] < 3 ? 10.0 : 0.1;
      scale = std::min(scale, cap / std::max(std::abs(dx(c)), 1e-300));
    }
    RigidBodyState trial = s;
    Vec6 rt = r;
    for (int ls = 0; ls < 10; ++ls, scale *= 0.5) {
      trial = s;
      for (int c = 0; c < nf; ++c) dof(trial, free_dofs[c]) += scale * dx(c);
      rt = StaticResidual(trial, &ok, &msg);
      double tmax = 0.0;
      for (int j : free_dofs) tmax = std::max(tmax, std::abs(rt(j)));
      if (tmax < rmax) break;
    }
    s = trial;
    r = rt;
  }
  // Leave every line at the equilibrium of the accepted pose (the last evaluation may be a trial).
  r = StaticResidual(s, &ok, &msg);
  hull0_ = s;
  rep.hull = s;
  rep.lines = SolveLineStatics();
  for (const auto& l : rep.lines) rep.line_force_N += l.top_force_N;
  if (!ok) rep.converged = false;
  if (!rep.converged)
    rep.message = msg.empty() ? "coupled statics did not converge: residual " + std::to_string(rep.residual_N) +
                                    " N after " + std::to_string(rep.iterations) + " iterations"
                              : msg;
  return rep;
}

void FloatingSystem::StartDynamics() {
  const AnalysisSpec& an = scenario_.analysis;
  const NewmarkParams params = NewmarkParams::FromSpec(an.integrator);
  const NewtonSettings newton = NewtonFromSpec(an.newton);
  std::vector<LineSolver*> lines;
  for (auto& s : solvers_) lines.push_back(s.get());
  if (coupling() == CouplingKind::kWkc) {
    std::vector<FairleadMotion*> tops;
    for (auto& t : tops_) tops.push_back(t.get());
    weak_ = std::make_unique<WeakCoupling>(lines, tops, fairleads_,
                                           std::vector<int>(lines.size(), std::max(1, an.coupling.line_substeps)),
                                           hull_.get(), schedule_, runner_);
    weak_->PlaceFairleads(hull0_);
    for (int i = 0; i < num_lines(); ++i) {
      if (!solvers_[i]->StartDynamics(params, newton, 0.0)) {
        NumericalFailure f;
        f.line = solvers_[i]->model().name;
        f.what = "singular mass matrix at the start of the dynamics";
        throw NumericalError(f);
      }
    }
    weak_->Start(hull0_, 0.0);
    return;
  }
  StcOptions opt;
  opt.solver = coupling() == CouplingKind::kStcGlobal ? StcSolver::kGlobal : StcSolver::kCondensed;
  opt.ordering = ToOrdering(an.coupling.ordering);
  opt.symmetric = an.coupling.symmetric_tangent;
  strong_ = std::make_unique<StrongCoupling>(lines, fairleads_, hull_.get(), schedule_, opt, runner_);
  stc_integrator_ = std::make_unique<NewmarkIntegrator>();
  if (!stc_integrator_->Initialize(strong_.get(), params, newton, strong_->InitialDisplacements(hull0_),
                                   strong_->InitialVelocities(hull0_), 0.0)) {
    NumericalFailure f;
    f.what = "singular coupled mass matrix at the start of the dynamics";
    throw NumericalError(f);
  }
}

CoupledStepReport FloatingSystem::Step(double dt) {
  CoupledStepReport rep;
  if (weak_) {
    const WkcStepReport w = weak_->Step(dt);
    rep.ok = w.ok;
    rep.failed_line = w.failed_line;
    rep.result = w.worst;
    rep.newton_iterations = w.newton_iterations;
  } else {
    rep.result = stc_integrator_->Advance(dt);
    rep.ok = rep.result.ok();
    rep.newton_iterations = rep.result.iterations;
    if (!rep.ok && rep.result.worst_dof >= 0 && rep.result.worst_dof < strong_->hull_offset()) {
      int off = 0;
      for (int i = 0; i < num_lines(); ++i) {
        if (rep.result.worst_dof < off + solvers_[i]->num_dofs()) {
          rep.failed_line = i;
          break;
        }
        off += solvers_[i]->num_dofs();
      }
    }
  }
  last_iterations_ = rep.newton_iterations;
  return rep;
}

double FloatingSystem::time() const {
  if (weak_) return weak_->time();
  if (stc_integrator_) return stc_integrator_->time();
  return 0.0;
}

RigidBodyState FloatingSystem::hull_state() const {
  if (weak_) return weak_->state();
  if (strong_) return strong_->HullState(stc_integrator_->d(), stc_integrator_->v());
  return hull0_;
}

std::vector<std::string> FloatingSystem::ChannelNames() const {
  std::vector<std::string> c;
  const std::string h = scenario_.hull.name + ".";
  for (const char* q : {"x_m", "y_m", "z_m", "roll_deg", "pitch_deg", "yaw_deg", "vx_m_s", "vy_m_s", "vz_m_s",
                        "p_deg_s", "q_deg_s", "r_deg_s", "line_Fx_N", "line_Fy_N", "line_Fz_N"})
    c.push_back(h + q);
  for (const auto& s : solvers_)
    for (const char* q : {"top_x_m", "top_y_m", "top_z_m", "tension_N", "Fx_N", "Fy_N", "Fz_N"})
      c.push_back(s->model().name + "." + q);
  c.push_back("newton_iterations");
  return c;
}

int FloatingSystem::num_channels() const { return 15 + 7 * num_lines() + 1; }

void FloatingSystem::SampleChannels(double* out) const {
  const RigidBodyState s = hull_state();
  for (int k = 0; k < 3; ++k) {
    out[k] = s.position(k);
    out[3 + k] = s.euler(k) / kDegToRad;
    out[6 + k] = s.velocity(k);
    out[9 + k] = s.omega(k) / kDegToRad;
  }
  Vec3 F = Vec3::Zero();
  for (const auto& L : solvers_) F += L->top_force();
  for (int k = 0; k < 3; ++k) out[12 + k] = F(k);
  out += 15;
  for (const auto& L : solvers_) {
    const Vec3& x = L->positions().back();
    const Vec3& f = L->top_force();
    out[0] = x.x();
    out[1] = x.y();
    out[2] = x.z();
    out[3] = f.norm();
    out[4] = f.x();
    out[5] = f.y();
    out[6] = f.z();
    out += 7;
  }
  out[0] = last_iterations_;
}

std::vector<std::pair<std::string, double>> FloatingSystem::PhaseTimes() const {
  if (weak_) {
    const WkcTimings& t = weak_->timings();
    return {{"hull_s", t.hull}, {"lines_s", t.lines}, {"reduction_s", t.reduction}};
  }
  if (strong_) {
    const StcTimings& t = strong_->timings();
    return {{"line_evaluate_s", t.line_evaluate}, {"hull_s", t.hull}, {"reduction_s", t.reduction},
            {"factorize_s", t.factorize}, {"solve_s", t.solve}};
  }
  return {};
}

}  // namespace fps::engine
