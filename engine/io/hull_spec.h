#pragma once
// Scenario data for the hull and the coupled analysis (part of scenario.h's Scenario). SI units;
// positions are GLOBAL with the hull at its initial pose unless a name says _body.
#include <string>
#include <vector>

#include "engine/core/types.h"

namespace fps::engine {

// Linear hydrostatic restoring about a reference point (e.g. the WAMIT origin at the waterline), for
// the upright hull (zero Euler angles) with its CG at cg_m: positions are global in that pose.
struct LinearHydrostaticsSpec {
  bool present = false;
  Vec3 reference_point_m = Vec3::Zero();  // global, at rest
  Mat6 stiffness = Mat6::Zero();          // buoyancy/waterplane stiffness about it (no -m g z_G terms)
  double displaced_volume_m3 = 0.0;
  Vec3 buoyancy_centre_m = Vec3::Zero();  // global, at rest
};

struct HullSpec {
  bool present = false;
  std::string name = "hull";
  double mass_kg = 0.0;
  Vec3 cg_m = Vec3::Zero();         // CG at the start (global)
  Vec3 euler_deg = Vec3::Zero();    // initial roll, pitch, yaw
  Vec3 radii_of_gyration_m = Vec3::Zero();  // about the CG, body axes (roll, pitch, yaw)
  LinearHydrostaticsSpec hydrostatics;
  Mat6 added_mass = Mat6::Zero();   // constant, about the CG, global axes
  Mat6 damping = Mat6::Zero();      // constant linear damping on [v_G; ω_g]
  // DOFs held fixed in coupled statics (0..5 = surge, sway, heave, roll, pitch, yaw).
  std::vector<int> statics_fixed_dofs;
  int line = 0;                     // 1-based line in the file, for messages
};

enum class CouplingKind { kNone, kWkc, kStcGlobal, kStcCondensed };
enum class OrderingKind { kNatural, kAmd, kMetis };

struct CouplingSpec {
  CouplingKind kind = CouplingKind::kWkc;  // with a hull; kNone = lines with prescribed tops
  // WkC: analysis.dt_s is the hull step; each line advances in line_substeps steps of dt/k inside it.
  int line_substeps = 1;
  OrderingKind ordering = OrderingKind::kAmd;  // StC global
  bool symmetric_tangent = true;           // StC (global requires it)
};

}  // namespace fps::engine
