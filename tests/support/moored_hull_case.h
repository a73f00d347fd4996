#pragma once
// A small moored hull for the coupling tests: four slack chains (the grounded-chain verification
// line: 800 m of 84 mm chain, 1300 N/m wet, in 100 m of water) spread at 0°, 90°, 180°, 270°,
// fairleads 40 m from the centre at z = −5 m, the CG at the fairlead level (so surge does not couple
// into pitch through the fairlead height), linear hydrostatics in heave/roll/pitch, constant added
// mass. Built as a Scenario in code, run through FloatingSystem like any user scenario.
//
// MooredSemisub: the same mass on the same chains, as a small semisubmersible in a regular wave — four
// columns (at the fairleads) and four ring pontoons as hull members (hull.members: with linear
// hydrostatics the members give drag, Froude–Krylov, diffraction and added mass, hull_builder.h), so
// the hull has wave loads for WkC-vs-StC comparisons in waves.
#include <memory>
#include <vector>

#include "engine/coupling/fairlead_motion.h"
#include "engine/coupling/floating_system.h"
#include "engine/coupling/hull_builder.h"
#include "engine/environment/ocean.h"
#include "engine/io/scenario.h"
#include "engine/line/line_builder.h"

namespace fps::test {

struct MooredHullCase {
  static constexpr double kMass_kg = 2.0e7;
  static constexpr double kAddedMassSurge_kg = 1.0e7;
  static constexpr double kFairleadRadius_m = 40.0;
  static constexpr double kCgZ_m = -5.0;
  static constexpr double kWaterplaneArea_m2 = 1500.0;
  static constexpr double kRollPitchStiffness_Nm_rad = 3.0e9;
};

// element_length_m: chain mesh; surge_offset_m: the hull's surge at the start (held in statics, so
// the run is a free decay from a static offset).
engine::Scenario MooredHullScenario(engine::CouplingKind coupling, double dt_s, double element_length_m,
                                    double surge_offset_m);

// Semisub geometry (global at rest; the CG at (0, 0, kCgZ_m)): columns of diameter kColumnD_m from the
// keel z = −kDraft_m to z = +10 m at the four fairleads (±40, 0), (0, ±40); pontoons of diameter
// kPontoonD_m along the diamond's sides between the column walls, axes at z = −kDraft_m + D_p/2.
// Displaced volume 12 315 m³ (columns) + 7 323 m³ (pontoons) ≈ kMass_kg / ρ (0.6 % over).
struct MooredSemisubCase {
  static constexpr double kColumnD_m = 14.0;
  static constexpr double kPontoonD_m = 7.4;
  static constexpr double kDraft_m = 20.0;
  static constexpr int kStrips = 4;  // per member: strips of 5–11 m, short against the 156 m wave
  static double WaterplaneArea_m2();   // 4 π D_c² / 4
};

// The semisub on the chains at rest (no offset) in one regular Airy wave along +x, ramped in over
// ramp_s; no constant added mass (the members give it). Linear hydrostatics of the same geometry
// (waterplane of the columns, centre of buoyancy of columns and pontoons).
engine::Scenario MooredSemisubScenario(engine::CouplingKind coupling, double dt_s, double element_length_m,
                                       double wave_height_m, double wave_period_s, double ramp_s);

// Replaces the four grounded chains by four fully suspended ones (the SuspendedChain verification
// line: 230 m of the same chain from a free end 20 m above the seabed, 200 m out from the fairlead),
// at the same fairleads and azimuths: no seabed contact, so line responses are smooth in time.
void UseSuspendedChains(engine::Scenario* sc);

// One step's record for test::MaxPoseTensionDifference (tests/support/compare.h): the CG position [m]
// and Euler angles [rad], then every line's top tension [N], appended to state.
inline void AppendPoseAndTopTensions(engine::FloatingSystem& sys, std::vector<double>* state) {
  const engine::RigidBodyState& s = sys.hull_state();
  for (int k = 0; k < 3; ++k) state->push_back(s.position[k]);
  for (int k = 0; k < 3; ++k) state->push_back(s.euler[k]);
  for (int i = 0; i < sys.num_lines(); ++i) state->push_back(sys.line(i).top_force().norm());
}

// The pieces FloatingSystem owns, built the same way from the same scenario, for tests that drive
// WeakCoupling or StrongCoupling directly (per-line substeps, connection elements). The lines start
// at the positions of `solved` (a FloatingSystem of the same scenario after SolveStatics, not
// started) and the hull at its equilibrium pose.
struct MooredHullParts {
  std::unique_ptr<engine::Ocean> fluid;
  std::vector<std::unique_ptr<engine::BuiltLine>> built;
  std::vector<std::unique_ptr<engine::FairleadMotion>> tops;
  std::vector<std::unique_ptr<engine::LineSolver>> lines;
  engine::HullBuild hull_build;  // BuildHull(scenario, *fluid), as FloatingSystem builds it
  engine::HullModel* hull = nullptr;
  std::vector<Vec3> fairleads_body;
  engine::RigidBodyState hull0;
  engine::LoadSchedule schedule;

  std::vector<engine::LineSolver*> line_ptrs() const;
  std::vector<engine::FairleadMotion*> top_ptrs() const;
};
MooredHullParts BuildMooredHullParts(const engine::Scenario& sc, engine::FloatingSystem& solved);

}  // namespace fps::test
