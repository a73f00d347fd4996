#include "engine/hull/wamit_reference_point.h"

#include <gtest/gtest.h>

#include <cmath>

#include "engine/core/rotations.h"
#include "tests/support/finite_difference.h"

namespace fps::engine {
namespace {

// Products of O(1)-O(50) numbers summed over a few terms: 1e-12 relative covers round-off.
constexpr double kRoundOffTol = 1e-12;

RigidBodyState TiltedState() {
  RigidBodyState s;
  s.position = Vec3(12.0, -3.0, 0.5);
  s.euler = Vec3(0.08, -0.05, 0.6);  // roll, pitch, yaw [rad]
  s.velocity = Vec3(0.7, -0.2, 0.15);
  s.omega = Vec3(0.03, -0.02, 0.05);
  return s;
}

const Vec3 kXO(3.0, -1.5, 14.0);  // O from the CG, body axes (O above a low CG, off centre)

// A pure force at O: the moment about the CG is r × F with r the CG→O vector in global axes; for a
// yaw-only pose that vector is the planar rotation of X_O (independent of GlobalToBody).
TEST(WamitReferencePoint, PureForceAtReferenceGivesLeverMoment) {
  RigidBodyState s;
  const double psi = 0.7;
  s.euler = Vec3(0.0, 0.0, psi);
  const Vec3 r = ReferenceOffset(s, kXO);
  const Vec3 r_expected(std::cos(psi) * kXO.x() - std::sin(psi) * kXO.y(),
                        std::sin(psi) * kXO.x() + std::cos(psi) * kXO.y(), kXO.z());
  EXPECT_LE((r - r_expected).norm(), kRoundOffTol * kXO.norm());
  const Vec3 f(1.0e6, -2.0e5, 3.0e5);
  HullLoads out;
  Vec6 load;
  load << f, Vec3::Zero();
  AddLoadAtReference(r, load, out);
  EXPECT_LE((out.force - f).norm(), 0.0);
  const Vec3 m_expected(r_expected.y() * f.z() - r_expected.z() * f.y(),
                        r_expected.z() * f.x() - r_expected.x() * f.z(),
                        r_expected.x() * f.y() - r_expected.y() * f.x());
  EXPECT_LE((out.moment - m_expected).norm(), kRoundOffTol * f.norm() * kXO.norm());
}

// Power is frame-independent: [F; M_O]·ẋ_O = [F; M_G]·[v_G; ω_g] for any load and motion. This ties
// the load transfer to the velocity transfer (a wrong sign in either breaks it).
TEST(WamitReferencePoint, LoadAndVelocityTransfersConservePower) {
  const RigidBodyState s = TiltedState();
  const Vec3 r = ReferenceOffset(s, kXO);
  const Vec6 xdot_O = ReferenceVelocity(s, r);
  const Vec3 omega_g = GlobalToBody(s.euler).transpose() * s.omega;
  Vec6 load_O;
  load_O << 2.0e5, -1.0e5, 4.0e5, 3.0e6, -2.0e6, 1.0e6;
  HullLoads out;
  AddLoadAtReference(r, load_O, out);
  const double p_O = load_O.dot(xdot_O);
  const double p_G = out.force.dot(s.velocity) + out.moment.dot(omega_g);
  EXPECT_NEAR(p_O, p_G, kRoundOffTol * load_O.norm() * xdot_O.norm());
}

// v_O against the central difference of x_O(t) = x_G(t) + Aᵀ(θ(t)) X_O, θ̇ = B⁻¹(θ) ω_body.
TEST(WamitReferencePoint, VelocityMatchesFiniteDifferenceOfPosition) {
  const RigidBodyState s = TiltedState();
  auto x_O = [&](double h) {
    const Vec3 euler = s.euler + h * BodyOmegaToEulerRate(s.euler) * s.omega;
    return Vec3(s.position + h * s.velocity + GlobalToBody(euler).transpose() * kXO);
  };
  const double h = test::CentralStep(1.0 / s.omega.norm());
  const Vec3 fd = (x_O(h) - x_O(-h)) / (2.0 * h);
  const Vec6 v = ReferenceVelocity(s, ReferenceOffset(s, kXO));
  // The Euler path is first order in h only through θ(h) = θ + h θ̇ (no θ̈ term): its second-order
  // error is O(h² |θ̇|² |X_O|) ~ 1e-9; with round-off, 1e-8 m/s.
  constexpr double kFdTol = 1e-8;
  EXPECT_LE((v.head<3>() - fd).norm(), kFdTol);
}

// Point mass m at O, no rotational inertia of its own: Newton for the mass gives
//   F = m a_O = m (a_G + ω̇ × r) = m (a_G - Skew(r) ω̇),   M_G = r × F,
// so A_G = [m I, -m Skew(r); m Skew(r), -m Skew(r)²] (-Skew(r)² = |r|² I - r rᵀ: parallel axes).
TEST(WamitReferencePoint, AddedMassTransferIsSymmetricAndMatchesPointMass) {
  const RigidBodyState s = TiltedState();
  const Vec3 r = ReferenceOffset(s, kXO);
  const double m = 2.5e6;
  Mat6 a_O = Mat6::Zero();
  a_O.block<3, 3>(0, 0) = m * Mat3::Identity();
  const Mat6 a_G = AddedMassAboutCg(r, a_O);
  const Vec3 ag(0.1, -0.3, 0.2), wdot(0.01, 0.02, -0.015);
  const Vec3 f = m * (ag + wdot.cross(r));
  const Vec3 mg = r.cross(f);
  Vec6 acc;
  acc << ag, wdot;
  const Vec6 direct = (Vec6() << f, mg).finished();
  EXPECT_LE((a_G * acc - direct).norm(), kRoundOffTol * direct.norm());
  // Parallel-axis block.
  const Mat3 parallel = m * (r.squaredNorm() * Mat3::Identity() - r * r.transpose());
  EXPECT_LE((a_G.block<3, 3>(3, 3) - parallel).norm(), kRoundOffTol * parallel.norm());

  // A full symmetric WAMIT-like matrix stays symmetric, and kinetic energy is preserved:
  // ½ ẋ_Oᵀ A_O ẋ_O = ½ q̇ᵀ A_G q̇ with ẋ_O = T q̇ (the velocity transfer).
  Mat6 a_full;
  a_full.setRandom();
  a_full = (a_full * a_full.transpose() + 6.0 * Mat6::Identity()).eval() * 1e6;
  const Mat6 g = AddedMassAboutCg(r, a_full);
  EXPECT_LE((g - g.transpose()).norm(), kRoundOffTol * g.norm());
  const Vec6 xdot_O = ReferenceVelocity(s, r);
  Vec6 q;
  q << s.velocity, GlobalToBody(s.euler).transpose() * s.omega;
  EXPECT_NEAR(xdot_O.dot(a_full * xdot_O), q.dot(g * q), kRoundOffTol * g.norm() * q.squaredNorm());
}

}  // namespace
}  // namespace fps::engine
