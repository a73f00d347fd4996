// The hull's hydrodynamics reached through a scenario (hull_loader, hull_builder, FloatingSystem):
//  - OC4 DeepCwind free decays (scenarios/verification/oc4_decay.yaml): heave and pitch periods from
//    zero crossings vs the closed form 2π√((m + A(ω_n))/C) and vs the published 17.3 s / 26.8 s;
//  - coupled statics through FloatingSystem: a freely floating member hull settles at the draft its
//    mass implies (nonlinear member hydrostatics, buoyancy counted once), the OC4 hull with the
//    WAMIT .hst at (ρgV − mg)/C33, and the statics include the MEAN drift and the MEAN wind;
//  - prescribed hull motion: the lines behave as lines whose tops follow the same motion;
//  - loader: every bad hull value reported with its file and line, WAMIT reader problems included,
//    and the expanded scenario loads back to the same text.
#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <numeric>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "engine/core/error.h"
#include "engine/core/parallel_runner.h"
#include "engine/core/rotations.h"
#include "engine/coupling/floating_system.h"
#include "engine/coupling/hull_builder.h"
#include "engine/coupling/line_analysis.h"
#include "engine/environment/wind.h"
#include "engine/hull/wamit_reference_point.h"
#include "engine/io/scenario_loader.h"

