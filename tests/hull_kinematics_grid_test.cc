// The hull's Morison strips on the wave kinematics time grid (issue 7, MorisonHull::EnableTimeGrid,
// key environment.waves.kinematics_interval_s): the water-plane elevation of every item and the wave
// u, a of the fully submerged strips and closed caps (caps since session 25) summed at T_k = k Δ only
// and cubic-Hermite interpolated between.
//  - Δ = 0 (the default) builds no grid, and the callers that must not use the grid (statics,
//    hydrostatics, the hydrostatic stiffness, the still-water matrices) give the per-call bits;
//  - a hull at a fixed pose in a regular wave: per strip |δu|, |δa| and the buoyancy change from δη
//    against the Hermite bound A (ωΔ)⁴/384, and the measured convergence order (≈ 4, Δ halved three
//    times; vertical and Wheeler stretching);
//  - the same hull in a prescribed smooth motion, evaluated as the RK4 stages do: against the bound
//    with the motion terms (kinematics_time_grid.h, morison_hull.h);
//  - the same bits for no runner, the serial runner and the oneTBB graph at 1 and 2 threads, for two
//    chunk counts; no allocation per evaluation;
//  - coupled: the moored semisub of the coupling tests in an irregular sea, WkC, the hull's grid at
//    Δ = 0.1 s against the per-step run: hull motion RMS difference / std.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <vector>

#include "engine/core/ramp.h"
#include "engine/core/rotations.h"
#include "engine/coupling/floating_system.h"
#include "engine/coupling/hull_builder.h"
#include "engine/environment/ocean.h"
#include "engine/environment/sea_state.h"
#include "engine/hull/morison_hull.h"
#include "engine/hull/prescribed_motion.h"
#include "tasks/graph/graph_runner.h"
#include "tests/support/allocation_counter.h"
#include "tests/support/moored_hull_case.h"
#include "tests/support/compare.h"

