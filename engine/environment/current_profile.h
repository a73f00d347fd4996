#pragma once
// Steady, horizontal current varying with depth, from a table of (depth, speed, direction) rows.
#include <algorithm>
#include <cstdint>
#include <span>
#include <vector>

#include "engine/core/types.h"
#include "engine/io/scenario.h"

namespace fps::engine {

class CurrentProfile {
 public:
  // No current.
  CurrentProfile() = default;

  // Rows must have finite depth_m >= 0, strictly increasing (the scenario loader reports violations
  // to the user; here they are invariants). Each row becomes the velocity vector
  // speed (cos dir, sin dir, 0), dir measured from +x towards +y, the direction the water flows to.
  explicit CurrentProfile(std::span<const CurrentRow> rows);

  // Current velocity [m/s] at elevation z (z up, 0 = mean surface, depth d = -z).
  //  - Between rows: linear in depth of the velocity *components* (not of speed and direction), so a
  //    direction change between rows takes the chord, and the speed dips between opposed rows.
  //  - Deeper than the last row: the last row's value; between the surface and the first row (when it
  //    is deeper than 0): the first row's value.
  //  - z > 0 (inside a crest): the surface value, i.e. the current is kept up to the instantaneous
  //    surface, as in the reference paper, rather than cut at the mean level. Whether the point is
  //    wet at all is the caller's (Ocean's) decision.
  // The current is steady: it contributes no acceleration.
  Vec3 Velocity(double z_m) const;
  // The same bits, remembering the table segment: *segment is the index i1 of the row below the
  // depth d = -z_m of the last call (any value at first); it is reused when still
  // depth[i1 - 1] <= d < depth[i1] (the row upper_bound finds, rows strictly increasing), else the
  // table is searched and *segment updated. For points that move little between calls.
  Vec3 Velocity(double z_m, std::uint32_t* segment) const {
    if (depth_m_.empty()) return Vec3::Zero();
    const double d = -z_m;
    if (d <= depth_m_.front()) return Vec3(ux_m_s_.front(), uy_m_s_.front(), 0.0);
    if (d >= depth_m_.back()) return Vec3(ux_m_s_.back(), uy_m_s_.back(), 0.0);
    std::size_t i1 = *segment;
    if (!(i1 >= 1 && i1 < depth_m_.size() && depth_m_[i1 - 1] <= d && d < depth_m_[i1])) {
      i1 = static_cast<std::size_t>(std::upper_bound(depth_m_.begin(), depth_m_.end(), d) -
                                    depth_m_.begin());
      *segment = static_cast<std::uint32_t>(i1);
    }
    return Between(i1, d);
  }

  bool empty() const { return depth_m_.empty(); }
  // The table: row depths [m] and velocity components [m/s] (for vectorised lookups).
  const std::vector<double>& depths_m() const { return depth_m_; }
  const std::vector<double>& ux_m_s() const { return ux_m_s_; }
  const std::vector<double>& uy_m_s() const { return uy_m_s_; }

 private:
  // Linear in depth between rows i1 - 1 and i1 (depth d between them).
  Vec3 Between(std::size_t i1, double d) const {
    const std::size_t i0 = i1 - 1;
    const double s = (d - depth_m_[i0]) / (depth_m_[i1] - depth_m_[i0]);
    return Vec3(ux_m_s_[i0] + s * (ux_m_s_[i1] - ux_m_s_[i0]),
                uy_m_s_[i0] + s * (uy_m_s_[i1] - uy_m_s_[i0]), 0.0);
  }

  std::vector<double> depth_m_;
  std::vector<double> ux_m_s_;
  std::vector<double> uy_m_s_;
};

}  // namespace fps::engine
