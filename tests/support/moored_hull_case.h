#pragma once
// A small moored hull for the coupling tests: four slack chains (the grounded-chain verification
// line: 800 m of 84 mm chain, 1300 N/m wet, in 100 m of water) spread at 0°, 90°, 180°, 270°,
// fairleads 40 m from the centre at z = −5 m, the CG at the fairlead level (so surge does not couple
// into pitch through the fairlead height), linear hydrostatics in heave/roll/pitch, constant added
// mass. Built as a Scenario in code, run through FloatingSystem like any user scenario.
#include "engine/io/scenario.h"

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

}  // namespace fps::test
