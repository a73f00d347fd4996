#include "engine/coupling/strong_coupling.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "engine/core/error.h"
#include "engine/core/ramp.h"
#include "engine/coupling/stc_seabed_stale.h"
#include "engine/hull/rigid_body.h"

namespace fps::engine {

namespace {
using Clock = std::chrono::steady_clock;
double Seconds(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }
}  // namespace

const char* ToString(StcSolver s) { return s == StcSolver::kGlobal ? "global" : "condensed"; }
const char* ToString(StcConnection c) {
  return c == StcConnection::kStiffElement ? "stiff-element" : "constraint";
}

template <class Pack, class Unpack>
void StrongCoupling::Exchange(int width, Pack&& pack, Unpack&& unpack) {
  const auto t0 = Clock::now();
  for (std::size_t k = 0; k < local_.size(); ++k) pack(local_[k], send_.data() + k * width);
  reduction_->GatherLines(send_.data(), width, recv_.data());
  for (int i = 0; i < num_lines(); ++i) unpack(i, static_cast<const double*>(recv_.data() + i * width));
  timings_.exchange += Seconds(t0, Clock::now());
  ++timings_.exchanges;
}

StrongCoupling::StrongCoupling(std::vector<LineSolver*> lines, std::vector<Vec3> fairleads_body,
                               HullModel* hull, LoadSchedule schedule, StcOptions options,
                               ParallelRunner* runner, std::vector<FrameLineSolver*> frames,
                               const Mat3& hull_reference_A, StcReduction* reduction)
    : lines_(std::move(lines)),
      frames_(std::move(frames)),
      A_ref_(hull_reference_A),
      fairleads_(std::move(fairleads_body)),
      hull_(hull),
      schedule_(schedule),
      options_(options),
      runner_(runner),
      reduction_(reduction) {
  FPS_DEMAND(lines_.size() == fairleads_.size(), lines_.size() << " lines, " << fairleads_.size() << " fairleads");
  FPS_DEMAND(frames_.empty() || frames_.size() == lines_.size(), frames_.size() << " frames, " << lines_.size() << " lines");
  FPS_DEMAND(reduction_ == nullptr || frames_.empty(), "frame lines over processes are not supported");
  for (int i = 0; i < num_lines(); ++i)
    if (lines_[i] != nullptr || is_frame(i)) local_.push_back(i);
  if (reduction_ != nullptr) {
    FPS_DEMAND(options_.solver == StcSolver::kCondensed, "lines over processes need the condensed solver");
    FPS_DEMAND(reduction_->num_lines() == num_lines() && reduction_->local_lines() == local_,
               "the reduction's lines are not the ones given");
  } else {
    FPS_DEMAND(static_cast<int>(local_.size()) == num_lines(), "a null line needs a reduction");
  }
  FPS_DEMAND(options_.symmetric || options_.solver == StcSolver::kCondensed,
             "the global Cholesky solver needs the symmetric tangent");
  const bool springs = options_.connection == StcConnection::kStiffElement;
  // StcOptions::line_iterations: truss lines with the constraint connection, either solver.
  FPS_DEMAND(options_.line_iterations >= 0, "line iterations " << options_.line_iterations);
  nesting_ = options_.line_iterations > 0 && !springs;
  // The global solver reads the lines' symmetric blocks and factorises none of them in Evaluate; a
  // line its nesting corrects is factorised then (RefineLine, line_factored_).
  const auto mode = !options_.symmetric ? LineSolver::TangentMode::kLu
                    : options_.solver == StcSolver::kCondensed ? LineSolver::TangentMode::kSymmetricLdlt
                                                               : LineSolver::TangentMode::kSymmetricAssembleOnly;
  FPS_DEMAND(!springs || options_.connection_stiffness_factor > 0.0,
             "connection stiffness factor " << options_.connection_stiffness_factor);
  const int n = num_lines();
  int off = 0;
  k_conn_.assign(n, 0.0);
  offset_.assign(n, -1);
  ext_.resize(n);
  for (int i : local_) {
    if (is_frame(i)) {
      // The 6-DOF clamp: the line's factorisation spans its unknowns plus the 6×6 top block.
      FPS_DEMAND(!springs, "line '" << frames_[i]->model().line.name << "': connection elements for frame lines");
      frames_[i]->EnableTopCoupling(mode);
      offset_[i] = off;
      off += frames_[i]->num_dofs();
      ext_[i] = Eigen::VectorXd::Zero(frames_[i]->num_dofs() + 6);
      continue;
    }
    if (springs) {
      const ElementProps& top = lines_[i]->model().elements.back();
      k_conn_[i] = options_.connection_stiffness_factor * top.EA / top.L0;
      lines_[i]->EnableTopSpring(mode, k_conn_[i]);
    } else {
      lines_[i]->EnableTopCoupling(mode);
    }
    offset_[i] = off;
    off += lines_[i]->num_dofs();
    // The line's factorisation spans its unknowns, plus the top node with the constraint.
    ext_[i] = Eigen::VectorXd::Zero(lines_[i]->num_dofs() + (springs ? 0 : 3));
  }
  nested_.assign(n, NestedLine{});
  nest_in_.assign(n, Vec3::Zero());
  nest_g_.assign(n, Vec3::Zero());
  nest_ref_.assign(n, 0.0);
  nest_x_.resize(n);
  if (nesting_)
    for (int i : local_)
      if (!is_frame(i)) nest_x_[i] = Eigen::VectorXd::Zero(lines_[i]->num_dofs());
  k_w_.assign(n, 0.0);
  P_.assign(n, Mat3::Zero());
  FPS_DEMAND(options_.seabed_tangent_refresh >= 0.0, "seabed tangent refresh " << options_.seabed_tangent_refresh);
  seabed_kt_.resize(n);
  seabed_kt_nonzero_.resize(n);
  seabed_kt_end_.assign(n, 0);
  seabed_kzz_.resize(n);
  seabed_fn_.resize(n);
  seabed_know_.resize(n);
  node_mass_.resize(n);
  refreshed_.assign(n, 0);
  line_blocks_.assign(n, 0);
  line_factored_.assign(n, 0);
  // The node-block refresh refactorises a line from its first stale node (the pivots kept for that).
  if (options_.seabed_refresh_nodes && options_.seabed_tangent_refresh > 0.0 &&
      mode == LineSolver::TangentMode::kSymmetricLdlt)
    for (int i : local_)
      if (!is_frame(i)) lines_[i]->SetKeepLdltPivots(true);
  for (int i : local_) {
    if (is_frame(i)) continue;
    // Unknown node u is line node j = u + 1; m_j = half the structural and normal added mass of
    // each adjacent element (the lumped mass of the node's transverse motion).
    const LineModel& m = lines_[i]->model();
    const int nu = lines_[i]->num_dofs() / 3;
    seabed_kt_[i].assign(nu, Mat3::Zero());
    seabed_kt_nonzero_[i].assign(nu, 0);
    seabed_kzz_[i].assign(nu, 0.0);
    seabed_fn_[i].assign(nu, 0.0);
    seabed_know_[i].assign(nu, 0.0);
    node_mass_[i].assign(nu, 0.0);
    for (int u = 0; u < nu; ++u) {
      const int j = u + 1;
      double mj = 0.0;
      if (j - 1 >= 0 && j - 1 < m.num_elements()) mj += 0.5 * (m.elements[j - 1].mass + m.elements[j - 1].added_n);
      if (j < m.num_elements()) mj += 0.5 * (m.elements[j].mass + m.elements[j].added_n);
      node_mass_[i][u] = mj;
    }
  }
  hull_offset_ = off;
  num_dofs_ = off + 6;
  top_in_.assign(n, Vec3::Zero());
  top_g_.assign(n, Vec3::Zero());
  top_min_.assign(n, Vec3::Zero());
  top_mg_.assign(n, Vec3::Zero());
  T_.assign(n, Eigen::Matrix<double, 3, 6>::Zero());
  Tf_.assign(n, Mat6::Zero());
  S_.assign(n, Mat6::Zero());
  g_.assign(n, Vec6::Zero());
  line_ok_.assign(n, 1);
  ref_.assign(n, 0.0);
  norms_.assign(n, {0.0, 0.0, 0.0, 0.0});
  system_offset_.assign(n + 1, 0);
  if (reduction_ != nullptr) {
    send_.assign(local_.size() * StcReduction::kMaxWidth, 0.0);
    recv_.assign(static_cast<std::size_t>(n) * StcReduction::kMaxWidth, 0.0);
    std::vector<int> dofs(n, 0);
    Exchange(
        1, [&](int i, double* x) { x[0] = lines_[i]->num_dofs(); },
        [&](int i, const double* x) { dofs[i] = static_cast<int>(x[0]); });
    for (int i = 0; i < n; ++i) system_offset_[i + 1] = system_offset_[i] + dofs[i];
  } else {
    for (int i = 0; i < n; ++i) system_offset_[i + 1] = system_offset_[i] + line_dofs(i);
  }
  hull_reference_force_ = std::max(1.0, 1e-6 * hull_->properties().mass_kg * 9.81);
  {
    const RigidBodyProperties& p = hull_->properties();
    for (int k = 0; k < 3; ++k)
      hull_gyration_m_[k] =
          std::max(kMinGyrationRadius_m, std::sqrt(p.inertia_body_kg_m2(k, k) / p.mass_kg));
  }
  if (options_.solver == StcSolver::kGlobal) {
    cholmod_ = std::make_unique<CholmodSolver>();
    BuildGlobalPattern();
    global_refresh_ = options_.seabed_tangent_refresh > 0.0 && options_.factor == SparseFactor::kLdlt;
    if (global_refresh_) {
      // Every unknown node of every truss line may be stale at once: the work arrays for that.
      seabed_du_.resize(n);
      seabed_dk_.resize(n);
      std::size_t nodes = 0;
      for (int i : local_) {
        if (is_frame(i)) continue;
        const std::size_t nu = seabed_kt_[i].size();
        seabed_du_[i].reserve(nu);
        seabed_dk_[i].reserve(nu);
        nodes += nu;
      }
      update_first_.reserve(nodes);
      update_dk_.reserve(nodes);
      cholmod_->ReserveBlockUpdates(static_cast<int>(nodes));
    }
  }
}

int StrongCoupling::LineOfSystemDof(int dof, int* line_dof) const {
  for (int i = 0; i < num_lines(); ++i)
    if (dof >= system_offset_[i] && dof < system_offset_[i + 1]) {
      if (line_dof != nullptr) *line_dof = dof - system_offset_[i];
      return i;
    }
  if (line_dof != nullptr) *line_dof = dof - system_hull_offset();
  return -1;
}

LoadContext StrongCoupling::ContextAt(double t) const {
  const double r = Ramp(t, schedule_.ramp_s).r;
  LoadContext c;
  c.t_s = t;
  c.scale = {r, schedule_.ramp_current ? r : 1.0};
  c.wind = schedule_.ramp_current ? r : 1.0;
  return c;
}

Eigen::VectorXd StrongCoupling::InitialDisplacements(const RigidBodyState& s) const {
  Eigen::VectorXd d(num_dofs_);
  for (int i : local_) {
    if (is_frame(i)) {  // positions and zero rotation increments
      d.segment(offset_[i], frames_[i]->num_dofs()) = frames_[i]->FreeDofs();
      continue;
    }
    const int n = lines_[i]->num_dofs();
    d.segment(offset_[i], n) = lines_[i]->FreeDofs(lines_[i]->positions());
    // A connection element starts stretched by the line's top force F (k_c u = F, u = F / k_c), or
    // the whole tension would start unbalanced on the top node. The line takes the top's shift u
    // spread linearly in unstretched arclength s (node j moves by u s_j / s_top), so no element is
    // strained by more than u L0 / s_top: the start is in equilibrium up to O(1/k_c) of the line's
    // static stiffness, not of one element's EA/L0.
    if (lines_[i]->top_free()) {
      const LineModel& m = lines_[i]->model();
      const Vec3 u = lines_[i]->top_force() / k_conn_[i];
      const double s_top = m.s0_m.back();
      for (int j = 0; j < n / 3; ++j) d.segment<3>(offset_[i] + 3 * j) += (m.s0_m[j + 1] / s_top) * u;
    }
  }
  d.segment<3>(hull_offset_) = s.position;
  d.segment<3>(hull_offset_ + 3) = s.euler;
  return d;
}

Eigen::VectorXd StrongCoupling::InitialVelocities(const RigidBodyState& s) const {
  Eigen::VectorXd v(num_dofs_);
  for (int i : local_) {
    if (is_frame(i)) {
      v.segment(offset_[i], frames_[i]->num_dofs()) = frames_[i]->FreeVelocities();
      continue;
    }
    const int n = lines_[i]->num_dofs();
    v.segment(offset_[i], n) = lines_[i]->FreeDofs(lines_[i]->velocities());
    if (lines_[i]->top_free()) v.segment<3>(offset_[i] + n - 3) = BodyPointVelocity(s, fairleads_[i]);
  }
  FPS_DEMAND(!NearGimbalLock(s.euler), "initial pitch at the Euler-angle singularity");
  v.segment<3>(hull_offset_) = s.velocity;
  v.segment<3>(hull_offset_ + 3) = BodyOmegaToEulerRate(s.euler) * s.omega;
  return v;
}

RigidBodyState StrongCoupling::HullState(const Eigen::VectorXd& d, const Eigen::VectorXd& v) const {
  RigidBodyState s;
  s.position = d.segment<3>(hull_offset_);
  s.euler = d.segment<3>(hull_offset_ + 3);
  s.velocity = v.segment<3>(hull_offset_);
  s.omega = EulerRateToBodyOmega(s.euler) * Vec3(v.segment<3>(hull_offset_ + 3));
  return s;
}

void StrongCoupling::PrepareStep(double t_new, const double* d_last, const double* v_last) {
  t_ = t_new;
  memo_valid_ = false;
  static constexpr double kZero6[6] = {0, 0, 0, 0, 0, 0};
  GeneralizedHull h;
  h.Set(d_last + hull_offset_, v_last + hull_offset_, kZero6);
  runner_->ForEach(static_cast<int>(local_.size()), [&](int k) {
    const int i = local_[k];
    const PointMotion p = h.Point(fairleads_[i]);
    if (is_frame(i)) {
      frames_[i]->SetTopKinematics(p.x, p.v, p.a);
      frames_[i]->SetTopRotation(h.A.transpose() * A_ref_, h.omega_g, h.omegad_g);
      frames_[i]->PrepareStep(t_new, d_last + offset_[i], v_last + offset_[i]);
      return;
    }
    lines_[i]->SetTopKinematics(p.x, p.v, p.a);
    lines_[i]->PrepareStep(t_new, d_last + offset_[i], v_last + offset_[i]);
  });
}

void StrongCoupling::HullForceOnly(const GeneralizedHull& h, const LoadContext& ctx, Vec6* force) {
  Vec6 inertia;
  HullParts(h, ctx, &inertia, force);
}

void StrongCoupling::HullParts(const GeneralizedHull& h, const LoadContext& ctx, Vec6* inertia, Vec6* force,
                               bool memo) {
  if (NearGimbalLock(h.theta)) {
    NumericalFailure f;
    f.time_s = ctx.t_s;
    f.norm = h.theta.y() / kDegToRad;
    f.what = "hull pitch reached the Euler-angle singularity (pitch ±90°), pitch = " +
             std::to_string(f.norm) + " deg";
    throw NumericalError(f);
  }
  const RigidBodyState state = h.State();
  if (memo) {
    const std::array<double, 13> key = {ctx.t_s,           state.position.x(), state.position.y(), state.position.z(),
                                        state.euler.x(),   state.euler.y(),    state.euler.z(),    state.velocity.x(),
                                        state.velocity.y(), state.velocity.z(), state.omega.x(),    state.omega.y(),
                                        state.omega.z()};
    if (memo_valid_ && std::memcmp(key.data(), memo_key_.data(), sizeof(double) * key.size()) == 0) {
      loads_work_ = memo_loads_;
      ++timings_.hull_loads_reused;
    } else {
      hull_->Loads(state, ctx, &loads_work_);
      memo_loads_ = loads_work_;
      memo_key_ = key;
      memo_valid_ = true;
    }
  } else {
    hull_->Loads(state, ctx, &loads_work_);
  }
  const RigidBodyProperties& P = hull_->properties();
  const Mat6& Am = loads_work_.added_mass;
  const Mat3 Ig = h.A.transpose() * P.inertia_body_kg_m2 * h.A;
  const Vec3 w_acc = h.G * h.thetadd;                                  // acceleration part of ω̇_g
  const Vec3 w_vel = h.A.transpose() * BdotThetadot(h.theta, h.thetad);  // velocity part of ω̇_g
  const Mat3 Irr = Ig + Am.block<3, 3>(3, 3);
  inertia->head<3>() = P.mass_kg * h.xdd + Am.block<3, 3>(0, 0) * h.xdd + Am.block<3, 3>(0, 3) * w_acc;
  inertia->tail<3>() = h.G.transpose() * (Am.block<3, 3>(3, 0) * h.xdd + Irr * w_acc);
  force->head<3>() = Am.block<3, 3>(0, 3) * w_vel - loads_work_.force;
  force->tail<3>() =
      h.G.transpose() * (Irr * w_vel + h.omega_g.cross(Ig * h.omega_g) - loads_work_.moment);
  for (int i = 0; i < num_lines(); ++i) {
    *inertia += h.GeneralizedForce(fairleads_[i], top_in_[i]);
    *force += h.GeneralizedForce(fairleads_[i], top_g_[i]);
    if (is_frame(i)) {  // T_fᵀ [R; m]: the clamp moment projected like the lever-arm moment
      inertia->tail<3>() += h.G.transpose() * top_min_[i];
      force->tail<3>() += h.G.transpose() * top_mg_[i];
    }
  }
}

void StrongCoupling::HullTangent(const double* q, const double* qd, const double* qdd,
                                 const LoadContext& ctx, const TangentWeights& w) {
  // Generalized mass M_q = [[mI + A_tt, A_tr G], [Gᵀ A_rt, Gᵀ (I_g + A_rr) G]] (at h_, loads_).
  const RigidBodyProperties& P = hull_->properties();
  const Mat6& Am = loads_.added_mass;
  const Mat3 Ig = h_.A.transpose() * P.inertia_body_kg_m2 * h_.A;
  Mat6 Mq;
  Mq.block<3, 3>(0, 0) = P.mass_kg * Mat3::Identity() + Am.block<3, 3>(0, 0);
  Mq.block<3, 3>(0, 3) = Am.block<3, 3>(0, 3) * h_.G;
  Mq.block<3, 3>(3, 0) = h_.G.transpose() * Am.block<3, 3>(3, 0);
  Mq.block<3, 3>(3, 3) = h_.G.transpose() * (Ig + Am.block<3, 3>(3, 3)) * h_.G;
  K_hh_ = w.mass * Mq;
  // Reuse within a step: same time and same Newmark weights (a step cut changes them) as the last
  // refresh.
  if (!(ctx.t_s == J_seen_time_)) {
    J_seen_time_ = ctx.t_s;
    ++J_steps_seen_;
  }
  const bool same_step = ctx.t_s == J_time_;
  const bool within_interval = J_steps_seen_ - J_refresh_step_ < options_.hull_jacobian_interval_steps;
  const bool reuse = options_.hull_jacobian_once_per_step && (same_step || within_interval) &&
                     w.force_x == J_wx_ && w.force_v == J_wv_;
  if (w.force_x > 0.0 && reuse) {
    K_hh_ += w.force_x * J_force_;
  } else if (w.force_x > 0.0) {
    ++timings_.hull_jacobians;
    J_time_ = ctx.t_s;
    J_refresh_step_ = J_steps_seen_;
    J_wx_ = w.force_x;
    J_wv_ = w.force_v;
    // Column j: ∂f/∂q_j + c ∂f/∂q̇_j, c = w_v / w_x = γ/(βΔt): Newmark moves q̇ with q.
    const double c = w.force_v / w.force_x;
    double qp[6], qdp[6];
    GeneralizedHull hp;
    Vec6 fp, fm;
    for (int j = 0; j < 6; ++j) {
      const double step = j < 3 ? options_.fd_step_m : options_.fd_step_rad;
      for (int sgn = 0; sgn < 2; ++sgn) {
        std::copy(q, q + 6, qp);
        std::copy(qd, qd + 6, qdp);
        const double s = sgn == 0 ? step : -step;
        qp[j] += s;
        qdp[j] += c * s;
        hp.Set(qp, qdp, qdd);
        HullForceOnly(hp, ctx, sgn == 0 ? &fp : &fm);
      }
      J_force_.col(j) = (fp - fm) / (2.0 * step);
    }
    K_hh_ += w.force_x * J_force_;
  }
  if (options_.symmetric) K_hh_ = (0.5 * (K_hh_ + K_hh_.transpose())).eval();
}

bool StrongCoupling::Evaluate(const double* d, const double* v, const double* abar, double* inertia,
                              double* force, const TangentWeights* w) {
  const auto t0 = Clock::now();
  ++timings_.evaluations;
  const double* q = d + hull_offset_;
  h_.Set(q, v + hull_offset_, abar + hull_offset_);
  const bool condensed = options_.solver == StcSolver::kCondensed;
  // StcOptions::seabed_tangent_refresh: lines whose seabed tangent went stale get a fresh one in an
  // evaluation without a tangent (after the first tangent); with the global solver their stale nodes'
  // blocks go into its factor after the lines' phase (UpdateGlobalSeabedBlocks). Should the phase
  // fail, the blocks collected are not applied, and the step's retry starts from a whole tangent.
  const bool refresh_on = (condensed && options_.seabed_tangent_refresh > 0.0) || global_refresh_;
  if (w != nullptr) {
    w_last_ = *w;
    have_w_last_ = true;
  }
  runner_->ForEach(static_cast<int>(local_.size()), [&](int k) {
    const int i = local_[k];
    const PointMotion p = h_.Point(fairleads_[i]);
    const int o = offset_[i];
    if (is_frame(i)) {
      FrameLineSolver& F = *frames_[i];
      F.SetTopKinematics(p.x, p.v, p.a);
      F.SetTopRotation(h_.A.transpose() * A_ref_, h_.omega_g, h_.omegad_g);
      line_ok_[i] = F.Evaluate(d + o, v + o, abar + o, inertia + o, force + o, w) ? 1 : 0;
      if (w != nullptr && line_ok_[i]) {
        Tf_[i] = h_.ClampJacobian(fairleads_[i]);
        k_w_[i] = 0.0;
        if (condensed) {
          const Mat6& S = F.tangent_mode() == FrameLineSolver::TangentMode::kLu ? F.factorization().LastPivot()
                                                                                : F.ldlt().LastPivot();
          S_[i] = Tf_[i].transpose() * S * Tf_[i];
        }
      }
      return;
    }
    lines_[i]->SetTopKinematics(p.x, p.v, p.a);
    refreshed_[i] = 0;
    line_blocks_[i] = 0;
    line_ok_[i] = EvaluateTrussLine(i, d, v, abar, inertia, force, w, refresh_on) ? 1 : 0;
  });
  timings_.line_evaluate += Seconds(t0, Clock::now());
  for (int i : local_) {
    if (is_frame(i)) {
      const Vec6& ti = frames_[i]->top_inertia();
      const Vec6& tg = frames_[i]->top_g();
      top_in_[i] = ti.head<3>();
      top_g_[i] = tg.head<3>();
      top_min_[i] = ti.tail<3>();
      top_mg_[i] = tg.tail<3>();
      ref_[i] = frames_[i]->ReferenceForce();
      continue;
    }
    if (lines_[i]->top_free()) {
      // The hull supplies −k_c (x_t − x_f) to the line: the reaction R_i of the header.
      top_in_[i].setZero();
      top_g_[i] = -lines_[i]->connection_force();
    } else {
      top_in_[i] = lines_[i]->top_inertia();
      top_g_[i] = lines_[i]->top_g();
    }
    ref_[i] = lines_[i]->ReferenceForce();
  }
  if (reduction_ != nullptr) {
    // Every line's reaction, reference force and status (and with a tangent, or with the seabed
    // refresh, its 6×6 block and whether it was refreshed): slot = top_in (3), top_g (3), ok,
    // reference force [, S_i column-major (36), refreshed].
    const bool blocks = condensed && (w != nullptr || refresh_on);
    Exchange(
        blocks ? 45 : 8,
        [&](int i, double* x) {
          Vec3::Map(x) = top_in_[i];
          Vec3::Map(x + 3) = top_g_[i];
          x[6] = line_ok_[i];
          x[7] = ref_[i];
          if (blocks) {
            Mat6::Map(x + 8) = S_[i];
            x[44] = refreshed_[i] ? 1.0 + line_blocks_[i] : 0.0;  // refreshed, and its node blocks
          }
        },
        [&](int i, const double* x) {
          top_in_[i] = Eigen::Map<const Vec3>(x);
          top_g_[i] = Eigen::Map<const Vec3>(x + 3);
          line_ok_[i] = x[6] != 0.0 ? 1 : 0;
          ref_[i] = x[7];
          if (blocks) {
            S_[i] = Eigen::Map<const Mat6>(x + 8);
            refreshed_[i] = x[44] != 0.0 ? 1 : 0;
            line_blocks_[i] = refreshed_[i] ? static_cast<int>(x[44]) - 1 : 0;
          }
        });
  }
  failed_line_ = -1;
  for (int i = 0; i < num_lines() && failed_line_ < 0; ++i)
    if (!line_ok_[i]) failed_line_ = i;
  if (failed_line_ >= 0) return false;

  const auto t1 = Clock::now();  // the hull phase (after the exchange, which is timed on its own)
  const LoadContext ctx = ContextAt(t_);
  Vec6 hi, hf;
  HullParts(h_, ctx, &hi, &hf, /*memo=*/true);
  loads_ = loads_work_;
  Eigen::Map<Vec6>(inertia + hull_offset_) = hi;
  Eigen::Map<Vec6>(force + hull_offset_) = hf;
  line_force_.setZero();
  line_moment_.setZero();
  for (int i = 0; i < num_lines(); ++i) {
    const Vec3 F = -(top_in_[i] + top_g_[i]);
    line_force_ += F;
    line_moment_ += (h_.A.transpose() * fairleads_[i]).cross(F);
    if (is_frame(i)) line_moment_ -= top_min_[i] + top_mg_[i];
  }
  if (w == nullptr) {
    timings_.hull += Seconds(t1, Clock::now());
    if (global_refresh_ && have_w_last_ && !UpdateGlobalSeabedBlocks()) {
      // The modified matrix is not positive definite: a whole tangent at the last weights instead
      // (the same state, so the same residual).
      ++timings_.seabed_block_fallbacks;
      const TangentWeights wl = w_last_;
      return Evaluate(d, v, abar, inertia, force, &wl);
    }
    bool any = false;
    for (int i = 0; i < num_lines(); ++i) {
      if (!refreshed_[i]) continue;
      any = true;
      ++timings_.seabed_refreshes;
      timings_.seabed_blocks += line_blocks_[i];
    }
    if (!any) return true;
    // Some lines' blocks S_i are new: the 6×6 hull matrix K_hh + Σ S_i again, with the hull block of
    // the last tangent (in line order, as there).
    return FactorizeReducedHull();
  }
  ++timings_.tangents;
  HullTangent(q, v + hull_offset_, abar + hull_offset_, ctx, *w);
  const auto t2 = Clock::now();
  timings_.hull += Seconds(t1, t2);
  bool factored = true;
  if (condensed) {
    factored = FactorizeReducedHull();
  } else {
    FillGlobal();
    const auto t3 = Clock::now();
    timings_.reduction += Seconds(t2, t3);
    factored = cholmod_->Factorize();
    timings_.factorize += Seconds(t3, Clock::now());
  }
  return factored;
}

bool StrongCoupling::EvaluateTrussLine(int i, const double* d, const double* v, const double* abar, double* inertia,
                                       double* force, const TangentWeights* w, bool refresh_on) {
  LineSolver& L = *lines_[i];
  const int o = offset_[i];
  const TangentWeights* wl = w;
  const double* seabed_fn = nullptr;  // the nodes' normal forces from the test, if it formed them
  if (w == nullptr && refresh_on && have_w_last_) {
    if (options_.solver == StcSolver::kGlobal) {
      CollectSeabedBlocks(i, d + o, v + o, w_last_);
    } else if (options_.seabed_refresh_nodes && L.tangent_mode() == LineSolver::TangentMode::kSymmetricLdlt &&
               line_factored_[i]) {
      bool normals = false;
      const int first = RefreshSeabedBlocks(i, d + o, v + o, &normals);
      if (normals) seabed_fn = seabed_fn_[i].data();
      if (first >= 0) {
        refreshed_[i] = 1;
        if (L.FactorizeAssembledTangentFrom(first)) {
          CondenseLine(i);
        } else {  // not positive definite: a whole tangent at the last weights instead
          wl = &w_last_;
          seabed_fn = nullptr;
        }
      }
    } else if (SeabedTangentStale(i, d + o, v + o, w_last_, false)) {
      wl = &w_last_;
      refreshed_[i] = 1;
    } else if (L.model().seabed.enabled && L.model().seabed.friction_coefficient <= 0.0) {
      seabed_fn = seabed_fn_[i].data();
    }
  }
  const bool ok = seabed_fn != nullptr
                      ? L.EvaluateWithSeabedNormals(d + o, v + o, abar + o, inertia + o, force + o, seabed_fn)
                      : L.Evaluate(d + o, v + o, abar + o, inertia + o, force + o, wl);
  if (wl != nullptr && ok) {
    line_factored_[i] = L.tangent_mode() != LineSolver::TangentMode::kSymmetricAssembleOnly;
    if (refresh_on) SeabedTangentStale(i, d + o, v + o, *wl, /*store=*/true);
    T_[i] = h_.PointJacobian(fairleads_[i]);
    k_w_[i] = wl->force_x * k_conn_[i];
    if (options_.solver == StcSolver::kCondensed) CondenseLine(i);
  }
  return ok;
}

void StrongCoupling::CondenseLine(int i) {
  const LineSolver& L = *lines_[i];
  const Mat3& S = L.tangent_mode() == LineSolver::TangentMode::kLu ? L.factorization().LastPivot()
                                                                    : L.ldlt().LastPivot();
  if (L.top_free()) {
    // S here is the top node's pivot S_i + k I (see the header): k I − k² P = series springs.
    P_[i] = S.inverse();
    const double k = k_w_[i];
    Mat3 C = k * Mat3::Identity() - (k * k) * P_[i];
    if (options_.symmetric) C = (0.5 * (C + C.transpose())).eval();  // round-off only
    S_[i] = T_[i].transpose() * C * T_[i];
  } else {
    S_[i] = T_[i].transpose() * S * T_[i];
  }
}

int StrongCoupling::RefreshSeabedBlocks(int i, const double* d, const double* v, bool* normals) {
  LineSolver& L = *lines_[i];
  const SeabedModel& sb = L.model().seabed;
  *normals = false;
  if (!sb.enabled) return -1;
  Mat3* const kt = seabed_kt_[i].data();
  double* const kzz = seabed_kzz_[i].data();
  std::uint8_t* const nonzero = seabed_kt_nonzero_[i].data();
  const double* const contact = L.model().node_contact_m2.data();
  auto band = [&L](int j) { return L.seabed_band_m(j); };
  const int nu = static_cast<int>(seabed_kt_[i].size());
  const double eta = options_.seabed_tangent_refresh;
  int end = seabed_kt_end_[i], first = -1;
  // Node u's block becomes K (its stored block too); the scan reads kt[u] / kzz[u] only when it
  // judges node u, and the store's precondition (zero from end on) holds with end grown.
  auto renew = [&](int u, const Mat3& K) {
    const Mat3 delta = K - kt[u];
    L.AddToTangentDiagonal(u, 0.5 * (delta + delta.transpose()));
    kt[u] = K;
    kzz[u] = K(2, 2);
    nonzero[u] = !K.isZero(0.0);
    if (nonzero[u]) end = std::max(end, u + 1);
    if (first < 0) first = u;
    ++line_blocks_[i];
  };
  if (sb.friction_coefficient <= 0.0) {
    *normals = true;
    SeabedNormalsVisit(sb, contact, L.seabed_bands_m(), nu, d, v, w_last_, eta, node_mass_[i].data(), kzz,
                       seabed_kt_end_[i], seabed_fn_[i].data(), seabed_know_[i].data(), [&](int u, double k) {
                         Mat3 K = Mat3::Zero();
                         K(2, 2) = k;
                         renew(u, K);
                         return false;
                       });
  } else {
    SeabedBlocksVisit(sb, contact, band, nu, d, v, w_last_, eta, node_mass_[i].data(), kt, nonzero, seabed_kt_end_[i],
                      [&](int u, const Mat3& K) {
                        renew(u, K);
                        return false;
                      });
  }
  seabed_kt_end_[i] = end;
  return first;
}

StrongCoupling::NestedLine StrongCoupling::RefineLine(int i, const NewmarkIterate& it, double tolerance_N,
                                                      bool refresh_on) {
  NestedLine out;
  if (is_frame(i) || lines_[i]->top_free()) return out;
  LineSolver& L = *lines_[i];
  const int n = L.num_dofs(), o = offset_[i];
  double* const d = it.d + o;
  double* const v = it.v + o;
  double* const a = it.a + o;
  double* const abar = it.abar + o;
  const double* const in = it.inertia + o;
  const double* const f = it.force + o;
  const double* const an = it.an + o;
  const double* const gn = it.gn + o;
  const double af = it.alpha_f, caf = 1.0 - af, am = it.alpha_m, cam = 1.0 - am;
  double* const e = ext_[i].data();  // n + 3: the line's unknowns, then its top node
  double* const x = nest_x_[i].data();
  // e = -r_i = -(M abar + (1 - alpha_f) G + alpha_f G_n) on the line's rows, as Step forms it; returns
  // ‖r_i‖₂² and sets max |r_i|.
  double rmax = 0.0;
  auto negated_residual = [&] {
    double sq = 0.0;
    rmax = 0.0;
    for (int j = 0; j < n; ++j) {
      e[j] = -(in[j] + caf * f[j] + af * gn[j]);
      sq += e[j] * e[j];
      rmax = std::max(rmax, std::abs(e[j]));
    }
    return sq;
  };
  // Every line of every Refine comes here (63 × 1582 in 15 s of the case study) and most pass: first
  // max |r_i| alone, in four independent lanes (no add chain, no stores); only a line above the
  // tolerance takes the pass above (RefineLine's own instructions 308 -> 198 M there, docs §30). The
  // same verdict: a finite max is the same value in any order, and with a NaN in r_i both ways
  // return unchanged (the pass above by its non-finite ‖r_i‖₂).
  {
    double m4[4] = {0.0, 0.0, 0.0, 0.0};
    int j = 0;
    for (; j + 4 <= n; j += 4)
      for (int l = 0; l < 4; ++l) {
        const double r = std::abs(in[j + l] + caf * f[j + l] + af * gn[j + l]);
        m4[l] = r > m4[l] ? r : m4[l];
      }
    for (; j < n; ++j) {
      const double r = std::abs(in[j] + caf * f[j] + af * gn[j]);
      m4[0] = r > m4[0] ? r : m4[0];
    }
    const double m = std::max(std::max(m4[0], m4[1]), std::max(m4[2], m4[3]));
    if (!(m > tolerance_N)) return out;
  }
  double l2_prev = std::sqrt(negated_residual());
  if (!(rmax > tolerance_N) || !std::isfinite(l2_prev)) return out;  // passes (a NaN: Step's test)
  // Global solver: the line's block LDLᵀ of the last tangent, now (the same bits as the condensed
  // solver's in Evaluate): 988 of the 10 710 line tangents of 3 s of the case study, docs §25.
  // A line whose factorisation fails is not nested: the next whole-system correction handles it.
  if (!line_factored_[i]) {
    if (!L.FactorizeAssembledTangent()) return out;
    line_factored_[i] = 1;
  }
  refreshed_[i] = 0;
  line_blocks_[i] = 0;
  const bool lu = L.tangent_mode() == LineSolver::TangentMode::kLu;
  for (int k = 0; k < options_.line_iterations; ++k) {
    // δx_I = K_II⁻¹ (−r_I): the condensed factorisation's forward sweep with a zero top block, then its
    // back substitution from δx_f = 0 (the top held at the hull's iterate).
    e[n] = e[n + 1] = e[n + 2] = 0.0;
    if (lu)
      L.factorization().ForwardSubstitute(e);
    else
      L.ldlt().ForwardSubstitute(e);
    e[n] = e[n + 1] = e[n + 2] = 0.0;
    if (lu)
      L.factorization().BackSubstituteFromLast(e);
    else
      L.ldlt().BackSubstituteFromLast(e);
    double* const step = it.increment + o;
    for (int j = 0; j < n; ++j) {  // Step's correction on the line's DOFs, and the iteration's increment
      x[j] = e[j];
      d[j] += x[j];
      a[j] += it.da_dd * x[j];
      v[j] += it.dv_dd * x[j];
      abar[j] = cam * a[j] + am * an[j];
      step[j] += x[j];
    }
    ++out.corrections;
    if (!EvaluateTrussLine(i, it.d, it.v, it.abar, it.inertia, it.force, nullptr, refresh_on)) {
      out.ok = false;
      return out;
    }
    const double l2 = std::sqrt(negated_residual());
    if (!(l2 < l2_prev)) {
      // Not a descent for the line: back to the state before this correction.
      for (int j = 0; j < n; ++j) {
        d[j] -= x[j];
        a[j] -= it.da_dd * x[j];
        v[j] -= it.dv_dd * x[j];
        abar[j] = cam * a[j] + am * an[j];
        step[j] -= x[j];
      }
      out.undone = true;
      out.ok = EvaluateTrussLine(i, it.d, it.v, it.abar, it.inertia, it.force, nullptr, false);
      return out;
    }
    l2_prev = l2;
    if (rmax <= tolerance_N) break;
  }
  return out;
}

RefineStatus StrongCoupling::Refine(const NewmarkIterate& it) {
  if (!nesting_ || !have_w_last_) return RefineStatus::kUnchanged;
  const auto t0 = Clock::now();
  // Every line against the same tolerance, the test's at the iterate as evaluated.
  const double tol = it.residual_tolerance * ReferenceForce();
  // Only where the hull's rows pass (as Norms scales them): otherwise the system needs a
  // whole-system correction anyway, and the lines' own ones would be spent before it.
  {
    const double af = it.alpha_f;
    double hull_max = 0.0;
    for (int k = 0; k < 6; ++k) {
      const int j = hull_offset_ + k;
      const double r = it.inertia[j] + (1.0 - af) * it.force[j] + af * it.gn[j];
      hull_max = std::max(hull_max, std::abs(r) / (k < 3 ? 1.0 : hull_gyration_m_[k - 3]));
    }
    if (!(hull_max <= tol)) return RefineStatus::kUnchanged;
  }
  // The seabed refresh only with the condensed solver: a refreshed line tangent would change the
  // global matrix, whose factor is the next whole-system correction's (StcOptions).
  const bool refresh_on = options_.solver == StcSolver::kCondensed && options_.seabed_tangent_refresh > 0.0;
  runner_->ForEach(static_cast<int>(local_.size()), [&](int k) {
    const int i = local_[k];
    nested_[i] = RefineLine(i, it, tol, refresh_on);
    if (nested_[i].corrections > 0) {
      nest_in_[i] = lines_[i]->top_inertia();
      nest_g_[i] = lines_[i]->top_g();
      nest_ref_[i] = lines_[i]->ReferenceForce();
    }
  });
  if (reduction_ != nullptr) {
    // Every line's outcome: slot = corrections (−1: an evaluation failed), undone, refreshed, and of a
    // nested line its top reaction (3 + 3), reference force and S_i (36, column-major).
    Exchange(
        46,
        [&](int i, double* x) {
          const NestedLine& nl = nested_[i];
          x[0] = nl.ok ? nl.corrections : -1.0;
          x[1] = nl.undone ? 1.0 : 0.0;
          x[2] = refreshed_[i] ? 1.0 + line_blocks_[i] : 0.0;  // refreshed, and its node blocks
          Vec3::Map(x + 3) = nest_in_[i];
          Vec3::Map(x + 6) = nest_g_[i];
          x[9] = nest_ref_[i];
          Mat6::Map(x + 10) = S_[i];
        },
        [&](int i, const double* x) {
          NestedLine& nl = nested_[i];
          nl.ok = x[0] >= 0.0;
          nl.corrections = nl.ok ? static_cast<int>(x[0]) : 1;
          nl.undone = x[1] != 0.0;
          if (nl.corrections == 0) return;
          refreshed_[i] = x[2] != 0.0 ? 1 : 0;
          line_blocks_[i] = refreshed_[i] ? static_cast<int>(x[2]) - 1 : 0;
          nest_in_[i] = Eigen::Map<const Vec3>(x + 3);
          nest_g_[i] = Eigen::Map<const Vec3>(x + 6);
          nest_ref_[i] = x[9];
          S_[i] = Eigen::Map<const Mat6>(x + 10);
        });
  }
  // In line order: the hull's rows gain T_iᵀ ΔR_i of every refined line (its reaction's change).
  bool any = false, refactor = false;
  for (int i = 0; i < num_lines(); ++i) {
    const NestedLine& nl = nested_[i];
    if (nl.corrections == 0) continue;
    if (!nl.ok) {
      failed_line_ = i;
      timings_.nested += Seconds(t0, Clock::now());
      return RefineStatus::kFailed;
    }
    any = true;
    ++timings_.nested_lines;
    timings_.nested_corrections += nl.corrections + (nl.undone ? 1 : 0);
    timings_.nested_undone += nl.undone ? 1 : 0;
    Eigen::Map<Vec6>(it.inertia + hull_offset_) += h_.GeneralizedForce(fairleads_[i], nest_in_[i] - top_in_[i]);
    Eigen::Map<Vec6>(it.force + hull_offset_) += h_.GeneralizedForce(fairleads_[i], nest_g_[i] - top_g_[i]);
    top_in_[i] = nest_in_[i];
    top_g_[i] = nest_g_[i];
    ref_[i] = nest_ref_[i];
    if (refreshed_[i]) {
      refactor = true;
      ++timings_.seabed_refreshes;
      timings_.seabed_blocks += line_blocks_[i];
    }
  }
  if (any) {
    line_force_.setZero();
    line_moment_.setZero();
    for (int i = 0; i < num_lines(); ++i) {  // as Evaluate
      const Vec3 F = -(top_in_[i] + top_g_[i]);
      line_force_ += F;
      line_moment_ += (h_.A.transpose() * fairleads_[i]).cross(F);
      if (is_frame(i)) line_moment_ -= top_min_[i] + top_mg_[i];
    }
  }
  timings_.nested += Seconds(t0, Clock::now());
  if (refactor && !FactorizeReducedHull()) return RefineStatus::kFailed;
  return any ? RefineStatus::kRefined : RefineStatus::kUnchanged;
}

bool StrongCoupling::SeabedTangentStale(int i, const double* d, const double* v, const TangentWeights& w,
                                        bool store) {
  // Per unknown node u (line node j = u + 1, at d[3u..3u+3), v[3u..3u+3)): K_sb = the seabed
  // contact's weighted 3×3 tangent there (zero off the seabed or where the normal force is zero),
  // exactly as LineSolver adds it to the node's diagonal block. The test itself: SeabedBlocksStale
  // (stc_seabed_stale.h: why it is written that way, docs §30).
  const LineSolver& L = *lines_[i];
  const SeabedModel& sb = L.model().seabed;
  const int nu = static_cast<int>(seabed_kt_[i].size());
  if (!sb.enabled) return false;
  Mat3* const kt = seabed_kt_[i].data();
  std::uint8_t* const nonzero = seabed_kt_nonzero_[i].data();
  const double* const contact = L.model().node_contact_m2.data();
  auto band = [&L](int j) { return L.seabed_band_m(j); };
  const bool frictionless = sb.friction_coefficient <= 0.0;
  if (!store) {
    if (frictionless)
      return SeabedNormalsStale(sb, contact, L.seabed_bands_m(), nu, d, v, w, options_.seabed_tangent_refresh,
                                node_mass_[i].data(), seabed_kzz_[i].data(), seabed_kt_end_[i], seabed_fn_[i].data(),
                                seabed_know_[i].data());
    return SeabedBlocksStale(sb, contact, band, nu, d, v, w, options_.seabed_tangent_refresh, node_mass_[i].data(), kt,
                             nonzero, seabed_kt_end_[i]);
  }
  int end = 0;  // 1 + the last node with a block (SeabedBlocksStale's precondition)
  double* const kzz = seabed_kzz_[i].data();
  Vec3 g;
  Mat3 K;
  for (int u = 0; u < nu; ++u) {
    if (!(d[3 * u + 2] < sb.z_m)) {  // off the seabed: K = 0
      kt[u].setZero();
      kzz[u] = 0.0;
      nonzero[u] = 0;
      continue;
    }
    const int j = u + 1;
    if (frictionless) {  // EvaluateSeabedNode's K: zero but for its zz entry
      double fn_unused;
      const double k =
          SeabedNodeZZ(sb, contact[j], d[3 * u + 2], v[3 * u + 2], band(j), w.force_x, w.force_v, &fn_unused);
      kt[u].setZero();
      kt[u](2, 2) = k;
      kzz[u] = k;
      nonzero[u] = k != 0.0;
      if (nonzero[u]) end = u + 1;
      continue;
    }
    K.setZero();
    g.setZero();
    EvaluateSeabedNode(sb, contact[j], Eigen::Map<const Vec3>(d + 3 * u), Eigen::Map<const Vec3>(v + 3 * u), &g, &w,
                       &K, band(j));
    kt[u] = K;
    kzz[u] = K(2, 2);
    nonzero[u] = !K.isZero(0.0);
    if (nonzero[u]) end = u + 1;
  }
  seabed_kt_end_[i] = end;
  return false;
}

void StrongCoupling::CollectSeabedBlocks(int i, const double* d, const double* v, const TangentWeights& w) {
  std::vector<int>& du = seabed_du_[i];
  std::vector<Mat3>& dk = seabed_dk_[i];
  du.clear();
  dk.clear();
  LineSolver& L = *lines_[i];
  const SeabedModel& sb = L.model().seabed;
  if (!sb.enabled) return;
  Mat3* const kt = seabed_kt_[i].data();
  std::uint8_t* const nonzero = seabed_kt_nonzero_[i].data();
  const double* const contact = L.model().node_contact_m2.data();
  auto band = [&L](int j) { return L.seabed_band_m(j); };
  int end = seabed_kt_end_[i];
  // Renewing kt[u] inside the scan is safe: the scan reads kt[u] only when it judges node u. The
  // precondition (kt = 0 from end on) stays true with end grown to cover a new block.
  SeabedBlocksVisit(sb, contact, band, static_cast<int>(seabed_kt_[i].size()), d, v, w,
                    options_.seabed_tangent_refresh, node_mass_[i].data(), kt, nonzero, seabed_kt_end_[i],
                    [&](int u, const Mat3& K) {
                      const Mat3 delta = K - kt[u];
                      du.push_back(u);
                      dk.push_back(0.5 * (delta + delta.transpose()));
                      L.AddToTangentDiagonal(u, dk.back());
                      kt[u] = K;
                      seabed_kzz_[i][u] = K(2, 2);
                      nonzero[u] = !K.isZero(0.0);
                      if (nonzero[u]) end = std::max(end, u + 1);
                      return false;
                    });
  seabed_kt_end_[i] = end;
  // The line's own factorisation (the nesting's, RefineLine) is then of the old tangent: renewed there.
  if (!du.empty()) line_factored_[i] = 0;
}

bool StrongCoupling::UpdateGlobalSeabedBlocks() {
  update_first_.clear();
  update_dk_.clear();
  for (int i = 0; i < num_lines(); ++i) {
    if (is_frame(i) || seabed_du_[i].empty()) continue;
    for (std::size_t k = 0; k < seabed_du_[i].size(); ++k) {
      update_first_.push_back(offset_[i] + 3 * seabed_du_[i][k]);
      update_dk_.push_back(seabed_dk_[i][k]);
    }
    seabed_du_[i].clear();
    seabed_dk_[i].clear();
  }
  if (update_first_.empty()) return true;
  const auto t0 = Clock::now();
  const bool ok = cholmod_->UpdateBlocks(static_cast<int>(update_first_.size()), update_first_.data(),
                                         update_dk_.data());
  timings_.factorize += Seconds(t0, Clock::now());
  timings_.seabed_blocks += static_cast<long>(update_first_.size());
  return ok;
}

void StrongCoupling::Solve(double* rhs) {
  const auto t0 = Clock::now();
  const double exchange0 = timings_.exchange;  // the exchange below is timed on its own
  ++timings_.solves;
  if (options_.solver == StcSolver::kGlobal) {
    cholmod_->Solve(rhs);
    timings_.solve += Seconds(t0, Clock::now());
    return;
  }
  // Forward sweeps with the top block of the right-hand side zero: the last block becomes
  // g = -K_fI K_II⁻¹ b_I, and the hull equation gains Tᵀ g (see the header).
  // With connection elements the top block is the top node's own right-hand side, and after the
  // sweep it holds y_i: the hull gains k T_iᵀ P_i y_i.
  // A truss line with the constraint and the symmetric tangent: its rows swept in place (below).
  auto in_place = [&](int i) {
    return !is_frame(i) && !lines_[i]->top_free() && lines_[i]->tangent_mode() != LineSolver::TangentMode::kLu;
  };
  auto forward = [&](int i) {
    Eigen::VectorXd& e = ext_[i];
    if (is_frame(i)) {
      const FrameLineSolver& F = *frames_[i];
      const int n = F.num_dofs();
      e.head(n) = Eigen::Map<const Eigen::VectorXd>(rhs + offset_[i], n);
      e.tail<6>().setZero();
      if (F.tangent_mode() == FrameLineSolver::TangentMode::kLu)
        F.factorization().ForwardSubstitute(e.data());
      else
        F.ldlt().ForwardSubstitute(e.data());
      g_[i] = Tf_[i].transpose() * e.tail<6>();
      return;
    }
    LineSolver& L = *lines_[i];
    const int n = L.num_dofs();
    if (in_place(i)) {
      // The line's rows swept in place in rhs, the zero top block in a local (the split sweeps of
      // BlockTridiagonalLdlt<3>): the same operations on the same numbers as through ext_, without
      // its copy in and out (258 M of 15 s of the case study, docs §31). The back sweep below
      // reads rhs's line rows as this sweep left them.
      Vec3 top = Vec3::Zero();
      L.ldlt().ForwardSubstitute(rhs + offset_[i], top.data());
      g_[i] = T_[i].transpose() * top;
      return;
    }
    e.head(n) = Eigen::Map<const Eigen::VectorXd>(rhs + offset_[i], n);
    if (!L.top_free()) e.tail<3>().setZero();
    if (L.tangent_mode() == LineSolver::TangentMode::kLu)
      L.factorization().ForwardSubstitute(e.data());
    else
      L.ldlt().ForwardSubstitute(e.data());
    if (L.top_free())
      g_[i] = k_w_[i] * (T_[i].transpose() * (P_[i] * e.tail<3>()));
    else
      g_[i] = T_[i].transpose() * e.tail<3>();
  };
  // Lines in pairs: two in-place sweeps interleaved (BlockTridiagonalLdlt<3>::ForwardSubstitutePair,
  // the same bits as one after the other; a sweep is a latency-bound chain, two chains run in nearly
  // the time of one).
  const int nl = static_cast<int>(local_.size());
  runner_->ForEach((nl + 1) / 2, [&](int k) {
    const int i = local_[2 * k];
    if (2 * k + 1 == nl) return forward(i);
    const int j = local_[2 * k + 1];
    if (!in_place(i) || !in_place(j)) {
      forward(i);
      forward(j);
      return;
    }
    Vec3 ti = Vec3::Zero(), tj = Vec3::Zero();
    BlockTridiagonalLdlt<3>::ForwardSubstitutePair(lines_[i]->ldlt(), rhs + offset_[i], ti.data(), lines_[j]->ldlt(),
                                                   rhs + offset_[j], tj.data());
    g_[i] = T_[i].transpose() * ti;
    g_[j] = T_[j].transpose() * tj;
  });
  if (reduction_ != nullptr)
    Exchange(
        6, [&](int i, double* x) { Vec6::Map(x) = g_[i]; },
        [&](int i, const double* x) { g_[i] = Eigen::Map<const Vec6>(x); });
  Vec6 b = Eigen::Map<const Vec6>(rhs + hull_offset_);
  for (int i = 0; i < num_lines(); ++i) b += g_[i];
  const Vec6 dq = red_lu_.solve(b);
  Eigen::Map<Vec6>(rhs + hull_offset_) = dq;
  auto back = [&](int i) {
    Eigen::VectorXd& e = ext_[i];
    if (is_frame(i)) {
      const FrameLineSolver& F = *frames_[i];
      const int n = F.num_dofs();
      e.tail<6>() = Tf_[i] * dq;
      if (F.tangent_mode() == FrameLineSolver::TangentMode::kLu)
        F.factorization().BackSubstituteFromLast(e.data());
      else
        F.ldlt().BackSubstituteFromLast(e.data());
      Eigen::Map<Eigen::VectorXd>(rhs + offset_[i], n) = e.head(n);
      return;
    }
    LineSolver& L = *lines_[i];
    const int n = L.num_dofs();
    if (in_place(i)) {  // in place, as above
      const Vec3 top = T_[i] * dq;
      L.ldlt().BackSubstituteFromLast(rhs + offset_[i], top.data());
      return;
    }
    if (L.top_free())
      e.tail<3>() = P_[i] * (e.tail<3>() + k_w_[i] * (T_[i] * dq));
    else
      e.tail<3>() = T_[i] * dq;
    if (L.tangent_mode() == LineSolver::TangentMode::kLu)
      L.factorization().BackSubstituteFromLast(e.data());
    else
      L.ldlt().BackSubstituteFromLast(e.data());
    Eigen::Map<Eigen::VectorXd>(rhs + offset_[i], n) = e.head(n);
  };
  // The back sweeps in pairs too, and in reverse line order: on one thread the lines swept last come
  // first, their factors and rows still in the cache (the factors of the case study's 63 lines fill
  // about the 1 MB L2 of this machine). Each line's sweep is its own: the order changes no bits.
  runner_->ForEach((nl + 1) / 2, [&](int k) {
    const int i = local_[nl - 1 - 2 * k];
    if (2 * k + 1 == nl) return back(i);
    const int j = local_[nl - 2 - 2 * k];
    if (!in_place(i) || !in_place(j)) {
      back(i);
      back(j);
      return;
    }
    const Vec3 ti = T_[i] * dq, tj = T_[j] * dq;
    BlockTridiagonalLdlt<3>::BackSubstituteFromLastPair(lines_[i]->ldlt(), rhs + offset_[i], ti.data(),
                                                        lines_[j]->ldlt(), rhs + offset_[j], tj.data());
  });
  timings_.solve += Seconds(t0, Clock::now()) - (timings_.exchange - exchange0);
}

bool StrongCoupling::FactorizeReducedHull() {
  const auto t0 = Clock::now();
  K_red_ = K_hh_;
  for (int i = 0; i < num_lines(); ++i) K_red_ += S_[i];  // in line order
  const auto t1 = Clock::now();
  timings_.reduction += Seconds(t0, t1);
  red_lu_.compute(K_red_);
  reduced_rcond_ = red_lu_.rcond();
  const bool ok = K_red_.allFinite() && reduced_rcond_ > 1e3 * std::numeric_limits<double>::epsilon();
  timings_.factorize += Seconds(t1, Clock::now());
  return ok;
}

double StrongCoupling::ReferenceForce() const {
  // ref_: every line's LineSolver::ReferenceForce() at the last Evaluate (gathered with a reduction).
  double r = hull_reference_force_;
  for (double f : ref_) r = std::max(r, f);
  return r;
}

void StrongCoupling::AcceptStep() {
  // NewmarkIntegrator leaves the converged arrays (every line's segment of d and v, the last Evaluate's
  // or RefineLine's) unchanged until the next step's PrepareStep passes them back as d_n: the lines'
  // copies of them there are skipped (a StrongCoupling is built for each integrator; its constructor's
  // EnableTopCoupling forgets any earlier state).
  for (int i : local_) {
    if (is_frame(i))
      frames_[i]->AcceptStep();
    else
      lines_[i]->AcceptStepKeepingState();
  }
  hull_->AcceptStep(h_.State(), t_);
  memo_valid_ = false;
}

namespace {

// Over x[0..n): Σ x_k², max |x_k| (NaN when any x_k is NaN) and the index of its first occurrence
// (the first NaN's), and the same max of dx (when not null): ArraySquaredNorms, whose four lanes
// are x_k with k mod 4 counted from the segment's start (not from an address), so a line gives the
// same bits in the single-process DOF vector and in a part's. (Before: one sequential sum, whose
// add-latency chain made this 4-5 % of an StC run; docs/performance.md §24.)
std::array<double, 4> SegmentNorms(const double* x, const double* dx, int n) {
  const SquaredNorms s = ArraySquaredNorms(x, dx, n);
  return {s.squares, s.norms.residual_max, static_cast<double>(s.norms.worst_dof), s.norms.increment_max};
}

}  // namespace

NewtonNorms StrongCoupling::Norms(const Eigen::VectorXd& r, const Eigen::VectorXd* dx) {
  // ‖r‖₂² = Σ_i ‖r_i‖₂² + ‖r_h‖₂² in DOF order (lines, then the hull), each term summed sequentially
  // (SegmentNorms); the maxima and the first DOF attaining the largest |r| likewise in DOF order,
  // so it is the single-process DOF the max-norm is found at.
  // O(DOFs) of trivial work: a plain loop (a parallel phase would cost more than it saves).
  for (int i : local_)
    norms_[i] = SegmentNorms(r.data() + offset_[i], dx != nullptr ? dx->data() + offset_[i] : nullptr,
                             line_dofs(i));
  if (reduction_ != nullptr)
    Exchange(
        4, [&](int i, double* x) { std::copy(norms_[i].begin(), norms_[i].end(), x); },
        [&](int i, const double* x) { std::copy(x, x + 4, norms_[i].begin()); });
  // The hull's rotation rows in force and length units (hull_gyration_m_): moment / r_k and
  // rotation increment × r_k, as the force at the radius of gyration that gives the same angular
  // acceleration and the displacement of a point there (StrongCoupling's header).
  double hr[6], hdx[6];
  for (int k = 0; k < 6; ++k) {
    const double L = k < 3 ? 1.0 : hull_gyration_m_[k - 3];
    hr[k] = r[hull_offset_ + k] / L;
    if (dx != nullptr) hdx[k] = (*dx)[hull_offset_ + k] * L;
  }
  const std::array<double, 4> hull = SegmentNorms(hr, dx != nullptr ? hdx : nullptr, 6);
  auto larger = [](double a, double m) { return a > m || (std::isnan(a) && !std::isnan(m)); };
  double sq = 0.0, m = -1.0, mi = 0.0;
  int worst = 0;
  for (int i = 0; i <= num_lines(); ++i) {
    const std::array<double, 4>& s = i < num_lines() ? norms_[i] : hull;
    const int base = i < num_lines() ? system_offset_[i] : system_hull_offset();
    sq += s[0];
    if (larger(s[1], m)) m = s[1], worst = base + static_cast<int>(s[2]);
    if (larger(s[3], mi)) mi = s[3];
  }
  NewtonNorms n;
  n.residual_l2 = std::sqrt(sq);
  n.residual_max = std::max(m, 0.0);
  n.worst_dof = worst;
  n.increment_max = dx != nullptr ? mi : 0.0;
  return n;
}

bool StrongCoupling::AllFinite(const Eigen::VectorXd& x) {
  // norms_[i][0] as the scratch flag of line i (Norms overwrites it before any use).
  for (int i : local_) norms_[i][0] = x.segment(offset_[i], line_dofs(i)).allFinite() ? 1.0 : 0.0;
  if (reduction_ != nullptr)
    Exchange(
        1, [&](int i, double* s) { s[0] = norms_[i][0]; }, [&](int i, const double* s) { norms_[i][0] = s[0]; });
  bool finite = x.segment<6>(hull_offset_).allFinite();
  for (const auto& f : norms_) finite = finite && f[0] != 0.0;
  return finite;
}

// Global matrix, upper triangle by columns. Line i's unknowns occupy [o_i, o_i + 3 n_i) (block b =
// node b + 1), the hull [H, H + 6). Column (line i, block b, component c): rows of block b-1
// (A(b-1, b) = upper[b-1]) then block b rows 0..c (diag[b]). Hull column k: for every line its last
// block, then hull rows 0..k. Constraint: the last block is the last free node, coupled by K_If T
// (K_If = upper[n_i - 1], the block to the top node), and the hull block is K_hh + Σ Tᵀ K_ff T
// (K_ff = diag[n_i]). Connection element: the last block is the top node itself (diag includes
// k I), coupled by −k T, and the hull block is K_hh + Σ k TᵀT (k = w_x k_c). A frame line has 6×6
// blocks (B = 6 below) and is coupled by K_If T_f, its top adding T_fᵀ K_ff T_f to the hull block.
void StrongCoupling::BuildGlobalPattern() {
  col_ptr_.assign(1, 0);
  row_index_.clear();
  for (int i = 0; i < num_lines(); ++i) {
    const int B = is_frame(i) ? 6 : 3;
    const int nb = line_dofs(i) / B, o = offset_[i];
    for (int b = 0; b < nb; ++b)
      for (int c = 0; c < B; ++c) {
        if (b > 0)
          for (int r = 0; r < B; ++r) row_index_.push_back(o + B * (b - 1) + r);
        for (int r = 0; r <= c; ++r) row_index_.push_back(o + B * b + r);
        col_ptr_.push_back(static_cast<int>(row_index_.size()));
      }
  }
  for (int k = 0; k < 6; ++k) {
    for (int i = 0; i < num_lines(); ++i) {
      const int B = is_frame(i) ? 6 : 3;
      const int nb = line_dofs(i) / B;
      for (int r = 0; r < B; ++r) row_index_.push_back(offset_[i] + B * (nb - 1) + r);
    }
    for (int r = 0; r <= k; ++r) row_index_.push_back(hull_offset_ + r);
    col_ptr_.push_back(static_cast<int>(row_index_.size()));
  }
  cholmod_->Analyze(num_dofs_, col_ptr_, row_index_, options_.ordering, options_.factor);
}

void StrongCoupling::FillGlobal() {
  double* x = cholmod_->values();
  Mat6 Khh = K_hh_;
  for (int i = 0; i < num_lines(); ++i) {
    if (is_frame(i)) {
      const auto& J = frames_[i]->tangent();
      const int nb = frames_[i]->num_dofs() / 6;
      for (int b = 0; b < nb; ++b)
        for (int c = 0; c < 6; ++c) {
          if (b > 0)
            for (int r = 0; r < 6; ++r) *x++ = J.upper[b - 1](r, c);
          for (int r = 0; r <= c; ++r) *x++ = J.diag[b](r, c);
        }
      Khh += Tf_[i].transpose() * J.diag[nb] * Tf_[i];
      continue;
    }
    const auto& J = lines_[i]->tangent();
    const int nb = lines_[i]->num_dofs() / 3;
    for (int b = 0; b < nb; ++b)
      for (int c = 0; c < 3; ++c) {
        if (b > 0)
          for (int r = 0; r < 3; ++r) *x++ = J.upper[b - 1](r, c);
        for (int r = 0; r <= c; ++r) *x++ = J.diag[b](r, c);
      }
    if (lines_[i]->top_free())
      Khh += k_w_[i] * (T_[i].transpose() * T_[i]);
    else
      Khh += T_[i].transpose() * J.diag[nb] * T_[i];
  }
  for (int k = 0; k < 6; ++k) {
    for (int i = 0; i < num_lines(); ++i) {
      if (is_frame(i)) {
        const auto& J = frames_[i]->tangent();
        const int nb = frames_[i]->num_dofs() / 6;
        const Vec6 col = J.upper[nb - 1] * Tf_[i].col(k);
        for (int r = 0; r < 6; ++r) *x++ = col(r);
        continue;
      }
      const auto& J = lines_[i]->tangent();
      const int nb = lines_[i]->num_dofs() / 3;
      const Vec3 col = lines_[i]->top_free() ? Vec3(-k_w_[i] * T_[i].col(k)) : Vec3(J.upper[nb - 1] * T_[i].col(k));
      for (int r = 0; r < 3; ++r) *x++ = col(r);
    }
    for (int r = 0; r <= k; ++r) *x++ = Khh(r, k);
  }
}

}  // namespace fps::engine
