#include "engine/hull/prescribed_motion.h"

#include <algorithm>
#include <cmath>

#include "engine/core/error.h"
#include "engine/core/ramp.h"
#include "engine/core/rotations.h"

namespace fps::engine {

PrescribedHullMotion::PrescribedHullMotion(PrescribedHullMotionSpec spec) : spec_(std::move(spec)) {
  for (const auto& s : spec_.sinusoids) {
    FPS_DEMAND(s.period_s > 0.0, "prescribed hull sinusoid period must be > 0, got " << s.period_s);
    const int k = static_cast<int>(s.dof);
    FPS_DEMAND(k >= 0 && k < 6, "prescribed hull sinusoid dof " << k);
  }
  const std::size_t n = spec_.table_t_s.size();
  FPS_DEMAND(spec_.table_offsets.size() == n, "table has " << n << " times and "
                                                           << spec_.table_offsets.size() << " rows");
  for (std::size_t i = 1; i < n; ++i) {
    FPS_DEMAND(spec_.table_t_s[i] > spec_.table_t_s[i - 1],
               "table times must increase: t[" << i << "] = " << spec_.table_t_s[i]);
  }
  // m_i = (h_{i−1} d_i + h_i d_{i−1}) / (h_{i−1} + h_i) inside; 0 at both ends.
  slope_.assign(n, Vec6::Zero());
  const auto& t = spec_.table_t_s;
  const auto& p = spec_.table_offsets;
  for (std::size_t i = 1; i + 1 < n; ++i) {
    const double h0 = t[i] - t[i - 1], h1 = t[i + 1] - t[i];
    const Vec6 d0 = (p[i] - p[i - 1]) / h0, d1 = (p[i + 1] - p[i]) / h1;
    slope_[i] = (h0 * d1 + h1 * d0) / (h0 + h1);
  }
}

void PrescribedHullMotion::Offset(double t_s, Vec6* o, Vec6* od, Vec6* odd) const {
  o->setZero();
  od->setZero();
  odd->setZero();
  // a sin(w t + φ): derivatives a w cos(.), −a w² sin(.)
  for (const auto& s : spec_.sinusoids) {
    const double w = 2.0 * kPi / s.period_s;
    const double ph = w * t_s + s.phase_rad;
    const double sn = std::sin(ph), cs = std::cos(ph);
    const int k = static_cast<int>(s.dof);
    (*o)(k) += s.amplitude * sn;
    (*od)(k) += s.amplitude * w * cs;
    (*odd)(k) -= s.amplitude * w * w * sn;
  }
  const auto& t = spec_.table_t_s;
  const auto& p = spec_.table_offsets;
  if (t.empty()) return;
  if (t.size() == 1 || t_s <= t.front()) {
    *o += p.front();
    return;
  }
  if (t_s >= t.back()) {
    *o += p.back();
    return;
  }
  const auto it = std::upper_bound(t.begin(), t.end(), t_s);
  const std::size_t i = static_cast<std::size_t>(it - t.begin()) - 1;
  const double h = t[i + 1] - t[i];
  const double u = (t_s - t[i]) / h;
  // Cubic Hermite on u ∈ [0, 1]: p(u) = h00 p_i + h10 h m_i + h01 p_{i+1} + h11 h m_{i+1},
  // h00 = 2u³ − 3u² + 1, h10 = u³ − 2u² + u, h01 = −2u³ + 3u², h11 = u³ − u²; d/dt = (1/h) d/du.
  const double u2 = u * u, u3 = u2 * u;
  const double h00 = 2 * u3 - 3 * u2 + 1, h10 = u3 - 2 * u2 + u, h01 = -2 * u3 + 3 * u2, h11 = u3 - u2;
  const double d00 = 6 * u2 - 6 * u, d10 = 3 * u2 - 4 * u + 1, d01 = -6 * u2 + 6 * u, d11 = 3 * u2 - 2 * u;
  const double s00 = 12 * u - 6, s10 = 6 * u - 4, s01 = -12 * u + 6, s11 = 6 * u - 2;
  const Vec6 m0 = slope_[i] * h, m1 = slope_[i + 1] * h;
  *o += h00 * p[i] + h10 * m0 + h01 * p[i + 1] + h11 * m1;
  *od += (d00 * p[i] + d10 * m0 + d01 * p[i + 1] + d11 * m1) / h;
  *odd += (s00 * p[i] + s10 * m0 + s01 * p[i + 1] + s11 * m1) / (h * h);
}

void PrescribedHullMotion::Evaluate(double t_s, Vec6* q, Vec6* q_dot, Vec6* q_ddot) const {
  Vec6 o, od, odd;
  Offset(t_s, &o, &od, &odd);
  const RampValue r = Ramp(t_s, spec_.ramp_s);
  // q = q_mean + r o,  q̇ = ṙ o + r ȯ,  q̈ = r̈ o + 2 ṙ ȯ + r ö
  if (q != nullptr) {
    q->head<3>() = spec_.mean_position_m;
    q->tail<3>() = spec_.mean_euler_rad;
    *q += r.r * o;
  }
  if (q_dot != nullptr) *q_dot = r.dr * o + r.r * od;
  if (q_ddot != nullptr) *q_ddot = r.ddr * o + 2.0 * r.dr * od + r.r * odd;
}

RigidBodyState PrescribedHullMotion::StateAt(double t_s) const {
  Vec6 q, qd;
  Evaluate(t_s, &q, &qd, nullptr);
  RigidBodyState s;
  s.position = q.head<3>();
  s.euler = q.tail<3>();
  s.velocity = qd.head<3>();
  s.omega = EulerRateToBodyOmega(s.euler) * qd.tail<3>();  // ω = B θ̇
  return s;
}

Vec6 PrescribedHullMotion::AccelerationAt(double t_s) const {
  Vec6 qdd;
  Evaluate(t_s, nullptr, nullptr, &qdd);
  return qdd;
}

}  // namespace fps::engine