namespace fps::engine {
namespace {

const std::string kSource = FPS_SOURCE_DIR;
const std::string kOc4 = kSource + "/scenarios/verification/oc4_decay.yaml";

// ---- helpers ------------------------------------------------------------------------------------

struct Record {
  std::vector<double> t;
  std::vector<RigidBodyState> hull;
};

Record RunFree(const Scenario& sc, double duration_s) {
  SerialRunner serial;
  FloatingSystem sys(sc, &serial);
  sys.StartDynamics();
  Record r;
  r.t.push_back(0.0);
  r.hull.push_back(sys.hull_state());
  const double dt = sc.analysis.dt_s;
  const long n = std::lround(duration_s / dt);
  for (long k = 0; k < n; ++k) {
    const CoupledStepReport rep = sys.Step(dt);
    EXPECT_TRUE(rep.ok);
    r.t.push_back(sys.time());
    r.hull.push_back(sys.hull_state());
  }
  return r;
}

// Mean period between successive UPWARD zero crossings of x (linear interpolation between samples),
// over every full cycle of the record.
double ZeroCrossingPeriod(const std::vector<double>& t, const std::vector<double>& x, int* cycles) {
  std::vector<double> up;
  for (std::size_t k = 1; k < x.size(); ++k)
    if (x[k - 1] < 0.0 && x[k] >= 0.0) up.push_back(t[k - 1] + (t[k] - t[k - 1]) * (-x[k - 1]) / (x[k] - x[k - 1]));
  *cycles = static_cast<int>(up.size()) - 1;
  return up.size() < 2 ? 0.0 : (up.back() - up.front()) / (up.size() - 1);
}

// Single-DOF natural period with frequency-dependent added mass: the fixed point of
// ω = √(C / (M + A(ω))), and the damped period T_d = T_n / √(1 − ζ²), ζ = B(ω) / (2 ω (M + A(ω))).
struct Sdof {
  double omega = 0.0, added = 0.0, damping = 0.0, zeta = 0.0, Tn = 0.0, Td = 0.0;
};

template <class Coeffs>
Sdof SolveSdof(double mass, double stiffness, Coeffs&& coeffs) {
  Sdof s;
  s.omega = std::sqrt(stiffness / mass);
  for (int it = 0; it < 100; ++it) {
    coeffs(s.omega, &s.added, &s.damping);
    const double next = std::sqrt(stiffness / (mass + s.added));
    if (std::abs(next - s.omega) < 1e-14 * s.omega) break;
    s.omega = next;
  }
  coeffs(s.omega, &s.added, &s.damping);
  s.zeta = s.damping / (2.0 * s.omega * (mass + s.added));
  s.Tn = 2.0 * kPi / s.omega;
  s.Td = s.Tn / std::sqrt(1.0 - s.zeta * s.zeta);
  return s;
}

std::vector<InputProblem> ProblemsOfFile(const std::string& path) {
  try {
    LoadScenarioFile(path);
  } catch (const InputError& e) {
    return e.problems();
  }
  ADD_FAILURE() << "expected an InputError for " << path;
  return {};
}

std::string All(const std::vector<InputProblem>& ps) {
  std::string s;
  for (const auto& p : ps) s += "  " + p.ToString() + "\n";
  return s;
}

const InputProblem* Find(const std::vector<InputProblem>& ps, const std::string& path) {
  for (const auto& p : ps)
    if (p.path == path) return &p;
  return nullptr;
}

// ---- OC4 free decays ------------------------------------------------------------------------------
//
// The run (oc4_decay.yaml): OC4 platform alone, mass 1.3473e7 kg, CG z = −13.46 m, Ixx = Iyy =
// 6.827e9 kg m², Izz = 1.226e10 kg m² about the CG (Robertson et al. 2014, NREL/TP-5000-60601,
// Table 3-1). Restoring: the WAMIT .hst (buoyancy and water plane about the origin O on the still
// water line) plus the weight's −m g z_G, which the engine gets from gravity acting at the CG and the
// exact transfer of the hydrostatic moment from O to the CG (linear_hydrostatics.h):
//   heave  C33 = ρ g C̄33 (no weight term),   pitch  C55 = ρ g C̄55 + m g (z_O − z_G).
// Added mass: A(∞) on the left-hand side plus the Cummins memory of B(ω), which together act as A(ω)
// at the oscillation frequency; the closed form therefore uses A(ω_n) (fixed point above) and the
// damped period with ζ from B(ω_n). Pitch is about the CG: A_G = Tᵀ A_O T (wamit_reference_point.h),
// and, surge being free (no lines), the surge–pitch added-mass coupling lowers the pitch inertia to
// I55 + A55 − A15² / (m + A11) (the pitch mode of the free surge–pitch pair).
//
// Published periods (Robertson et al. 2014): heave 17.3 s, pitch 26.8 s, for the FULL system: the
// 5-MW turbine (5.99e5 kg with the tower, its mass 70–90 m above the water) on the platform and the
// three catenary lines. Heave barely depends on either, so it is checked against 17.3 s with the
// issue's 5 %. The turbine roughly doubles the pitch inertia about the system CG and lowers the
// restoring; the platform alone pitches in about 19.3 s. That is not a discrepancy of the engine, so
// pitch is checked against its own closed form, and its distance from 26.8 s is printed, not asserted.

// Measured (zero crossings, 6 cycles, dt = 0.05 s) vs closed form: the time-domain run differs from
// the single-frequency closed form through the kernel's truncation (60 s), its trapezoid sampling at
// dt, B(ω)'s variation over the decaying, slightly non-sinusoidal response, and the crossing
// interpolation. Measured: +0.01 % in heave and pitch; 0.2 % holds those effects with margin and is
// 25 times tighter than the published comparison.
constexpr double kClosedFormTolerance = 0.002;
// The tolerance on the published periods.
constexpr double kPublishedTolerance = 0.05;
constexpr double kPublishedHeave_s = 17.3;
constexpr double kPublishedPitch_s = 26.8;

struct Oc4Data {
  Scenario sc;
  double rho = 0.0, g = 0.0, m = 0.0;
};

Oc4Data LoadOc4() {
  Oc4Data d;
  d.sc = LoadScenarioFile(kOc4);
  d.rho = d.sc.environment.water_density_kg_m3;
  d.g = d.sc.environment.gravity_m_s2;
  d.m = d.sc.hull.mass_kg;
  return d;
}

TEST(OC4Decay, HeavePeriodMatchesClosedFormAndPublished) {
  Oc4Data d = LoadOc4();
  Scenario& sc = d.sc;
  sc.hull.initial_offset_m = Vec3(0, 0, 1.0);  // heave 1 m above the rest pose (= the equilibrium)
  sc.hull.euler_deg = Vec3::Zero();
  const PotentialFlowSpec& pf = sc.hull.potential_flow;
  ASSERT_TRUE(pf.radiation_table);
  const double C33 = pf.hydrostatics_stiffness(2, 2);
  const RadiationTable& rad = *pf.radiation_table;
  // Heave added mass and damping do not change between O and the CG (vertical offset only).
  const Sdof at_w = SolveSdof(d.m, C33, [&](double w, double* A, double* B) {
    Mat6 Am, Bm;
    RadiationCoefficientsAt(rad, w, &Am, &Bm);
    *A = Am(2, 2);
    *B = Bm(2, 2);
  });
  const double T_inf = 2.0 * kPi * std::sqrt((d.m + rad.added_mass_infinite(2, 2)) / C33);

  const Record r = RunFree(sc, 6.3 * at_w.Td);
  std::vector<double> z;
  for (const auto& s : r.hull) z.push_back(s.position.z() - sc.hull.cg_m.z());
  int cycles = 0;
  const double T = ZeroCrossingPeriod(r.t, z, &cycles);
  std::printf("OC4 heave: C33 = %.4e N/m, m = %.4e kg\n", C33, d.m);
  std::printf("  closed form with A33(inf) = %.4e kg:         T = %.3f s\n", rad.added_mass_infinite(2, 2), T_inf);
  std::printf("  closed form with A33(w_n) = %.4e kg (w_n = %.4f rad/s): Tn = %.3f s, zeta = %.4f, Td = %.3f s\n",
              at_w.added, at_w.omega, at_w.Tn, at_w.zeta, at_w.Td);
  std::printf("  measured (%d cycles): T = %.3f s (%+.2f %% vs Td);  published %.1f s (%+.2f %%)\n", cycles, T,
              100.0 * (T / at_w.Td - 1.0), kPublishedHeave_s, 100.0 * (T / kPublishedHeave_s - 1.0));
  ASSERT_GE(cycles, 5);
  EXPECT_NEAR(T / at_w.Td, 1.0, kClosedFormTolerance);
  EXPECT_NEAR(T / kPublishedHeave_s, 1.0, kPublishedTolerance);
  // No mean drift of the equilibrium: the rest pose is the equilibrium (V = m/ρ, see the scenario).
  const double z_mean = std::accumulate(z.begin(), z.end(), 0.0) / z.size();
  EXPECT_LT(std::abs(z_mean), 0.1) << "heave oscillates about " << z_mean << " m, not about the rest pose";
}

TEST(OC4Decay, PitchPeriodMatchesClosedFormPublishedIsTheFullSystem) {
  Oc4Data d = LoadOc4();
  Scenario& sc = d.sc;
  sc.hull.initial_offset_m = Vec3::Zero();
  sc.hull.euler_deg = Vec3(0, 2.0, 0);  // pitch 2 deg about the CG
  const PotentialFlowSpec& pf = sc.hull.potential_flow;
  ASSERT_TRUE(pf.radiation_table);
  const RadiationTable& rad = *pf.radiation_table;
  const Vec3 r_GO = pf.origin_m - sc.hull.cg_m;  // O relative to the CG (upright)
  const double C55 = pf.hydrostatics_stiffness(4, 4) + d.m * d.g * r_GO.z();
  const double I55 = d.m * std::pow(sc.hull.radii_of_gyration_m.y(), 2);
  // Effective pitch added mass about the CG with surge free: A55 − A15² / (m + A11).
  auto pitch_coeffs = [&](const Mat6& A_O, const Mat6& B_O, double* A, double* B) {
    const Mat6 A_G = AddedMassAboutCg(r_GO, A_O), B_G = AddedMassAboutCg(r_GO, B_O);
    *A = A_G(4, 4) - A_G(0, 4) * A_G(0, 4) / (d.m + A_G(0, 0));
    *B = B_G(4, 4);
  };
  const Sdof at_w = SolveSdof(I55, C55, [&](double w, double* A, double* B) {
    Mat6 Am, Bm;
    RadiationCoefficientsAt(rad, w, &Am, &Bm);
    pitch_coeffs(Am, Bm, A, B);
  });
  double A_inf = 0.0, unused = 0.0;
  pitch_coeffs(rad.added_mass_infinite, Mat6::Zero(), &A_inf, &unused);
  const double T_inf = 2.0 * kPi * std::sqrt((I55 + A_inf) / C55);

  const Record r = RunFree(sc, 6.3 * at_w.Td);
  std::vector<double> pitch;
  for (const auto& s : r.hull) pitch.push_back(s.euler.y());
  int cycles = 0;
  const double T = ZeroCrossingPeriod(r.t, pitch, &cycles);
  std::printf("OC4 pitch: C55 = C55_hst + m g (z_O - z_G) = %.4e + %.4e = %.4e N m/rad, I55 = %.4e kg m^2\n",
              pf.hydrostatics_stiffness(4, 4), d.m * d.g * r_GO.z(), C55, I55);
  std::printf("  closed form with A(inf) about the CG, %.4e kg m^2:  T = %.3f s\n", A_inf, T_inf);
  std::printf("  closed form with A(w_n) = %.4e kg m^2 (w_n = %.4f rad/s): Tn = %.3f s, zeta = %.4f, Td = %.3f s\n",
              at_w.added, at_w.omega, at_w.Tn, at_w.zeta, at_w.Td);
  std::printf("  measured (%d cycles): T = %.3f s (%+.2f %% vs Td);  published (full system with turbine and "
              "lines) %.1f s: %+.1f %% -- not asserted, see the comment above\n",
              cycles, T, 100.0 * (T / at_w.Td - 1.0), kPublishedPitch_s, 100.0 * (T / kPublishedPitch_s - 1.0));
  ASSERT_GE(cycles, 5);
  EXPECT_NEAR(T / at_w.Td, 1.0, kClosedFormTolerance);
  // The platform alone must pitch faster than the full system (lighter above the water): a model that
  // came out above 26.8 s would have the restoring or the inertia wrong.
  EXPECT_LT(T, kPublishedPitch_s);
}

// ---- statics through the scenario path ------------------------------------------------------------

// Coupled statics: converged when every residual component is below tolerance × weight (1e-8 here,
// the default); a heave error δz leaves C33 δz of residual, so positions agree to ~1e-8 W / C33 (a few
// 1e-7 m for these hulls). 1e-6 m holds that with margin.
constexpr double kStaticsPosition_m = 1e-6;
constexpr double kStaticsAngle_rad = 1e-7;

TEST(HullStatics, Oc4WithThePublishedVolumeRisesByTheExcessBuoyancy) {
  // V = PtfmVol0 = 13917 m³ (the full system's displacement) under the platform's mass alone: the
  // linear hydrostatics settle where C33 Δz = ρ g V − m g.
  Oc4Data d = LoadOc4();
  Scenario& sc = d.sc;
  sc.hull.initial_offset_m = Vec3::Zero();
  sc.hull.euler_deg = Vec3::Zero();
  sc.hull.hydrostatics.displaced_volume_m3 = 13917.0;
  SerialRunner serial;
  FloatingSystem sys(sc, &serial);
  const CoupledStaticsReport st = sys.SolveStatics();
  ASSERT_TRUE(st.converged) << st.message;
  const double C33 = sc.hull.potential_flow.hydrostatics_stiffness(2, 2);
  const double dz = (d.rho * d.g * 13917.0 - d.m * d.g) / C33;
  std::printf("OC4 statics with V = 13917 m^3: rise %.6f m (closed form %.6f m)\n",
              st.hull.position.z() - sc.hull.cg_m.z(), dz);
  EXPECT_NEAR(st.hull.position.z() - sc.hull.cg_m.z(), dz, kStaticsPosition_m);
  EXPECT_NEAR(st.hull.euler.x(), 0.0, kStaticsAngle_rad);
  // The .hst's small heave–pitch coupling C53 (−154 N/rad, a mesh asymmetry) pitches the risen hull by
  // −C53 Δz / C55, C55 the restoring about the CG (C55_hst − m g z_G): a few 1e-7 rad.
  const Mat6& C = sc.hull.potential_flow.hydrostatics_stiffness;
  const double C55 = C(4, 4) + d.m * d.g * (sc.hull.potential_flow.origin_m.z() - sc.hull.cg_m.z());
  EXPECT_NEAR(st.hull.euler.y(), -C(4, 2) * dz / C55, kStaticsAngle_rad * 0.1);
}

// A freely floating hull of four vertical columns (D = 10 m, at (±30, ±30)) with closed end caps:
// the members' exact hydrostatics put it at the draft its mass implies, d = m / (ρ · 4 · π D²/4).
std::string FourColumnHull(const std::string& hydrostatics, double mass_kg) {
  char mass[64];
  std::snprintf(mass, sizeof mass, "%.17g", mass_kg);
  std::string cols;
  for (const char* xy : {"30, 30", "-30, 30", "-30, -30", "30, -30"})
    cols += std::string("    - {end_a_m: [") + xy + ", -30], end_b_m: [" + xy +
            ", 10], diameter_m: 10, Cd_normal: 0.7, Ca_normal: 1.0, Cd_axial: 1.0, Ca_axial: 0.6, "
            "strip_length_m: 2.0}\n";
  // Member names default to member0..3.
  return "name: four_columns\n"
         "environment: {depth_m: 200, water_density_kg_m3: 1025, gravity_m_s2: 9.81,\n"
         "              current: [{depth_m: 0, speed_m_s: 0.0}]}\n"
         "hull:\n"
         "  mass_kg: " + std::string(mass) + "\n"
         "  cg_m: [0, 0, -10]\n"
         "  initial_offset_m: [0, 0, -3]\n"
         "  radii_of_gyration_m: [30, 30, 35]\n" +
         hydrostatics +
         "  members:\n" + cols +
         "  statics_fixed_dofs: [surge, sway, yaw]\n"
         "analysis: {dt_s: 0.1, duration_s: 10, start: statics}\n";
}

TEST(HullStatics, FreeFloatingMemberHullSettlesAtTheDraftItsMassImplies) {
  const double rho = 1025.0, D = 10.0, draft = 25.0;
  const double mass = rho * 4.0 * kPi * D * D / 4.0 * draft;
  const Scenario sc = LoadScenarioText(FourColumnHull("", mass), "four_columns.yaml", "");
  ASSERT_EQ(ResolvedHydrostaticsModel(sc.hull), HydrostaticsModel::kMembers);
  SerialRunner serial;
  FloatingSystem sys(sc, &serial);
  ASSERT_EQ(sys.hull_build().model_names, (std::vector<std::string>{"gravity", "members"}));
  const CoupledStaticsReport st = sys.SolveStatics();
  ASSERT_TRUE(st.converged) << st.message;
  // Column bottoms are 20 m below the CG (input pose: CG at −10, bottoms at −30): at the draft d the
  // CG is at 20 − d.
  const double z_expected = 20.0 - draft;
  std::printf("four-column hull: CG z = %.9f m (closed form %.9f m) after %d iterations\n", st.hull.position.z(),
              z_expected, st.iterations);
  EXPECT_NEAR(st.hull.position.z(), z_expected, kStaticsPosition_m);
  EXPECT_NEAR(st.hull.euler.x(), 0.0, kStaticsAngle_rad);
  EXPECT_NEAR(st.hull.euler.y(), 0.0, kStaticsAngle_rad);
  // The members' volume at the equilibrium is m/ρ (buoyancy counted once).
  const HullHydrostatics hs = sys.hull_build().members->StillWaterHydrostatics(st.hull);
  EXPECT_NEAR(hs.volume_m3, mass / rho, 1e-9 * mass / rho);
}

// With the CG off the columns' centre the hull trims and heels until the centre of buoyancy is on the
// vertical through the CG with V = m/ρ: the two exact conditions of free-floating equilibrium, checked
// on the members' own submerged geometry at the pose the statics found.
TEST(HullStatics, OffCentreCgHeelsUntilTheBuoyancyIsBelowIt) {
  const double rho = 1025.0, mass = 8.0e6;
  std::string text = FourColumnHull("", mass);
  text.replace(text.find("cg_m: [0, 0, -10]"), std::string("cg_m: [0, 0, -10]").size(), "cg_m: [1.5, -1.0, -10]");
  const Scenario sc = LoadScenarioText(text, "four_columns_offset.yaml", "");
  SerialRunner serial;
  FloatingSystem sys(sc, &serial);
  const CoupledStaticsReport st = sys.SolveStatics();
  ASSERT_TRUE(st.converged) << st.message;
  const HullHydrostatics hs = sys.hull_build().members->StillWaterHydrostatics(st.hull);
  const Vec3 GB = hs.centre_of_buoyancy_m - st.hull.position;
  std::printf("offset CG: roll %.5f deg, pitch %.5f deg; |GB horizontal| = %.2e m; V = %.6f m^3 (m/rho %.6f)\n",
              st.hull.euler.x() / kDegToRad, st.hull.euler.y() / kDegToRad, std::hypot(GB.x(), GB.y()), hs.volume_m3,
              mass / rho);
  EXPECT_GT(std::abs(st.hull.euler.y()), 1e-3) << "the offset must trim the hull for the test to mean anything";
  EXPECT_LT(std::hypot(GB.x(), GB.y()), kStaticsPosition_m);
  EXPECT_NEAR(hs.volume_m3, mass / rho, 1e-9 * mass / rho);
}

TEST(HullStatics, MembersWithLinearHydrostaticsAddNoSecondBuoyancy) {
  // Linear hydrostatics (V = 6000 m³, C33 = ρ g A_wp of the columns) with the same members for their
  // hydrodynamics only: the equilibrium is the LINEAR model's, C33 Δz_O = ρ g V − m g, not the members'
  // draft. Counting the members' buoyancy too would lift the hull by another ~ρ g 4 π D²/4 · 25 m / C33.
  const double rho = 1025.0, g = 9.81, D = 10.0, mass = 6.0e6;
  const double C33 = rho * g * 4.0 * kPi * D * D / 4.0;
  char block[512];
  std::snprintf(block, sizeof block,
                "  hydrostatics_model: linear\n"
                "  hydrostatics:\n"
                "    reference_point_m: [0, 0, 0]\n"
                "    stiffness_diagonal: [0, 0, %.17g, 1.0e10, 1.0e10, 0]\n"
                "    displaced_volume_m3: 6000\n"
                "    buoyancy_centre_m: [0, 0, -12]\n",
                C33);
  const Scenario sc = LoadScenarioText(FourColumnHull(block, mass), "four_columns_linear.yaml", "");
  SerialRunner serial;
  FloatingSystem sys(sc, &serial);
  ASSERT_EQ(sys.hull_build().model_names,
            (std::vector<std::string>{"gravity", "linear_hydrostatics", "members"}));
  const CoupledStaticsReport st = sys.SolveStatics();
  ASSERT_TRUE(st.converged) << st.message;
  const double dz = (rho * g * 6000.0 - mass * g) / C33;  // of O, = of the CG (no rotation)
  EXPECT_NEAR(st.hull.position.z() - sc.hull.cg_m.z(), dz, kStaticsPosition_m);
}

// Mean drift and mean wind in the statics: a hull on a linear surge spring k (given in the linear
// stiffness; pitch, heave, roll, yaw held) in a regular wave and a gusty wind, both along +x. The
// equilibrium offset is (a² D1(ω, 0) + ½ ρ_air U(z_cp)² A_X C_X(0)) / k, with the drift coefficient
// from the .9 table and U the MEAN wind at the centre of pressure: the gust must not enter.
TEST(HullStatics, IncludeTheMeanDriftAndTheMeanWind) {
  const std::string wamit = kSource + "/tests/data/wamit/";
  const double k = 2.0e5, H = 6.0, T = 8.0, U10 = 25.0, A_X = 2500.0, Cx = 0.9, z_cp = 30.0;
  char text[3000];
  std::snprintf(text, sizeof text,
                "name: drift_wind_statics\n"
                "environment:\n"
                "  depth_m: 1800\n"
                "  water_density_kg_m3: 1025\n"
                "  gravity_m_s2: 9.81\n"
                "  waves: {components: [{height_m: %g, period_s: %g, direction_deg: 0}]}\n"
                "  wind: {speed_m_s: %g, reference_height_m: 10, gust: api, seed: 7}\n"
                "hull:\n"
                "  mass_kg: 5.0e7\n"
                "  cg_m: [0, 0, -10]\n"
                "  radii_of_gyration_m: [30, 30, 35]\n"
                "  hydrostatics:\n"
                "    reference_point_m: [0, 0, 0]\n"
                "    stiffness_diagonal: [%g, %g, 1.36e7, 2.0e9, 2.0e9, 1.0e8]\n"
                "    displaced_volume_m3: 48780.487804878045\n"
                "    buoyancy_centre_m: [0, 0, -20]\n"
                "  potential_flow:\n"
                "    drift_file: %ssemisub_jacob2012_restrained.9\n"
                "    origin_m: [0, 0, 0]\n"
                "    drift: newman\n"
                "  wind:\n"
                "    frontal_area_m2: %g\n"
                "    lateral_area_m2: %g\n"
                "    centre_of_pressure_m: [0, 0, %g]\n"
                "    coefficients: [[0, %g, 0, 0], [90, 0, 1.0, 0], [180, -%g, 0, 0], [270, 0, -1.0, 0]]\n"
                "  statics_fixed_dofs: [heave, roll, pitch, yaw]\n"
                "analysis: {dt_s: 0.1, duration_s: 10, ramp_s: 20, start: statics}\n",
                H, T, U10, k, k, wamit.c_str(), A_X, A_X, z_cp, Cx, Cx);
  const Scenario sc = LoadScenarioText(text, "drift_wind.yaml", "");
  const Wind wind(sc.environment.wind);
  ASSERT_GT(std::abs(wind.Gust(0.0)), 0.1) << "the test needs a gust at t = 0 to tell the mean wind from the wind";
  const auto D = LookupMeanDrift(*sc.hull.potential_flow.drift_table, 2.0 * kPi / T, 0.0);
  ASSERT_TRUE(D);
  const double a = H / 2.0;
  const double F_drift = a * a * (*D)(0);
  const double F_wind = 0.5 * sc.environment.wind.air_density_kg_m3 * std::pow(wind.MeanSpeed(z_cp), 2) * A_X * Cx;
  SerialRunner serial;
  FloatingSystem sys(sc, &serial);
  const CoupledStaticsReport st = sys.SolveStatics();
  ASSERT_TRUE(st.converged) << st.message;
  const double x_expected = (F_drift + F_wind) / k;
  std::printf("statics offset %.6f m: drift %.1f N + mean wind %.1f N over k = %.0f N/m -> %.6f m\n",
              st.hull.position.x(), F_drift, F_wind, k, x_expected);
  ASSERT_GT(F_drift, 0.05 * F_wind) << "both loads must matter for the test to see each";
  EXPECT_NEAR(st.hull.position.x(), x_expected, kStaticsPosition_m);

  // The run starts from that equilibrium: the drift's mean is held at full scale from t = 0 (waves
  // still ramped to 0), so the load the hull feels at t = 0 is the statics' one.
  ASSERT_NE(sys.hull_build().drift, nullptr);
  EXPECT_TRUE(sys.hull_build().drift->hold_mean());
  LoadContext start;
  start.scale = {0.0, 1.0};
  HullLoads with;
  sys.hull_build().drift->Add(st.hull, start, with);
  EXPECT_NEAR(with.force.x(), F_drift, 1e-9 * F_drift);
}

// The held-mean drift F = D̄ + s² (F_Newman(t) − D̄): D̄ at s = 0, the Newman load at s = 1, and the
// plain (not held) drift s² F_Newman; exact algebra, so round-off tolerances.
TEST(HullStatics, HeldMeanDriftRampsOnlyItsOscillatingPart) {
  const MeanDriftTable table = ReadWamitMeanDrift(kSource + "/tests/data/wamit/semisub_jacob2012_restrained.9",
                                                  WamitScaling{1.0, 1025.0, 9.81});
  std::vector<WaveComponentSpec> spec = {{4.0, 9.0, 0.0, 0.0}, {3.0, 12.0, 0.0, 40.0}};
  const AiryWaves waves(1800.0, 9.81, spec, Stretching::kVertical);
  WaveDrift held(table, waves.components(), DriftMode::kNewman, Vec3::Zero(), 0.0, 0.0, true);
  WaveDrift plain(table, waves.components(), DriftMode::kNewman, Vec3::Zero(), 0.0, 0.0, false);
  RigidBodyState s;
  const double t = 13.7;
  const Vec6 N = plain.LoadAtReference(t), mean = plain.mean_load();
  for (double sw : {0.0, 0.5, 1.0}) {
    LoadContext c;
    c.t_s = t;
    c.scale = {sw, 1.0};
    HullLoads h, p;
    held.Add(s, c, h);
    plain.Add(s, c, p);
    const double scale = 1e-12 * N.head<3>().norm();
    EXPECT_NEAR(h.force.x(), mean(0) + sw * sw * (N(0) - mean(0)), scale) << sw;
    EXPECT_NEAR(p.force.x(), sw * sw * N(0), scale) << sw;
  }
}

// ---- model selection and wiring ---------------------------------------------------------------------

// With potential flow giving the first-order hydrodynamics, the members give only their viscous drag:
// no added mass, no Froude–Krylov. A vertical column (D = 6 m, 20 m submerged) moving at v = 2 m/s
// through still water has the drag −½ ρ Cd D l |v| v and nothing else (the caps see only axial flow).
TEST(HullModels, MembersGiveDragOnlyBesidePotentialFlow) {
  const std::string text =
      "name: hybrid\n"
      "environment: {depth_m: 200, water_density_kg_m3: 1025, gravity_m_s2: 9.81}\n"
      "hull:\n"
      "  mass_kg: 1.3473e7\n"
      "  cg_m: [0, 0, -13.46]\n"
      "  radii_of_gyration_m: [22.5, 22.5, 30.2]\n"
      "  hydrostatics:\n"
      "    displaced_volume_m3: 13144.39\n"
      "    buoyancy_centre_m: [0, 0, -13.15]\n"
      "  members: [{end_a_m: [0, 0, -20], end_b_m: [0, 0, 10], diameter_m: 6, Cd_normal: 0.8, strips: 30}]\n"
      "  potential_flow:\n"
      "    radiation_file: " + kSource + "/tests/data/wamit/marin_semi.1\n"
      "    hydrostatics_file: " + kSource + "/tests/data/wamit/marin_semi.hst\n"
      "    origin_m: [0, 0, 0]\n"
      "    radiation: {model: constant, frequency_rad_s: 0.4}\n"
      "analysis: {dt_s: 0.05}\n";
  const Scenario sc = LoadScenarioText(text, "hybrid.yaml", "");
  EXPECT_EQ(HullMemberParts(sc.hull), MorisonParts::kDrag);
  SerialRunner serial;
  FloatingSystem sys(sc, &serial);
  EXPECT_EQ(sys.hull_build().model_names,
            (std::vector<std::string>{"gravity", "linear_hydrostatics", "members", "radiation_constant"}));
  RigidBodyState s = InitialHullState(sc.hull);
  s.velocity = Vec3(2.0, 0.0, 0.0);
  HullLoads loads;
  sys.hull_build().members->Add(s, LoadContext{}, loads);
  const double drag = -0.5 * 1025.0 * 0.8 * 6.0 * 20.0 * 2.0 * 2.0;
  EXPECT_NEAR(loads.force.x(), drag, 1e-9 * std::abs(drag));
  EXPECT_NEAR(loads.force.z(), 0.0, 1e-9 * std::abs(drag));
  EXPECT_EQ(loads.added_mass, Mat6::Zero());
  // RadiationCoefficientsAt is linear between rows: at the midpoint of two rows, their mean.
  const RadiationTable& rad = *sc.hull.potential_flow.radiation_table;
  const auto& om = rad.omega_rad_s;
  const std::size_t i = std::upper_bound(om.begin(), om.end(), 0.4) - om.begin() - 1;
  Mat6 A, B;
  RadiationCoefficientsAt(rad, 0.5 * (rad.omega_rad_s[i] + rad.omega_rad_s[i + 1]), &A, &B);
  const Mat6 mean_A = 0.5 * (rad.added_mass[i] + rad.added_mass[i + 1]);
  const Mat6 mean_B = 0.5 * (rad.damping[i] + rad.damping[i + 1]);
  EXPECT_LT((A - mean_A).cwiseAbs().maxCoeff(), 1e-12 * mean_A.cwiseAbs().maxCoeff());
  EXPECT_LT((B - mean_B).cwiseAbs().maxCoeff(), 1e-12 * mean_B.cwiseAbs().maxCoeff());
}

// Excitation wired with the WAMIT origin's horizontal position as the phase reference: for one regular
// component η = a cos(k x − ω t + φ), the load about O is Re{a e^{−i(k x_O + φ)} X(ω, β) e^{iωt}}
// (wave_excitation.h). The hull model's force is that at a time t (CG moved off O so a wrong
// reference would show).
TEST(HullModels, ExcitationTakesThePhaseAtTheWamitOrigin) {
  const double H = 3.0, T = 11.0, phase_deg = 30.0;
  char text[2000];
  std::snprintf(text, sizeof text,
                "name: excitation\n"
                "environment:\n"
                "  depth_m: 2000\n"
                "  gravity_m_s2: 9.80665\n"
                "  waves: {components: [{height_m: %g, period_s: %g, direction_deg: 0, phase_deg: %g}]}\n"
                "hull:\n"
                "  mass_kg: 1.3473e7\n"
                "  cg_m: [40, 5, -13.46]\n"
                "  radii_of_gyration_m: [22.5, 22.5, 30.2]\n"
                "  hydrostatics_model: none\n"
                "  potential_flow:\n"
                "    excitation_file: %s/tests/data/wamit/marin_semi_hams.3\n"
                "    origin_m: [40, 5, 0]\n"
                "analysis: {dt_s: 0.05, ramp_s: 0}\n",
                H, T, phase_deg, kSource.c_str());
  const Scenario sc = LoadScenarioText(text, "excitation.yaml", "");
  SerialRunner serial;
  FloatingSystem sys(sc, &serial);
  ASSERT_EQ(sys.hull_build().model_names, (std::vector<std::string>{"gravity", "wave_excitation"}));
  const AiryComponent& c = static_cast<const Ocean&>(sys.fluid()).waves().components()[0];
  const auto X = LookupExcitation(*sc.hull.potential_flow.excitation_table, c.omega_rad_s, 0.0);
  ASSERT_TRUE(X);
  const double t = 7.3;
  const std::complex<double> A =
      (H / 2) * std::exp(std::complex<double>(0.0, -(c.kx_rad_m * 40.0 + c.ky_rad_m * 5.0 + phase_deg * kDegToRad)));
  const std::complex<double> e = std::exp(std::complex<double>(0.0, c.omega_rad_s * t));
  LoadContext ctx;
  ctx.t_s = t;
  HullLoads loads;
  sys.hull_model().Loads(InitialHullState(sc.hull), ctx, &loads);
  const double Fx = std::real(A * (*X)(0) * e), Fz = std::real(A * (*X)(2) * e);
  const double W = sc.hull.mass_kg * 9.80665;
  EXPECT_NEAR(loads.force.x(), Fx, 1e-9 * std::abs((*X)(0)) * H);
  EXPECT_NEAR(loads.force.z() + W, Fz, 1e-9 * W);
}

// ---- prescribed hull motion -------------------------------------------------------------------------

// A hull surging A sin(2π t/T) with one chain, against the same chain with its top given the same
// motion (top_motion): the fairlead follows the hull exactly at every step, and the top tension
// follows the lines-only run. They differ only by the top ACCELERATION the line sees at the step end
// (the second derivative of FairleadMotion's cubic Hermite between the step ends vs the exact
// sinusoid's), O(dt²) of the top acceleration: measured 0.22 N over a tension range of 1.5e5 N
// (1.5e-6 of it); 1e-5 of the range keeps a margin without hiding a wrong fairlead or a lag.
constexpr double kPrescribedTensionTolerance = 1e-5;
constexpr double kFairleadTolerance_m = 1e-9;

std::string ChainScenario(const std::string& hull_or_motion, bool hull) {
  return "name: prescribed\n"
         "environment: {depth_m: 100}\n"
         "line_types:\n"
         "  - {name: chain, diameter_m: 0.1, submerged_weight_N_m: 1300, mass_per_length_kg_m: 150, EA_N: 6.0e8,"
         " Cdn: 2.4, Cdt: 1.15, Can: 1.0, Cat: 0.5}\n"
         "lines:\n"
         "  - name: west\n"
         "    anchor: [-500, 0, -100]\n"
         "    top: [0, 0, -10]\n"
         "    segments: [{type: chain, length_m: 540, element_length_m: 20}]\n" +
         (hull ? std::string() : hull_or_motion) + (hull ? hull_or_motion : std::string()) +
         "analysis: {dt_s: 0.05, duration_s: 20, ramp_s: 5, start: statics" +
         (hull ? std::string(", coupling: {type: wkc}") : std::string(", coupling: {type: none}")) + "}\n";
}

TEST(PrescribedHull, LinesFollowTheHullAsLinesWithThatTopMotion) {
  const std::string hull =
      "hull:\n"
      "  mass_kg: 1.0e7\n"
      "  cg_m: [-20, 0, -5]\n"
      "  radii_of_gyration_m: [20, 20, 25]\n"
      "  prescribed_motion:\n"
      "    sinusoids: [{dof: surge, amplitude_m: 3, period_s: 12}]\n";
  const std::string motion = "    top_motion: {sinusoids: [{dof: x, amplitude_m: 3, period_s: 12}]}\n";
  const Scenario with_hull = LoadScenarioText(ChainScenario(hull, true), "prescribed_hull.yaml", "");
  const Scenario lines_only = LoadScenarioText(ChainScenario(motion, false), "top_motion.yaml", "");
  ASSERT_TRUE(with_hull.hull.prescribed_motion.present);

  SerialRunner serial;
  FloatingSystem sys(with_hull, &serial);
  ASSERT_TRUE(sys.prescribed());
  const CoupledStaticsReport st = sys.SolveStatics();
  ASSERT_TRUE(st.converged) << st.message;
  sys.StartDynamics();
  LineAnalysis ref(lines_only);
  ASSERT_TRUE(ref.SolveStatics(0).result.converged);
  ASSERT_TRUE(ref.StartDynamics(0));

  const double dt = with_hull.analysis.dt_s;
  double max_dT = 0.0, T_min = 1e300, T_max = 0.0, max_fairlead = 0.0, max_state = 0.0;
  PrescribedHullMotion motion_ref(HullPrescribedMotion(with_hull.hull, with_hull.analysis.ramp_s));
  for (int n = 1; n <= 400; ++n) {
    ASSERT_TRUE(sys.Step(dt).ok) << n;
    ASSERT_TRUE(ref.StepLine(0, dt).ok()) << n;
    const RigidBodyState s = sys.hull_state();
    const RigidBodyState e = motion_ref.StateAt(sys.time());
    max_state = std::max({max_state, (s.position - e.position).norm(), (s.velocity - e.velocity).norm()});
    const Vec3 fairlead = BodyPointPosition(s, sys.fairleads_body()[0]);
    max_fairlead = std::max(max_fairlead, (sys.line(0).positions().back() - fairlead).norm());
    const double T1 = sys.line(0).top_force().norm(), T2 = ref.solver(0).top_force().norm();
    max_dT = std::max(max_dT, std::abs(T1 - T2));
    T_min = std::min(T_min, T2);
    T_max = std::max(T_max, T2);
  }
  std::printf("prescribed hull vs top motion: max |dT| = %.3f N over a tension range %.1f .. %.1f N\n", max_dT,
              T_min, T_max);
  EXPECT_EQ(max_state, 0.0);
  EXPECT_LT(max_fairlead, kFairleadTolerance_m);
  ASSERT_GT(T_max - T_min, 1e3) << "the motion must load the line";
  EXPECT_LT(max_dT, kPrescribedTensionTolerance * (T_max - T_min));
}

// A prescribed-motion table (CSV, angles in degrees) is hit exactly at its rows, converted to radians,
// on top of the mean pose; with the ramp off the motion is the table itself.
TEST(PrescribedHull, TableRowsAreHitWithAnglesInDegrees) {
  const std::string text =
      "name: table\n"
      "hull:\n"
      "  mass_kg: 1.0e7\n"
      "  cg_m: [0, 0, -5]\n"
      "  radii_of_gyration_m: [20, 20, 25]\n"
      "  prescribed_motion:\n"
      "    mean_position_m: [1, 2, -4]\n"
      "    table_csv: prescribed_hull_motion.csv\n"
      "    ramp: false\n";
  const Scenario sc = LoadScenarioText(text, kSource + "/tests/data/cli/table.yaml", kSource + "/tests/data/cli");
  ASSERT_EQ(sc.hull.prescribed_motion.table_t_s.size(), 3u);
  const PrescribedHullMotion m(HullPrescribedMotion(sc.hull, sc.analysis.ramp_s));
  const RigidBodyState s = m.StateAt(5.0);
  EXPECT_LT((s.position - Vec3(2.0, 1.5, -3.8)).norm(), 1e-12);
  EXPECT_LT((s.euler - Vec3(1.0, -2.0, 3.0) * kDegToRad).norm(), 1e-15);
}

// ---- loader ---------------------------------------------------------------------------------------

TEST(HullLoader, EveryBadHullValueIsReportedWithItsLine) {
  const std::string file = kSource + "/tests/data/cli/bad_hull_models.yaml";
  const std::vector<InputProblem> ps = ProblemsOfFile(file);
  // path -> line in bad_hull_models.yaml (0: the problem is in another file, checked below)
  const std::vector<std::pair<std::string, int>> expected = {
      {"hull.initial_offset_m", 8},
      {"hull.hydrostatics_model", 10},
      {"hull.members[0].diameter_m", 15},
      {"hull.members[0].Cd_normal", 16},
      {"hull.members[1].end_b_m", 17},
      {"hull.members[1].strip_length_m", 17},
      {"hull.members[2].name", 18},
      {"hull.members[2].buoyancy", 18},
      {"hull.potential_flow.origin_m", 20},
      {"hull.potential_flow.excitation_file", 22},
      {"hull.potential_flow.drift_file", 23},
      {"hull.potential_flow.radiation.model", 24},
      {"hull.potential_flow.drift", 25},
      {"hull.wind.centre_of_pressure_m", 27},
      {"hull.wind.frontal_area_m2", 27},
      {"hull.wind.coefficients", 32},
      {"hull.prescribed_motion.sinusoids[0].dof", 36},
      {"hull.prescribed_motion.sinusoids[1].amplitude_m", 37},
      {"hull.prescribed_motion.sinusoids[1].amplitude_deg", 37},
      {"hull.prescribed_motion.sinusoids[1].period_s", 37},
      {"hull.prescribed_motion", 34},
  };
  for (const auto& [path, line] : expected) {
    const InputProblem* p = Find(ps, path);
    ASSERT_NE(p, nullptr) << path << " not reported; got:\n" << All(ps);
    EXPECT_EQ(p->line, line) << p->ToString();
    EXPECT_EQ(p->file, file) << p->ToString();
  }
  // The broken WAMIT file's own problems, with its name and lines, under the key that named it.
  int in_wamit = 0;
  for (const auto& p : ps)
    if (p.file.find("bad_radiation.1") != std::string::npos) {
      ++in_wamit;
      EXPECT_EQ(p.path, "hull.potential_flow.radiation_file") << p.ToString();
      EXPECT_GT(p.line, 0) << p.ToString();
    }
  EXPECT_GE(in_wamit, 2) << All(ps);
  // ... and the YAML problems come first, in line order (the file's own reading order).
  EXPECT_EQ(ps.front().file, file);
}

// The excitation and drift tables must cover every wave heading of the environment (the semisub's
// are computed for 0..90 deg only); a CSV drift file needs its case; both reported at load.
TEST(HullLoader, TablesMustCoverTheWaveHeadings) {
  const std::string w = kSource + "/tests/data/wamit/";
  const std::string text =
      "name: headings\n"
      "environment:\n"
      "  gravity_m_s2: 9.80665\n"
      "  waves: {components: [{height_m: 2, period_s: 9, direction_deg: 45},\n"
      "                       {height_m: 2, period_s: 9, direction_deg: 135}]}\n"
      "hull:\n"
      "  mass_kg: 5.0e7\n"
      "  cg_m: [0, 0, -10]\n"
      "  radii_of_gyration_m: [30, 30, 35]\n"
      "  hydrostatics_model: none\n"
      "  potential_flow:\n"
      "    excitation_file: " + w + "semisub_jacob2012.3\n"
      "    drift_file: " + w + "semisub_jacob2012_meandrift.csv\n"
      "    origin_m: [0, 0, 0]\n";
  std::vector<InputProblem> ps;
  try {
    LoadScenarioText(text, "headings.yaml", "");
    ADD_FAILURE() << "expected an InputError";
  } catch (const InputError& e) {
    ps = e.problems();
  }
  const InputProblem* ex = Find(ps, "hull.potential_flow.excitation_file");
  ASSERT_NE(ex, nullptr) << All(ps);
  EXPECT_NE(ex->message.find("135 deg of environment.waves.components[1]"), std::string::npos) << ex->ToString();
  EXPECT_EQ(ex->line, 12);
  EXPECT_EQ(std::count_if(ps.begin(), ps.end(), [](const InputProblem& p) {
              return p.path == "hull.potential_flow.excitation_file";
            }),
            1)
      << "45 deg is inside the table: only the 135 deg component is reported\n" << All(ps);
  ASSERT_NE(Find(ps, "hull.potential_flow.drift_csv_case"), nullptr) << All(ps);
}

TEST(HullLoader, ExpandedScenarioLoadsBackToTheSameText) {
  for (const std::string& text :
       {ExpandedScenarioYaml(LoadScenarioFile(kOc4)),
        ExpandedScenarioYaml(LoadScenarioText(FourColumnHull("", 8.0e6), "four.yaml", "")),
        ExpandedScenarioYaml(LoadScenarioText(
            ChainScenario("hull:\n  mass_kg: 1.0e7\n  cg_m: [-20, 0, -5]\n  radii_of_gyration_m: [20, 20, 25]\n"
                          "  wind: {frontal_area_m2: 10, lateral_area_m2: 20, centre_of_pressure_m: [0, 0, 20],\n"
                          "         coefficients: [[0, 1, 0, 0], [180, -1, 0, 0.1]]}\n"
                          "  prescribed_motion:\n    sinusoids: [{dof: pitch, amplitude_deg: 2, period_s: 12}]\n",
                          true),
            "p.yaml", ""))}) {
    const Scenario again = LoadScenarioText(text, "expanded.yaml", "");
    EXPECT_EQ(ExpandedScenarioYaml(again), text);
  }
}

TEST(HullLoader, MembersAreFixedInTheBodyAtTheInputPose) {
  // cg (1, 2, −10), euler (5°, −3°, 30°): X = A(θ0) (x − cg) for each end point.
  const std::string text =
      "name: pose\n"
      "hull:\n"
      "  mass_kg: 1.0e6\n"
      "  cg_m: [1, 2, -10]\n"
      "  euler_deg: [5, -3, 30]\n"
      "  radii_of_gyration_m: [10, 10, 10]\n"
      "  hydrostatics_model: none\n"
      "  members: [{end_a_m: [3, 4, -20], end_b_m: [-2, 7, 5], diameter_m: 2, strips: 7}]\n";
  const Scenario sc = LoadScenarioText(text, "pose.yaml", "");
  const std::vector<HullMemberSpec> m = HullMembersInBody(sc.hull);
  ASSERT_EQ(m.size(), 1u);
  const Mat3 A = GlobalToBody(Vec3(5, -3, 30) * kDegToRad);
  EXPECT_LT((m[0].end_a_body_m - A * Vec3(2, 2, -10)).norm(), 1e-12);
  EXPECT_LT((m[0].end_b_body_m - A * Vec3(-3, 5, 15)).norm(), 1e-12);
  EXPECT_EQ(m[0].strips, 7);
  // And back: at the input pose the body point is where the user put it.
  RigidBodyState s;
  s.position = sc.hull.cg_m;
  s.euler = sc.hull.euler_deg * kDegToRad;
  EXPECT_LT((BodyPointPosition(s, m[0].end_b_body_m) - Vec3(-2, 7, 5)).norm(), 1e-12);
}

}  // namespace
}  // namespace fps::engine

