#pragma once
// Transfer of potential-flow quantities between the WAMIT reference point O and the hull CG G
// (shared by RadiationMemory, LinearRadiation, WaveExcitation and WaveDrift).
//
// WAMIT loads, velocities and added mass are about O, in global axes (small-angle, as OpenFAST
// HydroDyn: the coefficients are not rotated with the body). The hull state is at G. With X_O the
// body-frame position of O relative to G and A(θ) the global→body rotation (core/rotations.h):
//   r     = Aᵀ X_O                                 (current pose; global components)
//   v_O   = v_G + ω_g × r,  ω_g = Aᵀ ω_body        (6-DOF reference velocity ẋ_O = [v_O; ω_g])
//   F_G   = F_O,  M_G = M_O + r × F_O              ([F; M_G] = Tᵀ [F; M_O])
//   A_G   = Tᵀ A_O T,  T = [I  -Skew(r); 0  I]     (a_O = a_G + ω̇ × r = a_G - Skew(r) ω̇)
// The centripetal part ω × (ω × r) of a_O is quadratic in the motion and dropped, consistent with
// the linear (first-order) hydrodynamic coefficients it multiplies.
#include "engine/core/rotations.h"
#include "engine/core/types.h"
#include "engine/hull/hull_types.h"

namespace fps::engine {

// r = Aᵀ X_O: O relative to G, global components [m].
inline Vec3 ReferenceOffset(const RigidBodyState& s, const Vec3& p_GO_body_m) {
  return GlobalToBody(s.euler).transpose() * p_GO_body_m;
}

// ẋ_O = [v_G + ω_g × r; ω_g], global components.
inline Vec6 ReferenceVelocity(const RigidBodyState& s, const Vec3& r) {
  const Vec3 omega_g = GlobalToBody(s.euler).transpose() * s.omega;
  Vec6 v;
  v.head<3>() = s.velocity + omega_g.cross(r);
  v.tail<3>() = omega_g;
  return v;
}

// Adds a load [F; M_O] acting about O to out (force unchanged, moment moved to the CG).
inline void AddLoadAtReference(const Vec3& r, const Vec6& load_O, HullLoads& out) {
  const Vec3 f = load_O.head<3>();
  out.force += f;
  out.moment += load_O.tail<3>() + r.cross(f);
}

// A_G = Tᵀ A_O T, T = [I -Skew(r); 0 I]. Symmetric when A_O is.
inline Mat6 AddedMassAboutCg(const Vec3& r, const Mat6& A_O) {
  Mat6 T = Mat6::Identity();
  T.block<3, 3>(0, 3) = -Skew(r);
  return T.transpose() * A_O * T;
}

}  // namespace fps::engine
