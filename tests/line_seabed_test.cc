// Touchdown smoothing of the seabed contact (engine/line/truss_element.h, EvaluateSeabedNode with
// band_m > 0; LineSolver's per-node band): the normal force is C1 at touchdown for any sinking speed,
// equals the sharp penalty law beyond the band, its tangent inside the band matches central
// differences, resting grounded nodes sit on the sharp law, and a grounded chain driven through its
// touchdown zone then needs no Newton step cuts where the sharp law needs many.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "engine/environment/ocean.h"
#include "engine/line/line_builder.h"
#include "engine/line/line_solver.h"
#include "engine/line/top_motion.h"
#include "tests/support/finite_difference.h"
#include "tests/support/line_cases.h"

namespace fps::engine {
namespace {

using test::kMachineEpsilon;

// The 84 mm chain node of the grounded-chain case (25 m elements): contact D L0 = 3.75 m², wet
// weight 32.5 kN, resting penetration w / (k D L0) = 2.89 mm on the default seabed.
constexpr double kContact_m2 = 0.15 * 25.0;
constexpr double kNodeWeight_N = 1300.0 * 25.0;

SeabedModel Seabed(double mu) {
  SeabedModel sb;
  sb.z_m = -100.0;
  sb.friction_coefficient = mu;
  return sb;
}

double Band(const SeabedModel& sb) { return sb.smoothing_fraction * kNodeWeight_N / (sb.stiffness_Pa_per_m * kContact_m2); }

Vec3 G(const SeabedModel& sb, double band, const Vec3& x, const Vec3& v) {
  Vec3 g = Vec3::Zero();
  EvaluateSeabedNode(sb, kContact_m2, x, v, &g, nullptr, nullptr, band);
  return g;
}

double NormalForce(const SeabedModel& sb, double band, double p, double vz) {
  return -G(sb, band, Vec3(1.0, 2.0, sb.z_m - p), Vec3(0.0, 0.0, vz)).z();
}

TEST(SeabedSmoothing, NormalForceIsC1AtTouchdownAndSharpBeyondTheBand) {
  const SeabedModel sb = Seabed(0.0);
  const double band = Band(sb);
  const double kA = sb.stiffness_Pa_per_m * kContact_m2, cA = sb.damping_Pa_s_per_m * kContact_m2;
  const double vz = -0.1;  // sinking at 0.1 m/s: the sharp law's damping jumps to cA |v_z| = 113 kN
  ASSERT_NEAR(band, 2.89e-3, 1e-5);
  // Touching down: the sharp law starts at cA |v_z|, the smooth one at 0 with zero slope.
  const double p0 = 1e-9 * band;
  EXPECT_NEAR(NormalForce(sb, 0.0, p0, vz), cA * 0.1, 1e-6 * cA * 0.1);
  const double f0 = NormalForce(sb, band, p0, vz);
  std::printf("touchdown at 0.1 m/s sinking: sharp law %.4g N, smoothed %.3g N at p = 1e-9 band\n",
              NormalForce(sb, 0.0, p0, vz), f0);
  // f(p) ~ (3 cA |v_z| + 2 kA band)(p/band)^2 near 0; the kernel's penetration z_b − z rounds at
  // eps |z| = 2.2e-14 m, so compare with the round-off of the penetration itself.
  const double pen_roundoff = 4.0 * kMachineEpsilon * std::abs(sb.z_m);
  EXPECT_LE(f0, (3.0 * cA * 0.1 + 2.0 * kA * band) * std::pow((p0 + pen_roundoff) / band, 2));
  // C1 at the band's edge: the one-sided slopes agree. Each carries h/2 |f''|, from the cubics'
  // curvature just inside, (h/band)(kA + 3 cA |v_z| / band) ~ 1e-5 of kA at h = 1e-6 band, and the
  // penetration's round-off eps |z| / h ~ 1e-5 of kA: 1e-4 leaves margin (a kink would give O(1)).
  const double h = 1e-6 * band;
  const double left = (NormalForce(sb, band, band, vz) - NormalForce(sb, band, band - h, vz)) / h;
  const double right = (NormalForce(sb, band, band + h, vz) - NormalForce(sb, band, band, vz)) / h;
  constexpr double kSlopeAgreement = 1e-4;
  EXPECT_NEAR(left / right, 1.0, kSlopeAgreement) << left << " vs " << right;
  EXPECT_NEAR(right, kA, kSlopeAgreement * kA) << "beyond the band the slope is the penalty stiffness";
  // Beyond the band: bit for bit the sharp law, for every speed.
  for (double p : {band * (1.0 + 1e-12), 1.5 * band, 0.05})
    for (double v : {-0.3, 0.0, 0.002})
      EXPECT_EQ(NormalForce(sb, band, p, v), NormalForce(sb, 0.0, p, v)) << "p " << p << " v " << v;
  // Inside it, the force is monotone in penetration (no spurious extremum) at any sinking speed.
  for (double v : {-1.0, -0.1, 0.0}) {
    double prev = 0.0;
    for (int k = 1; k <= 100; ++k) {
      const double f = NormalForce(sb, band, k * 0.01 * band, v);
      EXPECT_GT(f, prev) << "k " << k << " v " << v;
      prev = f;
    }
  }
}

TEST(SeabedSmoothing, TangentMatchesCentralDifferencesInsideTheBand) {
  const SeabedModel sb = Seabed(0.7);
  const double band = Band(sb);
  for (double s : {0.2, 0.5, 0.9}) {
    // Sinking and sliding fast, sinking and sliding slowly (inside the friction regularisation),
    // and lifting off slowly enough that the force is still positive.
    for (const Vec3& v : {Vec3(0.3, -0.25, -0.05), Vec3(0.006, 0.004, -0.01), Vec3(0.2, 0.1, 0.0002)}) {
      const Vec3 x(2.0, -1.0, sb.z_m - s * band);
      ASSERT_GT(-G(sb, band, x, v).z(), 0.0);
      TangentWeights wx, wv;
      wx.force_x = 1.0;
      wv.force_v = 1.0;
      Mat3 Tx = Mat3::Zero(), Tv = Mat3::Zero();
      Vec3 g = Vec3::Zero();
      EvaluateSeabedNode(sb, kContact_m2, x, v, &g, &wx, &Tx, band);
      g.setZero();
      EvaluateSeabedNode(sb, kContact_m2, x, v, &g, &wv, &Tv, band);
      // Steps: 1e-4 of the band in z (truncation (h/band)² ~ 1e-8, round-off eps|z|/h ~ 1e-7);
      // the optimal step on the friction velocity scale in v.
      const double hx = 1e-4 * band, hv = test::CentralStep(sb.friction_velocity_m_s);
      auto gx = [&](const Vec3& xx) { return G(sb, band, xx, v); };
      auto gv = [&](const Vec3& vv) { return G(sb, band, x, vv); };
      const Mat3 Fx = test::CentralJacobian(gx, x, hx), Fv = test::CentralJacobian(gv, v, hv);
      constexpr double kFdRelTol = 1e-6;
      EXPECT_LE((Fx - Tx).cwiseAbs().maxCoeff(), kFdRelTol * Tx.cwiseAbs().maxCoeff())
          << "s " << s << " v " << v.transpose() << "\nanalytic:\n" << Tx << "\nFD:\n" << Fx;
      EXPECT_LE((Fv - Tv).cwiseAbs().maxCoeff(), kFdRelTol * Tv.cwiseAbs().maxCoeff())
          << "s " << s << " v " << v.transpose() << "\nanalytic:\n" << Tv << "\nFD:\n" << Fv;
    }
  }
}

// Every switch of the law, both sides: the seabed level p = 0, the band's edge p = band, and the
// no-suction clip f_n = 0 of a rising node (where the damper cancels the spring), inside the band and
// beyond it, smoothed and sharp (band 0), with friction. At points a small gap g off each switch the
// analytic tangent (force_x and force_v separately) must match central differences whose stencil
// stays on that side (step g/100) — the Newton matrix StC's touchdown iterations use
// (docs/performance.md §19). Off the seabed and on the clipped side the tangent is exactly zero.
TEST(SeabedSmoothing, TangentMatchesDifferencesOnBothSidesOfEverySwitch) {
  const SeabedModel sb = Seabed(0.7);
  const double kA = sb.stiffness_Pa_per_m * kContact_m2, cA = sb.damping_Pa_s_per_m * kContact_m2;
  constexpr double kGap = 1e-3;  // relative distance of the evaluation points from the switch
  // Central differences with step h = g/100 on a cubic: truncation (h/band)² ~ 1e-10 and the
  // penetration's round-off eps |z| / h ~ 1e-6 of the slope at the smallest step (g = 1e-3 of a
  // 2.9 mm band): 1e-5 of the tangent's scale (kA in x, cA in v) leaves margin; a missing or wrong
  // term is O(1) of it (the damper's blending term alone is cA |v_z| psi' ~ 3e2 kA at s = 1/2).
  constexpr double kFdRelTol = 1e-5;
  struct Point {
    double band, p, vz;
    const char* what;
  };
  std::vector<Point> points;
  for (double band : {Band(sb), 0.0}) {
    const double b = band > 0.0 ? band : Band(sb);  // length scale of the gaps for the sharp law
    for (double side : {-1.0, 1.0}) {
      points.push_back({band, side * kGap * b, -0.1, "seabed level"});
      if (band > 0.0) points.push_back({band, band * (1.0 + side * kGap), -0.1, "band edge"});
      // The clip of a rising node at p: v_z* = kA phi(p) / (cA psi(p)); side -1: in contact.
      for (double p : {0.5 * b, 1.5 * b}) {
        if (band == 0.0 && p < b) continue;
        const double s = band > 0.0 ? std::min(p / band, 1.0) : 1.0;
        const double phi = band > 0.0 && s < 1.0 ? band * s * s * (2.0 - s) : p;
        const double psi = band > 0.0 && s < 1.0 ? s * s * (3.0 - 2.0 * s) : 1.0;
        const double vstar = kA * phi / (cA * psi);
        points.push_back({band, p, vstar * (1.0 + side * kGap), "no-suction clip"});
      }
    }
  }
  int in_contact = 0, clipped_or_off = 0;
  for (const Point& q : points) {
    const double b = q.band > 0.0 ? q.band : Band(sb);
    const Vec3 x(2.0, -1.0, sb.z_m - q.p), v(0.3, -0.2, q.vz);
    TangentWeights wx, wv;
    wx.force_x = 1.0;
    wv.force_v = 1.0;
    Mat3 Tx = Mat3::Zero(), Tv = Mat3::Zero();
    Vec3 g = Vec3::Zero();
    EvaluateSeabedNode(sb, kContact_m2, x, v, &g, &wx, &Tx, q.band);
    const bool contact = g.z() < 0.0;
    g.setZero();
    EvaluateSeabedNode(sb, kContact_m2, x, v, &g, &wv, &Tv, q.band);
    // Steps: 1/100 of the distance to the nearest switch (in z at least kGap b: exactly that at the
    // level and the edge, 1.5 and 3 kGap b at the clips beyond and in the band; in v_z at the clip
    // kGap v_z*), and at most 1/100 of the friction velocity scale.
    const double hx = 1e-2 * kGap * b;
    const double hv = 1e-2 * std::min(kGap * std::abs(q.vz), sb.friction_velocity_m_s);
    auto gx = [&](const Vec3& xx) { return G(sb, q.band, xx, v); };
    auto gv = [&](const Vec3& vv) { return G(sb, q.band, x, vv); };
    const Mat3 Fx = test::CentralJacobian(gx, x, hx), Fv = test::CentralJacobian(gv, v, hv);
    const double ex = (Fx - Tx).cwiseAbs().maxCoeff(), ev = (Fv - Tv).cwiseAbs().maxCoeff();
    std::printf("%-16s band %.2e p %+.4e vz %+.4e %s: |FD - tangent| %.2e kA (x), %.2e cA (v)\n", q.what, q.band,
                q.p, q.vz, contact ? "contact" : "no force", ex / kA, ev / cA);
    EXPECT_LE(ex, kFdRelTol * kA) << q.what << " p " << q.p << " vz " << q.vz << "\nanalytic:\n" << Tx << "\nFD:\n" << Fx;
    EXPECT_LE(ev, kFdRelTol * cA) << q.what << " p " << q.p << " vz " << q.vz << "\nanalytic:\n" << Tv << "\nFD:\n" << Fv;
    if (contact) {
      ++in_contact;
    } else {
      ++clipped_or_off;
      EXPECT_EQ(Tx.cwiseAbs().maxCoeff(), 0.0);
      EXPECT_EQ(Tv.cwiseAbs().maxCoeff(), 0.0);
    }
  }
  // Both sides of every switch were visited: force on one side, none on the other (level, clip).
  EXPECT_GE(in_contact, 7);
  EXPECT_GE(clipped_or_off, 5);
}

TEST(SeabedSmoothing, RestingGroundedNodesSitOnTheSharpLaw) {
  const Scenario sc = test::GroundedChainScenario(25.0);
  const BuiltLine b = BuildLine(sc, sc.lines[0]);
  Ocean ocean(sc.environment);
  TopMotion top(TopMotionSpec{}, sc.lines[0].top, 0.0);
  LineSolver L(b.model, &ocean, &top, LoadSchedule{});
  const SeabedModel& sb = b.model.seabed;
  int grounded = 0;
  for (int j = 1; j + 1 < b.model.num_nodes(); ++j) {
    const double kA = sb.stiffness_Pa_per_m * b.model.node_contact_m2[j];
    const double rest = b.model.node_weight_N[j] / kA;
    EXPECT_DOUBLE_EQ(L.seabed_band_m(j), sb.smoothing_fraction * rest);
    // The builder starts grounded nodes at the resting penetration: there the smoothed law (fraction
    // <= 1) carries exactly the node's weight, as the sharp one does.
    const double pen = sb.z_m - b.x0[j].z();
    if (pen <= 0.0) continue;
    ++grounded;
    const double f = -G(sb, L.seabed_band_m(j), b.x0[j], Vec3::Zero()).z();
    EXPECT_NEAR(f, b.model.node_weight_N[j], 1e-9 * b.model.node_weight_N[j]) << "node " << j;
  }
  EXPECT_GT(grounded, 10);
}

// A grounded chain (25 m elements, the moored-hull tests' mesh) whose top surges 2 m at a 30 s period
// for 300 s, HHT α = −0.1 at 0.05 s: the touchdown sweeps back and forth over several nodes.
struct DrivenChain {
  int cuts = 0;
  long iterations = 0;
  int steps = 0;
};

DrivenChain RunDrivenChain(double smoothing_fraction) {
  const Scenario sc = test::GroundedChainScenario(25.0);
  const BuiltLine b = BuildLine(sc, sc.lines[0]);
  Ocean ocean(sc.environment);
  TopMotionSpec spec;
  SinusoidSpec s;
  s.dof = MotionDof::kX;
  s.amplitude_m = 2.0;
  s.period_s = 30.0;
  spec.sinusoids.push_back(s);
  spec.ramp = true;
  constexpr double kRamp_s = 20.0, kDt_s = 0.05, kDuration_s = 300.0;
  TopMotion top(spec, sc.lines[0].top, kRamp_s);
  LoadSchedule schedule;
  schedule.ramp_s = kRamp_s;
  LineSolver L(b.model, &ocean, &top, schedule);
  L.SetSeabedSmoothing(smoothing_fraction);
  L.SetPositions(b.x0);
  EXPECT_TRUE(L.SolveStatics(sc.analysis.statics, 0.0).converged);
  EXPECT_TRUE(L.StartDynamics(NewmarkParams::Hht(-0.1), NewtonSettings{}, 0.0));
  DrivenChain r;
  const int n = static_cast<int>(std::lround(kDuration_s / kDt_s));
  for (int k = 0; k < n; ++k) {
    const StepResult res = L.Advance(kDt_s);
    EXPECT_TRUE(res.ok()) << "t = " << L.time();
    if (!res.ok()) break;
    r.cuts += res.cuts;
    r.iterations += res.iterations;
    ++r.steps;
  }
  return r;
}

TEST(SeabedSmoothing, DrivenTouchdownNeedsNoStepCuts) {
  const DrivenChain sharp = RunDrivenChain(0.0), smooth = RunDrivenChain(1.0);
  std::printf("grounded chain, top surging 2 m / 30 s, 300 s at 0.05 s: sharp seabed %d step cuts (%.2f Newton "
              "iterations/step), smoothed %d (%.2f)\n",
              sharp.cuts, double(sharp.iterations) / sharp.steps, smooth.cuts,
              double(smooth.iterations) / smooth.steps);
  // The sharp law's damping jump makes Newton cycle at the touchdown node (the case fails without
  // the smoothing, so this is not a test that cannot fail).
  EXPECT_GT(sharp.cuts, 10);
  EXPECT_EQ(smooth.cuts, 0);
}

}  // namespace
}  // namespace fps::engine
