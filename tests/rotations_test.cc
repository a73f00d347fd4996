// Euler-angle algebra of core/rotations.h against hand-built elementary rotations and against finite
// differences of A(θ(t)) along a path: Skew(ω_body) = −Ȧ Aᵀ and Skew(ω_global) = −Aᵀ Ȧ.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/core/rotations.h"
#include "tests/support/finite_difference.h"

namespace {

using namespace fps;

// Matrix entries are O(1): products and trig round-off are a few ulps.
constexpr double kRoundoffTol = 1e-14;
// Central differences of O(1) functions varying on O(1) (rad, rad/s) scales with the optimal step:
// relative error ~ (3 eps)^(2/3) ~ 1e-10 (finite_difference.h); 1e-8 leaves margin for the constants.
constexpr double kFdTol = 1e-8;

const Vec3 kAngles[] = {Vec3(0.3, -0.7, 2.1), Vec3(-1.4, 0.2, -2.9), Vec3(2.8, 1.2, 0.5),
                        Vec3(0.0, 0.0, 0.0), Vec3(kPi / 2, -1.5, kPi)};

// Elementary body→global rotations (right-handed, active): R_x(γ), R_y(α), R_z(β).
Mat3 Rx(double a) {
  Mat3 r;
  r << 1, 0, 0, 0, std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a);
  return r;
}
Mat3 Ry(double a) {
  Mat3 r;
  r << std::cos(a), 0, std::sin(a), 0, 1, 0, -std::sin(a), 0, std::cos(a);
  return r;
}
Mat3 Rz(double a) {
  Mat3 r;
  r << std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a), 0, 0, 0, 1;
  return r;
}

TEST(Rotations, GlobalToBodyIsAProperRotation) {
  for (const Vec3& th : kAngles) {
    const Mat3 A = GlobalToBody(th);
    EXPECT_LT((A * A.transpose() - Mat3::Identity()).cwiseAbs().maxCoeff(), kRoundoffTol) << th.transpose();
    EXPECT_NEAR(A.determinant(), 1.0, kRoundoffTol) << th.transpose();
    EXPECT_TRUE((BodyToGlobal(th).array() == A.transpose().array()).all());
  }
}

TEST(Rotations, ElementaryRotationsMatchHandMatrices) {
  const double a = 0.37;
  const double c = std::cos(a), s = std::sin(a);
  Mat3 yaw, pitch, roll;  // global -> body for a single rotation of the body by a
  yaw << c, s, 0, -s, c, 0, 0, 0, 1;
  pitch << c, 0, -s, 0, 1, 0, s, 0, c;
  roll << 1, 0, 0, 0, c, s, 0, -s, c;
  EXPECT_LT((GlobalToBody(Vec3(0, 0, a)) - yaw).cwiseAbs().maxCoeff(), kRoundoffTol);
  EXPECT_LT((GlobalToBody(Vec3(0, a, 0)) - pitch).cwiseAbs().maxCoeff(), kRoundoffTol);
  EXPECT_LT((GlobalToBody(Vec3(a, 0, 0)) - roll).cwiseAbs().maxCoeff(), kRoundoffTol);
  // Yaw about Z, then pitch about the new Y, then roll about the newest X: body→global = Rz Ry Rx.
  for (const Vec3& th : kAngles) {
    const Mat3 R = Rz(th.z()) * Ry(th.y()) * Rx(th.x());
    EXPECT_LT((GlobalToBody(th) - R.transpose()).cwiseAbs().maxCoeff(), kRoundoffTol) << th.transpose();
  }
}

TEST(Rotations, SkewAndUnskew) {
  const Vec3 a(0.3, -1.2, 2.5), b(-0.7, 0.4, 1.1);
  EXPECT_LT((Skew(a) * b - a.cross(b)).cwiseAbs().maxCoeff(), kRoundoffTol);
  EXPECT_LT((Unskew(Skew(a)) - a).cwiseAbs().maxCoeff(), kRoundoffTol);
}

