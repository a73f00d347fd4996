#pragma once
// Euler angles of the hull (paper eqs. 1-4; DESIGN.md §2 Hull). θ = (γ roll, α pitch, β yaw), applied
// yaw about Z, then pitch about the new Y, then roll about the newest X.
//   global -> body:  X = A (x - x_G)        body -> global:  x = x_G + Aᵀ X
//   body angular velocity  ω = B θ̇,  B = [1 0 -sα; 0 cγ cα sγ; 0 -sγ cα cγ]
// B is singular at α = ±90° (gimbal lock); EulerRatesFromOmega demands |cos α| > kGimbalCosLimit.
#include <cmath>

#include "engine/core/types.h"

namespace fps {

// |cos α| below this is treated as the Euler-angle singularity (α within 0.06° of ±90°).
inline constexpr double kGimbalCosLimit = 1e-3;

// Cross-product matrix: Skew(a) b = a × b.
inline Mat3 Skew(const Vec3& a) {
  Mat3 s;
  s << 0.0, -a.z(), a.y(), a.z(), 0.0, -a.x(), -a.y(), a.x(), 0.0;
  return s;
}

// A(θ): rotates global components into body components.
inline Mat3 GlobalToBody(const Vec3& euler) {
  const double sg = std::sin(euler.x()), cg = std::cos(euler.x());
  const double sa = std::sin(euler.y()), ca = std::cos(euler.y());
  const double sb = std::sin(euler.z()), cb = std::cos(euler.z());
  Mat3 A;
  A << cb * ca, sb * ca, -sa,                                      //
      -sb * cg + cb * sa * sg, cb * cg + sb * sa * sg, ca * sg,    //
      sb * sg + cb * sa * cg, -cb * sg + sb * sa * cg, ca * cg;
  return A;
}

// B(θ): ω_body = B θ̇.
inline Mat3 EulerRateToBodyOmega(const Vec3& euler) {
  const double sg = std::sin(euler.x()), cg = std::cos(euler.x());
  const double sa = std::sin(euler.y()), ca = std::cos(euler.y());
  Mat3 B;
  B << 1.0, 0.0, -sa, 0.0, cg, ca * sg, 0.0, -sg, ca * cg;
  return B;
}

// True when the pitch angle is too close to ±90° for the Euler-rate kinematics.
inline bool NearGimbalLock(const Vec3& euler) { return std::abs(std::cos(euler.y())) <= kGimbalCosLimit; }

// B⁻¹(θ): θ̇ = B⁻¹ ω_body. Caller checks NearGimbalLock first (the result divides by cos α).
inline Mat3 BodyOmegaToEulerRate(const Vec3& euler) {
  const double sg = std::sin(euler.x()), cg = std::cos(euler.x());
  const double ta = std::tan(euler.y()), inv_ca = 1.0 / std::cos(euler.y());
  Mat3 Bi;
  Bi << 1.0, sg * ta, cg * ta, 0.0, cg, -sg, 0.0, sg * inv_ca, cg * inv_ca;
  return Bi;
}

// ---- Derived quantities (added for the rigid body and prescribed hull motion) ----------------------
//
// Angular velocity from the rate of A. A body-fixed point x = x_G + Aᵀ X moves with
//   ẋ − v = d(Aᵀ)/dt X = d(Aᵀ)/dt A (x − x_G),  so  d(Aᵀ)/dt A = Skew(ω_g),  ω_g = Aᵀ ω (global).
// Transposing, Ȧ = −A Skew(ω_g) = −A Aᵀ Skew(ω) A = −Skew(ω) A (Skew(Rᵀa) = Rᵀ Skew(a) R), hence
//   Skew(ω_body) = −Ȧ Aᵀ   and   Skew(ω_global) = −Aᵀ Ȧ.

// Axial vector of the skew-symmetric part of S: Unskew(Skew(a)) = a.
inline Vec3 Unskew(const Mat3& S) {
  return 0.5 * Vec3(S(2, 1) - S(1, 2), S(0, 2) - S(2, 0), S(1, 0) - S(0, 1));
}

// Aᵀ(θ): rotates body components into global components (x = x_G + Aᵀ X).
inline Mat3 BodyToGlobal(const Vec3& euler) { return GlobalToBody(euler).transpose(); }

// G(θ) = Aᵀ B: ω_global = G θ̇ = γ̇ (body X axis) + α̇ (Y axis after the yaw) + β̇ ẑ, each axis in
// global components (columns ordered as θ̇ = (γ̇, α̇, β̇)):
//   G = [ cβcα  −sβ  0 ;  sβcα  cβ  0 ;  −sα  0  1 ].
inline Mat3 EulerRateToGlobalOmega(const Vec3& euler) {
  const double sa = std::sin(euler.y()), ca = std::cos(euler.y());
  const double sb = std::sin(euler.z()), cb = std::cos(euler.z());
  Mat3 G;
  G << cb * ca, -sb, 0.0,  //
      sb * ca, cb, 0.0,    //
      -sa, 0.0, 1.0;
  return G;
}

// Ḃ = dB/dt along a path θ(t) with rate θ̇ = (γ̇, α̇, β̇), so that ω̇_body = B θ̈ + Ḃ θ̇.
// From B = [1 0 −sα; 0 cγ cαsγ; 0 −sγ cαcγ]:
//   Ḃ = [ 0  0        −cα α̇
//         0  −sγ γ̇    −sα sγ α̇ + cα cγ γ̇
//         0  −cγ γ̇    −sα cγ α̇ − cα sγ γ̇ ]
inline Mat3 EulerRateToBodyOmegaDot(const Vec3& euler, const Vec3& euler_dot) {
  const double sg = std::sin(euler.x()), cg = std::cos(euler.x());
  const double sa = std::sin(euler.y()), ca = std::cos(euler.y());
  const double gd = euler_dot.x(), ad = euler_dot.y();
  Mat3 Bd;
  Bd << 0.0, 0.0, -ca * ad,                        //
      0.0, -sg * gd, -sa * sg * ad + ca * cg * gd,  //
      0.0, -cg * gd, -sa * cg * ad - ca * sg * gd;
  return Bd;
}

// ω̇_body = B θ̈ + Ḃ θ̇ (the time derivative of ω = B θ̇).
inline Vec3 BodyOmegaDot(const Vec3& euler, const Vec3& euler_dot, const Vec3& euler_ddot) {
  return EulerRateToBodyOmega(euler) * euler_ddot + EulerRateToBodyOmegaDot(euler, euler_dot) * euler_dot;
}

// Euler angles θ = (γ, α, β) of a proper rotation A = GlobalToBody(θ), with α in [−90°, 90°] and
// γ, β in (−180°, 180°]. From the first row and last column of A:
//   A(0,2) = −sα,  A(0,0) = cβ cα,  A(0,1) = sβ cα,  A(1,2) = cα sγ,  A(2,2) = cα cγ.
// At gimbal lock (cα = 0) only γ − β (or γ + β) is defined; the result then sets β = 0.
inline Vec3 EulerFromGlobalToBody(const Mat3& A) {
  const double ca = std::hypot(A(0, 0), A(0, 1));
  const double alpha = std::atan2(-A(0, 2), ca);
  if (ca <= 1e-12) {
    // α = ±90°: A(1,0) = −sβcγ + cβsαsγ, A(1,1) = cβcγ + sβsαsγ; with β = 0: A(1,0) = sα sγ, A(1,1) = cγ.
    return Vec3(std::atan2(A(1, 0) * (alpha > 0 ? 1.0 : -1.0), A(1, 1)), alpha, 0.0);
  }
  return Vec3(std::atan2(A(1, 2), A(2, 2)), alpha, std::atan2(A(0, 1), A(0, 0)));
}

}  // namespace fps
