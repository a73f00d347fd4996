// Corotational frame element (engine/line/frame_element.h): objectivity (rigid motion), the linear
// limit against the textbook Euler-Bernoulli stiffness matrix, and the exact tangent against central
// differences; plus the finite-rotation helpers it uses.
#include "engine/line/frame_element.h"

#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "engine/core/rotations.h"
#include "tests/support/finite_difference.h"

namespace fps::engine {
namespace {

FrameElementProps Props() {
  FrameElementProps p;
  p.L0 = 2.0;
  p.EA = 3.0e8;
  p.c_axial = 0.0;
  p.EI2 = 4.0e5;
  p.EI3 = 2.5e5;
  p.GJ = 3.0e5;
  return p;
}

// A generic deformed state: stretched, nodal triads rotated differently (bending both ways, twist).
FrameKinematics DeformedState() {
  FrameKinematics k;
  const Mat3 base = RotationExp(Vec3(0.3, -0.5, 0.8));  // element roughly along base's first axis
  k.x1 = Vec3(1.0, -2.0, 0.5);
  k.x2 = k.x1 + 2.01 * (RotationExp(Vec3(0.0, 0.05, -0.03)) * base.col(0));
  k.Q1 = RotationExp(Vec3(0.1, -0.2, 0.15)) * base;
  k.Q2 = RotationExp(Vec3(-0.12, 0.25, 0.1)) * base;
  k.v1 = Vec3(0.3, -0.1, 0.2);
  k.v2 = Vec3(-0.2, 0.4, 0.1);
  return k;
}

// Objectivity: a rigid rotation R and translation c of the element changes no local quantity, so the
// internal force rotates with it, f' = diag(R) f; a stress-free element so rotated has f = 0.
// Tolerance: the force is a sum of terms ~ (EI/L0) theta and EA strain ~ 1e5..1e6 N with rounding of
// the rotated inputs ~ eps; 1e-9 of the force scale is far above round-off and far below any real
// error (a wrong sign or a missing frame-spin term is O(1)).
constexpr double kObjectivityRelTol = 1e-9;

TEST(FrameElement, RigidBodyMotionProducesNoInternalForce) {
  const FrameElementProps p = Props();
  FrameKinematics k;
  const Mat3 base = RotationExp(Vec3(0.2, 0.1, -0.4));
  k.x1 = Vec3(0, 0, 0);
  k.x2 = p.L0 * base.col(0);
  k.Q1 = k.Q2 = base;
  k.v1 = k.v2 = Vec3::Zero();
  for (const Vec3& rv : {Vec3(0.0, 0.0, 2.5), Vec3(1.3, -0.7, 2.0), Vec3(-2.9, 0.1, 0.4)}) {
    const Mat3 R = RotationExp(rv);
    FrameKinematics kr = k;
    const Vec3 c(10.0, -3.0, 7.0);
    kr.x1 = R * k.x1 + c;
    kr.x2 = R * k.x2 + c;
    kr.Q1 = R * k.Q1;
    kr.Q2 = R * k.Q2;
    FrameResult r;
    ASSERT_TRUE(EvaluateFrame(p, kr, &r, nullptr));
    const double scale = std::max(p.EA, p.EI2 / p.L0);
    std::printf("rigid motion (%.1f, %.1f, %.1f): max |f| = %.2e N (EA = %.1e N)\n", rv.x(), rv.y(), rv.z(),
                r.f.cwiseAbs().maxCoeff(), p.EA);
    EXPECT_LT(r.f.cwiseAbs().maxCoeff(), kObjectivityRelTol * scale) << "rotation " << rv.transpose();
    EXPECT_LT(r.theta1.norm() + r.theta2.norm(), 1e-12);
  }
}

TEST(FrameElement, DeformedForceRotatesWithTheElement) {
  const FrameElementProps p = Props();
  const FrameKinematics k = DeformedState();
  FrameResult r0;
  ASSERT_TRUE(EvaluateFrame(p, k, &r0, nullptr));
  ASSERT_GT(r0.f.norm(), 1e3);  // genuinely loaded
  const Mat3 R = RotationExp(Vec3(-1.1, 2.2, 0.6));
  FrameKinematics kr = k;
  kr.x1 = R * k.x1 + Vec3(5, 5, 5);
  kr.x2 = R * k.x2 + Vec3(5, 5, 5);
  kr.Q1 = R * k.Q1;
  kr.Q2 = R * k.Q2;
  kr.v1 = R * k.v1;
  kr.v2 = R * k.v2;
  FrameResult r1;
  ASSERT_TRUE(EvaluateFrame(p, kr, &r1, nullptr));
  Eigen::Matrix<double, 12, 1> expected;
  for (int b = 0; b < 4; ++b) expected.segment<3>(3 * b) = R * r0.f.segment<3>(3 * b);
  std::printf("deformed element rotated: max |f' - R f| / max |f| = %.2e\n",
              (r1.f - expected).cwiseAbs().maxCoeff() / r0.f.cwiseAbs().maxCoeff());
  EXPECT_LT((r1.f - expected).cwiseAbs().maxCoeff(), kObjectivityRelTol * r0.f.cwiseAbs().maxCoeff());
  // Force and moment balance of the free element: sum f_x = 0, sum (x x f_x + f_th) = 0.
  const Vec3 fsum = r0.f.segment<3>(0) + r0.f.segment<3>(6);
  const Vec3 msum = k.x1.cross(r0.f.segment<3>(0)) + r0.f.segment<3>(3) + k.x2.cross(r0.f.segment<3>(6)) +
                    r0.f.segment<3>(9);
  EXPECT_LT(fsum.norm(), kObjectivityRelTol * r0.f.norm());
  EXPECT_LT(msum.norm(), kObjectivityRelTol * r0.f.norm() * 10.0);  // moments carry |x| ~ 3 m
}

// Linear limit: at the stress-free straight state the tangent is the classical 12x12 Euler-Bernoulli
// beam stiffness (e.g. Przemieniecki, Theory of Matrix Structural Analysis, 1968, eq. 5.116):
// EA/L, 12EI/L^3, 6EI/L^2, 4EI/L, 2EI/L, GJ/L. Element along x, e2 = y, e3 = z. The tangent is exact
// (automatic differentiation), so only round-off separates the two: 1e-10 of the largest entry.
constexpr double kLinearStiffnessRelTol = 1e-10;

TEST(FrameElement, LinearLimitIsTheEulerBernoulliStiffnessMatrix) {
  const FrameElementProps p = Props();
  FrameKinematics k;
  k.x1 = Vec3::Zero();
  k.x2 = Vec3(p.L0, 0, 0);
  k.Q1 = k.Q2 = Mat3::Identity();
  k.v1 = k.v2 = Vec3::Zero();
  FrameResult r;
  FrameTangent t;
  ASSERT_TRUE(EvaluateFrame(p, k, &r, &t));
  const double L = p.L0;
  Eigen::Matrix<double, 12, 12> K = Eigen::Matrix<double, 12, 12>::Zero();
  // DOFs: 0-2 u1, 3-5 th1, 6-8 u2, 9-11 th2.
  auto sym = [&](int i, int j, double v) { K(i, j) = K(j, i) = v; };
  sym(0, 0, p.EA / L); sym(6, 6, p.EA / L); sym(0, 6, -p.EA / L);
  sym(3, 3, p.GJ / L); sym(9, 9, p.GJ / L); sym(3, 9, -p.GJ / L);
  // Bending in x-y (rotation about z, EI3): w = u_y, theta_z.
  const double a = p.EI3;
  sym(1, 1, 12 * a / (L * L * L)); sym(7, 7, 12 * a / (L * L * L)); sym(1, 7, -12 * a / (L * L * L));
  sym(1, 5, 6 * a / (L * L)); sym(1, 11, 6 * a / (L * L)); sym(7, 5, -6 * a / (L * L)); sym(7, 11, -6 * a / (L * L));
  sym(5, 5, 4 * a / L); sym(11, 11, 4 * a / L); sym(5, 11, 2 * a / L);
  // Bending in x-z (rotation about y, EI2): u_z with theta_y = -du_z/dx.
  const double b = p.EI2;
  sym(2, 2, 12 * b / (L * L * L)); sym(8, 8, 12 * b / (L * L * L)); sym(2, 8, -12 * b / (L * L * L));
  sym(2, 4, -6 * b / (L * L)); sym(2, 10, -6 * b / (L * L)); sym(8, 4, 6 * b / (L * L)); sym(8, 10, 6 * b / (L * L));
  sym(4, 4, 4 * b / L); sym(10, 10, 4 * b / L); sym(4, 10, 2 * b / L);
  std::printf("linear limit vs Euler-Bernoulli matrix: max rel err %.2e\n",
              (t.K - K).cwiseAbs().maxCoeff() / K.cwiseAbs().maxCoeff());
  EXPECT_LT((t.K - K).cwiseAbs().maxCoeff(), kLinearStiffnessRelTol * K.cwiseAbs().maxCoeff())
      << "K =\n" << t.K << "\nexpected\n" << K;
  EXPECT_LT(r.f.cwiseAbs().maxCoeff(), 1e-6);
}

// Tangent vs central differences of the force in the same variables: x additive, triads by a left
// spin Q -> exp([h e_k]x) Q. Central differences with the optimal step carry relative error ~1e-10
// of the entries (finite_difference.h); 1e-6 of the largest entry leaves room for the spread of entry
// sizes (EA/L ~ 1e8 next to moments ~ 1e5) while any missing term (frame spin, J^{-T}) is >= 1e-3.
constexpr double kTangentRelTol = 1e-6;

TEST(FrameElement, TangentMatchesCentralDifferences) {
  FrameElementProps p = Props();
  p.c_axial = 2.0e6;
  const FrameKinematics k0 = DeformedState();
  FrameResult r;
  FrameTangent t;
  ASSERT_TRUE(EvaluateFrame(p, k0, &r, &t));
  // The residual-only path gives the same force as the differentiated one.
  FrameResult r2;
  ASSERT_TRUE(EvaluateFrame(p, k0, &r2, nullptr));
  EXPECT_LT((r.f - r2.f).cwiseAbs().maxCoeff(), 1e-12 * r.f.cwiseAbs().maxCoeff());

  auto force = [&](const Eigen::Matrix<double, 12, 1>& q) {
    FrameKinematics k = k0;
    k.x1 += q.segment<3>(0);
    k.Q1 = RotationExp(q.segment<3>(3)) * k0.Q1;
    k.x2 += q.segment<3>(6);
    k.Q2 = RotationExp(q.segment<3>(9)) * k0.Q2;
    FrameResult out;
    EXPECT_TRUE(EvaluateFrame(p, k, &out, nullptr));
    return Eigen::Matrix<double, 12, 1>(out.f);
  };
  const Eigen::Matrix<double, 12, 1> q0 = Eigen::Matrix<double, 12, 1>::Zero();
  const auto Kfd = test::CentralJacobian(force, q0, test::CentralStep(1.0));
  std::printf("element tangent vs central differences: max rel err %.2e (K), ", (t.K - Kfd).cwiseAbs().maxCoeff() / t.K.cwiseAbs().maxCoeff());
  EXPECT_LT((t.K - Kfd).cwiseAbs().maxCoeff(), kTangentRelTol * t.K.cwiseAbs().maxCoeff())
      << "AD\n" << t.K << "\nFD\n" << Kfd;

  auto force_v = [&](const Eigen::Matrix<double, 6, 1>& dv) {
    FrameKinematics k = k0;
    k.v1 += dv.head<3>();
    k.v2 += dv.tail<3>();
    FrameResult out;
    EXPECT_TRUE(EvaluateFrame(p, k, &out, nullptr));
    return Eigen::Matrix<double, 12, 1>(out.f);
  };
  const auto Cfd = test::CentralJacobian(force_v, Eigen::Matrix<double, 6, 1>::Zero().eval(), test::CentralStep(1.0));
  std::printf("%.2e (C)\n", (t.C - Cfd).cwiseAbs().maxCoeff() / t.C.cwiseAbs().maxCoeff());
  EXPECT_LT((t.C - Cfd).cwiseAbs().maxCoeff(), kTangentRelTol * t.C.cwiseAbs().maxCoeff());
}

// Large local rotations (~1 rad, where J^{-1}(theta) is far from I) still give the exact tangent.
TEST(FrameElement, TangentMatchesCentralDifferencesAtLargeLocalRotation) {
  const FrameElementProps p = Props();
  FrameKinematics k0 = DeformedState();
  k0.Q2 = RotationExp(Vec3(0.3, 0.9, -0.4)) * k0.Q2;
  FrameResult r;
  FrameTangent t;
  ASSERT_TRUE(EvaluateFrame(p, k0, &r, &t));
  ASSERT_GT(r.theta2.norm(), 0.8);
  auto force = [&](const Eigen::Matrix<double, 12, 1>& q) {
    FrameKinematics k = k0;
    k.x1 += q.segment<3>(0);
    k.Q1 = RotationExp(q.segment<3>(3)) * k0.Q1;
    k.x2 += q.segment<3>(6);
    k.Q2 = RotationExp(q.segment<3>(9)) * k0.Q2;
    FrameResult out;
    EXPECT_TRUE(EvaluateFrame(p, k, &out, nullptr));
    return Eigen::Matrix<double, 12, 1>(out.f);
  };
  const auto Kfd = test::CentralJacobian(force, Eigen::Matrix<double, 12, 1>::Zero().eval(), test::CentralStep(1.0));
  std::printf("element tangent at |theta2| = %.2f rad vs central differences: max rel err %.2e\n", r.theta2.norm(),
              (t.K - Kfd).cwiseAbs().maxCoeff() / t.K.cwiseAbs().maxCoeff());
  EXPECT_LT((t.K - Kfd).cwiseAbs().maxCoeff(), kTangentRelTol * t.K.cwiseAbs().maxCoeff());
}

TEST(FrameElement, RejectsExcessiveLocalRotation) {
  const FrameElementProps p = Props();
  FrameKinematics k = DeformedState();
  k.Q2 = RotationExp(Vec3(0.0, 2.6, 0.0)) * k.Q2;
  FrameResult r;
  EXPECT_FALSE(EvaluateFrame(p, k, &r, nullptr));
}

// Finite-rotation helpers: exp/log round trip and the left Jacobian against differences of exp.
// Central differences of exp: error ~1e-10 (finite_difference.h); 1e-8 leaves margin.
constexpr double kRotationRelTol = 1e-8;

TEST(FrameRotations, ExpLogAndLeftJacobian) {
  for (const Vec3& a : {Vec3(1e-9, 0, 0), Vec3(0.01, -0.02, 0.005), Vec3(0.7, -1.2, 0.4), Vec3(2.0, 1.0, -1.5)}) {
    EXPECT_LT((RotationLog(RotationExp(a)) - a).norm(), 1e-12 * std::max(1.0, a.norm()));
    EXPECT_LT((LeftJacobian(a) * LeftJacobianInverse(a) - Mat3::Identity()).cwiseAbs().maxCoeff(), 1e-12);
    // exp(a + h e_k) exp(a)^T = exp([J(a) h e_k]x) + O(h^2): column k of J.
    const double h = test::CentralStep(1.0);
    Mat3 Jfd;
    for (int kk = 0; kk < 3; ++kk) {
      const Mat3 Rp = RotationExp(a + h * Vec3::Unit(kk)), Rm = RotationExp(a - h * Vec3::Unit(kk));
      Jfd.col(kk) = Unskew((Rp - Rm) * RotationExp(a).transpose()) / (2.0 * h);
    }
    EXPECT_LT((LeftJacobian(a) - Jfd).cwiseAbs().maxCoeff(), kRotationRelTol) << a.transpose();
  }
}

}  // namespace
}  // namespace fps::engine
