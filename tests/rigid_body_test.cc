// The 6-DOF rigid body and its RK4 step:
//  - Derivative against the classical body-frame Euler equations (independent formulation), also with
//    a full coupled added-mass matrix;
//  - torque-free asymmetric body: kinetic energy, |H| and the global angular-momentum vector over
//    1000 s of large rotations;
//  - RK4 order 4, measured (torque-free body vs a fine run; linear spring vs the closed form);
//  - failures: gimbal lock, singular mass matrix, non-finite loads;
//  - body-point kinematics against finite differences along a prescribed motion.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <string>
#include <tuple>

#include "engine/core/error.h"
#include "engine/core/rotations.h"
#include "engine/hull/prescribed_motion.h"
#include "engine/hull/rigid_body.h"
#include "tests/support/finite_difference.h"
#include "tests/support/rigid_body_cases.h"

namespace {

using namespace fps;
using namespace fps::engine;

// Accelerations from two formulations of the same linear algebra (6×6 solves of a matrix with rcond
// ~ 0.1 after scaling): agreement to ~1e-15 relative; 1e-12 relative is far below any modelling error
// and far above round-off.
constexpr double kSolveRelTol = 1e-12;

RigidBodyState GenericState() {
  RigidBodyState s;
  s.position = Vec3(3.0, -2.0, -12.0);
  s.euler = Vec3(0.4, -0.3, 1.1);
  s.velocity = Vec3(0.5, 0.2, -0.1);
  s.omega = Vec3(0.05, -0.12, 0.08);
  return s;
}

RigidBodyProperties GenericBody() {
  RigidBodyProperties p;
  p.mass_kg = 2.0e7;
  // A full symmetric positive-definite inertia (products of inertia present).
  p.inertia_body_kg_m2 << 8.0e9, 0.4e9, -0.2e9,  //
      0.4e9, 9.0e9, 0.3e9,                          //
      -0.2e9, 0.3e9, 1.2e10;
  return p;
}

// Without added mass the equations decouple; in body components the rotational one is Euler's,
//   I ω̇ = M_body − ω × (I ω),  M_body = A M,   and translation is a_G = F / m.
TEST(RigidBodyDerivative, MatchesEulerEquationsInBodyFrame) {
  const RigidBodyProperties p = GenericBody();
  const RigidBodyState s = GenericState();
  HullLoads L;
  L.force = Vec3(1.0e6, -2.0e5, 3.0e5);
  L.moment = Vec3(4.0e7, 1.0e7, -2.0e7);
  const RigidBodyDerivative d = Derivative(p, s, L);
  const Mat3 A = GlobalToBody(s.euler);
  const Mat3& I = p.inertia_body_kg_m2;
  const Vec3 wdot = I.ldlt().solve(A * L.moment - s.omega.cross(I * s.omega));
  EXPECT_LT((d.omega_dot - wdot).norm(), kSolveRelTol * wdot.norm());
  EXPECT_LT((d.velocity_dot - L.force / p.mass_kg).norm(), kSolveRelTol * d.velocity_dot.norm());
  EXPECT_EQ(d.position_dot, s.velocity);
  EXPECT_LT((EulerRateToBodyOmega(s.euler) * d.euler_dot - s.omega).norm(), kSolveRelTol * s.omega.norm());
}

// With a full added mass (global components, acting on [a_G; ω̇_g]) the equations written in body
// components instead: T = blockdiag(A, A), A_b = T A_g Tᵀ, a_b = A a_G, ω̇ = A ω̇_g:
//   [m I + A_b,tt, A_b,tr; A_b,rt, I + A_b,rr] [a_b; ω̇] = [A F; A M − ω × I ω].
TEST(RigidBodyDerivative, MatchesBodyFrameFormulationWithCoupledAddedMass) {
  const RigidBodyProperties p = GenericBody();
  const RigidBodyState s = GenericState();
  HullLoads L;
  L.force = Vec3(-3.0e5, 7.0e5, 1.0e6);
  L.moment = Vec3(-1.0e7, 6.0e7, 2.0e7);
  // Symmetric positive definite added mass with surge-pitch and sway-roll coupling.
  Mat6 Ag = Mat6::Zero();
  Ag.diagonal() << 6.5e6, 6.5e6, 3.1e7, 7.2e9, 7.2e9, 4.9e9;
  Ag(0, 4) = Ag(4, 0) = -8.5e7;
  Ag(1, 3) = Ag(3, 1) = 8.5e7;
  Ag(2, 5) = Ag(5, 2) = 1.0e7;
  L.added_mass = Ag;
  const RigidBodyDerivative d = Derivative(p, s, L);

  const Mat3 A = GlobalToBody(s.euler);
  Mat6 T = Mat6::Zero();
  T.topLeftCorner<3, 3>() = A;
  T.bottomRightCorner<3, 3>() = A;
  Mat6 Mb = T * Ag * T.transpose();
  Mb.topLeftCorner<3, 3>() += p.mass_kg * Mat3::Identity();
  Mb.bottomRightCorner<3, 3>() += p.inertia_body_kg_m2;
  Vec6 rhs;
  rhs << A * L.force, A * L.moment - s.omega.cross(p.inertia_body_kg_m2 * s.omega);
  const Vec6 acc_b = Mb.fullPivLu().solve(rhs);
  EXPECT_LT((d.velocity_dot - A.transpose() * acc_b.head<3>()).norm(), kSolveRelTol * d.velocity_dot.norm());
  EXPECT_LT((d.omega_dot - acc_b.tail<3>()).norm(), kSolveRelTol * d.omega_dot.norm());
}

// ---- Torque-free body -----------------------------------------------------------------------------

// Body spinning mostly about its intermediate axis Y with components on X and Z: the motion lies just
// on the major-axis side of the separatrix (2E < |H|²/I₂), so the body keeps flipping end over end
// (Dzhanibekov effect) while H stays along global z and the pitch stays below ~30°.
const Vec3 kTorqueFreeOmega0(0.01, 0.2, 0.03);  // rad/s, body

struct TorqueFreeRun {
  double max_energy_rel = 0, max_hnorm_rel = 0, max_hvec_rel = 0, max_pitch_deg = 0, min_omega_y = 1;
  double first_reversal_s = -1;  // first time ω_y < 0
};

TorqueFreeRun RunTorqueFree(double dt_s, double duration_s) {
  const RigidBodyProperties p = test::TorqueFreeBody();
  RigidBodyState s = test::TorqueFreeInitialState(p, kTorqueFreeOmega0);
  test::NoLoads none;
  const double E0 = KineticEnergy(p, s);
  const Vec3 H0 = AngularMomentumGlobal(p, s);
  TorqueFreeRun r;
  const int n = static_cast<int>(std::lround(duration_s / dt_s));
  for (int i = 0; i < n; ++i) {
    s = Rk4Step(p, s, i * dt_s, dt_s, none);
    const Vec3 H = AngularMomentumGlobal(p, s);
    r.max_energy_rel = std::max(r.max_energy_rel, std::abs(KineticEnergy(p, s) - E0) / E0);
    r.max_hnorm_rel = std::max(r.max_hnorm_rel, std::abs(H.norm() - H0.norm()) / H0.norm());
    r.max_hvec_rel = std::max(r.max_hvec_rel, (H - H0).norm() / H0.norm());
    r.max_pitch_deg = std::max(r.max_pitch_deg, std::abs(s.euler.y()) / kDegToRad);
    r.min_omega_y = std::min(r.min_omega_y, s.omega.y() / kTorqueFreeOmega0.y());
    if (r.first_reversal_s < 0 && s.omega.y() < 0) r.first_reversal_s = (i + 1) * dt_s;
  }
  return r;
}

TEST(RigidBodyTorqueFree, InvariantsConservedOver1000s) {
  // RK4 with ω Δt = 0.2 · 0.05 = 0.01: the local error is ~ (ωΔt)^5 / 120 ~ 1e-12 per step, at most
  // ~ 2e-8 after 2e4 steps if it all accumulated. Measured: 1.0e-11 (E), 5e-12 (|H|), 1.5e-10 (H
  // vector, which also carries the orientation error). 2e-9 keeps a 10x margin on the largest; an
  // error in the gyroscopic term or in ω̇_body = A ω̇_g breaks the invariants at O(1).
  constexpr double kDt_s = 0.05;
  constexpr double kInvariantRelTol = 2e-9;
  // Pitch must stay well clear of ±90° for the Euler-angle kinematics to be well conditioned.
  constexpr double kMaxPitchDeg = 45.0;
  const TorqueFreeRun r = RunTorqueFree(kDt_s, 1000.0);
  std::cout << "torque-free 1000 s, dt " << kDt_s << " s: |dE|/E " << r.max_energy_rel << ", | |H| |/|H| "
            << r.max_hnorm_rel << ", |dH|/|H| " << r.max_hvec_rel << ", max |pitch| " << r.max_pitch_deg
            << " deg, min omega_y/omega_y0 " << r.min_omega_y << ", first reversal at " << r.first_reversal_s
            << " s\n";
  EXPECT_LT(r.max_energy_rel, kInvariantRelTol);
  EXPECT_LT(r.max_hnorm_rel, kInvariantRelTol);
  EXPECT_LT(r.max_hvec_rel, kInvariantRelTol);
  EXPECT_LT(r.max_pitch_deg, kMaxPitchDeg);
  // Large rotations really happened: the spin about body Y reversed (the body flipped over).
  EXPECT_LT(r.min_omega_y, -0.5);
}

// ---- Fourth-order convergence ---------------------------------------------------------------------

// Observed order between successive halvings; the classical RK4 local error is O(Δt^5), global O(Δt^4).
constexpr double kMinOrder = 3.8, kMaxOrder = 4.2;

double StateDistance(const RigidBodyState& a, const RigidBodyState& b, double length_m, double rate_1_s) {
  return std::max({(a.position - b.position).norm() / length_m, (a.euler - b.euler).norm(),
                   (a.velocity - b.velocity).norm() / (length_m * rate_1_s),
                   (a.omega - b.omega).norm() / rate_1_s});
}

TEST(RigidBodyRk4, FourthOrderOnTorqueFreeBody) {
  const RigidBodyProperties p = test::TorqueFreeBody();
  test::NoLoads none;
  const double T = 40.0;  // s, through the first flip (ω_y first changes sign at t ≈ 25 s)
  auto run = [&](int n) {
    RigidBodyState s = test::TorqueFreeInitialState(p, kTorqueFreeOmega0);
    const double dt = T / n;
    for (int i = 0; i < n; ++i) s = Rk4Step(p, s, i * dt, dt, none);
    return s;
  };
  // Reference with 16× the finest step: its error is 16⁴ ≈ 6.6e4 times smaller than the finest run's.
  const RigidBodyState ref = run(60 * 8 * 16);
  double prev = 0;
  for (int n : {60, 120, 240, 480}) {
    const double e = StateDistance(run(n), ref, 1.0, kTorqueFreeOmega0.norm());
    if (prev > 0) {
      const double order = std::log2(prev / e);
      std::cout << "torque-free RK4: dt " << T / n << " s, error " << e << ", order " << order << "\n";
      EXPECT_GT(order, kMinOrder) << "dt " << T / n;
      EXPECT_LT(order, kMaxOrder) << "dt " << T / n;
    }
    prev = e;
  }
}

// Translation under a linear spring F = −K (x − x0) with different stiffness per axis (and a pure spin
// about z so the rotational states move too): x_i(t) = x0 + u_i cos(w_i t) + (v_i / w_i) sin(w_i t).
class SpringLoads final : public RigidBodyLoads {
 public:
  SpringLoads(const Vec3& k, const Vec3& x0) : k_(k), x0_(x0) {}
  void Evaluate(const RigidBodyState& s, double, HullLoads& out) override {
    out.Clear();
    out.force = -k_.cwiseProduct(s.position - x0_);
  }

