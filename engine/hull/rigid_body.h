#pragma once
// The hull as a 6-DOF rigid body with large rotations (paper eqs. 1-15; DESIGN.md §2 Hull), its
// twelve first-order ODEs and one classical Runge-Kutta (RK4) step of them.
//
// State (hull_types.h): x_G, θ = (γ roll, α pitch, β yaw), v = ẋ_G (global), ω (BODY components).
// Kinematics:   ẋ_G = v,   θ̇ = B⁻¹(θ) ω                           (core/rotations.h)
// Kinetics, all blocks in GLOBAL components, moments about the CG:
//   [ m I₃ + A_tt      A_tr      ] [ a_G  ]   [ F                   ]
//   [ A_rt         I_g + A_rr    ] [ ω̇_g  ] = [ M − ω_g × (I_g ω_g) ]
// with I_g = Aᵀ I_body A, ω_g = Aᵀ ω, and the added mass A_** of HullLoads (acting on [a_G; ω̇_g]).
// The rotational row is d/dt(I_g ω_g) = M_total: since d(Aᵀ)/dt = Skew(ω_g) Aᵀ,
//   d/dt(I_g ω_g) = I_g ω̇_g + ω_g × (I_g ω_g).
// Back to body components: ω̇_g = d/dt(Aᵀ ω) = Skew(ω_g) Aᵀ ω + Aᵀ ω̇ = Aᵀ ω̇ exactly (ω_g × ω_g = 0),
// so ω̇_body = A ω̇_g.
#include "engine/core/rotations.h"
#include "engine/core/types.h"
#include "engine/hull/hull_types.h"

namespace fps::engine {

struct RigidBodyProperties {
  double mass_kg = 0.0;
  Mat3 inertia_body_kg_m2 = Mat3::Zero();  // about the CG, body axes (symmetric positive definite)
};

// Time derivative of the 12-component RigidBodyState.
struct RigidBodyDerivative {
  Vec3 position_dot = Vec3::Zero();  // ẋ_G = v [m/s]
  Vec3 euler_dot = Vec3::Zero();     // θ̇ = B⁻¹ ω [rad/s]
  Vec3 velocity_dot = Vec3::Zero();  // a_G, global [m/s²]
  Vec3 omega_dot = Vec3::Zero();     // ω̇, BODY components [rad/s²]
};

// Smallest reciprocal condition number (LU estimate, 1-norm) accepted for the 6×6 mass matrix after
// symmetric diagonal scaling to a unit diagonal. A physical mass matrix scaled so has rcond of order
// 0.01-1 (the translational and rotational blocks no longer differ by their units); 1e-12 means the
// accelerations would carry fewer than about 4 correct digits: the system is treated as singular.
inline constexpr double kMinMassMatrixRcond = 1e-12;

// Accelerations of the body under the loads (equations above). t_s only labels a failure.
// Throws NumericalError (norm = pitch angle in degrees) when NearGimbalLock(θ): "Euler-angle
// singularity (pitch ±90°)"; NumericalError when the mass matrix has a non-positive or non-finite
// diagonal entry or is singular (norm = rcond), or when the accelerations are not finite.
// FPS_DEMAND: mass_kg > 0. No allocation.
RigidBodyDerivative Derivative(const RigidBodyProperties& props, const RigidBodyState& s,
                               const HullLoads& loads, double t_s = 0.0);

// Where the loads of the RK4 stages come from.
class RigidBodyLoads {
 public:
  virtual ~RigidBodyLoads() = default;
  // Total loads at trial state s and time t (clear and fill out). Called 4 times per Rk4Step.
  virtual void Evaluate(const RigidBodyState& s, double t_s, HullLoads& out) = 0;
};

// One classical RK4 step t → t + dt of the 12 ODEs (Kutta 1901):
//   k1 = f(t, s),  k2 = f(t + dt/2, s + dt/2 k1),  k3 = f(t + dt/2, s + dt/2 k2),  k4 = f(t + dt, s + dt k3)
//   s(t + dt) = s + dt/6 (k1 + 2 k2 + 2 k3 + k4)
// applied componentwise to (x_G, θ, v, ω) — the Euler angles and the body angular velocity combine
// linearly across stages like any other state. Loads are evaluated at each stage's (state, time).
// Errors of Derivative propagate (with the stage time); a stage or the result whose cos(pitch) has
// the opposite sign of the start's (the pitch jumped over ±90° inside the step) throws the same
// Euler-angle singularity NumericalError. No allocation.
RigidBodyState Rk4Step(const RigidBodyProperties& props, const RigidBodyState& s, double t_s,
                       double dt_s, RigidBodyLoads& loads);

// ---- Helpers for coupling and diagnostics ---------------------------------------------------------
// A body-fixed point has body coordinates X (from the CG) and global offset r = Aᵀ X.

// x = x_G + Aᵀ X.
Vec3 BodyPointPosition(const RigidBodyState& s, const Vec3& X_body);
// ẋ = v + ω_g × r.
Vec3 BodyPointVelocity(const RigidBodyState& s, const Vec3& X_body);
// ẍ = a_G + ω̇_g × r + ω_g × (ω_g × r), with ω̇_g = Aᵀ ω̇_body; a_G and ω̇_body as in
// RigidBodyDerivative (velocity_dot, omega_dot).
Vec3 BodyPointAcceleration(const RigidBodyState& s, const Vec3& a_G, const Vec3& omega_dot_body,
                           const Vec3& X_body);

// Many body-fixed points of one pose (WkC: every fairlead at t_n and t_{n+1}, and the moments of the
// line loads): Aᵀ = BodyToGlobal(θ) and ω_g = Aᵀ ω are computed once instead of per point (each is
// six trigonometric calls). Position and Velocity evaluate the same expressions as
// BodyPointPosition and BodyPointVelocity, so they give the same bits (tests/hull_step_cost_test.cc).
class BodyPointFrame {
 public:
  explicit BodyPointFrame(const RigidBodyState& s)
      : position_(s.position), velocity_(s.velocity), At_(BodyToGlobal(s.euler)), omega_g_(At_ * s.omega) {}
  // x = x_G + Aᵀ X.
  Vec3 Position(const Vec3& X_body) const { return position_ + At_ * X_body; }
  // ẋ = v + ω_g × (Aᵀ X).
  Vec3 Velocity(const Vec3& X_body) const { return velocity_ + omega_g_.cross(At_ * X_body); }

 private:
  Vec3 position_, velocity_;
  Mat3 At_;
  Vec3 omega_g_;
};

// ω_g = Aᵀ ω.
Vec3 GlobalOmega(const RigidBodyState& s);
// T = ½ m |v|² + ½ ωᵀ I_body ω [J].
double KineticEnergy(const RigidBodyProperties& props, const RigidBodyState& s);
// Angular momentum about the CG in global components, H = I_g ω_g = Aᵀ I_body ω [kg m²/s].
Vec3 AngularMomentumGlobal(const RigidBodyProperties& props, const RigidBodyState& s);
// Adds a force F (global) applied at the global point p: force += F, moment += (p − x_G) × F.
void AddForceAtPoint(const Vec3& x_G, const Vec3& point, const Vec3& force, HullLoads& out);

}  // namespace fps::engine
