#include "tests/support/rigid_body_cases.h"

#include <cmath>

#include "engine/core/error.h"

namespace fps::test {

engine::RigidBodyProperties TorqueFreeBody() {
  engine::RigidBodyProperties p;
  p.mass_kg = 1.0e7;
  p.inertia_body_kg_m2 = Vec3(1.0e9, 2.0e9, 3.0e9).asDiagonal();
  return p;
}

engine::RigidBodyState TorqueFreeInitialState(const engine::RigidBodyProperties& p, const Vec3& omega_body) {
  // L_body = A L_global; with L_global = |L| ẑ, L_body/|L| is the last column of A,
  // (−sα, cα sγ, cα cγ): α = −asin(ℓ_x), γ = atan2(ℓ_y, ℓ_z), β free (0).
  const Vec3 l = (p.inertia_body_kg_m2 * omega_body).normalized();
  engine::RigidBodyState s;
  s.euler = Vec3(std::atan2(l.y(), l.z()), -std::asin(l.x()), 0.0);
  s.omega = omega_body;
  return s;
}

void ModelSumLoads::Evaluate(const engine::RigidBodyState& s, double t_s, engine::HullLoads& out) {
  out.Clear();
  engine::LoadContext ctx;
  ctx.t_s = t_s;
  for (auto* m : models_) m->Add(s, ctx, out);
  out.added_mass += added_mass_;
}

engine::RigidBodyProperties Oc4LikeBody() {
  engine::RigidBodyProperties p;
  p.mass_kg = kOc4Mass_kg;
  p.inertia_body_kg_m2 = Vec3(kOc4Iyy_kg_m2, kOc4Iyy_kg_m2, kOc4Izz_kg_m2).asDiagonal();
  return p;
}

double Oc4LikeVolume_m3() { return kOc4Mass_kg / kOc4Rho_kg_m3; }

engine::WamitHydrostatics Oc4LikeWamit() {
  engine::WamitHydrostatics w;
  Mat6 c_bar = Mat6::Zero();
  c_bar(2, 2) = kOc4Awp_m2;
  c_bar(3, 3) = kOc4C55Hst_m4;
  c_bar(4, 4) = kOc4C55Hst_m4;
  w.c_hst = engine::DimensionalWamitHydrostatics(c_bar, kOc4Rho_kg_m3, kOc4G_m_s2, 1.0);
  w.origin_body_m = Vec3(0.0, 0.0, kOc4CgBelowSwl_m);
  w.origin_position_m = Vec3::Zero();
  w.displaced_volume_m3 = Oc4LikeVolume_m3();
  w.buoyancy_centre_m = Vec3(0.0, 0.0, -13.15);  // only its horizontal position enters the loads
  w.water_density_kg_m3 = kOc4Rho_kg_m3;
  w.gravity_m_s2 = kOc4G_m_s2;
  return w;
}

std::vector<double> UpwardCrossings(const std::vector<double>& t, const std::vector<double>& y, double level) {
  FPS_DEMAND(t.size() == y.size(), t.size() << " times, " << y.size() << " values");
  std::vector<double> c;
  for (std::size_t i = 1; i < t.size(); ++i) {
    const double a = y[i - 1] - level, b = y[i] - level;
    if (a < 0.0 && b >= 0.0) c.push_back(t[i - 1] + (t[i] - t[i - 1]) * (-a) / (b - a));
  }
  return c;
}

double MeanPeriod(const std::vector<double>& c) {
  FPS_DEMAND(c.size() >= 2, "need two crossings, got " << c.size());
  return (c.back() - c.front()) / static_cast<double>(c.size() - 1);
}

}  // namespace fps::test
