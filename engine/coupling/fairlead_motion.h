#pragma once
// A line's top driven by the hull in weak coupling: within one hull step [t0, t1] the fairlead
// follows the cubic Hermite curve through its positions and velocities at both ends (taken from the
// hull states at t0 and t1), so line substeps see a C1 top motion, exact for motions cubic in time.
// Acceleration is the Hermite curve's second derivative.
#include <algorithm>

#include "engine/coupling/hull_kinematics.h"
#include "engine/line/frame_line.h"
#include "engine/line/top_motion.h"

namespace fps::engine {

class FairleadMotion final : public TopMotionSource {
 public:
  // The fairlead at rest at p (statics, start).
  void Hold(const Vec3& x) {
    t0_ = 0.0;
    h_ = 0.0;
    x0_ = x1_ = x;
    v0_ = v1_ = Vec3::Zero();
  }
  void SetSegment(double t0, const PointMotion& p0, double t1, const PointMotion& p1) {
    t0_ = t0;
    h_ = t1 - t0;
    x0_ = p0.x;
    v0_ = p0.v;
    x1_ = p1.x;
    v1_ = p1.v;
  }
  // Hermite basis h00 = 2s³−3s²+1, h10 = s³−2s²+s, h01 = −2s³+3s², h11 = s³−s², s = (t−t0)/h;
  // x = h00 x0 + h10 h v0 + h01 x1 + h11 h v1. Times outside [t0, t1] are clamped to the segment.
  void Evaluate(double t_s, Vec3* x, Vec3* v, Vec3* a) const override {
    if (h_ <= 0.0) {
      *x = x0_;
      v->setZero();
      a->setZero();
      return;
    }
    const double s = std::clamp((t_s - t0_) / h_, 0.0, 1.0);
    const double s2 = s * s, s3 = s2 * s;
    *x = (2 * s3 - 3 * s2 + 1) * x0_ + (s3 - 2 * s2 + s) * h_ * v0_ + (-2 * s3 + 3 * s2) * x1_ +
         (s3 - s2) * h_ * v1_;
    *v = ((6 * s2 - 6 * s) * x0_ + (-6 * s2 + 6 * s) * x1_) / h_ + (3 * s2 - 4 * s + 1) * v0_ +
         (3 * s2 - 2 * s) * v1_;
    *a = ((12 * s - 6) * x0_ + (-12 * s + 6) * x1_) / (h_ * h_) + ((6 * s - 4) * v0_ + (6 * s - 2) * v1_) / h_;
  }

 private:
  double t0_ = 0.0, h_ = 0.0;
  Vec3 x0_ = Vec3::Zero(), v0_ = Vec3::Zero(), x1_ = Vec3::Zero(), v1_ = Vec3::Zero();
};

// The rotation of a line top clamped to the hull (a frame line's TopRotationSource) in weak coupling:
// the support's rotation from its reference pose θ_ref,
//   R(θ) = A(θ)ᵀ A(θ_ref)        (A = GlobalToBody; body-fixed vectors turn by R; Ṙ Rᵀ = [ω_g]×),
// interpolated over a hull step [t0, t1] the way FairleadMotion interpolates the position: with
// R0, R1 and the global angular velocities ω0, ω1 of the hull states at both ends,
//   R(t) = exp([φ(t)]×) R0,   φ = h10 h ω0 + h01 Δ + h11 h u1,   Δ = log(R1 R0ᵀ),  u1 = J(Δ)⁻¹ ω1
// (the Hermite basis and s = (t − t0)/h of FairleadMotion; J the left Jacobian of exp, frame_element.h).
// The spatial angular velocity of exp([φ]×) R0 is ω = J(φ) φ̇, so the curve meets both hull states in
// rotation and angular velocity (φ̇(t0) = ω0, J(Δ) φ̇(t1) = ω1): C1 in rotation, and exact for a
// rotation about a fixed axis whose angle is cubic in time (then φ is that angle times the axis). The
// angular acceleration is the curve's:
//   α = dω/dt = J(φ) φ̈ + (φ·φ̇) [a′/θ (φ × φ̇) + b′/θ φ × (φ × φ̇)] + b φ̇ × (φ × φ̇),
// θ = |φ|, J(φ) = I + a [φ]× + b [φ]×², a = (1 − cos θ)/θ², b = (θ − sin θ)/θ³ (series below 1e-3 rad).
class FairleadRotation final : public TopRotationSource {
 public:
  // A_ref = A(θ_ref): the hull attitude at which the line's clamped top triad was set up.
  explicit FairleadRotation(const Mat3& A_ref = Mat3::Identity()) : A_ref_(A_ref) {}
  static Mat3 SupportRotation(const Vec3& euler, const Mat3& A_ref) { return BodyToGlobal(euler) * A_ref; }
  const Mat3& reference() const { return A_ref_; }

