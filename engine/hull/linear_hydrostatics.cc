#include "engine/hull/linear_hydrostatics.h"

#include <cmath>

#include "engine/core/error.h"
#include "engine/core/rotations.h"

namespace fps::engine {

Mat6 DimensionalWamitHydrostatics(const Mat6& c_bar, double rho_kg_m3, double g_m_s2, double ulen_m) {
  FPS_DEMAND(ulen_m > 0.0, "WAMIT ULEN must be > 0, got " << ulen_m);
  Mat6 c;
  for (int i = 0; i < 6; ++i) {
    for (int j = 0; j < 6; ++j) {
      // C_ij = ρ g L^k C̄_ij, k = 2 + [i rotational] + [j rotational]
      const int k = 2 + (i >= 3 ? 1 : 0) + (j >= 3 ? 1 : 0);
      c(i, j) = rho_kg_m3 * g_m_s2 * std::pow(ulen_m, k) * c_bar(i, j);
    }
  }
  return c;
}

LinearHydrostatics::LinearHydrostatics(const LinearHydrostaticsParams& p) : p_(p) {
  FPS_DEMAND(p_.stiffness.allFinite(), "hydrostatic stiffness has non-finite entries");
  FPS_DEMAND(std::isfinite(p_.buoyancy_N) && p_.buoyancy_N >= 0.0,
             "buoyancy must be finite and >= 0, got " << p_.buoyancy_N);
  // c0 × ρgV ẑ with c0 = A(θ0)ᵀ (X_B − X_O): the arm at q0, held fixed (see the header).
  const Vec3 c0 = BodyToGlobal(p_.reference_euler_rad) * (p_.buoyancy_centre_body_m - p_.reference_point_body_m);
  buoyancy_moment_about_O_ = c0.cross(Vec3(0.0, 0.0, p_.buoyancy_N));
}

namespace {
LinearHydrostaticsParams FromWamit(const WamitHydrostatics& w) {
  FPS_DEMAND(w.displaced_volume_m3 >= 0.0, "displaced volume must be >= 0, got " << w.displaced_volume_m3);
  LinearHydrostaticsParams p;
  p.reference_point_body_m = w.origin_body_m;
  p.reference_position_m = w.origin_position_m;
  p.reference_euler_rad.setZero();
  p.stiffness = w.c_hst;
  p.buoyancy_N = w.water_density_kg_m3 * w.gravity_m_s2 * w.displaced_volume_m3;
  p.buoyancy_centre_body_m = w.origin_body_m + w.buoyancy_centre_m;
  return p;
}
}  // namespace

LinearHydrostatics::LinearHydrostatics(const WamitHydrostatics& w) : LinearHydrostatics(FromWamit(w)) {}

Vec3 LinearHydrostatics::ReferenceCgPosition() const {
  return p_.reference_position_m - BodyToGlobal(p_.reference_euler_rad) * p_.reference_point_body_m;
}

void LinearHydrostatics::Add(const RigidBodyState& s, const LoadContext& /*ctx*/, HullLoads& out) {
  // r_O = Aᵀ X_O, x_O = x_G + r_O; q − q0 = (x_O − x_O0, θ − θ0)
  const Vec3 r_O = BodyToGlobal(s.euler) * p_.reference_point_body_m;
  Vec6 dq;
  dq.head<3>() = s.position + r_O - p_.reference_position_m;
  dq.tail<3>() = s.euler - p_.reference_euler_rad;
  // [F; M_O] = −C (q − q0) + [ρgV ẑ; c0 × ρgV ẑ]
  const Vec6 f = -(p_.stiffness * dq);
  const Vec3 F = f.head<3>() + Vec3(0.0, 0.0, p_.buoyancy_N);
  const Vec3 M_O = f.tail<3>() + buoyancy_moment_about_O_;
  // M_G = M_O + r_O × F
  out.force += F;
  out.moment += M_O + r_O.cross(F);
}

GravityLoad::GravityLoad(double mass_kg, double g_m_s2) : weight_N_(mass_kg * g_m_s2) {
  FPS_DEMAND(mass_kg > 0.0 && g_m_s2 >= 0.0, "mass " << mass_kg << " kg, g " << g_m_s2 << " m/s^2");
}

void GravityLoad::Add(const RigidBodyState& /*s*/, const LoadContext& /*ctx*/, HullLoads& out) {
  out.force.z() -= weight_N_;
}

}  // namespace fps::engine