// Along θ(t) = θ0 + θ̇ t: ω_body from −Ȧ Aᵀ and ω_global from −Aᵀ Ȧ (Ȧ by central differences) equal
// B θ̇ and G θ̇.
TEST(Rotations, AngularVelocityMatchesRateOfRotationMatrix) {
  const Vec3 rate(0.8, -0.5, 1.3);  // rad/s
  const double h = test::CentralStep(1.0);
  for (const Vec3& th : kAngles) {
    if (NearGimbalLock(th)) continue;
    const Mat3 A = GlobalToBody(th);
    const Mat3 Adot = (GlobalToBody(th + h * rate) - GlobalToBody(th - h * rate)) / (2 * h);
    const Mat3 Sb = -Adot * A.transpose(), Sg = -A.transpose() * Adot;
    EXPECT_LT((Sb + Sb.transpose()).cwiseAbs().maxCoeff(), kFdTol);  // skew-symmetric
    EXPECT_LT((Unskew(Sb) - EulerRateToBodyOmega(th) * rate).cwiseAbs().maxCoeff(), kFdTol) << th.transpose();
    EXPECT_LT((Unskew(Sg) - EulerRateToGlobalOmega(th) * rate).cwiseAbs().maxCoeff(), kFdTol) << th.transpose();
    EXPECT_LT((EulerRateToGlobalOmega(th) - A.transpose() * EulerRateToBodyOmega(th)).cwiseAbs().maxCoeff(),
              kRoundoffTol);
  }
}

TEST(Rotations, InverseEulerRateMatrix) {
  for (const Vec3& th : kAngles) {
    if (NearGimbalLock(th)) continue;
    const Mat3 P = BodyOmegaToEulerRate(th) * EulerRateToBodyOmega(th);
    // 1/cos(α) amplifies round-off: |α| ≤ 1.5 rad gives 1/cos α ≤ 14.
    EXPECT_LT((P - Mat3::Identity()).cwiseAbs().maxCoeff(), 20 * kRoundoffTol) << th.transpose();
  }
}

// ω̇ = B θ̈ + Ḃ θ̇ against central differences of ω(t) = B(θ(t)) θ̇(t) along a curved path.
TEST(Rotations, BodyOmegaDotMatchesFiniteDifferences) {
  const Vec3 rate(0.8, -0.5, 1.3), accel(-0.3, 0.9, 0.4);
  const double h = test::CentralStep(1.0);
  for (const Vec3& th : kAngles) {
    if (NearGimbalLock(th)) continue;
    auto theta = [&](double t) { return Vec3(th + rate * t + 0.5 * accel * t * t); };
    auto theta_dot = [&](double t) { return Vec3(rate + accel * t); };
    auto omega = [&](double t) { return Vec3(EulerRateToBodyOmega(theta(t)) * theta_dot(t)); };
    const Vec3 fd = (omega(h) - omega(-h)) / (2 * h);
    EXPECT_LT((BodyOmegaDot(th, rate, accel) - fd).cwiseAbs().maxCoeff(), kFdTol) << th.transpose();
    const Mat3 Bdot_fd = (EulerRateToBodyOmega(th + h * rate) - EulerRateToBodyOmega(th - h * rate)) / (2 * h);
    EXPECT_LT((EulerRateToBodyOmegaDot(th, rate) - Bdot_fd).cwiseAbs().maxCoeff(), kFdTol) << th.transpose();
  }
}

TEST(Rotations, EulerAnglesFromMatrixRoundTrip) {
  for (const Vec3& th : kAngles) {
    const Vec3 back = EulerFromGlobalToBody(GlobalToBody(th));
    EXPECT_LT((GlobalToBody(back) - GlobalToBody(th)).cwiseAbs().maxCoeff(), 1e-12) << th.transpose();
    if (std::abs(th.y()) < 1.4 && th.cwiseAbs().maxCoeff() < kPi - 0.1) {
      EXPECT_LT((back - th).cwiseAbs().maxCoeff(), 1e-12) << th.transpose();
    }
  }
  // At gimbal lock only a combination of roll and yaw is defined; the matrix must still round-trip.
  for (double pitch : {kPi / 2, -kPi / 2}) {
    const Vec3 th(0.4, pitch, -0.9);
    EXPECT_LT((GlobalToBody(EulerFromGlobalToBody(GlobalToBody(th))) - GlobalToBody(th)).cwiseAbs().maxCoeff(),
              1e-12);
  }
}

TEST(Rotations, GimbalLockDetection) {
  EXPECT_TRUE(NearGimbalLock(Vec3(0.1, 89.99 * kDegToRad, 0.2)));
  EXPECT_TRUE(NearGimbalLock(Vec3(0.1, -89.99 * kDegToRad, 0.2)));
  EXPECT_FALSE(NearGimbalLock(Vec3(0.1, 89.9 * kDegToRad, 0.2)));
  EXPECT_FALSE(NearGimbalLock(Vec3(0.1, 0.0, 0.2)));
}

}  // namespace
