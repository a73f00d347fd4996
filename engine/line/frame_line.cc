#include "engine/line/frame_line.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "engine/core/error.h"
#include "engine/core/ramp.h"
#include "engine/core/rotations.h"

namespace fps::engine {

bool FrameLineModel::NodeHasFrame(int j) const {
  const int ne = num_elements();
  return (j - 1 >= 0 && kind[j - 1] == ElementKind::kFrame) || (j < ne && kind[j] == ElementKind::kFrame);
}

FrameLineModel FrameModelFromLine(const LineModel& line, double EI_Nm2, double GJ_Nm2, double r2_m2) {
  FrameLineModel m;
  m.line = line;
  const int ne = line.num_elements();
  m.kind.assign(ne, ElementKind::kFrame);
  m.frame.resize(ne);
  m.node_rotary_inertia_kg_m2.assign(line.num_nodes(), 0.0);
  for (int e = 0; e < ne; ++e) {
    const ElementProps& p = line.elements[e];
    m.frame[e] = {p.L0, p.EA, p.c_axial, EI_Nm2, EI_Nm2, GJ_Nm2};
    for (int j : {e, e + 1}) m.node_rotary_inertia_kg_m2[j] += 0.5 * p.mass * r2_m2;
  }
  return m;
}

FrameLineSolver::FrameLineSolver(const FrameLineModel& model, const FluidField* fluid,
                                 const TopMotionSource* top, LoadSchedule schedule,
                                 const TopRotationSource* top_rotation)
    : model_(model), fluid_(fluid), top_(top), top_rotation_(top_rotation), schedule_(schedule) {
  nn_ = model_.num_nodes();
  const int ne = model_.num_elements();
  FPS_DEMAND(nn_ >= 3, "line '" << model_.line.name << "' needs at least 2 elements, has " << nn_ - 1);
  FPS_DEMAND(static_cast<int>(model_.kind.size()) == ne && static_cast<int>(model_.frame.size()) == ne &&
                 static_cast<int>(model_.node_rotary_inertia_kg_m2.size()) == nn_,
             "frame model sizes: kind " << model_.kind.size() << ", frame " << model_.frame.size()
                                        << ", rotary inertia " << model_.node_rotary_inertia_kg_m2.size());
  has_frame_.assign(nn_, 0);
  for (int j = 0; j < nn_; ++j) has_frame_[j] = model_.NodeHasFrame(j) ? 1 : 0;
  for (int j = 0; j < nn_; ++j)
    FPS_DEMAND(!has_frame_[j] || model_.node_rotary_inertia_kg_m2[j] > 0.0,
               "line '" << model_.line.name << "': node " << j << " needs a rotary inertia > 0");
  first_ = (model_.anchor_end == EndCondition::kPinned && has_frame_[0]) ? 0 : 1;
  const int last = (model_.top_end == EndCondition::kPinned && has_frame_[nn_ - 1]) ? nn_ - 1 : nn_ - 2;
  num_blocks_ = last - first_ + 1;

  hydro_ = model_.line.elements;
  rot_reg_.assign(nn_, 0.0);
  for (int e = 0; e < ne; ++e) {
    if (model_.kind[e] != ElementKind::kFrame) continue;
    hydro_[e].EA = 0.0;
    hydro_[e].c_axial = 0.0;
    hydro_[e].compression = true;
    // Statics tangent regularisation of the rotations: 1e-6 of the element's rotational stiffness.
    // It removes the zero pivot of a twist that nothing restrains (a frame segment between truss
    // segments, a pinned-pinned line) and changes only the Newton matrix, never the residual, so the
    // equilibrium found is the same; Newton's contraction rate degrades by ~1e-6 at most.
    const FrameElementProps& f = model_.frame[e];
    const double k_rot = std::max({f.EI2, f.EI3, f.GJ}) / f.L0;
    for (int j : {e, e + 1}) rot_reg_[j] = std::max(rot_reg_[j], 1e-6 * k_rot);
  }
  for (auto* vec : {&x_, &v_, &abar_, &w_, &alpha_, &uf_, &af_, &psi_base_, &psi_cur_, &kappa_, &moment_})
    vec->assign(nn_, Vec3::Zero());
  for (auto* vec : {&Q_, &Qc_, &Q0_}) vec->assign(nn_, Mat3::Identity());
  for (auto* vec : {&g_, &in_, &load_}) vec->assign(nn_, Vec6::Zero());
  tension_.assign(ne, 0.0);
  fres_.resize(ne);
  for (double w : model_.line.node_weight_N) max_node_weight_ = std::max(max_node_weight_, std::abs(w));
  // Touchdown smoothing band per node, as LineSolver::SetSeabedSmoothing.
  seabed_band_m_.assign(nn_, 0.0);
  const LineModel& lm = model_.line;
  for (int j = 0; j < nn_ && j < static_cast<int>(lm.node_contact_m2.size()) &&
                  j < static_cast<int>(lm.node_weight_N.size());
       ++j) {
    const double kA = lm.seabed.stiffness_Pa_per_m * lm.node_contact_m2[j];
    if (kA > 0.0 && lm.node_weight_N[j] > 0.0)
      seabed_band_m_[j] = lm.seabed.smoothing_fraction * lm.node_weight_N[j] / kA;
  }
  J_.Resize(num_blocks_);
  lu_.Reserve(num_blocks_);
  for (auto* vec : {&work_d_, &work_v_, &work_a_, &work_i_, &work_g_, &work_r_}) vec->setZero(num_dofs());
}

void FrameLineSolver::SetShape(const std::vector<Vec3>& x) {
  const std::vector<Mat3> Q0 = Q0_;  // outside the time loop: allocation is fine
  SetPositions(x);
  Q0_ = Q0;
}

void FrameLineSolver::MoveNodes(const std::vector<Vec3>& x) {
  FPS_DEMAND(static_cast<int>(x.size()) == nn_, "positions " << x.size() << " for " << nn_ << " nodes");
  x_ = x;
  Q_ = Qc_;
  for (auto* vec : {&v_, &abar_, &w_, &alpha_, &psi_base_, &psi_cur_}) std::fill(vec->begin(), vec->end(), Vec3::Zero());
  top_x_ = x_.back();
}

void FrameLineSolver::EnableTopCoupling(TangentMode mode) {
  FPS_DEMAND(model_.top_end == EndCondition::kClamped,
             "line '" << model_.line.name << "': strong coupling needs a clamped top");
  FPS_DEMAND(first_ + num_blocks_ == nn_ - 1, "clamped top: the last block is node " << nn_ - 2);
  top_coupled_ = true;
  tangent_mode_ = mode;
  J_.Resize(num_blocks_ + 1);
  lu_.Reserve(num_blocks_ + 1);
  ldlt_.Reserve(num_blocks_ + 1);
}

void FrameLineSolver::SetPositions(const std::vector<Vec3>& x) {
  FPS_DEMAND(static_cast<int>(x.size()) == nn_, "positions " << x.size() << " for " << nn_ << " nodes");
  std::vector<Mat3> Q(nn_);
  Vec3 t_prev = Vec3::Zero(), n_prev = Vec3::Zero();
  for (int j = 0; j < nn_; ++j) {
    const Vec3 a = (x[std::min(j + 1, nn_ - 1)] - x[j]).normalized();
    const Vec3 b = (x[j] - x[std::max(j - 1, 0)]).normalized();
    const Vec3 t = j == 0 ? a : j == nn_ - 1 ? b : (a + b).normalized();
    Vec3 n;
    if (j == 0) {
      // Any normal: the horizontal one for a non-vertical line, else x.
      n = Vec3::UnitZ().cross(t);
      if (n.norm() < 1e-6) n = Vec3::UnitY().cross(t);
      n.normalize();
    } else {
      // Parallel transport: the minimal rotation taking t_prev to t applied to n_prev.
      const Vec3 axis = t_prev.cross(t);
      const double s = axis.norm(), c = t_prev.dot(t);
      n = (s > 1e-14 ? RotationExp(std::atan2(s, c) / s * axis) : Mat3::Identity()) * n_prev;
      n = (n - n.dot(t) * t).normalized();
    }
    Q[j].col(0) = t;
    Q[j].col(1) = n;
    Q[j].col(2) = t.cross(n);
    t_prev = t;
    n_prev = n;
  }
  SetState(x, Q);
}

void FrameLineSolver::SetState(const std::vector<Vec3>& x, const std::vector<Mat3>& triads) {
  FPS_DEMAND(static_cast<int>(x.size()) == nn_ && static_cast<int>(triads.size()) == nn_,
             "state sizes " << x.size() << ", " << triads.size() << " for " << nn_ << " nodes");
  x_ = x;
  Q_ = Qc_ = Q0_ = triads;
  for (auto* vec : {&v_, &abar_, &w_, &alpha_, &psi_base_, &psi_cur_}) std::fill(vec->begin(), vec->end(), Vec3::Zero());
  top_x_ = x_.back();
  ComputeBendingOutput();
}

void FrameLineSolver::SetNodalLoad(int node, const Vec3& force, const Vec3& moment) {
  FPS_DEMAND(node >= 0 && node < nn_, "node " << node);
  load_[node] << force, moment;
  max_load_ = 0.0;
  for (const auto& l : load_) max_load_ = std::max(max_load_, l.cwiseAbs().maxCoeff());
}

Eigen::VectorXd FrameLineSolver::FreeDofs() const {
  Eigen::VectorXd d = Eigen::VectorXd::Zero(num_dofs());
  for (int b = 0; b < num_blocks_; ++b) {
    const int j = first_ + b;
    if (!TranslationPrescribed(j)) d.segment<3>(6 * b) = x_[j];
  }
  return d;
}

Eigen::VectorXd FrameLineSolver::FreeVelocities() const {
  Eigen::VectorXd d = Eigen::VectorXd::Zero(num_dofs());
  for (int b = 0; b < num_blocks_; ++b) {
    const int j = first_ + b;
    if (!TranslationPrescribed(j)) d.segment<3>(6 * b) = v_[j];
    if (has_frame_[j]) d.segment<3>(6 * b + 3) = w_[j];
  }
  return d;
}

void FrameLineSolver::UpdateFluid(double t) {
  const double r = Ramp(t, schedule_.ramp_s).r;
  fluid_->Kinematics(x_, t, {statics_ ? 0.0 : r, schedule_.ramp_current ? r : 1.0}, uf_, af_);
}

void FrameLineSolver::PrepareStep(double t_new, const double* d_last, const double* v_last) {
  for (int b = 0; b < num_blocks_; ++b) {
    const int j = first_ + b;
    if (!TranslationPrescribed(j)) {
      x_[j] = Eigen::Map<const Vec3>(d_last + 6 * b);
      v_[j] = Eigen::Map<const Vec3>(v_last + 6 * b);
    }
    // The converged triads Qc_ belong to these rotation DOFs (AcceptStep): Q(d) = exp(d - d_n) Qc.
    if (has_frame_[j]) psi_base_[j] = Eigen::Map<const Vec3>(d_last + 6 * b + 3);
  }
  if (top_ != nullptr && !top_coupled_) top_->Evaluate(t_new, &top_x_, &top_v_, &top_a_);
  if (top_rotation_ != nullptr && !top_coupled_) top_rotation_->Evaluate(t_new, &top_R_, &top_w_, &top_alpha_);
  x_[nn_ - 1] = top_x_;
  UpdateFluid(t_new);
}

void FrameLineSolver::AddBlock(int r, int c, const Mat6& blk) {
  // Blocks 0..num_blocks_-1 are the line's DOFs; in coupled mode block num_blocks_ is the top node,
  // whose translations are the coupling's (not dummies).
  const int br = r - first_, bc = c - first_, nb = J_.size();
  if (br < 0 || br >= nb || bc < 0 || bc >= nb) return;
  Mat6 m = blk;
  if (TranslationPrescribed(r) && br < num_blocks_) m.topRows<3>().setZero();
  if (TranslationPrescribed(c) && bc < num_blocks_) m.leftCols<3>().setZero();
  if (!has_frame_[r]) m.bottomRows<3>().setZero();
  if (!has_frame_[c]) m.rightCols<3>().setZero();
  if (br == bc)
    J_.diag[br] += m;
  else if (bc == br + 1)
    J_.upper[br] += m;
  else if (br == bc + 1)
    J_.lower[bc] += m;
}

bool FrameLineSolver::Evaluate(const double* d, const double* v, const double* abar, double* inertia,
                               double* force, const TangentWeights* w) {
  const LineModel& lm = model_.line;
  const int ne = model_.num_elements();
  for (int b = 0; b < num_blocks_; ++b) {
    const int j = first_ + b;
    if (!TranslationPrescribed(j)) {
      x_[j] = Eigen::Map<const Vec3>(d + 6 * b);
      v_[j] = Eigen::Map<const Vec3>(v + 6 * b);
      abar_[j] = Eigen::Map<const Vec3>(abar + 6 * b);
    }
    if (has_frame_[j]) {
      psi_cur_[j] = Eigen::Map<const Vec3>(d + 6 * b + 3);
      Q_[j] = RotationExp(psi_cur_[j] - psi_base_[j]) * Qc_[j];
      w_[j] = Eigen::Map<const Vec3>(v + 6 * b + 3);
      alpha_[j] = Eigen::Map<const Vec3>(abar + 6 * b + 3);
    }
  }
  x_[0] = lm.anchor;
  v_[0].setZero();
  abar_[0].setZero();
  x_[nn_ - 1] = top_x_;
  v_[nn_ - 1] = top_v_;
  abar_[nn_ - 1] = top_a_;
  if (first_ > 0) {  // clamped anchor
    Q_[0] = Q0_[0];
    w_[0].setZero();
    alpha_[0].setZero();
  }
  if (first_ + num_blocks_ < nn_) {  // clamped top: follows the support's rotation
    Q_[nn_ - 1] = top_R_ * Q0_[nn_ - 1];
    w_[nn_ - 1] = top_w_;
    alpha_[nn_ - 1] = top_alpha_;
  }
  for (int j = 0; j < nn_; ++j) {
    g_[j].setZero();
    in_[j].setZero();
  }
  if (w != nullptr) J_.SetZero();
  const double fx = w != nullptr ? w->force_x : 0.0, fv = w != nullptr ? w->force_v : 0.0;

  double max_tension = 0.0;
  TrussResult res;
  TrussTangent tan;
  FrameTangent ftan;
  Mat6 blk;
  for (int e = 0; e < ne; ++e) {
    // Hydrodynamics, mass and weight (and, for a truss, its axial force): the truss kernel.
    const TrussKinematics k{x_[e],       x_[e + 1], v_[e],  v_[e + 1],  abar_[e],
                            abar_[e + 1], uf_[e],   uf_[e + 1], af_[e], af_[e + 1]};
    EvaluateTruss(hydro_[e], k, &res, w, w != nullptr ? &tan : nullptr, allow_compression_);
    g_[e].head<3>() += res.g1;
    g_[e + 1].head<3>() += res.g2;
    in_[e].head<3>() += res.i1;
    in_[e + 1].head<3>() += res.i2;
    tension_[e] = res.tension;
    if (w != nullptr) {
      for (int a = 0; a < 2; ++a)
        for (int c = 0; c < 2; ++c) {
          blk.setZero();
          blk.topLeftCorner<3, 3>() = tan.k[a][c];
          AddBlock(e + a, e + c, blk);
        }
    }
    if (model_.kind[e] == ElementKind::kFrame) {
      const FrameKinematics fk{x_[e], x_[e + 1], Q_[e], Q_[e + 1], v_[e], v_[e + 1]};
      if (!EvaluateFrame(model_.frame[e], fk, &fres_[e], w != nullptr ? &ftan : nullptr)) return false;
      g_[e] += fres_[e].f.head<6>();
      g_[e + 1] += fres_[e].f.tail<6>();
      tension_[e] = fres_[e].tension;
      if (w != nullptr) {
        // d/dd = force_x K + force_v C (C acts on the translational velocities).
        for (int a = 0; a < 2; ++a)
          for (int c = 0; c < 2; ++c) {
            blk = fx * ftan.K.block<6, 6>(6 * a, 6 * c);
            blk.leftCols<3>() += fv * ftan.C.block<6, 3>(6 * a, 3 * c);
            AddBlock(e + a, e + c, blk);
          }
      }
    }
    max_tension = std::max(max_tension, std::abs(tension_[e]));
  }
  // Rotary inertia, isotropic: moment j alpha (its tangent, w_m j I, is added after the J(psi)
  // column factor below: alpha is the Newmark acceleration of d_rot itself, not a spin).
  for (int j = 0; j < nn_; ++j) {
    if (!has_frame_[j]) continue;
    in_[j].tail<3>() += model_.node_rotary_inertia_kg_m2[j] * alpha_[j];
  }
  if (lm.seabed.enabled) {
    Mat3 kt;
    Vec3 gt;
    for (int j = 0; j < nn_; ++j) {
      if (x_[j].z() >= lm.seabed.z_m) continue;
      kt.setZero();
      gt.setZero();
      EvaluateSeabedNode(lm.seabed, lm.node_contact_m2[j], x_[j], v_[j], &gt, w,
                         w != nullptr ? &kt : nullptr, seabed_band_m_[j]);
      g_[j].head<3>() += gt;
      if (w != nullptr) {
        blk.setZero();
        blk.topLeftCorner<3, 3>() = kt;
        AddBlock(j, j, blk);
      }
    }
  }
  for (int j = 0; j < nn_; ++j) g_[j] -= load_[j];
  if (model_.top_end == EndCondition::kPinned && model_.top_spring_Nm_rad > 0.0 && has_frame_[nn_ - 1]) {
    // Bend stiffener: G gains k psi, psi = log(Q_top Q_s^T) (Q_s = R_support Q_top,0); a spin dth of
    // Q_top changes psi by J^{-1}(psi) dth.
    const double k = model_.top_spring_Nm_rad;
    const Vec3 psi = RotationLog(Q_[nn_ - 1] * (top_R_ * Q0_[nn_ - 1]).transpose());
    g_[nn_ - 1].tail<3>() += k * psi;
    const int b = nn_ - 1 - first_;
    if (w != nullptr && b < num_blocks_)
      J_.diag[b].bottomRightCorner<3, 3>() += (fx * k) * LeftJacobianInverse(psi);
  }
  if (w != nullptr) {
    for (int b = 0; b < num_blocks_; ++b) {
      const int j = first_ + b;
      if (!has_frame_[j]) continue;
      if (statics_) {
        J_.diag[b].bottomRightCorner<3, 3>().diagonal().array() += rot_reg_[j];
      } else {
        // Spin tangent -> tangent in d_rot: rotational columns of block column b times J(psi).
        const Mat3 T = LeftJacobian(psi_cur_[j] - psi_base_[j]);
        J_.diag[b].rightCols<3>() = (J_.diag[b].rightCols<3>() * T).eval();
        if (b > 0) J_.upper[b - 1].rightCols<3>() = (J_.upper[b - 1].rightCols<3>() * T).eval();
        if (b + 1 < J_.size()) J_.lower[b].rightCols<3>() = (J_.lower[b].rightCols<3>() * T).eval();
      }
    }
    for (int b = 0; b < J_.size(); ++b) {
      const int j = first_ + b;
      if (has_frame_[j])
        J_.diag[b].bottomRightCorner<3, 3>().diagonal().array() += w->mass * model_.node_rotary_inertia_kg_m2[j];
    }
  }
  // Residual rows; dummy DOFs (prescribed translations of pinned ends, rotations of truss-only
  // nodes) obey abar + d = 0 from d = v = a = 0, so they stay zero.
  for (int b = 0; b < num_blocks_; ++b) {
    const int j = first_ + b;
    Eigen::Map<Vec6> ib(inertia + 6 * b), fb(force + 6 * b);
    ib = in_[j];
    fb = g_[j];
    const bool dummy[2] = {TranslationPrescribed(j), !has_frame_[j]};
    for (int part = 0; part < 2; ++part) {
      if (!dummy[part]) continue;
      ib.segment<3>(3 * part) = Eigen::Map<const Vec3>(abar + 6 * b + 3 * part);
      fb.segment<3>(3 * part) = Eigen::Map<const Vec3>(d + 6 * b + 3 * part);
      if (w != nullptr)
        J_.diag[b].block<3, 3>(3 * part, 3 * part).diagonal().array() += w->mass + w->force_x;
    }
  }
  reference_force_ = std::max({max_node_weight_, max_load_, 1e-3 * max_tension, 1.0});
  if (w == nullptr) return true;
  return FactorizeTangent();
}

bool FrameLineSolver::FactorizeTangent() {
  // Coupled mode: the condensation never inverts the top's pivot, so only its failure is accepted
  // (a top node without frame elements has no rotational stiffness at all).
  const int last = J_.size() - 1;
  switch (tangent_mode_) {
    case TangentMode::kLu: return lu_.Factorize(J_) || (top_coupled_ && lu_.failed_block() == last);
    case TangentMode::kSymmetricLdlt:
      SymmetrizeTangent();
      return ldlt_.Factorize(J_) || (top_coupled_ && ldlt_.failed_block() == last);
    case TangentMode::kSymmetricAssembleOnly: SymmetrizeTangent(); return true;
  }
  return false;
}

void FrameLineSolver::SymmetrizeTangent() {
  // (J + J^T)/2 blockwise, as LineSolver::SymmetrizeTangent.
  for (auto& d : J_.diag) d = 0.5 * (d + d.transpose()).eval();
  for (std::size_t i = 0; i < J_.lower.size(); ++i) {
    J_.lower[i] = 0.5 * (J_.lower[i] + J_.upper[i].transpose());
    J_.upper[i] = J_.lower[i].transpose();
  }
}

void FrameLineSolver::AcceptStep() {
  for (int b = 0; b < num_blocks_; ++b) {
    const int j = first_ + b;
    if (!has_frame_[j]) continue;
    Qc_[j] = Q_[j];
    psi_base_[j] = psi_cur_[j];
  }
  const Vec6 rt = in_[nn_ - 1] + g_[nn_ - 1], ra = in_[0] + g_[0];
  top_force_ = -rt.head<3>();
  anchor_force_ = -ra.head<3>();
  anchor_moment_ = first_ > 0 ? Vec3(-ra.tail<3>()) : Vec3::Zero();
  if (first_ + num_blocks_ < nn_) {
    top_moment_ = -rt.tail<3>();
  } else if (model_.top_spring_Nm_rad > 0.0) {
    top_moment_ = model_.top_spring_Nm_rad * RotationLog(Q_[nn_ - 1] * (top_R_ * Q0_[nn_ - 1]).transpose());
  } else {
    top_moment_.setZero();
  }
  ComputeBendingOutput();
}

void FrameLineSolver::ComputeBendingOutput() {
  for (int j = 0; j < nn_; ++j) {
    kappa_[j].setZero();
    moment_[j].setZero();
  }
  for (int e = 0; e < model_.num_elements(); ++e) {
    if (model_.kind[e] != ElementKind::kFrame) continue;
    const FrameResult& r = fres_[e];
    const FrameElementProps& p = model_.frame[e];
    // Hermite end curvatures (bending components y, z; the internal moment is -m1 at end 1, m2 at end 2).
    const Vec3 k1(0.0, -(4.0 * r.theta1.y() + 2.0 * r.theta2.y()) / p.L0, -(4.0 * r.theta1.z() + 2.0 * r.theta2.z()) / p.L0);
    const Vec3 k2(0.0, (2.0 * r.theta1.y() + 4.0 * r.theta2.y()) / p.L0, (2.0 * r.theta1.z() + 4.0 * r.theta2.z()) / p.L0);
    // Node average over its frame elements: weight 1/2 where both neighbours are frames.
    const double s1 = e > 0 && model_.kind[e - 1] == ElementKind::kFrame ? 0.5 : 1.0;
    const double s2 = e + 1 < model_.num_elements() && model_.kind[e + 1] == ElementKind::kFrame ? 0.5 : 1.0;
    kappa_[e] += s1 * (r.E * k1);
    kappa_[e + 1] += s2 * (r.E * k2);
    moment_[e] += s1 * (r.E * Vec3(0.0, p.EI2 * k1.y(), p.EI3 * k1.z()));
    moment_[e + 1] += s2 * (r.E * Vec3(0.0, p.EI2 * k2.y(), p.EI3 * k2.z()));
  }
}

bool FrameLineSolver::StartDynamics(const NewmarkParams& params, const NewtonSettings& newton, double t0) {
  statics_ = false;
  allow_compression_ = false;
  return integrator_.Initialize(this, params, newton, FreeDofs(), FreeVelocities(), t0);
}

LineStaticsResult FrameLineSolver::SolveStatics(const StaticsSpec& spec, double t) {
  FPS_DEMAND(!top_coupled_, "line '" << model_.line.name << "': statics after EnableTopCoupling");
  LineStaticsResult out;
  statics_ = true;
  allow_compression_ = true;  // as LineSolver::SolveStatics: clip checked after convergence
  if (top_ != nullptr) {
    Vec3 tv, ta;
    top_->Evaluate(t, &top_x_, &tv, &ta);
  }
  if (top_rotation_ != nullptr) {
    Vec3 tw, tal;
    top_rotation_->Evaluate(t, &top_R_, &tw, &tal);
  }
  top_v_.setZero();
  top_a_.setZero();
  top_w_.setZero();
  top_alpha_.setZero();
  for (auto* vec : {&v_, &w_, &psi_base_, &psi_cur_}) std::fill(vec->begin(), vec->end(), Vec3::Zero());
  work_v_.setZero();
  work_a_.setZero();
  TangentWeights tw;
  tw.force_x = 1.0;
  // Outside the time loop: allocation is fine here.
  std::vector<Vec3> xs(nn_);
  std::vector<Mat3> Qs(nn_);
  Eigen::VectorXd dtry(num_dofs());
  // Round-off floor of the residual (LineSolver::SolveStatics): eps (EA/L0) |x| per element force.
  constexpr double kRoundoffFactor = 16.0;
  double max_k = 0.0, max_coordinate = top_x_.cwiseAbs().maxCoeff();
  for (const auto& e : model_.line.elements) max_k = std::max(max_k, e.EA / e.L0);
  for (const auto& p : x_) max_coordinate = std::max(max_coordinate, p.cwiseAbs().maxCoeff());
  const double roundoff_N = kRoundoffFactor * std::numeric_limits<double>::epsilon() * max_k * max_coordinate;
  auto small_enough = [&](double rn) { return rn <= spec.tolerance || rn * reference_force_ <= roundoff_N; };

  auto residual = [&](const TangentWeights* w) {
    work_d_ = FreeDofs();
    UpdateFluid(t);
    if (!Evaluate(work_d_.data(), work_v_.data(), work_a_.data(), work_i_.data(), work_g_.data(), w))
      return std::numeric_limits<double>::infinity();
    const double r = work_g_.size() ? work_g_.cwiseAbs().maxCoeff() : 0.0;
    return std::isfinite(r) ? r / reference_force_ : std::numeric_limits<double>::infinity();
  };
  auto apply = [&](double lambda) {
    for (int b = 0; b < num_blocks_; ++b) {
      const int j = first_ + b;
      if (!TranslationPrescribed(j)) x_[j] = xs[j] + lambda * work_r_.segment<3>(6 * b);
      if (has_frame_[j]) Qc_[j] = RotationExp(lambda * work_r_.segment<3>(6 * b + 3)) * Qs[j];
    }
  };
  auto newton = [&](int* iterations) {
    out.residual_history.clear();
    double rn = residual(&tw);
    for (int it = 0; it < spec.max_iterations; ++it) {
      out.residual_history.push_back(rn);
      out.residual = rn;
      if (!std::isfinite(rn)) return false;
      if (small_enough(rn)) return true;
      ++*iterations;
      work_r_ = -work_g_;
      lu_.Solve(work_r_.data());
      // Caps keep a far-from-equilibrium start from throwing nodes across the seabed or spinning
      // triads past the element's rotation limit: 10 m, 0.5 rad per iteration.
      double tmax = 0.0, rmax = 0.0;
      for (int b = 0; b < num_blocks_; ++b) {
        tmax = std::max(tmax, work_r_.segment<3>(6 * b).cwiseAbs().maxCoeff());
        rmax = std::max(rmax, work_r_.segment<3>(6 * b + 3).norm());
      }
      const double cap = std::min({1.0, 10.0 / std::max(tmax, 1e-300), 0.5 / std::max(rmax, 1e-300)});
      work_r_ *= cap;
      xs = x_;
      Qs = Qc_;
      // Backtracking: accept the step length lambda when the residual decreases (as LineSolver) OR
      // Deuflhard's natural monotonicity test holds (Deuflhard, Newton Methods for Nonlinear
      // Problems, 2004, §3.3): the simplified Newton correction at the trial point,
      // dbar = -J_k^{-1} G(x + lambda dx) (old factors), satisfies |dbar| <= (1 - lambda/2) |dx|.
      // The residual test alone fails for bending: a transverse Newton step stretches every element
      // by O(dx^2/L0), and EA times that swamps the bending residual (a cantilever's residual grows
      // ~1e6-fold on a step that converges in the next iteration), whereas the correction that axial
      // residual asks for is tiny. The natural test alone is blind to the seabed kinks the residual
      // test handles.
      const double dx_norm = work_r_.cwiseAbs().maxCoeff();
      double lambda = 1.0;
      for (int ls = 0; ls < 12; ++ls, lambda *= 0.5) {
        apply(lambda);
        const double trial = residual(nullptr);
        if (!std::isfinite(trial)) continue;
        if (small_enough(trial) || trial < rn) break;
        dtry = -work_g_;
        lu_.Solve(dtry.data());
        if (dtry.cwiseAbs().maxCoeff() <= (1.0 - 0.5 * lambda) * dx_norm) break;
      }
      rn = residual(&tw);
    }
    out.residual_history.push_back(rn);
    out.residual = rn;
    return small_enough(rn);
  };
  out.converged = newton(&out.iterations);
  allow_compression_ = false;
  if (out.converged) {
    bool compressed = false;
    for (int e = 0; e < model_.num_elements(); ++e)
      compressed = compressed || (model_.kind[e] == ElementKind::kTruss &&
                                  !model_.line.elements[e].compression && tension_[e] < 0.0);
    if (compressed) {
      int extra = 0;
      out.converged = newton(&extra);
      out.iterations += extra;
    }
  }
  Eigen::Index worst = 0;
  if (work_g_.size()) work_g_.cwiseAbs().maxCoeff(&worst);
  out.worst_node = static_cast<int>(worst) / 6 + first_;
  if (!out.converged) {
    char msg[160];
    std::snprintf(msg, sizeof msg,
                  "static equilibrium not found: relative residual %.3g at node %d after %d Newton iterations",
                  out.residual, out.worst_node, out.iterations);
    out.message = msg;
  }
  statics_ = false;
  // The converged triads and zero rotation DOFs are the start of dynamics.
  AcceptStep();
  for (auto& v : v_) v.setZero();
  for (auto& v : w_) v.setZero();
  std::fill(psi_base_.begin(), psi_base_.end(), Vec3::Zero());
  return out;
}

}  // namespace fps::engine
