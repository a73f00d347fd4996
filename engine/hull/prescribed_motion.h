#pragma once
// Prescribed motion of the hull's CG: the six DOFs q = (x_G [m], θ = (γ, α, β) [rad]) as functions of
// time, for line-only analyses driven by a known hull motion (and to test the fairlead kinematics).
//
//   q(t) = q_mean + r(t) o(t),    o(t) = Σ_k a_k sin(2π t / T_k + φ_k) e_{dof_k} + table(t)
//
// r(t) is the C1 start-up ramp of core/ramp.h (r = 1 without one), so the motion starts from rest.
// The table is interpolated by cubic Hermite segments (C1) with slopes
//   m_i = (h_{i−1} d_i + h_i d_{i−1}) / (h_{i−1} + h_i),   d_i = (p_{i+1} − p_i)/h_i,  h_i = t_{i+1} − t_i,
// the derivative at t_i of the parabola through rows i−1, i, i+1 (second-order on uneven spacing,
// exact for quadratics), and zero slopes at the first and last rows: before the first and after the
// last row the table holds that row's value, and zero end slopes keep the velocity continuous there.
// Derivatives are analytic: q̇ = ṙ o + r ȯ, q̈ = r̈ o + 2 ṙ ȯ + r ö; the body angular velocity is
// ω = B(θ) θ̇ exactly.
#include <vector>

#include "engine/core/types.h"
#include "engine/hull/hull_types.h"

namespace fps::engine {

enum class HullDof { kSurge = 0, kSway = 1, kHeave = 2, kRoll = 3, kPitch = 4, kYaw = 5 };

struct HullSinusoid {
  HullDof dof = HullDof::kSurge;
  double amplitude = 0.0;  // m for surge/sway/heave, rad for roll/pitch/yaw
  double period_s = 0.0;   // > 0
  double phase_rad = 0.0;  // offset = amplitude sin(2π t / T + phase)
};

struct PrescribedHullMotionSpec {
  Vec3 mean_position_m = Vec3::Zero();   // mean x_G, global
  Vec3 mean_euler_rad = Vec3::Zero();    // mean θ
  std::vector<HullSinusoid> sinusoids;
  std::vector<double> table_t_s;         // strictly increasing times (empty: no table)
  std::vector<Vec6> table_offsets;       // offsets (x, y, z [m], γ, α, β [rad]) at table_t_s
  double ramp_s = 0.0;                   // ramp duration multiplying the offsets; <= 0: no ramp
};

class PrescribedHullMotion {
 public:
  PrescribedHullMotion() = default;
  // FPS_DEMAND: positive periods, table times strictly increasing, equal table sizes (validate user
  // input before, in the loader).
  explicit PrescribedHullMotion(PrescribedHullMotionSpec spec);

  // q, q̇, q̈ (any pointer may be null). No allocation.
  void Evaluate(double t_s, Vec6* q, Vec6* q_dot, Vec6* q_ddot) const;
  // x_G, θ, v = ẋ_G and ω = B(θ) θ̇ (body components) at time t.
  RigidBodyState StateAt(double t_s) const;
  // (a_G [m/s²]; θ̈ [rad/s²]). ω̇_body = BodyOmegaDot(θ, θ̇, θ̈) (core/rotations.h).
  Vec6 AccelerationAt(double t_s) const;

  const PrescribedHullMotionSpec& spec() const { return spec_; }

 private:
  void Offset(double t_s, Vec6* o, Vec6* o_dot, Vec6* o_ddot) const;
  PrescribedHullMotionSpec spec_;
  std::vector<Vec6> slope_;  // Hermite slopes at the table rows
};

}  // namespace fps::engine
