#pragma once
// Scenario data for the hull and the coupled analysis (part of scenario.h's Scenario). SI units;
// angles in degrees only in *_deg fields. The keys, their defaults and conventions are documented in
// scenarios/README.md (## hull).
//
// Three poses are named below:
//   REST pose     the hull upright (zero Euler angles) with its CG at cg_m: the pose the hydrostatic
//                 restoring pulls towards, and the mean position of the potential-flow coefficients;
//   INPUT pose    CG at cg_m with the attitude euler_deg: body-fixed points given globally (line tops,
//                 member end points, the wind centre of pressure) are at this pose, X = A(θ0)(x − cg_m);
//   INITIAL pose  the input pose translated by initial_offset_m: where the run (or the statics) starts.
#include <memory>
#include <string>
#include <vector>

#include "engine/core/types.h"
#include "engine/hull/wamit_files.h"

namespace fps::engine {

// Linear hydrostatic restoring about a reference point (e.g. the WAMIT origin at the waterline), for
// the hull at its REST pose: positions are global in that pose.
struct LinearHydrostaticsSpec {
  bool present = false;
  Vec3 reference_point_m = Vec3::Zero();  // global, at rest
  Mat6 stiffness = Mat6::Zero();          // buoyancy/waterplane stiffness about it (no -m g z_G terms)
  // The stiffness is potential_flow.hydrostatics_file's (dimensional, filled by the loader) and the
  // reference point is the WAMIT origin; the expanded scenario then names the file, not the matrix.
  bool stiffness_from_file = false;
  double displaced_volume_m3 = 0.0;
  Vec3 buoyancy_centre_m = Vec3::Zero();  // global, at rest
};

// Where the hull's hydrostatic loads come from.
enum class HydrostaticsModel {
  kAuto,     // from what is given: kLinear with a hydrostatics block (or .hst), else kMembers with
             // members, else kNone (ResolvedHydrostaticsModel; the loader always resolves it)
  kNone,     // no buoyancy and no restoring (e.g. a hull whose lines carry it: rare)
  kLinear,   // LinearHydrostatics from hull.hydrostatics (stiffness inline or from a WAMIT .hst)
  kMembers,  // the members' exact submerged geometry (nonlinear; MorisonHull's buoyancy)
};

// One circular-cylinder member as the user writes it (HullMemberSpec once converted to body axes).
struct HullMemberInput {
  std::string name;
  Vec3 end_a_m = Vec3::Zero();  // axis end points, GLOBAL at the input pose (like line tops)
  Vec3 end_b_m = Vec3::Zero();
  double diameter_m = 0.0;
  double Cd_normal = 1.0, Ca_normal = 1.0;  // transverse drag / added mass (on the diameter)
  double Cd_axial = 0.0, Ca_axial = 0.0;    // per closed end: axial drag / added mass
  bool cap_a = true, cap_b = true;          // closed (exposed) ends
  int strips = 20;                          // resolved count (strip_length_m is converted to it)
  bool buoyancy = true;                     // counts in the members' hydrostatics
  int line = 0;                             // 1-based line in the file, for messages
};

enum class RadiationModel { kNone, kMemory, kConstant };
enum class DriftModel { kNone, kMean, kNewman };

// Frequency-domain potential-flow data (WAMIT numeric files or the mean-drift CSV) and how they are
// used. Paths as written and resolved against the scenario's directory; the tables are read and
// checked by the loader (every reader problem is an input problem) and shared, read-only, by copies
// of the scenario.
struct PotentialFlowSpec {
  bool present = false;
  std::string radiation_file, excitation_file, hydrostatics_file, drift_file;  // as written ("" none)
  std::string radiation_path, excitation_path, hydrostatics_path, drift_path;  // resolved, absolute
  std::string drift_csv_case;  // the `case` of the CSV rows used (CSV drift files only)
  double ulen_m = 1.0;                  // WAMIT ULEN
  double bem_water_density_kg_m3 = 0.0;  // ρ and g the files were made non-dimensional with
  double bem_gravity_m_s2 = 0.0;         // (the loader fills the environment's when not given)
  Vec3 origin_m = Vec3::Zero();          // the WAMIT origin O, global, at rest
  RadiationModel radiation = RadiationModel::kNone;
  double truncation_s = 60.0;            // memory: convolution length T_c
  double frequency_rad_s = 0.0;          // constant: A(ω), B(ω) at this frequency
  DriftModel drift = DriftModel::kNone;
  std::shared_ptr<const RadiationTable> radiation_table;
  std::shared_ptr<const ExcitationTable> excitation_table;
  std::shared_ptr<const MeanDriftTable> drift_table;
  Mat6 hydrostatics_stiffness = Mat6::Zero();  // dimensional .hst (when hydrostatics_file is given)
};

struct HullWindRow {
  double angle_deg = 0.0, cx = 0.0, cy = 0.0, cmz = 0.0;
};

// The scenario's wind (environment.wind) on the hull's emerged part: WindLoadParams.
struct HullWindSpec {
  bool present = false;
  double frontal_area_m2 = 0.0;
  double lateral_area_m2 = 0.0;
  double reference_length_m = 0.0;
  Vec3 centre_of_pressure_m = Vec3::Zero();  // global, at the input pose
  bool relative_velocity = true;
  std::vector<HullWindRow> coefficients;     // angles strictly increasing, span < 360°
  std::string coefficients_csv;              // as written ("" = inline); the rows are loaded
};

// Prescribed hull motion (PrescribedHullMotionSpec): the hull follows it, no hull integration.
struct HullSinusoidInput {
  int dof = 0;             // 0..5 = surge, sway, heave, roll, pitch, yaw
  double amplitude = 0.0;  // m (surge, sway, heave) or deg (roll, pitch, yaw), as written
  double period_s = 0.0;
  double phase_deg = 0.0;  // offset = amplitude sin(2π t / T + phase)
};

struct PrescribedMotionInput {
  bool present = false;
  Vec3 mean_position_m = Vec3::Zero();   // mean CG, global (default: the initial CG)
  Vec3 mean_euler_deg = Vec3::Zero();    // default: euler_deg
  std::vector<HullSinusoidInput> sinusoids;
  std::string table_csv;                 // as written ("" none)
  std::string table_csv_resolved;
  std::vector<double> table_t_s;         // loaded rows
  std::vector<Vec6> table_offsets;       // surge, sway, heave [m], roll, pitch, yaw [deg]
  bool ramp = true;                      // multiply the offsets by the analysis.ramp_s ramp
};

struct HullSpec {
  bool present = false;
  std::string name = "hull";
  double mass_kg = 0.0;
  // `mass_kg: balance`: the mass is found when the system is built (FloatingSystem): the weight that
  // balances the buoyancy at the rest pose plus the lines' static vertical pull there, so the hull
  // floats at the draft its cg_m and geometry give (mass_kg stays 0 in the loaded scenario).
  bool mass_balance = false;
  Vec3 cg_m = Vec3::Zero();         // CG at the rest and input poses (global)
  Vec3 euler_deg = Vec3::Zero();    // initial roll, pitch, yaw (the input pose's attitude)
  Vec3 initial_offset_m = Vec3::Zero();  // the run starts with the hull translated by this
  Vec3 radii_of_gyration_m = Vec3::Zero();  // about the CG, body axes (roll, pitch, yaw)
  HydrostaticsModel hydrostatics_model = HydrostaticsModel::kAuto;
  LinearHydrostaticsSpec hydrostatics;
  std::vector<HullMemberInput> members;
  PotentialFlowSpec potential_flow;
  HullWindSpec wind;
  PrescribedMotionInput prescribed_motion;
  Mat6 added_mass = Mat6::Zero();   // constant, about the CG, global axes
  Mat6 damping = Mat6::Zero();      // constant linear damping on [v_G; ω_g]
  // DOFs held fixed in coupled statics (0..5 = surge, sway, heave, roll, pitch, yaw).
  std::vector<int> statics_fixed_dofs;
  int line = 0;                     // 1-based line in the file, for messages
};

// kAuto resolved: kLinear if hydrostatics.present, else kMembers if there are members, else kNone.
inline HydrostaticsModel ResolvedHydrostaticsModel(const HullSpec& h) {
  if (h.hydrostatics_model != HydrostaticsModel::kAuto) return h.hydrostatics_model;
  if (h.hydrostatics.present) return HydrostaticsModel::kLinear;
  return h.members.empty() ? HydrostaticsModel::kNone : HydrostaticsModel::kMembers;
}

enum class CouplingKind { kNone, kWkc, kStcGlobal, kStcCondensed };
// StC: how a line's top node is tied to its fairlead (StcConnection in strong_coupling.h).
enum class ConnectionKind { kConstraint, kStiffElement };
enum class OrderingKind { kNatural, kAmd, kMetis };
enum class FactorKind { kLlt, kLdlt };  // StC global: SparseFactor (engine/solvers/cholmod_solver.h)

struct CouplingSpec {
  CouplingKind kind = CouplingKind::kWkc;  // with a hull; kNone = lines with prescribed tops
  // WkC: analysis.dt_s is the hull step; each line advances in line_substeps steps of dt/k inside it.
  int line_substeps = 1;
  // WkC: the hull one step ahead of the lines, the line loads extrapolated (WeakCoupling::SetPipelined).
  bool pipelined = false;
  // Pipelined WkC: the steps between two output samples run as one wavefront, without a barrier
  // per step (WeakCoupling::StepBlock; the same bits); false: one phase per step. On by default
  // since its lanes keep each line on its thread (docs/performance.md §37).
  bool wavefront = true;
  OrderingKind ordering = OrderingKind::kAmd;  // StC global
  FactorKind factorization = FactorKind::kLdlt;  // StC global (default LDLᵀ since session 26: docs/performance.md §40)
  bool symmetric_tangent = true;           // StC (global requires it)
  ConnectionKind connection = ConnectionKind::kConstraint;  // StC
  double connection_stiffness_factor = 1e3;  // kStiffElement: k_c = factor × EA/L0 of the top element
  // StC: the hull load Jacobian (central differences) once per step (true) or at every Newton iteration.
  bool hull_jacobian_per_step = true;
  // StC with per_step: the Jacobian is refreshed every this many steps (1 = every step).
  int hull_jacobian_interval_steps = 10;
  // StC: refresh a line's tangent (condensed), or the stale nodes' blocks in the global LDLᵀ factor
  // (global), in a Newton iteration that reuses the factorisation when its seabed contact tangent
  // changed by more than this fraction of a node's inertia term (0 = off;
  // StcOptions::seabed_tangent_refresh).
  double seabed_tangent_refresh = 0.1;
  // StC condensed with the symmetric tangent: the refresh changes only the stale nodes' blocks of the
  // line's tangent and refactorises it from the first of them (true, `seabed_refresh: nodes`, the
  // default), or gives the line a whole new tangent (false, `line`). StcOptions::seabed_refresh_nodes.
  bool seabed_refresh_nodes = true;
  // StC (condensed or global): at most this many Newton corrections of a line on its own per
  // whole-system iteration (0 = off; StcOptions::line_iterations).
  int line_iterations = 2;
};

}  // namespace fps::engine