 private:
  Vec3 k_, x0_;
};

TEST(RigidBodyRk4, FourthOrderOnLinearSpringAgainstClosedForm) {
  RigidBodyProperties p;
  p.mass_kg = 1.3473e7;
  p.inertia_body_kg_m2 = Vec3(6.8e9, 6.8e9, 1.2e10).asDiagonal();
  const Vec3 k(7.08e4, 1.0e5, 3.8e6), x0(0.0, 0.0, -13.46);
  SpringLoads springs(k, x0);
  const Vec3 u0(10.0, -4.0, 1.5), v0(0.2, 0.3, -0.4);
  const Vec3 w = (k / p.mass_kg).cwiseSqrt();
  const double yaw_rate = 0.01;
  const double T = 60.0;  // s: ~0.5 surge period, ~30 heave periods
  double prev = 0;
  for (int n : {600, 1200, 2400, 4800}) {
    RigidBodyState s;
    s.position = x0 + u0;
    s.velocity = v0;
    s.omega = Vec3(0, 0, yaw_rate);
    const double dt = T / n;
    for (int i = 0; i < n; ++i) s = Rk4Step(p, s, i * dt, dt, springs);
    RigidBodyState exact;
    for (int i = 0; i < 3; ++i) {
      exact.position(i) = x0(i) + u0(i) * std::cos(w(i) * T) + v0(i) / w(i) * std::sin(w(i) * T);
      exact.velocity(i) = -u0(i) * w(i) * std::sin(w(i) * T) + v0(i) * std::cos(w(i) * T);
    }
    exact.euler = Vec3(0, 0, yaw_rate * T);
    exact.omega = Vec3(0, 0, yaw_rate);
    const double e = StateDistance(s, exact, u0.norm(), w.maxCoeff());
    if (prev > 0) {
      const double order = std::log2(prev / e);
      std::cout << "spring RK4: dt " << dt << " s, error " << e << ", order " << order << "\n";
      EXPECT_GT(order, kMinOrder) << "dt " << dt;
      EXPECT_LT(order, kMaxOrder) << "dt " << dt;
    }
    prev = e;
  }
}

// ---- Failures --------------------------------------------------------------------------------------

TEST(RigidBodyDerivative, GimbalLockThrowsNumericalError) {
  const RigidBodyProperties p = GenericBody();
  RigidBodyState s = GenericState();
  s.euler.y() = 89.99 * kDegToRad;
  try {
    Derivative(p, s, HullLoads{}, 12.5);
    FAIL() << "no exception at pitch 89.99 deg";
  } catch (const NumericalError& e) {
    EXPECT_NE(std::string(e.what()).find("Euler-angle singularity (pitch ±90°)"), std::string::npos) << e.what();
    EXPECT_NEAR(e.failure().norm, 89.99, 1e-9);
    EXPECT_EQ(e.failure().time_s, 12.5);
  }
  // RK4: a stage landing in the singular band (89.9° + 0.1 s · 0.01 rad/s = 89.957°), and a step
  // jumping over it (89° + 0.05 s · 1 rad/s = 91.9°) both fail, with a stage time inside the step.
  test::NoLoads none;
  for (const auto& [pitch_deg, rate, dt] : {std::tuple{89.9, 0.01, 0.2}, std::tuple{89.0, 1.0, 0.1}}) {
    s.euler.y() = pitch_deg * kDegToRad;
    s.omega = EulerRateToBodyOmega(s.euler) * Vec3(0, rate, 0);  // pitching up
    try {
      Rk4Step(p, s, 100.0, dt, none);
      FAIL() << "no exception when the RK4 stages reach pitch 90 deg from " << pitch_deg;
    } catch (const NumericalError& e) {
      EXPECT_NE(std::string(e.what()).find("Euler-angle singularity (pitch ±90°)"), std::string::npos)
          << e.what();
      EXPECT_GT(e.failure().time_s, 100.0);
      EXPECT_LE(e.failure().time_s, 100.0 + dt);
    }
  }
}

TEST(RigidBodyDerivative, SingularOrInvalidMassMatrixThrows) {
  RigidBodyProperties p;
  p.mass_kg = 1.0e7;
  p.inertia_body_kg_m2 = Vec3(1e9, 2e9, 3e9).asDiagonal();
  const RigidBodyState s;  // θ = 0: I_g = I_body
  HullLoads L;
  // Surge-roll coupling that makes rows 0 and 3 proportional: det [m, c; c, I_xx] = 0 for c = √(m I_xx).
  L.added_mass(0, 3) = L.added_mass(3, 0) = std::sqrt(p.mass_kg * 1e9);
  EXPECT_THROW(Derivative(p, s, L), NumericalError);
  // Added mass cancelling the heave mass: zero diagonal.
  L.Clear();
  L.added_mass(2, 2) = -p.mass_kg;
  EXPECT_THROW(Derivative(p, s, L), NumericalError);
  // Non-finite loads.
  L.Clear();
  L.force.x() = std::nan("");
  EXPECT_THROW(Derivative(p, s, L), NumericalError);
  // A regular case passes.
  L.Clear();
  EXPECT_NO_THROW(Derivative(p, s, L));
}

// ---- Helpers ---------------------------------------------------------------------------------------

TEST(RigidBodyHelpers, EnergyMomentumAndForceAtPoint) {
  const RigidBodyProperties p = GenericBody();
  const RigidBodyState s = GenericState();
  const Mat3 At = GlobalToBody(s.euler).transpose();
  const Mat3 I_g = At * p.inertia_body_kg_m2 * At.transpose();
  const Vec3 w_g = At * s.omega;
  // The same quantities in global components: T = ½ m v² + ½ ω_gᵀ I_g ω_g, H = I_g ω_g.
  const double T = 0.5 * p.mass_kg * s.velocity.squaredNorm() + 0.5 * w_g.dot(I_g * w_g);
  EXPECT_NEAR(KineticEnergy(p, s), T, 1e-14 * T);
  EXPECT_LT((AngularMomentumGlobal(p, s) - I_g * w_g).norm(), 1e-14 * (I_g * w_g).norm());
  EXPECT_LT((GlobalOmega(s) - w_g).norm(), 1e-15);
  HullLoads L;
  AddForceAtPoint(Vec3(1, 2, 3), Vec3(11, 2, 3), Vec3(0, 0, 5), L);  // +z force 10 m along +x
  EXPECT_EQ(L.force, Vec3(0, 0, 5));
  EXPECT_EQ(L.moment, Vec3(0, -50, 0));
}

// Body-fixed point kinematics along an analytic motion: velocity and acceleration are the central
// differences of position and velocity; acceleration uses a_G and ω̇ = B θ̈ + Ḃ θ̇ of the motion.
TEST(RigidBodyHelpers, BodyPointKinematicsMatchFiniteDifferences) {
  PrescribedHullMotionSpec spec;
  spec.mean_position_m = Vec3(5, -3, -10);
  spec.mean_euler_rad = Vec3(0.05, -0.02, 0.3);
  spec.sinusoids = {{HullDof::kSurge, 8.0, 90.0, 0.3}, {HullDof::kHeave, 2.0, 14.0, 1.0},
                    {HullDof::kRoll, 0.1, 25.0, -0.5}, {HullDof::kPitch, 0.08, 20.0, 2.0},
                    {HullDof::kYaw, 0.4, 60.0, 0.0}};
  const PrescribedHullMotion m(spec);
  const Vec3 X(30.0, -25.0, -14.0);  // a fairlead, body coordinates
  // Functions varying over ~10 s: optimal step (3 eps)^(1/3)·10 s. Positions ~40 m: FD error
  // ~ 1e-10 relative → ~1e-8 m/s, ~1e-9 m/s²; 1e-6 leaves margin.
  const double h = test::CentralStep(10.0);
  constexpr double kTol = 1e-6;
  for (double t : {3.0, 17.0, 42.5}) {
    auto x = [&](double tt) { return BodyPointPosition(m.StateAt(tt), X); };
    auto v = [&](double tt) { return BodyPointVelocity(m.StateAt(tt), X); };
    const RigidBodyState s = m.StateAt(t);
    const Vec6 q_ddot = m.AccelerationAt(t);
    const Vec3 theta_dot = BodyOmegaToEulerRate(s.euler) * s.omega;
    const Vec3 wdot = BodyOmegaDot(s.euler, theta_dot, q_ddot.tail<3>());
    const Vec3 a = BodyPointAcceleration(s, q_ddot.head<3>(), wdot, X);
    EXPECT_LT((v(t) - (x(t + h) - x(t - h)) / (2 * h)).norm(), kTol) << t;
    EXPECT_LT((a - (v(t + h) - v(t - h)) / (2 * h)).norm(), kTol) << t;
  }
}

}  // namespace