namespace fps::engine {
namespace {

using test::DifferingDoubles;
using test::RelRms;
using test::SameBits;
using test::Std;


// ---- the test hull and sea --------------------------------------------------------------------
// One regular wave H 4 m, T 8 s along +x in 100 m (kh = 6.3: deep water, λ = 100 m). Members in
// body axes (CG at the origin): a submerged pontoon (axis 12 m down), a column through the surface,
// a submerged tilted brace; strips of 1–2.7 m (short against λ).
constexpr double kDepth_m = 100.0, kH_m = 4.0, kT_s = 8.0;
constexpr double kRho = 1025.0, kG = 9.81;
constexpr double kColumnD_m = 8.0;

EnvironmentSpec RegularSea(Stretching stretching) {
  EnvironmentSpec env;
  env.depth_m = kDepth_m;
  env.stretching = stretching;
  env.kinematics_tolerance = 0.0;  // every component everywhere: the bound is for the plain sums
  env.waves.push_back({kH_m, kT_s, 0.0, 30.0});
  return env;
}

std::vector<HullMemberSpec> TestMembers() {
  std::vector<HullMemberSpec> m(3);
  m[0].name = "pontoon";
  m[0].end_a_body_m = Vec3(-20, 0, -12);
  m[0].end_b_body_m = Vec3(20, 0, -12);
  m[0].diameter_m = 6.0;
  m[0].Cd_axial = 1.0;
  m[0].Ca_axial = 0.6;
  m[0].strips = 20;
  m[1].name = "column";
  m[1].end_a_body_m = Vec3(0, 15, -12);
  m[1].end_b_body_m = Vec3(0, 15, 8);
  m[1].diameter_m = kColumnD_m;
  m[1].Cd_axial = 1.0;
  m[1].Ca_axial = 0.6;
  m[1].cap_b = false;
  m[1].strips = 20;
  m[2].name = "brace";
  m[2].end_a_body_m = Vec3(-10, -10, -15);
  m[2].end_b_body_m = Vec3(10, -5, -6);
  m[2].diameter_m = 2.0;
  m[2].strips = 8;
  return m;
}

struct SeaAndHulls {
  std::unique_ptr<Ocean> ocean;
  std::unique_ptr<MorisonHull> exact, grid;
};
SeaAndHulls Make(Stretching stretching, MorisonParts parts, double interval_s, double ramp_s = 0.0) {
  SeaAndHulls s;
  s.ocean = std::make_unique<Ocean>(RegularSea(stretching));
  s.exact = std::make_unique<MorisonHull>(TestMembers(), kRho, kG, s.ocean.get(), parts);
  s.grid = std::make_unique<MorisonHull>(TestMembers(), kRho, kG, s.ocean.get(), parts);
  if (interval_s > 0.0) s.grid->EnableTimeGrid(interval_s, ramp_s);
  return s;
}

LoadContext ContextAt(double t, double ramp_s = 0.0) {
  LoadContext c;
  c.t_s = t;
  const double r = Ramp(t, ramp_s).r;
  c.scale = {r, r};
  return c;
}

// The wave's own numbers: a, ω, k, and the depth factor C = cosh k(z+h)/sinh kh (S = sinh k(z+h)/sinh kh < C).
struct Wave {
  double a, omega, k;
  double C(double z) const { return std::cosh(k * (z + kDepth_m)) / std::sinh(k * kDepth_m); }
};
Wave TheWave(const Ocean& o) {
  const AiryComponent& c = o.waves().components()[0];
  return {0.5 * kH_m, c.omega_rad_s, c.k_rad_m};
}

// Round-off allowance on a compared quantity of scale A: the Hermite sum and the per-call sum each
// round at ~1e-16 of their terms; 1e-12 A is 1e4 times that and far below every bound tested.
constexpr double kRoundOff = 1e-12;

// ---- 1. Δ = 0, and the callers that never use the grid ----------------------------------------

TEST(HullKinematicsGrid, IntervalZeroBuildsNoGridAndNonMarchingCallersKeepTheirBits) {
  // The scenario key at its default builds the members without a grid; set, with one.
  for (const double interval : {0.0, 0.1}) {
    Scenario sc = test::MooredSemisubScenario(CouplingKind::kWkc, 0.01, 25.0, 2.0, 10.0, 5.0);
    sc.environment.kinematics_interval_s = interval;
    const Ocean ocean(sc.environment);
    const HullBuild b = BuildHull(sc, ocean);
    ASSERT_NE(b.members, nullptr);
    EXPECT_EQ(b.members->grid_interval_s(), interval);
  }
  // With the grid enabled, the statics context, the hydrostatics, the stiffness and the still-water
  // matrices are the per-call path's bits; without EnableTimeGrid every evaluation is.
  for (const MorisonParts parts : {MorisonParts::kAll, MorisonParts::kBuoyancyAndDrag}) {
    SeaAndHulls s = Make(Stretching::kWheeler, parts, 0.2);
    SeaAndHulls none = Make(Stretching::kWheeler, parts, 0.0);
    RigidBodyState pose;
    pose.position = Vec3(1.0, -0.5, 0.7);
    pose.euler = Vec3(0.03, -0.02, 0.1);
    pose.velocity = Vec3(0.5, 0.2, -0.3);
    pose.omega = Vec3(0.01, 0.02, -0.01);
    for (int j = 0; j < 30; ++j) {
      const LoadContext ctx = ContextAt(3.0 + 0.03 * j);
      HullLoads march_grid, march_exact, march_none;
      s.grid->Add(pose, ctx, march_grid);  // a marching evaluation first: the grid is live
      s.exact->Add(pose, ctx, march_exact);
      none.grid->Add(pose, ctx, march_none);
      EXPECT_EQ(DifferingDoubles(march_exact, march_none), 0);  // no EnableTimeGrid: per call
      LoadContext st = ctx;
      st.statics = true;
      HullLoads a, b;
      s.grid->Add(pose, st, a);
      s.exact->Add(pose, st, b);
      EXPECT_EQ(DifferingDoubles(a, b), 0) << "statics, j " << j;
      const HullHydrostatics ha = s.grid->Hydrostatics(pose, ctx), hb = s.exact->Hydrostatics(pose, ctx);
      EXPECT_TRUE(SameBits(ha.volume_m3, hb.volume_m3) && DifferingDoubles(ha.force_N, hb.force_N) == 0 &&
                  DifferingDoubles(ha.moment_Nm, hb.moment_Nm) == 0 &&
                  SameBits(ha.waterplane_area_m2, hb.waterplane_area_m2));
      if (j % 10 == 0) {
        EXPECT_EQ(DifferingDoubles(s.grid->HydrostaticStiffness(pose, ctx), s.exact->HydrostaticStiffness(pose, ctx)), 0);
        EXPECT_EQ(DifferingDoubles(s.grid->StillWaterHydrostaticStiffness(pose),
                                   s.exact->StillWaterHydrostaticStiffness(pose)), 0);
        EXPECT_EQ(DifferingDoubles(s.grid->StillWaterAddedMass(pose), s.exact->StillWaterAddedMass(pose)), 0);
      }
      // And the grid did change the marching loads (it is in use).
      if (j == 29) {
        EXPECT_GT(DifferingDoubles(march_grid, march_exact), 0);
        EXPECT_GT(s.grid->grid_items(), 0);
      }
    }
  }
}

// ---- 2. fixed pose: the Hermite bound and the order -------------------------------------------

struct FixedPoseErrors {
  double u = 0, a = 0;        // max over time and on-grid strips of |δu| / bound, |δa| / bound
  double u_abs = 0, a_abs = 0;  // the same, absolute (for the order)
  double fz = 0, fz_abs = 0;  // buoyancy |δF_z| / bound, absolute
  int on_grid_min = 1 << 30;  // fewest strips on the grid in any evaluation
  int caps_on_grid_min = 1 << 30;  // fewest closed caps on the grid in any evaluation
};

// The hull at rest at its pose over two wave periods (past any ramp), evaluated every dt_eval (not
// a multiple of Δ/2, so the times sweep the interval), grid vs per call. The bound per strip centre
// at depth z: |δu| <= a ω C (ωΔ)⁴/384. (u_x, u_z) = a ω (C cos θ, S sin θ) is the sum of two vectors
// of constant lengths a ω (C ± S)/2 rotating at ω, and the Hermite error of each is at most its
// length times (ωΔ)⁴/384 (the remainder's integral form: |f''''| Δ⁴ s²(1 − s)²/24), so the sum's
// is at most a ω C (ωΔ)⁴/384 (S < C). |δa| likewise times ω. The buoyancy of a vertical column is
// ρ g A (wet length), linear in η, so |δF_z| <= ρ g (π D²/4) a (ωΔ)⁴/384.
FixedPoseErrors FixedPose(Stretching stretching, double interval_s) {
  FixedPoseErrors e;
  SeaAndHulls kin = Make(stretching, MorisonParts::kHydrodynamic, interval_s);
  SeaAndHulls buoy = Make(stretching, MorisonParts::kBuoyancy, interval_s);
  const Wave w = TheWave(*kin.ocean);
  const double herm = std::pow(w.omega * interval_s, 4) / 384.0;
  RigidBodyState pose;
  pose.position = Vec3(3.0, 2.0, -1.0);
  const double column_area = kPi * kColumnD_m * kColumnD_m / 4.0;
  constexpr double kDtEval_s = 0.0173;
  for (double t = 40.0; t < 40.0 + 2.0 * kT_s; t += kDtEval_s) {
    const LoadContext ctx = ContextAt(t);
    HullLoads lg, le;
    kin.grid->Add(pose, ctx, lg);
    kin.exact->Add(pose, ctx, le);
    const int n_strips = kin.grid->strip_count();
    int on = 0;
    // Strip centres, member by member (body axes plus the pose: upright, so z = pose z + centre z).
    int k = 0;
    for (const HullMemberSpec& m : kin.grid->members()) {
      for (int i = 0; i < m.strips; ++i, ++k) {
        if (!kin.grid->item_on_grid(k)) continue;
        ++on;
        const Vec3 c = pose.position + m.end_a_body_m + ((i + 0.5) / m.strips) * (m.end_b_body_m - m.end_a_body_m);
        const double amp_u = w.a * w.omega * w.C(c.z());
        const double amp_a = amp_u * w.omega;
        const double du = (kin.grid->item_fluid_velocity()[k] - kin.exact->item_fluid_velocity()[k]).norm();
        const double da = (kin.grid->item_fluid_acceleration()[k] - kin.exact->item_fluid_acceleration()[k]).norm();
        e.u = std::max(e.u, du / (amp_u * (herm + kRoundOff)));
        e.a = std::max(e.a, da / (amp_a * (herm + kRoundOff)));
        e.u_abs = std::max(e.u_abs, du);
        e.a_abs = std::max(e.a_abs, da);
      }
    }
    EXPECT_LE(k, n_strips);
    e.on_grid_min = std::min(e.on_grid_min, on);
    // The closed caps under the water plane, on the grid at their disc centres (item n_strips + 2 j
    // + end): the same bound at the centre's depth.
    int caps_on = 0;
    for (int j = 0; j < static_cast<int>(kin.grid->members().size()); ++j) {
      const HullMemberSpec& m = kin.grid->members()[j];
      for (int end = 0; end < 2; ++end) {
        const int item = n_strips + 2 * j + end;
        if (!kin.grid->item_on_grid(item)) continue;
        ++caps_on;
        const Vec3 c = pose.position + (end == 0 ? m.end_a_body_m : m.end_b_body_m);
        const double amp_u = w.a * w.omega * w.C(c.z());
        const double du = (kin.grid->item_fluid_velocity()[item] - kin.exact->item_fluid_velocity()[item]).norm();
        const double da =
            (kin.grid->item_fluid_acceleration()[item] - kin.exact->item_fluid_acceleration()[item]).norm();
        e.u = std::max(e.u, du / (amp_u * (herm + kRoundOff)));
        e.a = std::max(e.a, da / (amp_u * w.omega * (herm + kRoundOff)));
      }
    }
    e.caps_on_grid_min = std::min(e.caps_on_grid_min, caps_on);
    HullLoads bg, be;
    buoy.grid->Add(pose, ctx, bg);
    buoy.exact->Add(pose, ctx, be);
    const double fz_scale = kRho * kG * column_area * w.a;
    const double dfz = std::abs(bg.force.z() - be.force.z());
    e.fz = std::max(e.fz, dfz / (fz_scale * herm + kRoundOff * std::abs(be.force.z())));
    e.fz_abs = std::max(e.fz_abs, dfz);
  }
  return e;
}

TEST(HullKinematicsGrid, FixedPoseWithinTheHermiteBound) {
  for (const Stretching st : {Stretching::kVertical}) {  // below z = 0: u, a exactly the Airy sinusoids
    for (const double iv : {0.8, 0.4, 0.2}) {
      const FixedPoseErrors e = FixedPose(st, iv);
      std::printf("fixed pose, stretching %d, Δ %.2f s: max error / bound: u %.4f a %.4f buoyancy F_z %.4f "
                  "(%d strips or more on the grid)\n",
                  static_cast<int>(st), iv, e.u, e.a, e.fz, e.on_grid_min);
      EXPECT_LE(e.u, 1.0);
      EXPECT_LE(e.a, 1.0);
      EXPECT_LE(e.fz, 1.0);
      // The pontoon's 20, the brace's 8 and the column's strips below the troughs (z < -3 m: 10).
      EXPECT_GE(e.on_grid_min, 20 + 8 + 10);
      // Every closed cap is under water here: the pontoon's two, the brace's two, the column's keel.
      EXPECT_EQ(e.caps_on_grid_min, 5);
      // Not a test that cannot fail: the error is of the bound's size, not far below it.
      EXPECT_GT(e.u, 0.3);
      EXPECT_GT(e.fz, 0.3);
    }
  }
}

// Order p = log2(e(Δ) / e(Δ/2)), Δ = 0.4, 0.2, 0.1, 0.05 s. Tolerance 4 ± 0.25: the next term of the
// Hermite error is (ωΔ)² ≈ 0.1 of the leading one at 0.4 s; an order-3 scheme, or slopes missing a
// term (e.g. Wheeler's moving evaluation depth, which gives order 1), is rejected.
TEST(HullKinematicsGrid, FixedPoseConvergesAtOrderFour) {
  constexpr double kOrder = 4.0, kOrderTolerance = 0.25;
  for (const Stretching st : {Stretching::kVertical, Stretching::kWheeler}) {
    FixedPoseErrors prev = FixedPose(st, 0.4);
    for (const double iv : {0.2, 0.1, 0.05}) {
      const FixedPoseErrors e = FixedPose(st, iv);
      const double pu = std::log2(prev.u_abs / e.u_abs), pa = std::log2(prev.a_abs / e.a_abs);
      const double pf = std::log2(prev.fz_abs / e.fz_abs);
      std::printf("stretching %d, Δ %.2f -> %.3f s: order u %.3f a %.3f buoyancy %.3f (errors %.3e m/s, %.3e m/s², %.3e N)\n",
                  static_cast<int>(st), 2 * iv, iv, pu, pa, pf, e.u_abs, e.a_abs, e.fz_abs);
      EXPECT_NEAR(pu, kOrder, kOrderTolerance);
      EXPECT_NEAR(pa, kOrder, kOrderTolerance);
      EXPECT_NEAR(pf, kOrder, kOrderTolerance);
      prev = e;
    }
  }
}

// ---- 3. prescribed smooth motion, the RK4 stages ----------------------------------------------

// Surge 3 m, heave 1 m, pitch 2°, all at period 25 s (point speeds up to ≈ 1 m/s). Per step t_n,
// t_n + dt/2 twice, t_n + dt, as WeakCoupling's RK4 asks (the states on the path: the stage states'
// own distance from it is the same for both hulls' inputs). Bound per on-grid strip, with the
// strip's path derivatives v, a_p, j, s (max over the run, at its points) and its highest depth
// factor C_max = C(z_max) (S <= C):
//   |δu| <= a ω C_max E4 Δ⁴/384 + √2 k a ω C_max (v Δ/4 + a_p Δ²/2 (1 + ωΔ/4)),
// the first term the Hermite error along the path of u ∝ exp(ψ(t)), ψ = k z(t) + i(k x(t) − ω t)
// (deep water; the two rotating vectors of the fixed-pose test), whose 4th derivative is bounded by
// E4 = Φ1⁴ + 6 Φ1² Φ2 + 4 Φ1 Φ3 + 3 Φ2² + Φ4, Φ1 = ω + √2 k v, Φn = √2 k (n-th derivative of the
// path) (Faà di Bruno); the second: the directional derivative |(d·∇)u| <= √2 k a ω C_max times the
// slopes' missing v·∇u (weights |h10| + |h11| <= 1/4), the predicted positions' error a_p Δ²/2
// (values) and its effect on the slopes (ω times it, weight Δ/4). For a, every term times ω. The
// measured error is a fraction of it by design: v and a_p are bounds (R Ω with R the summed
// amplitudes), and with the two slopes' errors alike the weights give Δ s(1 − s)|1 − 2s| <= 0.1 Δ,
// not Δ/4.
TEST(HullKinematicsGrid, PrescribedMotionWithinTheMotionBound) {
  constexpr double kTm_s = 25.0, kSurge_m = 3.0, kHeave_m = 1.0, kPitch_rad = 2.0 * kDegToRad;
  PrescribedHullMotionSpec spec;
  spec.mean_position_m = Vec3(0.0, 0.0, -1.0);
  spec.sinusoids = {{HullDof::kSurge, kSurge_m, kTm_s, 0.0},
                    {HullDof::kHeave, kHeave_m, kTm_s, 0.7},
                    {HullDof::kPitch, kPitch_rad, kTm_s, 1.9}};
  const PrescribedHullMotion motion(spec);
  constexpr double kDt_s = 0.01;
  const double omega_m = 2.0 * kPi / kTm_s;
  for (const double iv : {0.1, 0.2, 0.4}) {
    SeaAndHulls s = Make(Stretching::kVertical, MorisonParts::kHydrodynamic, iv);
    const Wave w = TheWave(*s.ocean);
    // The strips' path derivatives: amplitude R of a point = surge + heave + |r| pitch (the rigid
    // motion of a point at lever r, small angles), times Ω^n; v and a_p also measured below.
    double r_max = 0;
    for (const HullMemberSpec& m : s.grid->members())
      r_max = std::max({r_max, m.end_a_body_m.norm(), m.end_b_body_m.norm()});
    const double R = kSurge_m + kHeave_m + r_max * kPitch_rad;
    const double v = R * omega_m, ap = R * omega_m * omega_m, j = ap * omega_m, sn = j * omega_m;
    const double p1 = w.omega + std::sqrt(2.0) * w.k * v, p2 = std::sqrt(2.0) * w.k * ap,
                 p3 = std::sqrt(2.0) * w.k * j, p4 = std::sqrt(2.0) * w.k * sn;
    const double e4 = std::pow(p1, 4) + 6 * p1 * p1 * p2 + 4 * p1 * p3 + 3 * p2 * p2 + p4;
    const double herm = e4 * std::pow(iv, 4) / 384.0;
    const double motion_term = std::sqrt(2.0) * w.k * (0.25 * v * iv + 0.5 * ap * iv * iv * (1.0 + 0.25 * w.omega * iv));
    double worst_u = 0, worst_a = 0, v_seen = 0;
    int on_min = 1 << 30, caps_min = 1 << 30;
    const double t0 = 30.0;
    for (int n = 0; n < static_cast<int>(2.0 * kTm_s / kDt_s); ++n) {
      const double tn = t0 + n * kDt_s;
      for (const double t : {tn, tn + 0.5 * kDt_s, tn + 0.5 * kDt_s, tn + kDt_s}) {
        const RigidBodyState st = motion.StateAt(t);
        const LoadContext ctx = ContextAt(t);
        HullLoads lg, le;
        s.grid->Add(st, ctx, lg);
        s.exact->Add(st, ctx, le);
        const Mat3 At = GlobalToBody(st.euler).transpose();
        int k = 0, on = 0;
        for (const HullMemberSpec& m : s.grid->members()) {
          for (int i = 0; i < m.strips; ++i, ++k) {
            const Vec3 X = m.end_a_body_m + ((i + 0.5) / m.strips) * (m.end_b_body_m - m.end_a_body_m);
            const Vec3 c = st.position + At * X;
            v_seen = std::max(v_seen, (st.velocity + (At * st.omega).cross(At * X)).norm());
            if (!s.grid->item_on_grid(k)) continue;
            ++on;
            const double c_max = w.C(c.z() + v * iv + ap * iv * iv);  // the highest the path gets within Δ
            const double amp = w.a * w.omega * c_max;
            const double bu = amp * (herm + motion_term + kRoundOff);
            const double du = (s.grid->item_fluid_velocity()[k] - s.exact->item_fluid_velocity()[k]).norm();
            const double da = (s.grid->item_fluid_acceleration()[k] - s.exact->item_fluid_acceleration()[k]).norm();
            worst_u = std::max(worst_u, du / bu);
            worst_a = std::max(worst_a, da / (w.omega * bu));
          }
        }
        on_min = std::min(on_min, on);
        int caps_on = 0;
        for (int jm = 0; jm < static_cast<int>(s.grid->members().size()); ++jm) {
          const HullMemberSpec& m = s.grid->members()[jm];
          for (int end = 0; end < 2; ++end) {
            const int item = k + 2 * jm + end;  // k = the strip count here
            if (!s.grid->item_on_grid(item)) continue;
            ++caps_on;
            const Vec3 c = st.position + At * (end == 0 ? m.end_a_body_m : m.end_b_body_m);
            const double amp = w.a * w.omega * w.C(c.z() + v * iv + ap * iv * iv);
            const double bu = amp * (herm + motion_term + kRoundOff);
            const double du = (s.grid->item_fluid_velocity()[item] - s.exact->item_fluid_velocity()[item]).norm();
            const double da =
                (s.grid->item_fluid_acceleration()[item] - s.exact->item_fluid_acceleration()[item]).norm();
            worst_u = std::max(worst_u, du / bu);
            worst_a = std::max(worst_a, da / (w.omega * bu));
          }
        }
        caps_min = std::min(caps_min, caps_on);
      }
    }
    std::printf("prescribed motion, Δ %.2f s: max error / bound u %.3f a %.3f (point speed %.3f m/s <= %.3f; "
                "Hermite part %.2e, motion part %.2e of the amplitude; >= %d strips and %d caps on the grid)\n",
                iv, worst_u, worst_a, v_seen, v, herm, motion_term, on_min, caps_min);
    EXPECT_LE(v_seen, v);  // the bound's speed is an upper bound
    EXPECT_LE(worst_u, 1.0);
    EXPECT_LE(worst_a, 1.0);
    EXPECT_GT(worst_u, 0.0);
    EXPECT_GE(on_min, 28);
    EXPECT_EQ(caps_min, 5);  // every closed cap stays under water
  }
}

// ---- 4. threads, chunks, allocation ------------------------------------------------------------

// A marching sequence (RK4-like stages over several grid intervals, one backward jump like a step
// cut) on a moving pose, every MorisonParts selection with a grid: the loads with no runner, the
// serial runner at 1 and 3 chunks, the graph at 1 and 2 threads with 2 and 7 chunks, bit for bit.
std::vector<HullLoads> March(MorisonParts parts, ParallelRunner* runner, int chunks, bool count_allocations) {
  const SeaAndHulls s = Make(Stretching::kWheeler, parts, 0.05, 20.0);
  MorisonHull& hull = *s.grid;
  if (runner != nullptr) hull.SetRunner(runner, chunks);
  std::vector<HullLoads> out;
  out.reserve(400);
  RigidBodyState st;
  auto run = [&](double t0, int steps) {
    for (int n = 0; n < steps; ++n) {
      const double tn = t0 + n * 0.01;
      for (const double t : {tn, tn + 0.005, tn + 0.005, tn + 0.01}) {
        st.position = Vec3(2.0 * std::sin(0.3 * t), 0.5 * std::cos(0.2 * t), -0.5 + 0.8 * std::sin(0.25 * t));
        st.euler = Vec3(0.02 * std::sin(0.4 * t), 0.03 * std::sin(0.3 * t + 1.0), 0.05 * std::sin(0.1 * t));
        st.velocity = Vec3(0.6 * std::cos(0.3 * t), -0.1 * std::sin(0.2 * t), 0.2 * std::cos(0.25 * t));
        st.omega = Vec3(0.008 * std::cos(0.4 * t), 0.009 * std::cos(0.3 * t + 1.0), 0.005 * std::cos(0.1 * t));
        HullLoads l;
        hull.Add(st, ContextAt(t, 20.0), l);
        if (out.size() < out.capacity()) out.push_back(l);
      }
    }
  };
  run(10.0, 12);  // warm: the first samples grow the threads' buffers
  if (count_allocations) {
    g_allocations = 0;
    g_counting = true;
  }
  run(10.12, 30);
  run(10.2, 10);  // a jump back into an earlier interval (a step cut's retry)
  g_counting = false;
  if (count_allocations) {
    EXPECT_EQ(g_allocations.load(), 0) << "chunks " << chunks;
  }
  EXPECT_GT(hull.grid_sample_passes(), 6);
  return out;
}

TEST(HullKinematicsGrid, SameBitsForAnyRunnerThreadsAndChunksAndNoAllocation) {
  for (const MorisonParts parts : {MorisonParts::kAll, MorisonParts::kHydrodynamic, MorisonParts::kBuoyancy,
                                   MorisonParts::kDrag, MorisonParts::kBuoyancyAndDrag}) {
    const std::vector<HullLoads> ref = March(parts, nullptr, 1, true);
    SerialRunner serial;
    std::vector<std::vector<HullLoads>> runs = {March(parts, &serial, 1, true), March(parts, &serial, 3, true)};
    for (const int threads : {1, 2}) {
      tasks::GraphRunner graph(16, threads);
      // Allocations are counted on one thread only: each thread's cos/sin buffer grows on that
      // thread's first sample, and with two threads the scheduler decides which thread first runs a
      // chunk, possibly only after the warm-up (seen once in CI: one allocation, 2 threads, 2 chunks).
      for (const int chunks : {2, 7}) runs.push_back(March(parts, &graph, chunks, threads == 1));
    }
    for (std::size_t r = 0; r < runs.size(); ++r) {
      ASSERT_EQ(runs[r].size(), ref.size());
      int differing = 0;
      for (std::size_t i = 0; i < ref.size(); ++i) differing += DifferingDoubles(runs[r][i], ref[i]);
      EXPECT_EQ(differing, 0) << "parts " << static_cast<int>(parts) << " run " << r;
    }
  }
}

// ---- 5. coupled ----------------------------------------------------------------------------------

// The moored semisub of the coupling tests (members: drag, Froude–Krylov, diffraction, added mass;
// 4 strips per member) in JONSWAP Hs 4 m Tp 9 s (80 components) with a 0.8 m/s current and Wheeler
// stretching, WkC, dt 0.01 s, 20 s with an 8 s ramp. Three runs: per step; the hull's grid alone
// (Δ = 0.1 s on the members, lines per step); the key (Δ = 0.1 s on hull and lines).
// Tolerance from the bound, as in kinematics_time_grid_test: ε = (ω_max Δ)⁴/384 + K (Δ v/4 + a Δ²/2)
// relative to the surface velocity scale V0 = Σ a ω coth kh (K = Σ a ω k coth kh / V0, v and a the
// hull points' largest speed and acceleration in the run); a load quadratic in the relative velocity
// changes by <= 2ε of its scale, a response linear in the loads by as much of its amplitude, and its
// std is at least half its amplitude: RMS(δy)/std(y) <= 4 ε.
constexpr double kSysDt_s = 0.01, kSysDuration_s = 20.0, kSysRamp_s = 8.0;

Scenario SemisubInASea(double interval_s) {
  Scenario sc = test::MooredSemisubScenario(CouplingKind::kWkc, kSysDt_s, 25.0, 1.0, 10.0, kSysRamp_s);
  test::UseSuspendedChains(&sc);
  sc.environment.waves.clear();
  SeaStateSpec sea;
  sea.Hs_m = 4.0;
  sea.Tp_s = 9.0;
  sea.gamma = 2.0;
  sea.components = 80;
  sea.seed = 2012;
  sc.environment.spectra.push_back(sea);
  sc.environment.current = {{0.0, 0.8, 0.0}, {100.0, 0.0, 0.0}};
  sc.environment.current_reference = CurrentReference::kInstantaneousSurface;
  sc.environment.stretching = Stretching::kWheeler;
  sc.environment.kinematics_interval_s = interval_s;
  return sc;
}

struct Motion {
  std::vector<double> surge, heave, pitch;
  double v_max = 0, a_max = 0;
  int grid_items_min = 1 << 30;
};

Motion RunCoupled(const Scenario& sc, double hull_only_interval_s) {
  SerialRunner serial;
  FloatingSystem sys(sc, &serial);
  EXPECT_TRUE(sys.SolveStatics().converged);
  MorisonHull* members = sys.hull_build().members;
  if (hull_only_interval_s > 0.0) members->EnableTimeGrid(hull_only_interval_s, sc.analysis.ramp_s);
  sys.StartDynamics();
  Motion m;
  const int n = static_cast<int>(std::lround(kSysDuration_s / kSysDt_s));
  double r_max = 0;
  for (const HullMemberSpec& mb : members->members())
    r_max = std::max({r_max, mb.end_a_body_m.norm(), mb.end_b_body_m.norm()});
  Vec3 v_prev = Vec3::Zero(), om_prev = Vec3::Zero();
  for (int k = 0; k < n; ++k) {
    EXPECT_TRUE(sys.Step(kSysDt_s).ok) << k;
    const RigidBodyState s = sys.hull_state();
    m.surge.push_back(s.position.x());
    m.heave.push_back(s.position.z());
    m.pitch.push_back(s.euler.y());
    // A hull point's speed and acceleration are at most those of the CG plus |r| times the rotation's.
    const Vec3 om = GlobalToBody(s.euler).transpose() * s.omega;
    m.v_max = std::max(m.v_max, s.velocity.norm() + r_max * om.norm());
    if (k > 0)
      m.a_max = std::max(m.a_max, (s.velocity - v_prev).norm() / kSysDt_s + r_max * (om - om_prev).norm() / kSysDt_s +
                                      r_max * om.norm() * om.norm());
    v_prev = s.velocity;
    om_prev = om;
    if (members->grid_interval_s() > 0.0) m.grid_items_min = std::min(m.grid_items_min, members->grid_items());
  }
  return m;
}


TEST(HullKinematicsGrid, CoupledHullMotionAgreesWithThePerStepRun) {
  constexpr double kLoadFactor = 2.0, kStdFactor = 2.0;
  constexpr double kInterval_s = 0.1;
  const Motion ref = RunCoupled(SemisubInASea(0.0), 0.0);
  const Motion hull = RunCoupled(SemisubInASea(0.0), kInterval_s);
  const Motion key = RunCoupled(SemisubInASea(kInterval_s), 0.0);
  const Scenario sc = SemisubInASea(0.0);
  const AiryWaves waves(sc.environment.depth_m, sc.environment.gravity_m_s2, EnvironmentWaveComponents(sc.environment),
                        sc.environment.stretching, 0.0);
  double v0 = 0, kv = 0, wmax = 0;
  for (const AiryComponent& c : waves.components()) {
    v0 += std::abs(c.a_omega) * c.coth_kh;
    kv += std::abs(c.a_omega) * c.coth_kh * c.k_rad_m;
    wmax = std::max(wmax, c.omega_rad_s);
  }
  const double K = kv / v0;
  const double eps = std::pow(wmax * kInterval_s, 4) / 384.0 +
                     K * (0.25 * kInterval_s * ref.v_max + 0.5 * ref.a_max * kInterval_s * kInterval_s);
  const double tol = kLoadFactor * kStdFactor * eps;
  for (const auto& [name, r] : {std::pair<const char*, const Motion*>{"hull grid only", &hull}, {"the key (hull + lines)", &key}}) {
    const double ds = RelRms(ref.surge, r->surge), dh = RelRms(ref.heave, r->heave), dp = RelRms(ref.pitch, r->pitch);
    std::printf("coupled WkC, %s, Δ %.1f s: RMS diff / std: surge %.2e heave %.2e pitch %.2e; bound ε %.2e "
                "(v %.2f m/s, a %.2f m/s²), tolerance %.2e; >= %d strips on the grid\n",
                name, kInterval_s, ds, dh, dp, eps, ref.v_max, ref.a_max, tol, r->grid_items_min);
    EXPECT_LE(ds, tol);
    EXPECT_LE(dh, tol);
    EXPECT_LE(dp, tol);
    EXPECT_GT(dh, 0.0);  // the grid is in use
    EXPECT_GT(r->grid_items_min, 0);
  }
}

}  // namespace
}  // namespace fps::engine
