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

}  // namespace fps
