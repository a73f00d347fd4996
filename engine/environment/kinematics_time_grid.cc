#include "engine/environment/kinematics_time_grid.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "engine/core/error.h"
#include "engine/core/ramp.h"

namespace fps::engine {

KinematicsTimeGrid::KinematicsTimeGrid(double interval_s, std::size_t points)
    : interval_s_(interval_s) {
  FPS_DEMAND(interval_s > 0.0 && std::isfinite(interval_s), "kinematics interval " << interval_s);
  s0_.assign(points, WaveSample{});
  s1_.assign(points, WaveSample{});
  predicted_.assign(points, Vec3::Zero());
  state_.assign(points, WaveState{});
}

std::int64_t KinematicsTimeGrid::IntervalOf(double t_s) const {
  return static_cast<std::int64_t>(std::ceil(t_s / interval_s_ - kGridSnap)) - 1;
}

KinematicsTimeGrid::HermiteWeights KinematicsTimeGrid::Weights(double s, double interval_s) {
  const double r = 1.0 - s;
  return {(1.0 + 2.0 * s) * r * r, interval_s * s * r * r, s * s * (3.0 - 2.0 * s),
          -(interval_s * s * s * r)};
}

void KinematicsTimeGrid::Sample(const FluidField& field, std::span<const Vec3> p, double t_s,
                                double ramp_s, std::vector<WaveSample>* out) {
  const RampValue r = Ramp(t_s, ramp_s);
  field.SampleWaves(p, t_s, r.r, r.dr, *out);
  ++sample_passes_;
}

void KinematicsTimeGrid::Evaluate(const FluidField& field, std::span<const Vec3> x,
                                  std::span<const Vec3> v, double t_s, double ramp_s,
                                  bool ramp_current, std::span<Vec3> u, std::span<Vec3> a) {
  const std::size_t n = s0_.size();
  FPS_DEMAND(x.size() == n && v.size() == n && u.size() == n && a.size() == n,
             "points " << n << ": x=" << x.size() << " v=" << v.size() << " u=" << u.size()
                       << " a=" << a.size());
  const double dg = interval_s_;
  const std::int64_t k = IntervalOf(t_s);
  const double t_k = static_cast<double>(k) * dg;
  if (!valid_ || k != k_) {
    if (valid_ && k == k_ + 1) {
      std::swap(s0_, s1_);  // the old end sample starts the new interval (no allocation)
    } else {
      Sample(field, x, t_k, ramp_s, &s0_);  // a jump: start afresh at the current positions
    }
    for (std::size_t i = 0; i < n; ++i) predicted_[i] = x[i] + dg * v[i];
    Sample(field, predicted_, static_cast<double>(k + 1) * dg, ramp_s, &s1_);
    k_ = k;
    valid_ = true;
  }
  const double s = std::clamp((t_s - t_k) / dg, 0.0, 1.0);
  const HermiteWeights w = Weights(s, dg);
  for (std::size_t i = 0; i < n; ++i) {
    const WaveSample& p = s0_[i];
    const WaveSample& q = s1_[i];
    WaveState& st = state_[i];
    st.u = w.h00 * p.u + w.h10 * p.du_dt + w.h01 * q.u + w.h11 * q.du_dt;
    st.a = w.h00 * p.a + w.h10 * p.da_dt + w.h01 * q.a + w.h11 * q.da_dt;
    st.eta_known = p.eta_known && q.eta_known;
    st.eta_m = st.eta_known ? w.h00 * p.eta_m + w.h10 * p.deta_dt + w.h01 * q.eta_m + w.h11 * q.deta_dt
                            : 0.0;
  }
  const RampValue r = Ramp(t_s, ramp_s);
  field.CompleteKinematics(x, state_, {r.r, ramp_current ? r.r : 1.0}, u, a);
}

}  // namespace fps::engine