// ---- mass_kg: balance ---------------------------------------------------------------------------

namespace fps::engine {
namespace {

std::string ReadText(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  std::string s;
  if (!f) return s;
  char buf[4096];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, f)) > 0;) s.append(buf, n);
  std::fclose(f);
  return s;
}

// The defining property: with the balanced mass the coupled statics leave the hull at the draft it
// was given (its CG height unchanged), and the mass equals the buoyancy ρV less the lines' static
// vertical pull at that pose divided by g (checked against the lines solved on their own there).
TEST(MassBalance, HullFloatsAtItsGivenDraftWithTheLines) {
  // The moored-hull decay case: linear hydrostatics, four slack chains, CG on the centre of buoyancy's
  // vertical; surge held (it is the decay DOF there), everything else free.
  std::string text = ReadText(kSource + "/scenarios/verification/moored_hull_decay.yaml");
  const std::string mass_line = "mass_kg: 2.0e7";
  ASSERT_NE(text.find(mass_line), std::string::npos);
  text.replace(text.find(mass_line), mass_line.size(), "mass_kg: balance");
  const Scenario sc = LoadScenarioText(text, "balanced.yaml", kSource + "/scenarios/verification");
  ASSERT_TRUE(sc.hull.mass_balance);
  SerialRunner serial;
  FloatingSystem sys(sc, &serial);
  const double rho = sc.environment.water_density_kg_m3, g = sc.environment.gravity_m_s2;
  // Independent: the lines alone at the rest pose (here the initial pose: no offset, no heel).
  double Fz = 0.0;
  for (const LineStaticsReport& r : sys.SolveLineStatics()) {
    ASSERT_TRUE(r.result.converged) << r.name;
    Fz += r.top_force_N.z();
  }
  ASSERT_LT(Fz, 0.0);  // the chains pull the hull down
  const double expected = (rho * g * sc.hull.hydrostatics.displaced_volume_m3 + Fz) / g;
  // Both sides come from the same converged line statics (tolerance 1e-8 of the line weight):
  // agreement to 1e-9 of the mass.
  constexpr double kMassTol = 1e-9;
  EXPECT_NEAR(sys.hull_mass_kg() / expected, 1.0, kMassTol) << sys.hull_mass_kg() << " vs " << expected;
  const CoupledStaticsReport st = sys.SolveStatics();
  ASSERT_TRUE(st.converged) << st.message;
  // The statics converge to 1e-8 of the weight: a heave residual of 1e-8 W over C33 = 1.5e7 N/m is
  // ~1e-4 m; 1 mm is asked.
  constexpr double kDraftTol_m = 1e-3;
  EXPECT_NEAR(st.hull.position.z(), sc.hull.cg_m.z(), kDraftTol_m);
  // Without balance (the scenario's own 2.0e7 kg, heavier), the same statics sink it measurably
  // (measured: 56 mm), so the check above can fail.
  const Scenario heavy = LoadScenarioFile(kSource + "/scenarios/verification/moored_hull_decay.yaml");
  FloatingSystem sys2(heavy, &serial);
  const CoupledStaticsReport st2 = sys2.SolveStatics();
  ASSERT_TRUE(st2.converged) << st2.message;
  EXPECT_GT(std::abs(st2.hull.position.z() - sc.hull.cg_m.z()), 10 * kDraftTol_m);
  // The expanded scenario keeps the word, not a number.
  EXPECT_NE(ExpandedScenarioYaml(sc).find("mass_kg: balance"), std::string::npos);
}