  // The support at rest at the hull pose s (statics, start).
  void Hold(const RigidBodyState& s) {
    t0_ = 0.0;
    h_ = 0.0;
    R0_ = SupportRotation(s.euler, A_ref_);
    w0_ = u1_ = delta_ = Vec3::Zero();
  }
  void SetSegment(double t0, const RigidBodyState& s0, double t1, const RigidBodyState& s1) {
    t0_ = t0;
    h_ = t1 - t0;
    R0_ = SupportRotation(s0.euler, A_ref_);
    const Mat3 R1 = SupportRotation(s1.euler, A_ref_);
    w0_ = BodyToGlobal(s0.euler) * s0.omega;
    delta_ = RotationLog(R1 * R0_.transpose());
    u1_ = LeftJacobianInverse(delta_) * (BodyToGlobal(s1.euler) * s1.omega);
  }
  void Evaluate(double t_s, Mat3* R, Vec3* omega, Vec3* alpha) const override {
    if (h_ <= 0.0) {
      *R = R0_;
      omega->setZero();
      alpha->setZero();
      return;
    }
    const double s = std::clamp((t_s - t0_) / h_, 0.0, 1.0);
    const double s2 = s * s, s3 = s2 * s;
    const Vec3 phi = (s3 - 2 * s2 + s) * h_ * w0_ + (-2 * s3 + 3 * s2) * delta_ + (s3 - s2) * h_ * u1_;
    const Vec3 phid = ((-6 * s2 + 6 * s) * delta_) / h_ + (3 * s2 - 4 * s + 1) * w0_ + (3 * s2 - 2 * s) * u1_;
    const Vec3 phidd = ((-12 * s + 6) * delta_) / (h_ * h_) + ((6 * s - 4) * w0_ + (6 * s - 2) * u1_) / h_;
    *R = RotationExp(phi) * R0_;
    const Mat3 J = LeftJacobian(phi);
    *omega = J * phid;
    const double th2 = phi.squaredNorm(), th = std::sqrt(th2);
    double b, da, db;  // b, a'/θ, b'/θ
    if (th < 1e-3) {
      b = 1.0 / 6.0 - th2 / 120.0;
      da = -1.0 / 12.0 + th2 / 180.0;
      db = -1.0 / 60.0 + th2 / 1260.0;
    } else {
      const double sn = std::sin(th), cs = std::cos(th), th3 = th2 * th;
      b = (th - sn) / th3;
      da = sn / th3 - 2.0 * (1.0 - cs) / (th2 * th2);
      db = (1.0 - cs) / (th2 * th2) - 3.0 * (th - sn) / (th3 * th2);
    }
    const Vec3 c = phi.cross(phid);
    *alpha = J * phidd + phi.dot(phid) * (da * c + db * phi.cross(c)) + b * phid.cross(c);
  }

 private:
  Mat3 A_ref_;
  double t0_ = 0.0, h_ = 0.0;
  Mat3 R0_ = Mat3::Identity();
  Vec3 w0_ = Vec3::Zero(), u1_ = Vec3::Zero(), delta_ = Vec3::Zero();
};

}  // namespace fps::engine
