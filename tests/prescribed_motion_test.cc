// Prescribed hull motion: analytic derivatives against central differences (position, Euler angles,
// the body angular velocity against −Ȧ Aᵀ, accelerations, ω̇), the table interpolation through its
// rows, exact for quadratics on interior intervals, C1 at rows and at both ends, and the ramp.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>

#include "engine/core/ramp.h"
#include "engine/core/rotations.h"
#include "engine/hull/prescribed_motion.h"
#include "tests/support/finite_difference.h"

namespace {

using namespace fps;
using namespace fps::engine;

// The motion varies over ~5-100 s; the optimal central step for a 10 s scale is (3 eps)^(1/3)·10 s
// ≈ 9e-5 s, with a relative derivative error ~1e-10. Offsets are ≤ ~10 m, so errors are ~1e-9 m/s and
// ~1e-8 m/s² (the acceleration is the difference of a difference-free analytic velocity, no worse).
// 1e-6 leaves a wide margin while a wrong factor in any derivative term shows at ≥ 1e-3.
constexpr double kFdTol = 1e-6;
const double kFdStep_s = test::CentralStep(10.0);

PrescribedHullMotionSpec MixedSpec() {
  PrescribedHullMotionSpec s;
  s.mean_position_m = Vec3(2.0, -1.0, -13.46);
  s.mean_euler_rad = Vec3(0.01, -0.02, 0.5);
  s.sinusoids = {{HullDof::kSurge, 6.0, 100.0, 0.4}, {HullDof::kSway, 1.5, 80.0, 0.0},
                 {HullDof::kHeave, 1.0, 12.0, 1.0},  {HullDof::kRoll, 0.05, 25.0, -0.3},
                 {HullDof::kPitch, 0.07, 20.0, 2.0}, {HullDof::kYaw, 0.2, 60.0, 0.1},
                 {HullDof::kHeave, 0.3, 7.0, -1.0}};
  s.table_t_s = {0.0, 10.0, 22.0, 40.0, 47.0, 70.0};
  Vec6 r0, r1, r2, r3, r4, r5;
  r0 << 0, 0, 0, 0, 0, 0;
  r1 << 1.0, 0.5, 0.0, 0.01, -0.02, 0.05;
  r2 << -2.0, 1.5, 0.2, 0.03, 0.0, 0.1;
  r3 << 0.5, 1.0, -0.3, -0.02, 0.04, 0.3;
  r4 << 0.0, -1.0, 0.1, 0.0, 0.02, 0.2;
  r5 << 0.3, 0.0, 0.0, 0.01, 0.0, 0.0;
  s.table_offsets = {r0, r1, r2, r3, r4, r5};
  s.ramp_s = 30.0;
  return s;
}

// Times inside the ramp, inside each table interval, after the table; none at a table row (q̈ jumps there).
const double kTimes[] = {3.0, 14.5, 26.0, 29.5, 33.3, 44.0, 55.0, 90.0};

TEST(PrescribedHullMotion, DerivativesMatchFiniteDifferences) {
  const PrescribedHullMotion m(MixedSpec());
  const double h = kFdStep_s;
  double worst = 0;
  for (double t : kTimes) {
    Vec6 q, qd, qdd, qp, qdp, qm, qdm;
    m.Evaluate(t, &q, &qd, &qdd);
    m.Evaluate(t + h, &qp, &qdp, nullptr);
    m.Evaluate(t - h, &qm, &qdm, nullptr);
    const double ev = ((qp - qm) / (2 * h) - qd).cwiseAbs().maxCoeff();
    const double ea = ((qdp - qdm) / (2 * h) - qdd).cwiseAbs().maxCoeff();
    worst = std::max({worst, ev, ea});
    EXPECT_LT(ev, kFdTol) << t;
    EXPECT_LT(ea, kFdTol) << t;
    EXPECT_EQ(m.AccelerationAt(t), qdd) << t;
  }
  std::cout << "prescribed motion: max |analytic - central difference| " << worst << "\n";
}

// The state's ω is the body angular velocity of the rotating frame itself: Skew(ω) = −Ȧ Aᵀ, with Ȧ from
// central differences of A(θ(t)); v is the rate of the position; ω̇ = B θ̈ + Ḃ θ̇ is the rate of ω.
TEST(PrescribedHullMotion, StateIsKinematicallyConsistent) {
  const PrescribedHullMotion m(MixedSpec());
  const double h = kFdStep_s;
  for (double t : kTimes) {
    const RigidBodyState s = m.StateAt(t), sp = m.StateAt(t + h), sm = m.StateAt(t - h);
    Vec6 q;
    m.Evaluate(t, &q, nullptr, nullptr);
    EXPECT_EQ(s.position, Vec3(q.head<3>()));
    EXPECT_EQ(s.euler, Vec3(q.tail<3>()));
    EXPECT_LT(((sp.position - sm.position) / (2 * h) - s.velocity).norm(), kFdTol) << t;
    const Mat3 Adot = (GlobalToBody(sp.euler) - GlobalToBody(sm.euler)) / (2 * h);
    const Vec3 omega_fd = Unskew(-Adot * GlobalToBody(s.euler).transpose());
    EXPECT_LT((omega_fd - s.omega).norm(), kFdTol) << t;
    const Vec6 acc = m.AccelerationAt(t);
    const Vec3 theta_dot = BodyOmegaToEulerRate(s.euler) * s.omega;
    const Vec3 wdot = BodyOmegaDot(s.euler, theta_dot, acc.tail<3>());
    EXPECT_LT(((sp.omega - sm.omega) / (2 * h) - wdot).norm(), kFdTol) << t;
    EXPECT_LT(((sp.velocity - sm.velocity) / (2 * h) - acc.head<3>()).norm(), kFdTol) << t;
  }
}

PrescribedHullMotionSpec TableOnly(const std::vector<double>& t, const std::vector<Vec6>& rows) {
  PrescribedHullMotionSpec s;
  s.table_t_s = t;
  s.table_offsets = rows;
  return s;
}

TEST(PrescribedHullMotion, TablePassesThroughRowsAndHoldsOutside) {
  const PrescribedHullMotionSpec spec = MixedSpec();
  const PrescribedHullMotion m(TableOnly(spec.table_t_s, spec.table_offsets));
  for (std::size_t i = 0; i < spec.table_t_s.size(); ++i) {
    Vec6 q;
    m.Evaluate(spec.table_t_s[i], &q, nullptr, nullptr);
    EXPECT_EQ(q, spec.table_offsets[i]) << "row " << i;  // Hermite basis at u = 0 is exactly (1, 0, 0, 0)
  }
  Vec6 q, qd, qdd;
  m.Evaluate(-5.0, &q, &qd, &qdd);
  EXPECT_EQ(q, spec.table_offsets.front());
  EXPECT_EQ(qd, Vec6::Zero());
  m.Evaluate(500.0, &q, &qd, &qdd);
  EXPECT_EQ(q, spec.table_offsets.back());
  EXPECT_EQ(qd, Vec6::Zero());
}

// q̇ is continuous across every row (interior: same Hermite slope from both sides; ends: zero slope
// meets the held value). Across a row at distance ε the velocity differs by ≤ ε max|q̈| ~ 1e-9 · 0.1.
TEST(PrescribedHullMotion, TableIsC1AtRowsAndEnds) {
  const PrescribedHullMotionSpec spec = MixedSpec();
  const PrescribedHullMotion m(TableOnly(spec.table_t_s, spec.table_offsets));
  constexpr double kEps_s = 1e-9;
  constexpr double kJumpTol = 1e-9;  // m/s, rad/s: ≫ ε max|q̈| (~1e-10) and ≪ any slope (~0.1)
  for (double t : spec.table_t_s) {
    Vec6 qd_left, qd_right;
    m.Evaluate(t - kEps_s, nullptr, &qd_left, nullptr);
    m.Evaluate(t + kEps_s, nullptr, &qd_right, nullptr);
    EXPECT_LT((qd_right - qd_left).cwiseAbs().maxCoeff(), kJumpTol) << t;
  }
}

// Slopes are the derivative of the parabola through three rows, so on intervals between two interior
// rows the Hermite cubic reproduces a quadratic exactly (uneven spacing).
TEST(PrescribedHullMotion, TableReproducesQuadraticsOnInteriorIntervals) {
  const std::vector<double> t = {0.0, 1.0, 2.5, 3.0, 5.0, 8.0, 9.0};
  Vec6 c0, c1, c2;
  c0 << 1, -2, 0.5, 0.01, 0.02, -0.03;
  c1 << 0.3, 0.1, -0.4, 0.002, -0.001, 0.004;
  c2 << -0.05, 0.02, 0.01, 0.0003, 0.0001, -0.0002;
  auto p = [&](double x) { return Vec6(c0 + c1 * x + c2 * x * x); };
  std::vector<Vec6> rows;
  for (double x : t) rows.push_back(p(x));
  const PrescribedHullMotion m(TableOnly(t, rows));
  // Round-off of O(1) values: a few ulps, amplified by 1/h² ≤ 4 in the second derivative.
  constexpr double kExactTol = 1e-13;
  for (std::size_t i = 1; i + 2 < t.size(); ++i) {
    for (double u : {0.1, 0.5, 0.77}) {
      const double x = t[i] + u * (t[i + 1] - t[i]);
      Vec6 q, qd, qdd;
      m.Evaluate(x, &q, &qd, &qdd);
      EXPECT_LT((q - p(x)).cwiseAbs().maxCoeff(), kExactTol) << x;
      EXPECT_LT((qd - (c1 + 2 * c2 * x)).cwiseAbs().maxCoeff(), kExactTol) << x;
      EXPECT_LT((qdd - 2 * c2).cwiseAbs().maxCoeff(), kExactTol) << x;
    }
  }
}

TEST(PrescribedHullMotion, RampStartsFromRestAndReachesFullMotion) {
  PrescribedHullMotionSpec spec = MixedSpec();
  const PrescribedHullMotion ramped(spec);
  spec.ramp_s = 0.0;
  const PrescribedHullMotion full(spec);
  const RigidBodyState s0 = ramped.StateAt(0.0);
  EXPECT_EQ(s0.position, spec.mean_position_m);
  EXPECT_EQ(s0.euler, spec.mean_euler_rad);
  EXPECT_EQ(s0.velocity, Vec3::Zero());
  EXPECT_EQ(s0.omega, Vec3::Zero());
  // Halfway through the ramp r = 1/2: the offset is half the unramped one.
  Vec6 q_half, q_full;
  ramped.Evaluate(15.0, &q_half, nullptr, nullptr);
  full.Evaluate(15.0, &q_full, nullptr, nullptr);
  Vec6 mean;
  mean << spec.mean_position_m, spec.mean_euler_rad;
  EXPECT_LT(((q_half - mean) - 0.5 * (q_full - mean)).cwiseAbs().maxCoeff(), 1e-14);
  // After the ramp both motions are identical.
  for (double t : {30.0, 31.0, 65.0}) {
    Vec6 a, b, ad, bd;
    ramped.Evaluate(t, &a, &ad, nullptr);
    full.Evaluate(t, &b, &bd, nullptr);
    EXPECT_EQ(a, b) << t;
    EXPECT_EQ(ad, bd) << t;
  }
}

}  // namespace
