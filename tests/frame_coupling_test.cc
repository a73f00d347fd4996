// Frame lines coupled to a hull (issue 9; engine/coupling, docs/frame-elements.md): the rotation source
// of weak coupling against its definition (end values, finite differences of its own rates, a motion it
// must reproduce exactly); the clamped top turning with a prescribed hull; the clamp moment on the hull
// against the slope-deflection closed form; WkC, StC-condensed and StC-global with a frame riser on a
// hull in waves (agreement, the lag shrinking with the hull step, condensed = global to solver round-off);
// a riser with EI -> 0 against the same riser of truss elements in both couplings; the 6-DOF coupled
// Newton matrix against central differences of the coupled residual; no allocation in the time loop.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>

#include "engine/coupling/fairlead_motion.h"
#include "engine/coupling/floating_system.h"
#include "engine/io/hull_loader.h"
#include "engine/line/frame_element.h"
#include "tests/support/allocation_counter.h"
#include "tests/support/finite_difference.h"
#include "tests/support/line_cases.h"
#include "tests/support/moored_hull_case.h"

namespace fps::engine {
namespace {

constexpr double kChainElement_m = 25.0;

// --- The riser -----------------------------------------------------------------------------------------
// A fully suspended riser (no seabed contact, so responses are smooth in time) from a free end at
// (-100, 0, -80) to the hull centre at fairlead level (0, 0, -5): 135 m against a 125 m chord,
// w = 500 N/m wet, EA = 1 GN, 20 elements of 6.75 m. The bending length sqrt(EI/H) is ~6 m for
// EI = 1e6 N m^2 (H ~ 3e4 N), so bending matters along the whole line.
constexpr double kRiserEI_Nm2 = 1.0e6;
constexpr double kRiserLength_m = 135.0;
constexpr double kRiserElement_m = 6.75;

LineTypeSpec RiserType(double EI_Nm2, bool frame) {
  LineTypeSpec t;
  t.name = "riser";
  t.diameter_m = 0.25;
  t.mass_per_length_kg_m = 100.0;
  t.buoyancy_diameter_m = test::BuoyancyDiameterForWetWeight(100.0, 500.0);
  t.EA_N = 1.0e9;
  t.Cdn = 1.0;
  t.Cdt = 0.0;
  t.Can = 1.0;
  t.Cat = 0.0;
  t.compression = true;  // a frame takes compression; its truss twin must not clip either
  if (frame) {
    t.element = LineElementKind::kFrame;
    t.EI_Nm2 = EI_Nm2;
    t.GJ_Nm2 = EI_Nm2 / 1.3;
  }
  return t;
}

void AddRiser(Scenario* sc, double EI_Nm2, bool frame) {
  sc->line_types.push_back(RiserType(EI_Nm2, frame));
  LineSpec l;
  l.name = "riser";
  l.anchor = Vec3(-100.0, 0.0, -80.0);
  l.top = Vec3(sc->hull.cg_m.x(), 0.0, test::MooredHullCase::kCgZ_m);
  SegmentSpec s;
  s.type = "riser";
  s.length_m = kRiserLength_m;
  s.element_length_m = kRiserElement_m;
  l.segments.push_back(s);
  l.anchor_end = LineEndKind::kPinned;
  l.top_end = LineEndKind::kClamped;
  sc->lines.push_back(l);
  // The riser pulls the hull towards -x: surge is free in the statics (the chains hold it).
  sc->hull.statics_fixed_dofs.clear();
}

// The semisub of tests/support/moored_hull_case.h on its four suspended chains plus the riser, in a
// regular swell H = 2 m, T = 12 s along +x, ramped in over 10 s.
Scenario SemisubWithRiser(CouplingKind kind, double dt_s, double EI_Nm2 = kRiserEI_Nm2, bool frame = true) {
  Scenario sc = test::MooredSemisubScenario(kind, dt_s, kChainElement_m, 2.0, 12.0, 10.0);
  test::UseSuspendedChains(&sc);
  AddRiser(&sc, EI_Nm2, frame);
  return sc;
}

int RiserIndex(const FloatingSystem& sys) { return sys.num_lines() - 1; }

struct Series {
  std::vector<double> t, surge, heave, pitch, riser_force, riser_moment;
  int cuts = 0;
};

// Statics, then n steps of dt; samples after every step.
Series Simulate(const Scenario& sc, double duration_s, ParallelRunner* runner) {
  FloatingSystem sys(sc, runner);
  const CoupledStaticsReport st = sys.SolveStatics();
  EXPECT_TRUE(st.converged) << st.message;
  sys.StartDynamics();
  Series r;
  const double dt = sc.analysis.dt_s;
  const int n = static_cast<int>(std::lround(duration_s / dt));
  const int ir = RiserIndex(sys);
  for (int k = 0; k < n; ++k) {
    const CoupledStepReport rep = sys.Step(dt);
    EXPECT_TRUE(rep.ok) << "step " << k << " line " << rep.failed_line << " " << ToString(rep.result.status);
    if (!rep.ok) break;
    r.cuts += rep.result.cuts;
    const RigidBodyState s = sys.hull_state();
    r.t.push_back(sys.time());
    r.surge.push_back(s.position.x());
    r.heave.push_back(s.position.z());
    r.pitch.push_back(s.euler.y());
    r.riser_force.push_back(sys.line_top_force(ir).norm());
    r.riser_moment.push_back(sys.line_top_moment(ir).norm());
  }
  return r;
}

double RmsDifference(const std::vector<double>& a, const std::vector<double>& b) {
  const std::size_t n = std::min(a.size(), b.size());
  double s = 0.0;
  for (std::size_t k = 0; k < n; ++k) s += (a[k] - b[k]) * (a[k] - b[k]);
  return std::sqrt(s / static_cast<double>(n));
}

double Range(const std::vector<double>& a) {
  const auto [lo, hi] = std::minmax_element(a.begin(), a.end());
  return *hi - *lo;
}

// Every k-th sample (the times a coarser step shares with the reference).
std::vector<double> EveryKth(const std::vector<double>& a, int k) {
  std::vector<double> out;
  for (std::size_t j = k - 1; j < a.size(); j += k) out.push_back(a[j]);
  return out;
}

double RotationDistance(const Mat3& A, const Mat3& B) { return RotationLog(A * B.transpose()).norm(); }

// --- FairleadRotation --------------------------------------------------------------------------------------
RigidBodyState Pose(const Vec3& euler, const Vec3& omega_body) {
  RigidBodyState s;
  s.euler = euler;
  s.omega = omega_body;
  return s;
}

// Ends: R, omega exactly the hull's (R to round-off: exp(log(R1 R0^T)) R0). Inside: the angular
// velocity is the rate of R, [w]x = dR/dt R^T, and alpha the rate of w, both by central differences
// (step 1e-5 s on a 0.1 s segment: truncation (h/T)^2 ~ 1e-8 relative, round-off ~ eps/h ~ 1e-11).
constexpr double kRotationRoundoff = 1e-13;
constexpr double kRateFdRelTol = 1e-6;

TEST(FairleadRotation, MatchesTheHullAtBothEndsAndItsRatesAreConsistent) {
  const Mat3 A_ref = GlobalToBody(Vec3(0.05, -0.03, 0.4));
  FairleadRotation rot(A_ref);
  const RigidBodyState s0 = Pose(Vec3(0.10, -0.05, 0.30), Vec3(0.02, -0.04, 0.01));
  const RigidBodyState s1 = Pose(Vec3(0.102, -0.054, 0.301), Vec3(0.025, -0.035, 0.012));
  const double t0 = 3.0, h = 0.1;
  rot.SetSegment(t0, s0, t0 + h, s1);
  Mat3 R;
  Vec3 w, a;
  for (int end = 0; end < 2; ++end) {
    const RigidBodyState& s = end ? s1 : s0;
    rot.Evaluate(t0 + end * h, &R, &w, &a);
    const Mat3 R_hull = BodyToGlobal(s.euler) * A_ref;
    const Vec3 w_hull = BodyToGlobal(s.euler) * s.omega;
    EXPECT_LT(RotationDistance(R, R_hull), kRotationRoundoff) << "end " << end;
    EXPECT_LT((w - w_hull).norm(), kRotationRoundoff * 1e2) << "end " << end;
  }
  const double dt = 1e-5;
  double worst_w = 0.0, worst_a = 0.0;
  for (double s : {0.13, 0.5, 0.91}) {
    const double t = t0 + s * h;
    Mat3 Rp, Rm;
    Vec3 wp, wm, ap, am;
    rot.Evaluate(t, &R, &w, &a);
    rot.Evaluate(t + dt, &Rp, &wp, &ap);
    rot.Evaluate(t - dt, &Rm, &wm, &am);
    const Vec3 w_fd = Unskew((Rp - Rm) / (2 * dt) * R.transpose());
    const Vec3 a_fd = (wp - wm) / (2 * dt);
    worst_w = std::max(worst_w, (w_fd - w).norm() / w.norm());
    worst_a = std::max(worst_a, (a_fd - a).norm() / a.norm());
  }
  std::printf("FairleadRotation: omega vs dR/dt R^T rel %.2e, alpha vs d omega/dt rel %.2e\n", worst_w, worst_a);
  EXPECT_LT(worst_w, kRateFdRelTol);
  EXPECT_LT(worst_a, kRateFdRelTol);
}

// A rotation about a fixed axis n by an angle cubic in time, psi(t) = c0 + c1 t + c2 t^2 + c3 t^3, is
// reproduced exactly by the Hermite curve in the rotation vector (phi = (psi - psi0) n): R, omega =
// psi' n and alpha = psi'' n at any instant of the segment. The hull states at both ends are the
// attitudes with that support rotation. Large rates: 0.3 rad over the segment, so J(phi) != I matters.
constexpr double kExactRelTol = 1e-11;

TEST(FairleadRotation, ReproducesAFixedAxisRotationWithACubicAngleExactly) {
  const Vec3 n = Vec3(0.3, -0.5, 0.8).normalized();
  const double c[4] = {0.2, 1.5, -2.0, 3.0};
  auto psi = [&](double t) { return c[0] + t * (c[1] + t * (c[2] + t * c[3])); };
  auto psid = [&](double t) { return c[1] + t * (2 * c[2] + 3 * c[3] * t); };
  auto psidd = [&](double t) { return 2 * c[2] + 6 * c[3] * t; };
  const Mat3 A_ref = GlobalToBody(Vec3(0.1, 0.2, -0.3));
  // The hull state whose support rotation is R(t) = exp(psi(t) n) (from the reference): A(theta)^T
  // A_ref = R  =>  A(theta) = A_ref R^T; omega_body = A (psi' n).
  auto state = [&](double t) {
    const Mat3 A = A_ref * RotationExp(psi(t) * n).transpose();
    return Pose(EulerFromGlobalToBody(A), A * (psid(t) * n));
  };
  FairleadRotation rot(A_ref);
  const double t0 = 0.0, t1 = 0.25;
  rot.SetSegment(t0, state(t0), t1, state(t1));
  double worst = 0.0;
  for (double s : {0.0, 0.2, 0.5, 0.77, 1.0}) {
    const double t = t0 + s * (t1 - t0);
    Mat3 R;
    Vec3 w, a;
    rot.Evaluate(t, &R, &w, &a);
    worst = std::max({worst, RotationDistance(R, RotationExp(psi(t) * n)),
                      (w - psid(t) * n).norm() / std::abs(psid(t)), (a - psidd(t) * n).norm() / std::abs(psidd(t))});
  }
  std::printf("FairleadRotation, fixed axis, cubic angle: worst relative error %.2e\n", worst);
  EXPECT_LT(worst, kExactRelTol);
}

// --- The clamped top follows a prescribed hull roll and pitch -------------------------------------------
// Prescribed hull motion (roll 4 deg / 9 s, pitch 3 deg / 11 s, yaw 2 deg / 13 s about a yawed mean),
// lines advanced as in WkC with 2 substeps: after every step the clamped top triad equals the hull's
// rotation from the start pose applied to its start triad, Q_top = A(theta)^T A(theta_0) Q_top,0, and
// its angular velocity the hull's. Inside the step the substep sees the interpolated rotation, whose
// end value is exact to round-off.
constexpr double kTriadRoundoff = 1e-12;

TEST(FrameCoupling, ClampedTopTriadFollowsAPrescribedHullRotation) {
  SerialRunner serial;
  Scenario sc = test::MooredHullScenario(CouplingKind::kWkc, 0.1, kChainElement_m, 0.0);
  sc.lines.clear();
  AddRiser(&sc, kRiserEI_Nm2, true);
  sc.hull.euler_deg = Vec3(0.0, 0.0, 20.0);
  auto& pm = sc.hull.prescribed_motion;
  pm.present = true;
  pm.mean_position_m = sc.hull.cg_m;
  pm.mean_euler_deg = sc.hull.euler_deg;
  pm.ramp = false;
  pm.sinusoids = {{3, 4.0, 9.0, 0.0}, {4, 3.0, 11.0, 30.0}, {5, 2.0, 13.0, 60.0}};
  sc.analysis.coupling.line_substeps = 2;
  FloatingSystem sys(sc, &serial);
  ASSERT_TRUE(sys.SolveStatics().converged);
  const Mat3 Q0 = sys.frame_line(0).triads().back();
  const Mat3 A0 = GlobalToBody(sys.hull_state().euler);
  sys.StartDynamics();
  double worst_R = 0.0, worst_w = 0.0, max_angle = 0.0;
  for (int k = 0; k < 100; ++k) {
    ASSERT_TRUE(sys.Step(0.1).ok) << "step " << k;
    const RigidBodyState s = sys.hull_state();
    const Mat3 R = BodyToGlobal(s.euler) * A0;
    const FrameLineSolver& f = sys.frame_line(0);
    worst_R = std::max(worst_R, RotationDistance(f.triads().back(), R * Q0));
    worst_w = std::max(worst_w, (f.angular_velocities().back() - BodyToGlobal(s.euler) * s.omega).norm());
    max_angle = std::max(max_angle, RotationLog(R).norm());
  }
  std::printf("clamped top vs prescribed hull rotation (up to %.3f rad): triad %.2e rad, omega %.2e rad/s\n",
              max_angle, worst_R, worst_w);
  EXPECT_GT(max_angle, 0.05);
  EXPECT_LT(worst_R, kTriadRoundoff);
  EXPECT_LT(worst_w, kTriadRoundoff);
}

// --- The clamp moment reaches the hull: statics vs the slope-deflection closed form ---------------------
// The hull is held in every DOF but pitch; its only pitch restoring is the hydrostatic C55 and a
// straight weightless frame "line" of length L, clamped at its far end and clamped to the hull at the CG
// (so the fairlead does not move when the hull pitches: the line acts on the hull through its moment
// only). The centre of buoyancy lies e ahead of the CG: a constant pitch moment M_B = -e rho g V. The
// beam end turned by phi without translation resists with M = s(u) EI phi / L, s the slope-deflection
// stiffness under the axial tension T (u = L sqrt(T/EI); s -> 4 as T -> 0):
//   s(u) = u (u cosh u - sinh u) / (2 - 2 cosh u + u sinh u),
// so phi = M_B / (C55 + s EI / L). With a pinned top and a rotational spring k_s (bend stiffener) the
// spring and the beam end act in series, k = k_s k_b / (k_s + k_b), k_b = s EI / L; a pinned top without
// a spring gives the hull nothing (k = 0). The Hermite element is exact for the linear beam; what
// remains is the small-rotation linearisation, O(phi^2) ~ 1e-7 relative, and the statics tolerance.
constexpr double kClampClosedFormRelTol = 1e-5;

Scenario ClampedBeamHull(CouplingKind kind, LineEndKind top_end = LineEndKind::kClamped, double k_spring = 0.0) {
  Scenario sc = test::MooredHullScenario(kind, 0.05, kChainElement_m, 0.0);
  sc.lines.clear();
  constexpr double L = 20.0;
  LineTypeSpec t;
  t.name = "beam";
  t.diameter_m = 0.5;
  t.mass_per_length_kg_m = 200.0;
  t.buoyancy_diameter_m = test::BuoyancyDiameterForWetWeight(200.0, 0.0);  // weightless in water
  t.EA_N = 1.0e10;
  t.Cdn = t.Cdt = t.Can = t.Cat = 0.0;
  t.compression = true;
  t.element = LineElementKind::kFrame;
  t.EI_Nm2 = 1.0e10;
  t.GJ_Nm2 = 1.0e10;
  sc.line_types = {t};
  LineSpec l;
  l.name = "beam";
  // 1e-7 shorter than the chord: a weightless line starts straight with T = EA 1e-7 = 1 kN.
  l.top = sc.hull.cg_m;
  l.anchor = l.top - Vec3(L, 0.0, 0.0);
  SegmentSpec s;
  s.type = "beam";
  s.length_m = L * (1.0 - 1e-7);
  s.element_count = 4;
  l.segments = {s};
  l.anchor_end = LineEndKind::kClamped;
  l.top_end = top_end;
  l.top_rotational_stiffness_Nm_rad = k_spring;
  sc.lines.push_back(l);
  sc.hull.statics_fixed_dofs = {0, 1, 2, 3, 5};
  sc.hull.hydrostatics.buoyancy_centre_m = Vec3(0.01, 0.0, -15.0);
  sc.hull.hydrostatics.reference_point_m = sc.hull.cg_m;
  sc.analysis.statics.tolerance = 1e-12;
  return sc;
}

TEST(FrameCoupling, ClampMomentOnTheHullMatchesTheSlopeDeflectionClosedForm) {
  SerialRunner serial;
  constexpr double kSpring_Nm_rad = 1.0e9;
  struct Case {
    LineEndKind end;
    double k_spring;
    const char* name;
  };
  for (const Case& c : {Case{LineEndKind::kClamped, 0.0, "clamped"}, Case{LineEndKind::kPinned, kSpring_Nm_rad, "pinned + spring"},
                        Case{LineEndKind::kPinned, 0.0, "pinned"}}) {
    const Scenario sc = ClampedBeamHull(CouplingKind::kWkc, c.end, c.k_spring);
    FloatingSystem sys(sc, &serial);
    const CoupledStaticsReport st = sys.SolveStatics();
    ASSERT_TRUE(st.converged) << st.message;
    const double EI = sc.line_types[0].EI_Nm2, L = 20.0;
    const double T = sys.frame_line(0).tensions()[0];
    const double u = L * std::sqrt(T / EI);
    const double s = u * (u * std::cosh(u) - std::sinh(u)) / (2.0 - 2.0 * std::cosh(u) + u * std::sinh(u));
    const double kb = s * EI / L;
    const double k = c.end == LineEndKind::kClamped ? kb : c.k_spring * kb / (c.k_spring + kb);
    const double B = sc.hull.hydrostatics.displaced_volume_m3 * sc.environment.water_density_kg_m3 *
                     sc.environment.gravity_m_s2;
    const double M_B = -0.01 * B;
    const double C55 = sc.hull.hydrostatics.stiffness(4, 4);
    const double phi = M_B / (C55 + k);
    const double pitch = st.hull.euler.y();
    const Vec3 M_line = sys.line_top_moment(0);
    std::printf("beam, %s top: T = %.4g N (u = %.3g, s = %.8f), pitch %.10e rad vs closed form %.10e (rel %.2e); "
                "moment on the hull %.6e N m vs -k phi = %.6e\n",
                c.name, T, u, s, pitch, phi, (pitch - phi) / phi, M_line.y(), -k * phi);
    EXPECT_NEAR(pitch / phi, 1.0, kClampClosedFormRelTol) << c.name;
    if (k > 0.0) {
      EXPECT_NEAR(M_line.y() / (-k * phi), 1.0, kClampClosedFormRelTol) << c.name;
      // The line carries a sizeable part of the restoring (it is not negligible).
      EXPECT_GT(k, 0.1 * C55) << c.name;
    } else {
      EXPECT_EQ(M_line.norm(), 0.0) << c.name;
    }
  }
}

// The statics with the clamp moment is a rest state of both couplings' equations: released from it
// the hull does not move (any inconsistency between how statics and dynamics load the hull with the
// clamp would start a pitch oscillation of the size of the statics offset, ~1e-4 rad).
constexpr double kRestDrift_rad = 1e-9;

TEST(FrameCoupling, TheStaticEquilibriumWithTheClampMomentIsARestStateOfWkcAndStc) {
  SerialRunner serial;
  for (int variant = 0; variant < 4; ++variant) {
    // WkC, StC-condensed and StC-global with the clamped top; WkC with a pinned top and a spring.
    const CouplingKind kind = variant == 1   ? CouplingKind::kStcCondensed
                              : variant == 2 ? CouplingKind::kStcGlobal
                                             : CouplingKind::kWkc;
    Scenario sc = variant == 3 ? ClampedBeamHull(kind, LineEndKind::kPinned, 1.0e9) : ClampedBeamHull(kind);
    sc.hull.statics_fixed_dofs.clear();  // the beam's shear and tension would move held DOFs
    FloatingSystem sys(sc, &serial);
    const CoupledStaticsReport st = sys.SolveStatics();
    ASSERT_TRUE(st.converged) << st.message;
    sys.StartDynamics();
    double drift = 0.0;
    for (int k = 0; k < 40; ++k) {
      ASSERT_TRUE(sys.Step(0.05).ok);
      drift = std::max(drift, std::abs(sys.hull_state().euler.y() - st.hull.euler.y()));
    }
    std::printf("%s%s: pitch drift from the statics over 2 s %.2e rad (static pitch %.3e)\n", CouplingName(kind),
                variant == 3 ? " (pinned top + spring)" : "", drift, st.hull.euler.y());
    EXPECT_LT(drift, kRestDrift_rad) << CouplingName(kind);
  }
}

// Strong coupling ties frame lines to the hull by the clamp only: a pinned frame top, or connection
// elements, are input errors naming the key (reported when the system is built, before any statics).
TEST(FrameCoupling, StrongCouplingRejectsPinnedFrameTopsAndConnectionElements) {
  SerialRunner serial;
  for (int variant = 0; variant < 2; ++variant) {
    Scenario sc = ClampedBeamHull(CouplingKind::kStcCondensed, variant == 0 ? LineEndKind::kPinned : LineEndKind::kClamped);
    if (variant == 1) sc.analysis.coupling.connection = ConnectionKind::kStiffElement;
    try {
      FloatingSystem sys(sc, &serial);
      ADD_FAILURE() << "variant " << variant << ": no InputError";
    } catch (const InputError& e) {
      ASSERT_EQ(e.problems().size(), 1u);
      EXPECT_EQ(e.problems()[0].path, variant == 0 ? "lines[0].top_end" : "analysis.coupling.connection");
    }
  }
  // Weak coupling runs the pinned top (the statics above, ClampMomentOnTheHull...).
}

// --- WkC vs StC with a frame riser on a hull in waves -----------------------------------------------------
// Reference: StC-condensed with dt 0.05 s. WkC: hull steps 0.2, 0.1 and 0.05 s, the lines always at
// 0.05 s (4, 2 and 1 substeps), so only the lag changes. Issue 5's criterion: RMS difference within 1 %
// of the response range at the finest hull step, here for surge, pitch and the riser's top force and
// clamp moment. The difference e(h) = C h + e0 has a part e0 that does not depend on the hull step (the
// two formulations at the common 0.05 s line step), so the lag's order is measured on successive
// differences, log2((e(4h) - e(2h)) / (e(2h) - e(h))): first order, as for trusses
// (tests/coupling_test.cc), in pitch and in the clamp moment (measured 1.00 and 1.04; the top force
// 1.23). Surge's lag is smaller than its e0 (8.3e-4 m, which halves with the line step, 3.7e-4 m at
// 0.025 s, and is the same with a truss riser), so its successive differences are not asymptotic.
constexpr double kWkcVsStcFraction = 0.01;
constexpr double kLagOrderLow = 0.8, kLagOrderHigh = 1.25;

TEST(FrameCoupling, WeakAndStrongCouplingAgreeWithAFrameRiserInWaves) {
  SerialRunner serial;
  constexpr double kLineDt_s = 0.05, kDuration_s = 40.0;
  const Series ref = Simulate(SemisubWithRiser(CouplingKind::kStcCondensed, kLineDt_s), kDuration_s, &serial);
  EXPECT_EQ(ref.cuts, 0);
  std::vector<double> e_surge, e_pitch, e_force, e_moment;
  for (int k : {4, 2, 1}) {
    Scenario sc = SemisubWithRiser(CouplingKind::kWkc, kLineDt_s * k);
    sc.analysis.coupling.line_substeps = k;
    const Series w = Simulate(sc, kDuration_s, &serial);
    EXPECT_EQ(w.cuts, 0);
    ASSERT_EQ(w.surge.size(), EveryKth(ref.surge, k).size());
    e_surge.push_back(RmsDifference(w.surge, EveryKth(ref.surge, k)));
    e_pitch.push_back(RmsDifference(w.pitch, EveryKth(ref.pitch, k)));
    e_force.push_back(RmsDifference(w.riser_force, EveryKth(ref.riser_force, k)));
    e_moment.push_back(RmsDifference(w.riser_moment, EveryKth(ref.riser_moment, k)));
  }
  const double r_surge = Range(ref.surge), r_pitch = Range(ref.pitch), r_force = Range(ref.riser_force),
               r_moment = Range(ref.riser_moment);
  auto order = [](const std::vector<double>& e) { return std::log2((e[0] - e[1]) / (e[1] - e[2])); };
  std::printf("frame riser, WkC (hull dt 0.2 / 0.1 / 0.05 s) vs StC, RMS differences: surge %.3e %.3e %.3e m "
              "(range %.3f m, order %.2f), pitch %.3e %.3e %.3e rad (range %.3e, order %.2f), riser top force "
              "%.3e %.3e %.3e N (range %.4g N, order %.2f), clamp moment %.3e %.3e %.3e N m (range %.4g N m, "
              "order %.2f)\n",
              e_surge[0], e_surge[1], e_surge[2], r_surge, order(e_surge), e_pitch[0], e_pitch[1], e_pitch[2],
              r_pitch, order(e_pitch), e_force[0], e_force[1], e_force[2], r_force, order(e_force), e_moment[0],
              e_moment[1], e_moment[2], r_moment, order(e_moment));
  EXPECT_GT(r_surge, 0.5) << "the wave must move the hull";
  EXPECT_GT(r_moment, 1e3) << "the clamp must bend";
  EXPECT_LE(e_surge[2], kWkcVsStcFraction * r_surge);
  EXPECT_LE(e_pitch[2], kWkcVsStcFraction * r_pitch);
  EXPECT_LE(e_force[2], kWkcVsStcFraction * r_force);
  EXPECT_LE(e_moment[2], kWkcVsStcFraction * r_moment);
  for (const auto* e : {&e_pitch, &e_moment}) {
    EXPECT_GT(order(*e), kLagOrderLow);
    EXPECT_LT(order(*e), kLagOrderHigh);
  }
}

// StC-condensed and StC-global solve one Newton matrix: at a perturbed trial state both systems give the
// same residual bits and the same increments to the round-off of two direct factorisations of one SPD
// matrix (its condition number ~1e6 times eps; 1e-9 leaves margin); their time series agree well below
// the Newton tolerance (1e-6 m).
constexpr double kSameIncrementRel = 1e-9;
constexpr double kSameSeries_m = 1e-7;

TEST(FrameCoupling, CondensedAndGlobalStrongCouplingAgreeToSolverRoundoff) {
  SerialRunner serial;
  Scenario sc = SemisubWithRiser(CouplingKind::kStcCondensed, 0.05);
  FloatingSystem cond(sc, &serial);
  ASSERT_TRUE(cond.SolveStatics().converged);
  sc.analysis.coupling.kind = CouplingKind::kStcGlobal;
  FloatingSystem glob(sc, &serial);
  ASSERT_TRUE(glob.SolveStatics().converged);
  cond.StartDynamics();
  glob.StartDynamics();
  auto* a = const_cast<StrongCoupling*>(cond.strong());
  auto* b = const_cast<StrongCoupling*>(glob.strong());
  const RigidBodyState s0 = cond.hull_state();
  Eigen::VectorXd d = a->InitialDisplacements(s0), v = a->InitialVelocities(s0);
  const int n = a->num_dofs();
  ASSERT_EQ(n, b->num_dofs());
  Eigen::VectorXd abar = Eigen::VectorXd::Zero(n), in(n), f(n);
  for (int k = 0; k < n; ++k) d(k) += 0.002 * std::sin(0.7 * k);  // off equilibrium, every line and the hull
  TangentWeights w;
  w.mass = 1.0 / (0.3025 * 0.05 * 0.05);
  w.inertia_x = 1.0;
  w.force_x = 0.9;
  w.force_v = 0.9 * 0.6 / (0.3025 * 0.05);
  a->PrepareStep(0.05, d.data(), v.data());
  b->PrepareStep(0.05, d.data(), v.data());
  ASSERT_TRUE(a->Evaluate(d.data(), v.data(), abar.data(), in.data(), f.data(), &w));
  Eigen::VectorXd ra = -(in + f);
  ASSERT_TRUE(b->Evaluate(d.data(), v.data(), abar.data(), in.data(), f.data(), &w));
  Eigen::VectorXd rb = -(in + f);
  ASSERT_EQ((ra - rb).cwiseAbs().maxCoeff(), 0.0) << "same residual from both systems";
  a->Solve(ra.data());
  b->Solve(rb.data());
  const double diff = (ra - rb).cwiseAbs().maxCoeff(), size = ra.cwiseAbs().maxCoeff();
  std::printf("frame riser, StC global vs condensed increment: max diff %.3e, max increment %.3e\n", diff, size);
  EXPECT_LE(diff, kSameIncrementRel * size);
  EXPECT_GT(size, 1e-6);

  const Series c = Simulate(SemisubWithRiser(CouplingKind::kStcCondensed, 0.05), 20.0, &serial);
  const Series g = Simulate(SemisubWithRiser(CouplingKind::kStcGlobal, 0.05), 20.0, &serial);
  ASSERT_EQ(c.surge.size(), g.surge.size());
  double worst = 0.0;
  for (std::size_t k = 0; k < c.surge.size(); ++k)
    worst = std::max({worst, std::abs(c.surge[k] - g.surge[k]), std::abs(c.heave[k] - g.heave[k])});
  std::printf("frame riser, StC global vs condensed time series (20 s): max surge/heave difference %.2e m\n", worst);
  EXPECT_LT(worst, kSameSeries_m);
}

// --- EI -> 0: the frame riser becomes the truss riser in both couplings ----------------------------------
// The moored hull's surge decay from 2 m with the riser (20 s, dt 0.1 s) as frame elements with a vanishing
// bending stiffness and as trusses. Bending moments ~ EI kappa act on the hull and the nodes, so the
// difference in hull motion and riser top force falls in proportion to EI (measured below); asserted: at
// EI = 0.01 N m^2 (bending length 0.6 mm against 6.75 m elements) within 1e-6 m / 1e-6 of the force, and
// a reduction of at least 30 over the 100-fold decrease of EI (linear would be 100).
constexpr double kVanishingEIPosition_m = 1e-6;
constexpr double kVanishingEIForceRel = 1e-6;
constexpr double kMinReduction = 30.0;

TEST(FrameCoupling, RiserWithVanishingBendingStiffnessMatchesTheTrussRiserInBothCouplings) {
  SerialRunner serial;
  for (CouplingKind kind : {CouplingKind::kWkc, CouplingKind::kStcCondensed}) {
    auto scenario = [&](double EI, bool frame) {
      Scenario sc = test::MooredHullScenario(kind, 0.1, kChainElement_m, 2.0);
      AddRiser(&sc, EI, frame);
      return sc;
    };
    const Series truss = Simulate(scenario(0.0, false), 20.0, &serial);
    double dx[2], df[2];
    const double eis[2] = {1.0, 0.01};
    for (int j = 0; j < 2; ++j) {
      const Series fr = Simulate(scenario(eis[j], true), 20.0, &serial);
      ASSERT_EQ(fr.surge.size(), truss.surge.size());
      dx[j] = df[j] = 0.0;
      for (std::size_t k = 0; k < fr.surge.size(); ++k) {
        dx[j] = std::max({dx[j], std::abs(fr.surge[k] - truss.surge[k]), std::abs(fr.heave[k] - truss.heave[k])});
        df[j] = std::max(df[j], std::abs(fr.riser_force[k] - truss.riser_force[k]) / truss.riser_force[k]);
      }
    }
    std::printf("%s, riser EI = 1 / 0.01 N m^2 vs truss: hull motion %.2e / %.2e m, riser top force rel %.2e / %.2e\n",
                CouplingName(kind), dx[0], dx[1], df[0], df[1]);
    EXPECT_LT(dx[1], kVanishingEIPosition_m) << CouplingName(kind);
    EXPECT_LT(df[1], kVanishingEIForceRel) << CouplingName(kind);
    EXPECT_GT(df[0] / df[1], kMinReduction) << CouplingName(kind);
  }
}

// --- The 6-DOF coupled Newton matrix against central differences --------------------------------------
// StC-condensed with the exact (nonsymmetric) tangent and the hull Jacobian at every iteration, the hull
// turned (roll 2 deg, pitch 3 deg, yaw 10 deg, so G != I) and the trial state moved off the step's base
// in every DOF (hull angles by ~0.01 rad, line rotation increments psi != 0). Reference: A_fd, central
// differences of the coupled residual r(d) = I(d) + w_x G(d) with the Newmark relations of the trial
// (dabar/dd = w_m, dv/dd = w_v / w_x). The condensed solver applies J^-1, so the check is
// |J^-1 A_fd - I| (each column a solve): J^-1 (A_fd - J) is the FD error (~1e-10 relative, steps 1e-6)
// times the block-diagonally dominated inverse (measured 2.8e-9; 1.2e-3 when the rotary inertia's
// mass term is multiplied by J(psi) like the spin columns, the error this test found). The hull block's own central differences (fd_step 1e-4 m,
// 1e-6 rad) are a second FD at the same accuracy. Zero velocities and hull accelerations: the terms
// the tangent leaves out (dT/dq qdot, the added mass' position dependence) vanish there. No drag: at
// zero velocity |u| u is not twice differentiable and its central difference is off by c^2 h per unit
// drag coefficient (c = w_v/w_x = 40 1/s here: measured 3e-4 relative in a chain's coupling to yaw).
// The riser alone holds the hull: a chain's smoothed seabed contact (a 3 mm C1 band) puts an O(h^2)
// truncation error of 2e-6 into the central differences (it scales as h^2: 2e-4 at h = 1e-5).
constexpr double kCoupledTangentTol = 1e-7;

TEST(FrameCoupling, CoupledNewtonMatrixMatchesCentralDifferences) {
  SerialRunner serial;
  Scenario sc = test::MooredHullScenario(CouplingKind::kStcCondensed, 0.05, kChainElement_m, 0.0);
  sc.lines.clear();  // the riser alone (see above)
  AddRiser(&sc, kRiserEI_Nm2, true);
  for (auto& t : sc.line_types) t.Cdn = t.Cdt = 0.0;
  sc.hull.euler_deg = Vec3(2.0, 3.0, 10.0);
  sc.analysis.coupling.symmetric_tangent = false;
  sc.analysis.coupling.hull_jacobian_per_step = false;
  sc.analysis.start = StartMode::kCatenary;
  FloatingSystem sys(sc, &serial);
  sys.StartDynamics();
  auto* stc = const_cast<StrongCoupling*>(sys.strong());
  const RigidBodyState s0 = sys.hull_state();
  const int n = stc->num_dofs();
  Eigen::VectorXd d0 = stc->InitialDisplacements(s0), v0 = Eigen::VectorXd::Zero(n), a0 = Eigen::VectorXd::Zero(n);
  stc->PrepareStep(0.05, d0.data(), v0.data());
  Eigen::VectorXd d = d0;
  for (int k = 0; k < n; ++k) d(k) += (k >= stc->hull_offset() + 3 ? 0.01 : 0.02) * std::sin(1.3 * k + 0.4);
  TangentWeights w;
  w.mass = 1.0 / (0.3025 * 0.05 * 0.05);
  w.inertia_x = 1.0;
  w.force_x = 0.9;
  w.force_v = 0.9 * 0.6 / (0.3025 * 0.05);
  Eigen::VectorXd in(n), f(n);
  auto residual = [&](const Eigen::VectorXd& dd) {
    const Eigen::VectorXd delta = dd - d;
    const Eigen::VectorXd vv = v0 + (w.force_v / w.force_x) * delta, aa = a0 + w.mass * delta;
    Eigen::VectorXd i2(n), g2(n);
    EXPECT_TRUE(stc->Evaluate(dd.data(), vv.data(), aa.data(), i2.data(), g2.data(), nullptr));
    return Eigen::VectorXd(i2 + w.force_x * g2);
  };
  const Eigen::MatrixXd A_fd = test::CentralJacobian(residual, d, 1e-6);
  ASSERT_TRUE(stc->Evaluate(d.data(), v0.data(), a0.data(), in.data(), f.data(), &w));
  Eigen::MatrixXd X = A_fd;
  for (int j = 0; j < n; ++j) stc->Solve(X.col(j).data());
  const double err = (X - Eigen::MatrixXd::Identity(n, n)).cwiseAbs().maxCoeff();
  std::printf("coupled Newton matrix (%d DOFs, frame riser + hull): |J^-1 A_fd - I|_max = %.2e\n", n, err);
  EXPECT_LT(err, kCoupledTangentTol);
}

// --- No allocation in the coupled time loop with a frame line -------------------------------------------
TEST(FrameCoupling, CoupledStepsWithAFrameLineDoNotAllocate) {
  SerialRunner serial;
  for (CouplingKind kind : {CouplingKind::kWkc, CouplingKind::kStcCondensed}) {
    Scenario sc = test::MooredHullScenario(kind, 0.1, kChainElement_m, 2.0);
    AddRiser(&sc, kRiserEI_Nm2, true);
    FloatingSystem sys(sc, &serial);
    ASSERT_TRUE(sys.SolveStatics().converged);
    sys.StartDynamics();
    ASSERT_TRUE(sys.Step(0.1).ok);  // first step: lazily sized work arrays
    LineProfile profile;
    sys.SampleProfile(sys.num_lines() - 1, &profile);
    g_allocations = 0;
    g_counting = true;
    for (int k = 0; k < 10; ++k) {
      sys.Step(0.1);
      sys.UpdateEnvelopes();
      sys.SampleProfile(sys.num_lines() - 1, &profile);
    }
    g_counting = false;
    EXPECT_EQ(g_allocations.load(), 0) << CouplingName(kind);
  }
}

}  // namespace
}  // namespace fps::engine
