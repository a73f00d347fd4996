#include "engine/coupling/floating_system.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "engine/core/error.h"
#include "engine/io/hull_loader.h"

namespace fps::engine {

namespace {

using Clock = std::chrono::steady_clock;

SparseOrdering ToOrdering(OrderingKind k) {
  switch (k) {
    case OrderingKind::kNatural: return SparseOrdering::kNatural;
    case OrderingKind::kAmd: return SparseOrdering::kAmd;
    case OrderingKind::kMetis: return SparseOrdering::kMetis;
  }
  return SparseOrdering::kAmd;
}

PointMotion PointOf(const RigidBodyState& s, const Vec3& X) {
  PointMotion p;
  p.x = BodyPointPosition(s, X);
  p.v = BodyPointVelocity(s, X);
  return p;
}

}  // namespace

FloatingSystem::FloatingSystem(const Scenario& sc, ParallelRunner* runner) : scenario_(sc), runner_(runner) {
  FPS_DEMAND(scenario_.hull.present, "FloatingSystem needs a hull");
  const HullSpec& h = scenario_.hull;
  fluid_ = std::make_unique<Ocean>(scenario_.environment);
  schedule_.ramp_s = scenario_.analysis.ramp_s;
  schedule_.ramp_current = scenario_.analysis.start == StartMode::kCatenary;
  hull0_ = InitialHullState(h);
  if (h.prescribed_motion.present) {
    prescribed_ = std::make_unique<PrescribedHullMotion>(HullPrescribedMotion(h, scenario_.analysis.ramp_s));
    hull0_ = prescribed_->StateAt(0.0);
  }
  frame_reference_A_ = GlobalToBody(hull0_.euler);
  for (const auto& spec : scenario_.lines) {
    // The fairlead is fixed in the body at the input pose; the line's start shape ends where the
    // fairlead starts (the input pose moved to the initial or prescribed pose).
    const Vec3 X_f = BodyPointFromInputPose(h, spec.top);
    LineSpec placed = spec;
    placed.top = BodyPointPosition(hull0_, X_f);
    built_.push_back(std::make_unique<BuiltLine>(BuildLine(scenario_, placed)));
    tops_.push_back(std::make_unique<FairleadMotion>());
    tops_.back()->Hold(placed.top);
    solvers_.push_back(std::make_unique<LineSolver>(built_.back()->model, fluid_.get(), tops_.back().get(),
                                                    schedule_));
    solvers_.back()->SetPositions(built_.back()->x0);
    frames_.emplace_back();
    rotations_.emplace_back();
    if (LineHasFrames(scenario_, placed)) {
      // The start shape's top triad is the clamp's reference at this attitude (θ_0).
      rotations_.back() = std::make_unique<FairleadRotation>(frame_reference_A_);
      rotations_.back()->Hold(hull0_);
      frames_.back() = std::make_unique<FrameLineSolver>(BuildFrameLine(scenario_, placed, *built_.back()),
                                                         fluid_.get(), tops_.back().get(), schedule_,
                                                         rotations_.back().get());
      frames_.back()->SetPositions(built_.back()->x0);
    }
    envelopes_.push_back(MakeLineEnvelope(built_.back()->model.s0_m));
    fairleads_.push_back(X_f);
  }
  std::size_t max_nodes = 0;
  for (const auto& b : built_) max_nodes = std::max<std::size_t>(max_nodes, b->model.num_nodes());
  for (auto* v : {&profile_scratch_.s_m, &profile_scratch_.tension_N, &profile_scratch_.curvature_1_m,
                  &profile_scratch_.moment_Nm})
    v->reserve(max_nodes);
  profile_scratch_.x_m.reserve(max_nodes);
  if (h.mass_balance) BalanceMass();
  hull_ = BuildHull(scenario_, *fluid_);
  // The members' strips run as a parallel phase of kHullStripChunks tasks on the lines' runner (at
  // most one per line: the runner is built for num_lines() indices); the same bits for any runner.
  if (hull_.members != nullptr)
    hull_.members->SetRunner(runner_, std::max(1, std::min(kHullStripChunks, num_lines())));
  const bool stc = coupling() == CouplingKind::kStcGlobal || coupling() == CouplingKind::kStcCondensed;
  // Strong coupling ties a frame line to the hull by the exact 6-DOF clamp only.
  if (stc && !prescribed_) {
    std::vector<InputProblem> problems;
    for (int i = 0; i < num_lines(); ++i) {
      if (!is_frame(i)) continue;
      const LineSpec& l = scenario_.lines[i];
      if (l.top_end != LineEndKind::kClamped)
        problems.push_back({"lines[" + std::to_string(i) + "].top_end",
                            "strong coupling joins a frame line to the hull by a clamped top (top_end: clamped); a "
                            "pinned top needs weak coupling",
                            scenario_.file, l.source.line});
      if (scenario_.analysis.coupling.connection == ConnectionKind::kStiffElement)
        problems.push_back({"analysis.coupling.connection",
                            "line '" + l.name + "' is a frame line: strong coupling ties frame lines to the hull by the "
                            "exact clamp (connection: constraint)",
                            scenario_.file, l.source.line});
    }
    if (!problems.empty()) throw InputError(problems);
  }
}

int FloatingSystem::RunnerIndices(const Scenario& scenario) {
  const int lines = std::max(1, static_cast<int>(scenario.lines.size()));
  const auto& c = scenario.analysis.coupling;
  return lines + (c.kind == CouplingKind::kWkc && c.pipelined ? 1 : 0);
}

FloatingSystem::~FloatingSystem() = default;

// mass_kg: balance. With the hull at its REST pose (upright, CG at cg_m: the draft the geometry
// gives), the vertical equilibrium m g = F_z,hull + Σ F_z,line fixes the mass: F_z,hull is every
// hull load but gravity under the statics context (buoyancy, and the vertical part of current, mean
// drift and mean wind loads: nil for most hulls), F_z,line the lines' static top forces with their
// fairleads at that pose (negative: they pull down). The moments are not balanced (a CG off the centre
// of buoyancy heels the hull in the statics, as it would the real one). The lines are put back on
// their start shapes afterwards, so a catenary start is unaffected.
void FloatingSystem::BalanceMass() {
  HullSpec& h = scenario_.hull;
  const double g = scenario_.environment.gravity_m_s2;
  constexpr double kProbeMass_kg = 1.0;  // BuildHull needs a mass; its weight is removed below
  h.mass_kg = kProbeMass_kg;
  const HullBuild probe = BuildHull(scenario_, *fluid_);
  RigidBodyState rest;
  rest.position = h.cg_m;
  LoadContext ctx;
  ctx.scale = {0.0, 1.0};
  ctx.wind = 1.0;
  ctx.statics = true;
  HullLoads loads;
  probe.model->Loads(rest, ctx, &loads);
  double Fz = loads.force.z() + kProbeMass_kg * g;
  std::vector<std::string> failed;
  MoveTopsWithShapes(rest);
  for (int i = 0; i < num_lines(); ++i) {
    const LineStaticsResult r = SolveOneLineStatics(i);
    if (!r.converged) failed.push_back(line_name(i) + ": " + r.message);
    Fz += line_top_force(i).z();
    solvers_[i]->SetPositions(built_[i]->x0);
    tops_[i]->Hold(BodyPointPosition(hull0_, fairleads_[i]));
    if (is_frame(i)) {
      frames_[i]->SetPositions(built_[i]->x0);
      rotations_[i]->Hold(hull0_);
    }
  }
  std::vector<InputProblem> problems;
  for (const auto& f : failed)
    problems.push_back({"hull.mass_kg", "balance: the line statics at the rest pose failed (" + f + ")",
                        scenario_.file, h.line});
  if (failed.empty() && !(Fz > 0.0)) {
    char msg[200];
    std::snprintf(msg, sizeof msg,
                  "balance: buoyancy and line pull at the rest pose leave %.6g N upward (expected > 0: the hull "
                  "cannot float at this draft with these lines)", Fz);
    problems.push_back({"hull.mass_kg", msg, scenario_.file, h.line});
  }
  if (!problems.empty()) throw InputError(problems);
  h.mass_kg = Fz / g;
}

void FloatingSystem::PlaceTops(const RigidBodyState& s) {
  for (int i = 0; i < num_lines(); ++i) {
    tops_[i]->Hold(BodyPointPosition(s, fairleads_[i]));
    if (is_frame(i)) rotations_[i]->Hold(s);
  }
}

LineStaticsResult FloatingSystem::SolveOneLineStatics(int i) {
  return is_frame(i) ? frames_[i]->SolveStatics(scenario_.analysis.statics, 0.0)
                     : solvers_[i]->SolveStatics(scenario_.analysis.statics, 0.0);
}

bool FloatingSystem::StartLineDynamics(int i, const NewmarkParams& params, const NewtonSettings& newton) {
  return is_frame(i) ? frames_[i]->StartDynamics(params, newton, 0.0) : solvers_[i]->StartDynamics(params, newton, 0.0);
}

StepResult FloatingSystem::AdvanceLine(int i, double dt, int substeps) {
  return is_frame(i) ? AdvanceInSubsteps(*frames_[i], dt, substeps) : AdvanceInSubsteps(*solvers_[i], dt, substeps);
}

// Puts line i on the elastic catenary from its anchor to `top` (the line's own catenary problem with
// the spans of that top), at its nodes' arclengths. False (and the line untouched) when the catenary
// has no solution there.
bool FloatingSystem::PlaceOnCatenary(int i, const Vec3& top) {
  CatenaryProblem cp = built_[i]->catenary_problem;
  const Vec3 anchor = scenario_.lines[i].anchor;
  const Vec3 d = top - anchor;
  cp.horizontal_span_m = std::hypot(d.x(), d.y());
  cp.vertical_span_m = d.z();
  if (!(cp.horizontal_span_m > 0.0) || !(cp.vertical_span_m > 0.0)) return false;
  const CatenarySolution sol = SolveElasticCatenary(cp);
  if (!sol.converged) return false;
  const Vec3 u(d.x() / cp.horizontal_span_m, d.y() / cp.horizontal_span_m, 0.0);
  const std::vector<double>& s0 = line_model(i).s0_m;
  shape_buffer_.resize(s0.size());
  for (std::size_t k = 0; k < s0.size(); ++k) {
    const CatenaryPoint p = EvaluateCatenary(cp, sol, s0[k]);
    shape_buffer_[k] = anchor + p.x_m * u + Vec3(0.0, 0.0, p.z_m);
  }
  shape_buffer_.back() = top;
  if (is_frame(i))
    frames_[i]->SetShape(shape_buffer_);  // the clamps keep their reference triads
  else
    solvers_[i]->SetPositions(shape_buffer_);
  return true;
}

// Substeps per hull step of each line (WkC, prescribed hull): its own dt_s where given, else
// analysis.coupling.line_substeps; LineSubstepsFromDt checks that each divides analysis.dt_s.
std::vector<int> FloatingSystem::LineSubsteps() const {
  const AnalysisSpec& an = scenario_.analysis;
  std::vector<double> dts;
  std::vector<std::string> names;
  for (const auto& l : scenario_.lines) {
    dts.push_back(l.dt_s > 0.0 ? l.dt_s : an.dt_s / std::max(1, an.coupling.line_substeps));
    names.push_back(l.name);
  }
  return LineSubstepsFromDt(an.dt_s, dts, names);
}

// Statics predictor: a line whose fairlead moves by d from where its shape ends gets every node moved
// by d s/L (s the node's unstretched arclength from the anchor, L the line's): the anchor stays, the
// top lands on the fairlead, and each element is shifted and turned slightly instead of one top
// element being stretched by |d|. Without it a taut line's Newton statics diverges from a shape whose
// top is metres away (measured: 10 m on the case study's polyester legs).
void FloatingSystem::MoveTopsWithShapes(const RigidBodyState& s) {
  for (int i = 0; i < num_lines(); ++i) {
    const Vec3 top = BodyPointPosition(s, fairleads_[i]);
    tops_[i]->Hold(top);
    if (is_frame(i)) rotations_[i]->Hold(s);
    const Vec3 d = top - line_positions(i).back();
    if (d.squaredNorm() == 0.0) continue;
    const std::vector<double>& s0 = line_model(i).s0_m;
    shape_buffer_ = line_positions(i);
    for (std::size_t k = 0; k < shape_buffer_.size(); ++k) shape_buffer_[k] += d * (s0[k] / s0.back());
    if (is_frame(i))
      frames_[i]->MoveNodes(shape_buffer_);  // triads kept: the warm start of the bending state
    else
      solvers_[i]->SetPositions(shape_buffer_);
  }
}

std::vector<LineStaticsReport> FloatingSystem::SolveLineStatics() {
  PlaceTops(hull0_);
  std::vector<LineStaticsReport> out;
  for (int i = 0; i < num_lines(); ++i) {
    LineStaticsReport r;
    r.name = line_name(i);
    r.num_nodes = line_model(i).num_nodes();
    r.catenary = built_[i]->catenary;
    r.result = SolveOneLineStatics(i);
    r.top_force_N = line_top_force(i);
    r.anchor_force_N = is_frame(i) ? frames_[i]->anchor_force() : solvers_[i]->anchor_force();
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
  MoveTopsWithShapes(s);
  *ok = true;
  Vec3 F = Vec3::Zero(), M = Vec3::Zero();
  for (int i = 0; i < num_lines(); ++i) {
    LineStaticsResult r = SolveOneLineStatics(i);
    // A warm start can fail where the trial pose changes the line's regime (a taut leg whose chain
    // comes down onto the seabed); the analytic catenary to the trial fairlead is then a start with
    // the right touchdown.
    if (!r.converged && PlaceOnCatenary(i, BodyPointPosition(s, fairleads_[i]))) r = SolveOneLineStatics(i);
    if (!r.converged) {
      *ok = false;
      *msg = "line '" + line_name(i) + "': " + r.message;
    }
    const Vec3 f = line_top_force(i);
    F += f;
    M += (BodyPointPosition(s, fairleads_[i]) - s.position).cross(f);
    if (is_frame(i)) M += frames_[i]->top_moment();  // a clamped top's moment on the hull
  }
  LoadContext ctx;
  ctx.t_s = 0.0;
  ctx.scale = {0.0, 1.0};
  ctx.wind = 1.0;
  ctx.statics = true;  // mean drift and mean wind (hull_types.h)
  HullLoads loads;
  hull_.model->Loads(s, ctx, &loads);
  Vec6 r;
  r.head<3>() = loads.force + F;
  r.tail<3>() = loads.moment + M;
  return r;
}

CoupledStaticsReport FloatingSystem::SolveStatics() {
  CoupledStaticsReport rep;
  const StaticsSpec& spec = scenario_.analysis.statics;
  if (prescribed_) {
    // The hull is where its motion puts it at t = 0; only the lines are in equilibrium.
    rep.hull = hull0_;
    rep.lines = SolveLineStatics();
    rep.converged = true;
    for (const auto& l : rep.lines) {
      rep.line_force_N += l.top_force_N;
      if (!l.result.converged) {
        rep.converged = false;
        rep.message = "line '" + l.name + "': " + l.result.message;
      }
    }
    return rep;
  }
  std::vector<int> free_dofs;
  for (int j = 0; j < 6; ++j) {
    bool fixed = false;
    for (int f : scenario_.hull.statics_fixed_dofs) fixed = fixed || f == j;
    if (!fixed) free_dofs.push_back(j);
  }
  // Force scale: the hull's weight. Converged when every free component of the residual is below
  // tolerance × weight (forces in N, moments in N m per metre of lever).
  const double W = hull_.model->properties().mass_kg * scenario_.environment.gravity_m_s2;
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
  const NewtonSettings newton = NewtonFromSpec(an.newton);            // the coupled system (StC)
  const NewtonSettings line_newton = NewtonFromSpec(LineNewton(an));  // every line's own steps
  std::vector<LineSolver*> lines;
  for (auto& s : solvers_) lines.push_back(s.get());
  if (prescribed_) {
    PlaceTops(hull0_);
    prescribed_t_ = 0.0;
    prescribed_results_.assign(solvers_.size(), StepResult{});
    prescribed_substeps_ = LineSubsteps();
    for (int i = 0; i < num_lines(); ++i) {
      if (!StartLineDynamics(i, params, line_newton)) {
        NumericalFailure f;
        f.line = line_name(i);
        f.what = "singular mass matrix at the start of the dynamics";
        throw NumericalError(f);
      }
    }
    return;
  }
  // Models with memory (radiation) take the initial state as their t = 0 sample.
  hull_.model->AcceptStep(hull0_, 0.0);
  std::vector<FrameLineSolver*> frames;  // empty without frame lines
  std::vector<FairleadRotation*> rotations;
  for (int i = 0; i < num_lines(); ++i)
    if (is_frame(i)) {
      frames.assign(num_lines(), nullptr);
      rotations.assign(num_lines(), nullptr);
      break;
    }
  for (int i = 0; i < num_lines() && !frames.empty(); ++i) {
    frames[i] = frames_[i].get();
    rotations[i] = rotations_[i].get();
  }
  if (coupling() == CouplingKind::kWkc) {
    std::vector<FairleadMotion*> tops;
    for (auto& t : tops_) tops.push_back(t.get());
    weak_ = std::make_unique<WeakCoupling>(lines, tops, fairleads_, LineSubsteps(), hull_.model.get(), schedule_,
                                           runner_, frames, rotations);
    if (an.coupling.pipelined) {
      // The hull's RK4 runs in a task of the line phase: its members as the runner's nested phase
      // (the chunks served first by the other tasks), or on a serial runner inside that task where
      // the runner has none; the same chunks, so the same bits; no look-ahead.
      if (hull_.members != nullptr) {
        ParallelRunner* nested = runner_->Nested();
        hull_.members->SetRunner(nested != nullptr ? nested : &members_serial_,
                                 std::max(1, std::min(kHullStripChunks, num_lines())));
      }
      weak_->SetPipelined(true);
    } else if (hull_.members != nullptr && num_lines() > 0) {
      // The members' next first RK4 stage inside the line phase (same bits, one hull phase fewer).
      weak_->SetLookahead(hull_.members);
    }
    weak_->PlaceFairleads(hull0_);
    for (int i = 0; i < num_lines(); ++i) {
      if (!StartLineDynamics(i, params, line_newton)) {
        NumericalFailure f;
        f.line = line_name(i);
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
  opt.factor = an.coupling.factorization == FactorKind::kLdlt ? SparseFactor::kLdlt : SparseFactor::kLlt;
  opt.symmetric = an.coupling.symmetric_tangent;
  opt.connection = an.coupling.connection == ConnectionKind::kStiffElement ? StcConnection::kStiffElement
                                                                          : StcConnection::kConstraint;
  opt.connection_stiffness_factor = an.coupling.connection_stiffness_factor;
  opt.hull_jacobian_once_per_step = an.coupling.hull_jacobian_per_step;
  opt.hull_jacobian_interval_steps = an.coupling.hull_jacobian_interval_steps;
  opt.seabed_tangent_refresh = an.coupling.seabed_tangent_refresh;
  opt.seabed_refresh_nodes = an.coupling.seabed_refresh_nodes;
  opt.line_iterations = an.coupling.line_iterations;
  for (const auto& l : scenario_.lines)
    if (l.dt_s > 0.0)
      throw InputError({InputProblem{l.source.path + ".dt_s",
                                     "a line's own time step needs weak coupling (StC advances every line with "
                                     "the system step)",
                                     scenario_.file, l.source.line}});
  strong_ = std::make_unique<StrongCoupling>(lines, fairleads_, hull_.model.get(), schedule_, opt, runner_, frames,
                                             frame_reference_A_);
  stc_integrator_ = std::make_unique<NewmarkIntegrator>();
  if (!stc_integrator_->Initialize(strong_.get(), params, newton, strong_->InitialDisplacements(hull0_),
                                   strong_->InitialVelocities(hull0_), 0.0)) {
    NumericalFailure f;
    f.what = "singular coupled mass matrix at the start of the dynamics";
    throw NumericalError(f);
  }
}

// One step of the lines under the prescribed hull: fairleads on the Hermite curve through the
// prescribed states at t_n and t_{n+1}, each line in line_substeps substeps (as WeakCoupling::Step).
CoupledStepReport FloatingSystem::PrescribedStep(double dt) {
  const auto t0 = Clock::now();
  const double t_new = prescribed_t_ + dt;
  const RigidBodyState s0 = prescribed_->StateAt(prescribed_t_), s1 = prescribed_->StateAt(t_new);
  for (int i = 0; i < num_lines(); ++i) {
    tops_[i]->SetSegment(prescribed_t_, PointOf(s0, fairleads_[i]), t_new, PointOf(s1, fairleads_[i]));
    if (is_frame(i)) rotations_[i]->SetSegment(prescribed_t_, s0, t_new, s1);
  }
  runner_->ForEach(num_lines(), [&](int i) { prescribed_results_[i] = AdvanceLine(i, dt, prescribed_substeps_[i]); });
  prescribed_t_ = t_new;
  prescribed_lines_s_ += std::chrono::duration<double>(Clock::now() - t0).count();
  CoupledStepReport rep;
  for (int i = 0; i < num_lines(); ++i) {
    const StepResult& r = prescribed_results_[i];
    rep.newton_iterations += r.iterations;
    if (!r.ok() && rep.ok) {
      rep.ok = false;
      rep.failed_line = i;
      rep.failed_node = r.worst_dof >= 0 ? line_node_of_dof(i, r.worst_dof) : -1;
      rep.result = r;
    } else if (rep.ok && r.max_iterations >= rep.result.max_iterations) {
      rep.result = r;
    }
  }
  return rep;
}

CoupledStepReport FloatingSystem::Step(double dt) {
  CoupledStepReport rep;
  if (prescribed_) {
    rep = PrescribedStep(dt);
  } else if (weak_) {
    const WkcStepReport w = weak_->Step(dt);
    rep.ok = w.ok;
    rep.failed_line = w.failed_line;
    rep.result = w.worst;
    rep.newton_iterations = w.newton_iterations;
    if (!rep.ok && rep.failed_line >= 0 && rep.result.worst_dof >= 0)
      rep.failed_node = line_node_of_dof(rep.failed_line, rep.result.worst_dof);
  } else {
    rep.result = stc_integrator_->Advance(dt);
    rep.ok = rep.result.ok();
    rep.newton_iterations = rep.result.iterations;
    if (!rep.ok && rep.result.worst_dof >= 0 && rep.result.worst_dof < strong_->hull_offset()) {
      for (int i = 0; i < num_lines(); ++i) {
        const int local = rep.result.worst_dof - strong_->line_offset(i);
        if (local < strong_->line_dofs(i)) {
          rep.failed_line = i;
          rep.failed_node = line_node_of_dof(i, local);
          break;
        }
      }
    }
  }
  last_iterations_ = rep.newton_iterations;
  return rep;
}

bool FloatingSystem::runs_blocks() const {
  return weak_ && weak_->pipelined() && num_lines() > 0 && scenario_.analysis.coupling.wavefront;
}

void FloatingSystem::ReserveBlock(int K) {
  if (runs_blocks()) weak_->ReserveBlock(K);
}

CoupledBlockReport FloatingSystem::StepBlock(double dt, int K) {
  CoupledBlockReport out;
  if (!runs_blocks()) {
    for (int k = 0; k < K; ++k) {
      out.last = Step(dt);
      out.newton_iterations += out.last.newton_iterations;
      out.max_iterations = std::max(out.max_iterations, out.last.result.max_iterations);
      out.cuts += out.last.result.cuts;
      if (!out.last.ok) break;
      ++out.steps;
    }
    return out;
  }
  const WkcBlockReport b = weak_->StepBlock(dt, K);
  out.steps = b.steps;
  out.newton_iterations = b.newton_iterations;
  out.max_iterations = b.max_iterations;
  out.cuts = b.cuts;
  CoupledStepReport& rep = out.last;
  rep.ok = b.last.ok;
  rep.failed_line = b.last.failed_line;
  rep.result = b.last.worst;
  rep.newton_iterations = b.last.newton_iterations;
  if (!rep.ok && rep.failed_line >= 0 && rep.result.worst_dof >= 0)
    rep.failed_node = line_node_of_dof(rep.failed_line, rep.result.worst_dof);
  last_iterations_ = rep.newton_iterations;
  return out;
}

double FloatingSystem::time() const {
  if (prescribed_) return prescribed_t_;
  if (weak_) return weak_->time();
  if (stc_integrator_) return stc_integrator_->time();
  return 0.0;
}

RigidBodyState FloatingSystem::hull_state() const {
  if (prescribed_) return prescribed_->StateAt(prescribed_t_);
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
  for (int i = 0; i < num_lines(); ++i)
    for (const char* q : {"top_x_m", "top_y_m", "top_z_m", "tension_N", "Fx_N", "Fy_N", "Fz_N"})
      c.push_back(line_name(i) + "." + q);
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
  for (int i = 0; i < num_lines(); ++i) F += line_top_force(i);
  for (int k = 0; k < 3; ++k) out[12 + k] = F(k);
  out += 15;
  for (int i = 0; i < num_lines(); ++i) {
    const Vec3& x = line_positions(i).back();
    const Vec3& f = line_top_force(i);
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

void FloatingSystem::SampleProfile(int i, LineProfile* out) const {
  SampleLineProfile(line_model(i), line_positions(i), line_tensions(i), frames_[i].get(), out);
}

void FloatingSystem::UpdateEnvelopes() {
  for (int i = 0; i < num_lines(); ++i) {
    SampleProfile(i, &profile_scratch_);
    FoldIntoEnvelope(profile_scratch_, &envelopes_[i]);
  }
}

std::vector<std::pair<std::string, long>> FloatingSystem::StcCounts() const {
  if (!strong_) return {};
  const StcTimings& t = strong_->timings();
  return {{"evaluations", t.evaluations},
          {"tangents", t.tangents},
          {"solves", t.solves},
          {"hull_jacobians", t.hull_jacobians},
          {"hull_loads_reused", t.hull_loads_reused},
          {"seabed_refreshes", t.seabed_refreshes},
          {"seabed_blocks", t.seabed_blocks},
          {"seabed_block_fallbacks", t.seabed_block_fallbacks},
          {"nested_lines", t.nested_lines},
          {"nested_corrections", t.nested_corrections},
          {"nested_undone", t.nested_undone}};
}

std::vector<std::pair<std::string, double>> FloatingSystem::PhaseTimes() const {
  if (prescribed_) return {{"lines_s", prescribed_lines_s_}};
  if (weak_) {
    const WkcTimings& t = weak_->timings();
    return {{"hull_s", t.hull}, {"lines_s", t.lines}, {"reduction_s", t.reduction}};
  }
  if (strong_) {
    const StcTimings& t = strong_->timings();
    return {{"line_evaluate_s", t.line_evaluate}, {"hull_s", t.hull}, {"reduction_s", t.reduction},
            {"factorize_s", t.factorize}, {"solve_s", t.solve}, {"line_iterations_s", t.nested}};
  }
  return {};
}

}  // namespace fps::engine
