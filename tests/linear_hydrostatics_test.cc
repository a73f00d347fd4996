// Linear hydrostatics and gravity:
//  - the linearisation (central differences) of gravity + hydrostatics, as loads about the WAMIT
//    origin O, equals the TOTAL WAMIT restoring matrix: the buoyancy-only .hst matrix plus the weight
//    terms −m g z_G (C44, C55), m g x_G (C46), m g y_G (C56) — which the model never adds explicitly;
//  - the WAMIT re-dimensionalisation rule;
//  - a floating body with buoyancy = weight (CG off the centreline) stays at rest for 100 s;
//  - free decay in heave, pitch and surge: periods against 2π √((m + A) / C).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <vector>

#include "engine/core/rotations.h"
#include "engine/hull/linear_hydrostatics.h"
#include "engine/hull/rigid_body.h"
#include "tests/support/finite_difference.h"
#include "tests/support/rigid_body_cases.h"

namespace {

using namespace fps;
using namespace fps::engine;
using test::kOc4G_m_s2;
using test::kOc4Mass_kg;
using test::kOc4Rho_kg_m3;

// Generalized loads about the body-fixed point O: [F; M_O] with M_O = M_G − r_O × F.
Vec6 LoadsAboutO(std::vector<HullLoadModel*> models, const RigidBodyState& s, const Vec3& X_O) {
  HullLoads L;
  for (auto* m : models) m->Add(s, LoadContext{}, L);
  const Vec3 r_O = BodyToGlobal(s.euler) * X_O;
  Vec6 f;
  f << L.force, L.moment - r_O.cross(L.force);
  return f;
}

TEST(LinearHydrostatics, LinearisationEqualsTotalWamitRestoringMatrix) {
  const double rho = kOc4Rho_kg_m3, g = kOc4G_m_s2, m = kOc4Mass_kg;
  const double V = 13917.0;              // not m/ρ: the body need not be in equilibrium for this check
  const Vec3 cg_from_O(0.4, -0.3, -13.46);   // (x_G, y_G, z_G) relative to O
  const Vec3 cob_from_O(0.7, -0.2, -13.15);  // (x_B, y_B, z_B), not above the CG
  Mat6 c_bar = Mat6::Zero();  // buoyancy and water-plane terms (.hst style), some couplings
  c_bar(2, 2) = 380.0615;
  c_bar(2, 4) = c_bar(4, 2) = -0.01533109;
  c_bar(3, 3) = -37875.50;
  c_bar(4, 4) = -37875.27;
  c_bar(3, 5) = -V * cob_from_O.x();  // C46 = −ρ g V x_B
  c_bar(4, 5) = -V * cob_from_O.y();  // C56 = −ρ g V y_B
  WamitHydrostatics w;
  w.c_hst = DimensionalWamitHydrostatics(c_bar, rho, g, 1.0);
  w.origin_body_m = -cg_from_O;
  w.origin_position_m = Vec3(10.0, -5.0, 0.0);
  w.displaced_volume_m3 = V;
  w.buoyancy_centre_m = cob_from_O;
  w.water_density_kg_m3 = rho;
  w.gravity_m_s2 = g;
  LinearHydrostatics hydro(w);
  GravityLoad gravity(m, g);

  // Total restoring about O (WAMIT manual's free-body form):
  Mat6 C_total = w.c_hst;
  C_total(3, 3) -= m * g * cg_from_O.z();
  C_total(4, 4) -= m * g * cg_from_O.z();
  C_total(3, 5) += m * g * cg_from_O.x();
  C_total(4, 5) += m * g * cg_from_O.y();

  // q = (x_O, θ): the state of the CG that puts O at x_O with orientation θ.
  auto f = [&](const Vec6& q) {
    RigidBodyState s;
    s.euler = q.tail<3>();
    s.position = q.head<3>() - BodyToGlobal(s.euler) * w.origin_body_m;
    return LoadsAboutO({&hydro, &gravity}, s, w.origin_body_m);
  };
  Vec6 q0;
  q0 << w.origin_position_m, Vec3::Zero();
  // Step: angles on a 1 rad scale. The loads are linear in translation and trigonometric in the
  // angles with arms ~15 m: truncation ~ h² m g |X| ~ 1e-1 N m, round-off ~ eps |f| / h ~ 1e-1 N m,
  // against entries ~1e9: relative agreement ~1e-10 expected; 1e-8 of the largest entry asserted.
  const double h = test::CentralStep(1.0);
  const Mat6 J = test::CentralJacobian(f, q0, h);
  constexpr double kLinearisationRelTol = 1e-8;
  const double scale = C_total.cwiseAbs().maxCoeff();
  const double err = (J + C_total).cwiseAbs().maxCoeff() / scale;
  std::cout << "linearisation vs total WAMIT C: max |J + C| / max |C| = " << err << "\n";
  EXPECT_LT(err, kLinearisationRelTol) << "J =\n" << J << "\n-C_total =\n" << -C_total;

  // Zeroth order: net vertical force (ρgV − mg) and the moment of buoyancy at B and weight at G about O.
  const Vec6 f0 = f(q0);
  const Vec3 up(0, 0, 1);
  Vec6 expected;
  expected << (rho * g * V - m * g) * up, cob_from_O.cross(rho * g * V * up) + cg_from_O.cross(-m * g * up);
  EXPECT_LT((f0 - expected).cwiseAbs().maxCoeff(), 1e-12 * m * g * 15.0);
}

TEST(LinearHydrostatics, WamitRedimensionalisationPowers) {
  const double rho = 1025.0, g = 9.80665, L = 2.0;
  const Mat6 c = DimensionalWamitHydrostatics(Mat6::Ones(), rho, g, L);
  for (int i = 0; i < 6; ++i) {
    for (int j = 0; j < 6; ++j) {
      // Translation-translation L², translation-rotation L³, rotation-rotation L⁴.
      const int k = 2 + (i >= 3) + (j >= 3);
      EXPECT_NEAR(c(i, j), rho * g * std::pow(L, k), 1e-12 * rho * g * 16) << i << "," << j;
    }
  }
}

// A floating body whose buoyancy equals its weight, with the CG off the centreline (the paper's CG
// offsets, Table 2) and the centre of buoyancy directly above it, starts at q0 and stays there.
TEST(LinearHydrostatics, StaticEquilibriumHoldsFor100s) {
  WamitHydrostatics w = test::Oc4LikeWamit();
  const Vec3 cg_from_O(0.4034, 0.5575, -13.46);
  w.origin_body_m = -cg_from_O;
  w.buoyancy_centre_m = Vec3(cg_from_O.x(), cg_from_O.y(), -13.15);
  const double rgv = kOc4Rho_kg_m3 * kOc4G_m_s2 * w.displaced_volume_m3;
  w.c_hst(3, 5) = -rgv * w.buoyancy_centre_m.x();  // C46, C56 = −ρ g V (x_B, y_B): buoyancy-only
  w.c_hst(4, 5) = -rgv * w.buoyancy_centre_m.y();
  LinearHydrostatics hydro(w);
  GravityLoad gravity(kOc4Mass_kg, kOc4G_m_s2);
  Mat6 added = Mat6::Zero();
  added.diagonal() << test::kOc4A11_kg, test::kOc4A11_kg, test::kOc4A33_kg, test::kOc4A55_kg_m2,
      test::kOc4A55_kg_m2, 0.0;
  test::ModelSumLoads loads({&gravity, &hydro}, added);
  const RigidBodyProperties p = test::Oc4LikeBody();
  RigidBodyState s;
  s.position = hydro.ReferenceCgPosition();
  const RigidBodyState s0 = s;

  // Net loads at q0 are round-off of ~1.3e8 N terms: ~ulp(1.3e8) = 3e-8 N, and moments ~ 1e-7 N m.
  HullLoads L0;
  loads.Evaluate(s0, 0.0, L0);
  std::cout << "equilibrium loads at q0: |F| " << L0.force.norm() << " N, |M| " << L0.moment.norm() << " N m\n";
  EXPECT_LT(L0.force.norm(), 1e-14 * kOc4Mass_kg * kOc4G_m_s2);
  EXPECT_LT(L0.moment.norm(), 1e-14 * kOc4Mass_kg * kOc4G_m_s2 * 15.0);

  double max_dx = 0, max_dth = 0;
  const double dt = 0.05;
  for (int i = 0; i < 2000; ++i) {
    s = Rk4Step(p, s, i * dt, dt, loads);
    max_dx = std::max(max_dx, (s.position - s0.position).norm());
    max_dth = std::max(max_dth, s.euler.norm());
  }
  std::cout << "equilibrium over 100 s: max |dx| " << max_dx << " m, max |dtheta| " << max_dth << " rad\n";
  // A residual force of ~1e-7 N on 4e7 kg (with added mass) moves the body ½ (F/m) t² ~ 1e-11 m in
  // 100 s; a moment of 1e-6 N m on 1.4e10 kg m² rotates it ~ 1e-12 rad. Any real imbalance (a wrong
  // arm, a missing transfer term) gives metres and degrees.
  constexpr double kStillPositionTol_m = 1e-9;
  constexpr double kStillAngleTol_rad = 1e-11;
  EXPECT_LT(max_dx, kStillPositionTol_m);
  EXPECT_LT(max_dth, kStillAngleTol_rad);
}

// ---- Free decay --------------------------------------------------------------------------------

// Period of the free oscillation of one DOF (dof(state): its deviation from equilibrium), started
// from s, from the upward zero crossings of the sampled deviation.
template <class Extract>
double DecayPeriod(const RigidBodyProperties& p, RigidBodyLoads& loads, RigidBodyState s, double dt,
                   double duration, Extract dof) {
  std::vector<double> t, y;
  const int n = static_cast<int>(std::lround(duration / dt));
  t.reserve(n + 1);
  y.reserve(n + 1);
  t.push_back(0.0);
  y.push_back(dof(s));
  for (int i = 0; i < n; ++i) {
    s = Rk4Step(p, s, i * dt, dt, loads);
    t.push_back((i + 1) * dt);
    y.push_back(dof(s));
  }
  return test::MeanPeriod(test::UpwardCrossings(t, y, 0.0));
}

// RK4's phase error per period is ~ (ωΔt)^4 / 120 ≤ 1e-6 here; crossing times by linear interpolation
// err by O(Δt³) at a zero of a sinusoid (zero curvature there), ~1e-6 s. Measured: heave 2e-8, surge
// 1e-11. Pitch at 1° is geometrically nonlinear: O, 13.46 m above the CG, drops by Z_O φ²/2 as the
// body pitches, and the heave restoring C33 Z_O φ²/2 acting on the arm Z_O φ is a cubic stiffening
// k3/k = C33 Z_O² / (2 C55) ≈ 0.88, shortening the period by (3/8)(k3/k) φ² ≈ 1e-4 (measured
// −1.25e-4). 1e-3 is ten times tighter than the 1 % asked and above all of these.
constexpr double kPeriodRelTol = 1e-3;

Mat6 Oc4AddedMass() {
  Mat6 a = Mat6::Zero();
  a.diagonal() << test::kOc4A11_kg, test::kOc4A11_kg, test::kOc4A33_kg, test::kOc4A55_kg_m2,
      test::kOc4A55_kg_m2, 0.0;
  return a;
}

TEST(LinearHydrostaticsFreeDecay, HeavePeriod) {
  const WamitHydrostatics w = test::Oc4LikeWamit();
  LinearHydrostatics hydro(w);
  GravityLoad gravity(kOc4Mass_kg, kOc4G_m_s2);
  test::ModelSumLoads loads({&gravity, &hydro}, Oc4AddedMass());
  const double C33 = kOc4Rho_kg_m3 * kOc4G_m_s2 * test::kOc4Awp_m2;
  const double expected = 2 * kPi * std::sqrt((kOc4Mass_kg + test::kOc4A33_kg) / C33);
  RigidBodyState s;
  const double z0 = hydro.ReferenceCgPosition().z();
  s.position = hydro.ReferenceCgPosition() + Vec3(0, 0, 0.5);
  const double period = DecayPeriod(test::Oc4LikeBody(), loads, s, 0.05, 6.5 * expected,
                                    [z0](const RigidBodyState& x) { return x.position.z() - z0; });
  std::cout << "heave: period " << period << " s, expected " << expected << " s, rel. error "
            << period / expected - 1 << "\n";
  EXPECT_NEAR(period / expected, 1.0, kPeriodRelTol);
}

// Pitch about the CG with O on the water line 13.46 m above it: the effective stiffness about the CG
// is the buoyancy-only C55 plus the weight term −m g z_G = +m g · 13.46 m, which only the moment
// transfer of the model supplies.
TEST(LinearHydrostaticsFreeDecay, PitchPeriodIncludesWeightTerm) {
  const WamitHydrostatics w = test::Oc4LikeWamit();
  LinearHydrostatics hydro(w);
  GravityLoad gravity(kOc4Mass_kg, kOc4G_m_s2);
  test::ModelSumLoads loads({&gravity, &hydro}, Oc4AddedMass());
  const double C55 = kOc4Rho_kg_m3 * kOc4G_m_s2 * test::kOc4C55Hst_m4 +
                     kOc4Mass_kg * kOc4G_m_s2 * test::kOc4CgBelowSwl_m;
  const double expected = 2 * kPi * std::sqrt((test::kOc4Iyy_kg_m2 + test::kOc4A55_kg_m2) / C55);
  RigidBodyState s;
  s.position = hydro.ReferenceCgPosition();
  s.euler.y() = 1.0 * kDegToRad;
  const double period = DecayPeriod(test::Oc4LikeBody(), loads, s, 0.05, 6.5 * expected,
                                    [](const RigidBodyState& x) { return x.euler.y(); });
  std::cout << "pitch: period " << period << " s, expected " << expected << " s, rel. error "
            << period / expected - 1 << " (C55 buoyancy-only alone would be negative: "
            << kOc4Rho_kg_m3 * kOc4G_m_s2 * test::kOc4C55Hst_m4 << " N m/rad)\n";
  EXPECT_NEAR(period / expected, 1.0, kPeriodRelTol);
}

// Surge on a linear spring (a linearised mooring, K11), restoring about the CG itself.
TEST(LinearHydrostaticsFreeDecay, SurgePeriodOnLinearSpring) {
  LinearHydrostaticsParams hp;
  hp.reference_point_body_m = Vec3::Zero();
  hp.reference_position_m = Vec3(0, 0, -test::kOc4CgBelowSwl_m);
  hp.stiffness(0, 0) = test::kOc4SurgeStiffness_N_m;
  hp.stiffness(2, 2) = kOc4Rho_kg_m3 * kOc4G_m_s2 * test::kOc4Awp_m2;
  hp.buoyancy_N = kOc4Mass_kg * kOc4G_m_s2;
  hp.buoyancy_centre_body_m = Vec3(0, 0, 0.31);
  LinearHydrostatics hydro(hp);
  GravityLoad gravity(kOc4Mass_kg, kOc4G_m_s2);
  test::ModelSumLoads loads({&gravity, &hydro}, Oc4AddedMass());
  const double expected =
      2 * kPi * std::sqrt((kOc4Mass_kg + test::kOc4A11_kg) / test::kOc4SurgeStiffness_N_m);
  RigidBodyState s;
  s.position = hydro.ReferenceCgPosition() + Vec3(2.0, 0, 0);
  const double x0 = hydro.ReferenceCgPosition().x();
  const double period = DecayPeriod(test::Oc4LikeBody(), loads, s, 0.1, 4.5 * expected,
                                    [x0](const RigidBodyState& x) { return x.position.x() - x0; });
  std::cout << "surge: period " << period << " s, expected " << expected << " s, rel. error "
            << period / expected - 1 << "\n";
  EXPECT_NEAR(period / expected, 1.0, kPeriodRelTol);
}

}  // namespace
