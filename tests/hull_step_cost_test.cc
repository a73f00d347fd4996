// The savings in the serial part of a weak-coupling step (issue 7: the hull RK4 with its load models,
// the fairlead prescriptions, the reductions) are all re-arrangements that must not change a bit:
//   - BodyPointFrame: one rotation per pose for many body points (fairleads) vs BodyPointPosition /
//     BodyPointVelocity, which rebuild it per point;
//   - RadiationMemory: per accepted step only Σ K_n h_{n-1} is summed, Σ K_n h_n being the previous
//     one shifted; against the full re-summation of both;
//   - LoadCache (wave excitation and drift): repeated stage times served from the memo, and the next
//     step's stage times computed ahead (HullLoadModel::Prefetch) inside the line phase;
//   - MorisonHull: fluid kinematics requested at the wet points only.
// Each test compares raw bits (or, for the Morison points, which points are asked for).
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "engine/hull/load_cache.h"
#include "engine/hull/morison_hull.h"
#include "engine/hull/radiation.h"
#include "engine/hull/rigid_body.h"
#include "engine/hull/wamit_reference_point.h"

namespace fps::engine {
namespace {

bool SameBits(double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }
template <class V>
int DifferingBits(const V& a, const V& b) {
  int n = 0;
  for (int k = 0; k < a.size(); ++k) n += SameBits(a(k), b(k)) ? 0 : 1;
  return n;
}

RigidBodyState RandomState(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  RigidBodyState s;
  s.position = Vec3(30.0 * u(rng), 30.0 * u(rng), -2.0 + 3.0 * u(rng));
  s.euler = Vec3(0.2 * u(rng), 0.2 * u(rng), 3.0 * u(rng));
  s.velocity = Vec3(u(rng), u(rng), 0.5 * u(rng));
  s.omega = Vec3(0.05 * u(rng), 0.05 * u(rng), 0.02 * u(rng));
  return s;
}

// 200 poses x 63 fairleads: the frame's positions and velocities are BodyPointPosition's and
// BodyPointVelocity's bits (also at the upright pose, where the rotation has exact zeros).
TEST(BodyPointFrame, SameBitsAsThePerPointFunctions) {
  std::mt19937 rng(63);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Vec3> fairleads;
  for (int i = 0; i < 63; ++i) fairleads.push_back(Vec3(45.0 * u(rng), 45.0 * u(rng), -18.0 + u(rng)));
  int diff = 0, points = 0;
  for (int k = 0; k < 200; ++k) {
    const RigidBodyState s = k == 0 ? RigidBodyState{} : RandomState(rng);
    const BodyPointFrame frame(s);
    for (const Vec3& X : fairleads) {
      diff += DifferingBits(frame.Position(X), BodyPointPosition(s, X));
      diff += DifferingBits(frame.Velocity(X), BodyPointVelocity(s, X));
      ++points;
    }
  }
  EXPECT_EQ(diff, 0) << "over " << points << " points";
}

// The memory load after every one of 400 accepted steps (the ring of 9 samples wraps many times,
// and the start re-accepts t = 0 twice), at stage fractions 0, 1/2 and 1, against P and Q summed
// from scratch every step exactly as before the change (both loops, in lag order).
TEST(RadiationMemory, IncrementalSumsAreTheFullResummationBitForBit) {
  std::mt19937 rng(2012);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  RetardationKernel kernel;
  kernel.dt_s = 0.01;
  for (int n = 0; n <= 8; ++n) kernel.k.push_back(Mat6::NullaryExpr([&](Eigen::Index, Eigen::Index) { return 1e6 * u(rng); }));
  const Vec3 X_O(0.3, -0.2, 1.5);
  RadiationMemory mem(kernel, Mat6::Zero(), X_O);
  std::vector<Vec6> history(kernel.k.size(), Vec6::Zero());  // history[n] = h_n
  const std::size_t N = kernel.k.size() - 1;
  int diff = 0, checks = 0;
  double t = 0.0;
  for (int step = 0; step < 400; ++step) {
    RigidBodyState s = RandomState(rng);
    const bool initial = step <= 1;  // t = 0 accepted twice: the second replaces h_0
    if (!initial) t += kernel.dt_s;
    mem.AcceptStep(s, t);
    const Vec6 h0 = ReferenceVelocity(s, ReferenceOffset(s, X_O));  // what AcceptStep stores
    if (!initial)
      for (std::size_t n = N; n >= 1; --n) history[n] = history[n - 1];
    history[0] = h0;
    Vec6 P = Vec6::Zero(), Q = Vec6::Zero();
    for (std::size_t n = 1; n <= N; ++n) {
      const double w = n == N ? 0.5 : 1.0;
      P.noalias() += w * (kernel.k[n] * history[n - 1]);
      Q.noalias() += w * (kernel.k[n] * history[n]);
    }
    const Vec6 trial = 0.1 * Vec6::Ones();
    for (const double frac : {0.0, 0.5, 1.0}) {
      const double ts = t + frac * kernel.dt_s;
      const double c = std::clamp((ts - t) / kernel.dt_s, 0.0, 1.0);
      const Vec6 want = -kernel.dt_s * (0.5 * (kernel.k[0] * trial) + c * P + (1.0 - c) * Q);
      diff += DifferingBits(mem.MemoryLoad(trial, ts), want);
      ++checks;
    }
  }
  EXPECT_EQ(diff, 0) << "over " << checks << " memory loads";
}

// The memo returns the function's own value and evaluates it only for new times: over 100 RK4
// steps (stage times t, t + h/2, t + h/2, t + h) it is evaluated twice per step, plus once at t = 0.
TEST(LoadCache, RungeKuttaStagesEvaluateTwicePerStep) {
  LoadCache cache;
  int calls = 0;
  auto f = [&](double t) {
    ++calls;
    Vec6 v;
    for (int i = 0; i < 6; ++i) v(i) = std::cos((i + 1) * t) * 1e5;
    return v;
  };
  auto g = [](double t) {
    Vec6 v;
    for (int i = 0; i < 6; ++i) v(i) = std::cos((i + 1) * t) * 1e5;
    return v;
  };
  const double dt = 0.01, h2 = 0.5 * dt;
  double t = 0.0;
  int diff = 0;
  for (int step = 0; step < 100; ++step) {
    for (const double ts : {t, t + h2, t + h2, t + dt}) diff += DifferingBits(cache.Get(ts, f), g(ts));
    t = t + dt;
  }
  EXPECT_EQ(diff, 0);
  EXPECT_EQ(calls, 1 + 2 * 100);
}

// Weak coupling asks ahead, inside the line phase, for the next step's two new stage times
// (t_{n+1} + dt/2, t_{n+1} + dt; HullLoadModel::Prefetch): then every RK4 stage time is a hit, the
// function runs only in the prefetches (serial RK4 left with none), and the values are its own bits.
// A two-entry memo would have evicted t_{n+1} itself and this step's t + dt/2 by then: the count
// below would be 1 + 3 per step.
TEST(LoadCache, PrefetchedStageTimesAreAllHits) {
  LoadCache cache;
  int calls = 0;
  auto g = [](double t) {
    Vec6 v;
    for (int i = 0; i < 6; ++i) v(i) = std::cos((i + 1) * t) * 1e5;
    return v;
  };
  auto f = [&](double t) {
    ++calls;
    return g(t);
  };
  const double dt = 0.01, h2 = 0.5 * dt;
  constexpr int kSteps = 100;
  double t = 0.0;
  int diff = 0, calls_in_rk4 = 0;
  for (int step = 0; step < kSteps; ++step) {
    const int before = calls;
    // Rk4Step's stage times, formed as it forms them.
    for (const double ts : {t, t + h2, t + h2, t + dt}) diff += DifferingBits(cache.Get(ts, f), g(ts));
    if (step > 0) calls_in_rk4 += calls - before;
    const double t_new = t + dt;
    cache.Get(t_new + 0.5 * dt, f);  // WeakCoupling::Step's prefetch
    cache.Get(t_new + dt, f);
    t = t_new;
  }
  EXPECT_EQ(diff, 0);
  EXPECT_EQ(calls_in_rk4, 0) << "stage evaluations after the first step that missed the memo";
  EXPECT_EQ(calls, 3 + 2 * kSteps);  // the first step's t, t + h/2, t + h; then two prefetches a step
}

// A field that records the points it is asked for (still water otherwise).
class RecordingField final : public FluidField {
 public:
  void Kinematics(std::span<const Vec3> p, double, FieldScale, std::span<Vec3> u, std::span<Vec3> a) const override {
    asked.insert(asked.end(), p.begin(), p.end());
    for (std::size_t i = 0; i < p.size(); ++i) u[i] = a[i] = Vec3::Zero();
  }
  double Elevation(double, double, double, FieldScale) const override { return 0.0; }
  mutable std::vector<Vec3> asked;
};

// The case study's hull shape (four columns through the surface, two pontoons), heeled: with the
// members' drag only (wet geometry below the mean level), the fluid is asked at the wet strips and
// wet closed caps only — no point above z = 0, and as many as the wet strips and caps.
TEST(MorisonHullLoads, FluidIsAskedAtTheWetPointsOnly) {
  std::vector<HullMemberSpec> members;
  auto member = [&](Vec3 a, Vec3 b, double d, int strips, bool cap_a, bool cap_b) {
    HullMemberSpec m;
    m.end_a_body_m = a;
    m.end_b_body_m = b;
    m.diameter_m = d;
    m.strips = strips;
    m.cap_a = cap_a;
    m.cap_b = cap_b;
    m.Cd_axial = 1.0;
    members.push_back(m);
  };
  for (const double x : {-34.0, 34.0})
    for (const double y : {-34.0, 34.0}) member(Vec3(x, y, -24.0), Vec3(x, y, 16.5), 20.7, 21, true, false);
  for (const double y : {-34.0, 34.0}) member(Vec3(-25.5, y, -15.8), Vec3(25.5, y, -15.8), 16.3, 26, true, true);
  RecordingField field;
  MorisonHull hull(members, 1025.0, 9.81, &field, MorisonParts::kDrag);
  RigidBodyState s;
  s.position = Vec3(0.4, 0.6, -2.0);
  s.euler = Vec3(0.03, -0.02, 0.1);
  s.velocity = Vec3(0.5, 0.1, 0.0);
  HullLoads loads;
  LoadContext ctx;
  hull.Add(s, ctx, loads);
  // Expected: the strips with some part below z = 0 (the lowest point of a strip of radius R whose
  // axis is tilted by sigma = |e_horizontal| from the vertical is its lower end's z minus R sigma),
  // plus the closed caps, all submerged (the columns' bottoms, the pontoons' ends); not the columns'
  // open tops, nor the dry strips above the waterline.
  int expected = 4 + 4;
  const Mat3 At = BodyToGlobal(s.euler);
  for (const HullMemberSpec& m : members) {
    const Vec3 d = m.end_b_body_m - m.end_a_body_m;
    const Vec3 e = At * d.normalized();
    const double sigma = std::hypot(e.x(), e.y());
    for (int i = 0; i < m.strips; ++i) {
      const Vec3 a = s.position + At * (m.end_a_body_m + (double(i) / m.strips) * d);
      const Vec3 b = s.position + At * (m.end_a_body_m + (double(i + 1) / m.strips) * d);
      expected += std::min(a.z(), b.z()) - 0.5 * m.diameter_m * sigma < 0.0 ? 1 : 0;
    }
  }
  double z_max = -1e9;
  for (const Vec3& p : field.asked) z_max = std::max(z_max, p.z());
  EXPECT_LE(z_max, 0.0) << "a point above the mean level was asked for";
  EXPECT_EQ(static_cast<int>(field.asked.size()), expected);
  EXPECT_LT(expected, hull.strip_count() + 2 * static_cast<int>(members.size()) - 20)
      << "the pose should leave the columns' upper strips dry";
}

}  // namespace
}  // namespace fps::engine
