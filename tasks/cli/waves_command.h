#pragma once
// `fpsflow waves SCENARIO --out DIR [--at X,Y] [--duration S] [--dt S]`: the sea a run will see, for
// the user to check before running. Writes
//   DIR/elevation.csv        t_s,eta_m at (X, Y) (default 0,0), no start-up ramp
//   DIR/spectrum.csv         kind,sea,omega_rad_s,direction_deg,S_target_m2_s_rad,S_m2_s_rad:
//                            kind "component": one row per realised component of each sea state,
//                              S = a²/(2Δω) its own density and S_target = S(ω) f (the target's
//                              share of its direction bin f; f = 1 long-crested);
//                            kind "periodogram": the Welch estimate of the elevation record (sea and
//                              direction left empty), S_target the sum of every sea state's S(ω)
//   DIR/waves_summary.json   Hs target / of the components / of the record (4√m0), Tp, component
//                            counts, the record's expected sampling error, and per sea state its
//                            quasi-repeat period (equal_period)
// Files are written as *.part and renamed once all are complete. Exit 2 on bad input (nothing written).
#include <string>
#include <vector>

namespace fps::tasks {

// args: everything after "waves" on the command line.
int WavesMain(const std::vector<std::string>& args);

}  // namespace fps::tasks
