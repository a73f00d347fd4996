#include "tests/support/moored_hull_case.h"

#include <cmath>

#include "tests/support/line_cases.h"

namespace fps::test {

using engine::Scenario;

engine::Scenario MooredHullScenario(engine::CouplingKind coupling, double dt_s, double h,
                                    double surge_offset_m) {
  using C = GroundedChainCase;
  using H = MooredHullCase;
  Scenario sc = GroundedChainScenario(h);
  sc.name = "moored_hull";
  const engine::LineSpec proto = sc.lines[0];
  sc.lines.clear();
  const double anchor_r = H::kFairleadRadius_m + C::kTopX_m;
  for (int k = 0; k < 4; ++k) {
    const double a = k * 0.5 * kPi;
    engine::LineSpec l = proto;
    l.name = "chain" + std::to_string(k + 1);
    l.top = Vec3(surge_offset_m + H::kFairleadRadius_m * std::cos(a), H::kFairleadRadius_m * std::sin(a),
                 H::kCgZ_m);
    l.anchor = Vec3(anchor_r * std::cos(a), anchor_r * std::sin(a), -C::kDepth_m);
    sc.lines.push_back(l);
  }
  engine::HullSpec& hull = sc.hull;
  hull.present = true;
  hull.mass_kg = H::kMass_kg;
  hull.cg_m = Vec3(surge_offset_m, 0.0, H::kCgZ_m);
  hull.radii_of_gyration_m = Vec3(25.0, 25.0, 30.0);
  const double rho = sc.environment.water_density_kg_m3, g = sc.environment.gravity_m_s2;
  auto& hs = hull.hydrostatics;
  hs.present = true;
  hs.reference_point_m = Vec3(surge_offset_m, 0.0, 0.0);
  hs.stiffness(2, 2) = rho * g * H::kWaterplaneArea_m2;
  hs.stiffness(3, 3) = H::kRollPitchStiffness_Nm_rad;
  hs.stiffness(4, 4) = H::kRollPitchStiffness_Nm_rad;
  // Buoyancy = weight: the lines' vertical pull is taken up by a small heave offset in statics.
  hs.displaced_volume_m3 = H::kMass_kg / rho;
  hs.buoyancy_centre_m = Vec3(surge_offset_m, 0.0, -15.0);
  hull.added_mass.diagonal() << H::kAddedMassSurge_kg, H::kAddedMassSurge_kg, 2.0e7, 5.0e9, 5.0e9, 8.0e9;
  hull.statics_fixed_dofs = {0};
  sc.analysis.coupling.kind = coupling;
  sc.analysis.dt_s = dt_s;
  sc.analysis.ramp_s = 0.0;
  return sc;
}

}  // namespace fps::test