TEST(MassBalance, AHullThatCannotCarryItsLinesIsAnInputError) {
  std::string text = ReadText(kSource + "/scenarios/verification/moored_hull_decay.yaml");
  text.replace(text.find("mass_kg: 2.0e7"), 14, "mass_kg: balance");
  const std::string vol = "displaced_volume_m3: 19512.195121951219";
  ASSERT_NE(text.find(vol), std::string::npos);
  text.replace(text.find(vol), vol.size(), "displaced_volume_m3: 1.0");  // 1 m³ cannot hold four chains
  const Scenario sc = LoadScenarioText(text, "sinking.yaml", kSource + "/scenarios/verification");
  SerialRunner serial;
  try {
    FloatingSystem sys(sc, &serial);
    ADD_FAILURE() << "accepted a hull that cannot float";
  } catch (const InputError& e) {
    ASSERT_EQ(e.problems().size(), 1u);
    EXPECT_EQ(e.problems()[0].path, "hull.mass_kg");
    EXPECT_NE(e.problems()[0].message.find("cannot float"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace fps::engine

// ---- Coupling options from the scenario: per-line dt_s, StC connection elements, seabed smoothing --

namespace fps::engine {
namespace {

std::string DecayWith(const std::string& chain1_extra, const std::string& coupling) {
  std::string text = ReadText(kSource + "/scenarios/verification/moored_hull_decay.yaml");
  const std::string seg1 = "segments: [{type: chain, length_m: 800, element_length_m: 25}]}";
  const auto at = text.find(seg1);  // chain1's line
  if (!chain1_extra.empty()) text.replace(at + seg1.size() - 1, 1, ", " + chain1_extra + "}");
  const std::string cpl = "coupling: {type: wkc, line_substeps: 1}";
  text.replace(text.find(cpl), cpl.size(), "coupling: " + coupling);
  return text;
}

TEST(CouplingOptions, PerLineTimeStepsAndConnectionsAreReadCheckedAndWrittenBack) {
  const std::string dir = kSource + "/scenarios/verification";
  const Scenario a = LoadScenarioText(DecayWith("dt_s: 0.025", "{type: wkc}"), "a.yaml", dir);
  EXPECT_EQ(a.lines[0].dt_s, 0.025);
  EXPECT_EQ(a.lines[1].dt_s, 0.0);
  const Scenario again = LoadScenarioText(ExpandedScenarioYaml(a), "e.yaml", dir);
  EXPECT_EQ(again.lines[0].dt_s, 0.025);
  EXPECT_EQ(ScenarioHash(a), ScenarioHash(again));
  SerialRunner serial;
  FloatingSystem sys(a, &serial);
  sys.StartDynamics();
  ASSERT_NE(sys.weak(), nullptr);
  EXPECT_EQ(sys.weak()->substeps(), (std::vector<int>{4, 1, 1, 1}));  // 0.1 s hull step / 0.025 s
  const Scenario c = LoadScenarioText(
      DecayWith("", "{type: stc-condensed, connection: stiff_element, connection_stiffness_factor: 100}"), "c.yaml",
      dir);
  EXPECT_EQ(c.analysis.coupling.connection, ConnectionKind::kStiffElement);
  EXPECT_EQ(c.analysis.coupling.connection_stiffness_factor, 100.0);
  FloatingSystem stc(c, &serial);
  stc.StartDynamics();
  ASSERT_NE(stc.strong(), nullptr);
  EXPECT_GT(stc.strong()->connection_stiffness(0), 0.0);  // a spring, not the constraint (0)
  EXPECT_TRUE(stc.Step(0.1).ok);
}

TEST(CouplingOptions, BadPerLineStepsAreReportedWithTheirLines) {
  const std::string dir = kSource + "/scenarios/verification";
  for (const auto& [extra, coupling, what] :
       {std::tuple<std::string, std::string, std::string>{"dt_s: 0.03", "{type: wkc}", "divide"},
        {"dt_s: 0.05", "{type: stc-global}", "coupling.type wkc"}}) {
    try {
      LoadScenarioText(DecayWith(extra, coupling), "bad.yaml", dir);
      ADD_FAILURE() << "accepted " << extra << " with " << coupling;
    } catch (const InputError& e) {
      ASSERT_EQ(e.problems().size(), 1u) << e.what();
      EXPECT_EQ(e.problems()[0].path, "lines[0].dt_s") << e.what();
      EXPECT_GT(e.problems()[0].line, 0) << e.what();
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  }
}

// analysis.coupling.line_iterations (StcOptions::line_iterations): read, written back, a negative
// count refused at its line.
TEST(CouplingOptions, LineIterationsAreReadAndANegativeCountIsReported) {
  const std::string dir = kSource + "/scenarios/verification";
  const Scenario dflt = LoadScenarioText(DecayWith("", "{type: stc-condensed}"), "d.yaml", dir);
  EXPECT_EQ(dflt.analysis.coupling.line_iterations, 2);
  const Scenario a = LoadScenarioText(DecayWith("", "{type: stc-condensed, line_iterations: 5}"), "a.yaml", dir);
  EXPECT_EQ(a.analysis.coupling.line_iterations, 5);
  const Scenario again = LoadScenarioText(ExpandedScenarioYaml(a), "e.yaml", dir);
  EXPECT_EQ(again.analysis.coupling.line_iterations, 5);
  EXPECT_EQ(ScenarioHash(a), ScenarioHash(again));
  try {
    LoadScenarioText(DecayWith("", "{type: stc-condensed, line_iterations: -1}"), "bad.yaml", dir);
    ADD_FAILURE() << "accepted line_iterations: -1";
  } catch (const InputError& e) {
    ASSERT_EQ(e.problems().size(), 1u) << e.what();
    EXPECT_EQ(e.problems()[0].path, "analysis.coupling.line_iterations") << e.what();
    EXPECT_GT(e.problems()[0].line, 0) << e.what();
    EXPECT_NE(std::string(e.what()).find(">= 0"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace fps::engine
