#include "engine/environment/current_profile.h"

#include <algorithm>
#include <cmath>

#include "engine/core/error.h"

namespace fps::engine {

CurrentProfile::CurrentProfile(std::span<const CurrentRow> rows) {
  depth_m_.reserve(rows.size());
  ux_m_s_.reserve(rows.size());
  uy_m_s_.reserve(rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const CurrentRow& r = rows[i];
    FPS_DEMAND(std::isfinite(r.depth_m) && r.depth_m >= 0.0,
               "current[" << i << "].depth_m=" << r.depth_m);
    FPS_DEMAND(i == 0 || r.depth_m > rows[i - 1].depth_m,
               "current[" << i << "].depth_m=" << r.depth_m << " not below the previous row's "
                          << rows[i - 1].depth_m);
    FPS_DEMAND(std::isfinite(r.speed_m_s) && std::isfinite(r.direction_deg),
               "current[" << i << "] speed=" << r.speed_m_s << " direction=" << r.direction_deg);
    depth_m_.push_back(r.depth_m);
    ux_m_s_.push_back(r.speed_m_s * std::cos(r.direction_deg * kDegToRad));
    uy_m_s_.push_back(r.speed_m_s * std::sin(r.direction_deg * kDegToRad));
  }
}

Vec3 CurrentProfile::Velocity(double z_m) const {
  if (depth_m_.empty()) return Vec3::Zero();
  const double d = -z_m;
  if (d <= depth_m_.front()) return Vec3(ux_m_s_.front(), uy_m_s_.front(), 0.0);
  if (d >= depth_m_.back()) return Vec3(ux_m_s_.back(), uy_m_s_.back(), 0.0);
  // First row strictly deeper than d; the one before it is at or above d.
  const std::size_t i1 =
      static_cast<std::size_t>(std::upper_bound(depth_m_.begin(), depth_m_.end(), d) - depth_m_.begin());
  return Between(i1, d);
}

}  // namespace fps::engine
