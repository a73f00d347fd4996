#pragma once
// Scenario -> line model: element properties from the line types, the mesh (segment boundaries are
// always nodes; finer elements near the top and around the touchdown point of the analytic elastic
// catenary) and the catenary start shape that statics and dynamics begin from.
#include <vector>

#include "engine/io/scenario.h"
#include "engine/line/catenary.h"
#include "engine/line/frame_line.h"
#include "engine/line/line_model.h"

namespace fps::engine {

struct BuiltLine {
  LineModel model;
  CatenaryProblem catenary_problem;
  CatenarySolution catenary;     // the analytic start shape (and reference)
  std::vector<Vec3> x0;          // node positions on the catenary, anchor first
};

// Tolerance for "the anchor lies on the seabed": within this distance of z = -depth.
inline constexpr double kOnSeabedTolerance_m = 1e-3;

// Throws NumericalError if the catenary start shape has no solution (e.g. line too short).
BuiltLine BuildLine(const Scenario& scenario, const LineSpec& line);

// True when a segment of the line is of a frame line type (LineTypeSpec::element).
bool LineHasFrames(const Scenario& scenario, const LineSpec& line);

// The frame model of a built line (frame_line.h): element kinds from the segments' line types, EI and
// GJ from the frame types, end conditions and top spring from the line, and a lumped isotropic rotary
// inertia per node of m' D^2/16 per unit length (a solid circular section of the hydrodynamic
// diameter about a diameter; the thin tube's D^2/8 would double it — rotary inertia is immaterial
// for slender lines, it only makes the rotational mass non-singular).
FrameLineModel BuildFrameLine(const Scenario& scenario, const LineSpec& line, const BuiltLine& built);

// Node arclengths for a line's mesh (exposed for tests): refinement zones as [from, to] arclengths.
std::vector<double> MeshArclengths(const std::vector<double>& segment_lengths,
                                   const std::vector<double>& segment_element_lengths,
                                   const std::vector<int>& segment_element_counts,
                                   const std::vector<std::pair<double, double>>& zones,
                                   const std::vector<double>& zone_element_lengths);

}  // namespace fps::engine
