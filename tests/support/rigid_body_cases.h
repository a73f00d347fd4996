#pragma once
// Analytic rigid-body cases shared by the hull tests:
//
//   TorqueFreeBody     asymmetric body, I = diag(1, 2, 3)·1e9 kg m², no loads: kinetic energy and the
//                      global angular-momentum vector are invariants of the exact motion.
//   Oc4LikeFloater     OC4-DeepCwind-like mass, inertia, added mass and hydrostatics (OpenFAST r-test
//                      data in the shared data/oc4-semi; A_wp of the Jacob et al. 2012 semisub), for
//                      free-decay periods 2π √((m + A) / C).
//
// plus a RigidBodyLoads that sums HullLoadModels with a constant added mass, and the period of a
// sampled oscillation from its upward zero crossings.
#include <utility>
#include <vector>

#include "engine/hull/hull_types.h"
#include "engine/hull/linear_hydrostatics.h"
#include "engine/hull/rigid_body.h"

namespace fps::test {

// ---- Torque-free body -----------------------------------------------------------------------------
engine::RigidBodyProperties TorqueFreeBody();

// Initial state with body angular velocity omega_body and Euler angles chosen so that the angular
// momentum I ω points along global +z (then sin(pitch) = −L_body,x / |L|, so the pitch stays small
// while the body tumbles about its major axis). Position and velocity zero.
engine::RigidBodyState TorqueFreeInitialState(const engine::RigidBodyProperties& p, const Vec3& omega_body);

// No loads at all.
class NoLoads final : public engine::RigidBodyLoads {
 public:
  void Evaluate(const engine::RigidBodyState&, double, engine::HullLoads& out) override { out.Clear(); }
};

// Sum of HullLoadModels (not owned) plus a constant added mass (global, about the CG). Full-load
// context (no ramp): hydrostatics and gravity are never ramped.
class ModelSumLoads final : public engine::RigidBodyLoads {
 public:
  ModelSumLoads(std::vector<engine::HullLoadModel*> models, const Mat6& added_mass)
      : models_(std::move(models)), added_mass_(added_mass) {}
  void Evaluate(const engine::RigidBodyState& s, double t_s, engine::HullLoads& out) override;

 private:
  std::vector<engine::HullLoadModel*> models_;
  Mat6 added_mass_;
};

// ---- OC4-like floater -----------------------------------------------------------------------------
inline constexpr double kOc4Rho_kg_m3 = 1025.0;
inline constexpr double kOc4G_m_s2 = 9.80665;
inline constexpr double kOc4Mass_kg = 1.3473e7;        // OC4 steel + ballast (data/oc4-semi README)
inline constexpr double kOc4Awp_m2 = 1351.349;          // water plane (Jacob et al. semisub .hst C33)
inline constexpr double kOc4A33_kg = 30232.0 * kOc4Rho_kg_m3;
inline constexpr double kOc4A11_kg = 6329.164 * kOc4Rho_kg_m3;   // marin_semi.1 A11(∞)/ρ
inline constexpr double kOc4A55_kg_m2 = 7.03552e6 * kOc4Rho_kg_m3;  // marin_semi.1 A55(∞)/ρ
inline constexpr double kOc4Iyy_kg_m2 = 6.827e9;        // pitch inertia about the CG (OC4 definition)
inline constexpr double kOc4Izz_kg_m2 = 1.226e10;
inline constexpr double kOc4CgBelowSwl_m = 13.46;       // CG depth below the still-water line
inline constexpr double kOc4C55Hst_m4 = -37875.27;      // marin_semi.hst C̄55: buoyancy-only, about O
inline constexpr double kOc4SurgeStiffness_N_m = 7.08e4;  // linearised mooring K11 (NREL/TP-5000-60601)

engine::RigidBodyProperties Oc4LikeBody();
// Displaced volume making buoyancy equal to weight: V = m / ρ.
double Oc4LikeVolume_m3();
// WAMIT-style hydrostatics about O on the still-water line above the CG, O at the global origin at
// rest; C33 = ρ g A_wp, C44 = C55 = ρ g C̄55 (buoyancy only), COB directly above the CG.
engine::WamitHydrostatics Oc4LikeWamit();

// ---- Period measurement ---------------------------------------------------------------------------
// Times where y − level crosses zero upwards, by linear interpolation between samples.
std::vector<double> UpwardCrossings(const std::vector<double>& t, const std::vector<double>& y, double level);
// Mean spacing of successive crossings (needs at least two).
double MeanPeriod(const std::vector<double>& crossings);

}  // namespace fps::test
