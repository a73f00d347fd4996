#pragma once
// Kinematics shared by the coupled formulations: body-fixed points (fairleads) from the hull state,
// and the hull's generalized coordinates q = (x_G, θ) used by strong coupling.
//
// Body-fixed point with body coordinates X (from the CG), r = Aᵀ X:
//   x = x_G + r,   v = v_G + ω_g × r,   a = a_G + ω̇_g × r + ω_g × (ω_g × r)
// Euler-angle rates: ω_body = B θ̇, ω_g = Aᵀ B θ̇ = G θ̇, and since d(Aᵀ)/dt ω = ω_g × (Aᵀ ω) = 0 for
// ω = ω_body: ω̇_g = Aᵀ ω̇_body = Aᵀ (B θ̈ + Ḃ θ̇).
// A virtual displacement δq moves the point by δx = δx_G + δφ_g × r = T δq with
//   T = [ I₃   −[r]× G ]   (3×6),
// and a force F at the point does virtual work Fᵀ T δq: its generalized force is
//   Tᵀ F = [ F ;  Gᵀ (r × F) ]   (the moment about the CG projected on the Euler-angle rates).
#include "engine/core/rotations.h"
#include "engine/core/types.h"
#include "engine/hull/hull_types.h"

namespace fps::engine {

struct PointMotion {
  Vec3 x = Vec3::Zero(), v = Vec3::Zero(), a = Vec3::Zero();
};

// Ḃ(θ, θ̇) θ̇ for B = [1 0 −sα; 0 cγ cα sγ; 0 −sγ cα cγ] (B depends on γ and α only).
inline Vec3 BdotThetadot(const Vec3& th, const Vec3& thd) {
  const double sg = std::sin(th.x()), cg = std::cos(th.x());
  const double sa = std::sin(th.y()), ca = std::cos(th.y());
  const double gd = thd.x(), ad = thd.y(), bd = thd.z();
  return Vec3(-ca * ad * bd,                                      //
              -sg * gd * ad + (-sa * sg * ad + ca * cg * gd) * bd,  //
              -cg * gd * ad + (-sa * cg * ad - ca * sg * gd) * bd);
}

// The hull in generalized coordinates at one Newton trial: q = (x_G, θ), its rate and its
// (generalized-alpha blended) acceleration, with the derived rotation quantities.
struct GeneralizedHull {
  Vec3 x = Vec3::Zero(), theta = Vec3::Zero();
  Vec3 xd = Vec3::Zero(), thetad = Vec3::Zero();
  Vec3 xdd = Vec3::Zero(), thetadd = Vec3::Zero();
  Mat3 A = Mat3::Identity();  // global -> body
  Mat3 G = Mat3::Identity();  // ω_g = G θ̇, G = Aᵀ B
  Vec3 omega_body = Vec3::Zero(), omega_g = Vec3::Zero(), omegad_g = Vec3::Zero();

  void Set(const double* q, const double* qd, const double* qdd) {
    x = Vec3(q[0], q[1], q[2]);
    theta = Vec3(q[3], q[4], q[5]);
    xd = Vec3(qd[0], qd[1], qd[2]);
    thetad = Vec3(qd[3], qd[4], qd[5]);
    xdd = Vec3(qdd[0], qdd[1], qdd[2]);
    thetadd = Vec3(qdd[3], qdd[4], qdd[5]);
    A = GlobalToBody(theta);
    const Mat3 B = EulerRateToBodyOmega(theta);
    G = A.transpose() * B;
    omega_body = B * thetad;
    omega_g = A.transpose() * omega_body;
    omegad_g = A.transpose() * (B * thetadd + BdotThetadot(theta, thetad));
  }
  RigidBodyState State() const {
    RigidBodyState s;
    s.position = x;
    s.euler = theta;
    s.velocity = xd;
    s.omega = omega_body;
    return s;
  }
  // The motion of a body-fixed point X_body (from the CG).
  PointMotion Point(const Vec3& X_body) const {
    const Vec3 r = A.transpose() * X_body;
    PointMotion p;
    p.x = x + r;
    p.v = xd + omega_g.cross(r);
    p.a = xdd + omegad_g.cross(r) + omega_g.cross(omega_g.cross(r));
    return p;
  }
  // T = [I, −[r]× G] for the point r = Aᵀ X_body.
  Eigen::Matrix<double, 3, 6> PointJacobian(const Vec3& X_body) const {
    const Vec3 r = A.transpose() * X_body;
    Eigen::Matrix<double, 3, 6> T;
    T.leftCols<3>().setIdentity();
    T.rightCols<3>() = -Skew(r) * G;
    return T;
  }
  // The 6-DOF clamp of a frame line's top at X_body (strong_coupling.h): the top's translation and
  // the spin of its triad follow the hull, [δx_f; δφ_f] = T_f δq,
  //   T_f = [ I₃  −[r]× G ;  0  G ]   (6×6; δφ_f = δφ_g = G δθ: the top triad is A(θ)ᵀ A_ref Q₀).
  Mat6 ClampJacobian(const Vec3& X_body) const {
    const Vec3 r = A.transpose() * X_body;
    Mat6 T = Mat6::Zero();
    T.topLeftCorner<3, 3>().setIdentity();
    T.topRightCorner<3, 3>() = -Skew(r) * G;
    T.bottomRightCorner<3, 3>() = G;
    return T;
  }
  // Tᵀ F for a force F at the body-fixed point X_body.
  Vec6 GeneralizedForce(const Vec3& X_body, const Vec3& F) const {
    const Vec3 r = A.transpose() * X_body;
    Vec6 out;
    out.head<3>() = F;
    out.tail<3>() = G.transpose() * r.cross(F);
    return out;
  }
};

}  // namespace fps::engine
