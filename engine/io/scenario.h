#pragma once
// The scenario data model: what a user's YAML file says, with every default filled in. Plain structs;
// the loader (scenario_loader.h) validates the file and builds one of these, the expanded writer
// writes it back out with all defaults (scenario.expanded.yaml). SI units; angles in *_deg fields.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "engine/core/types.h"
#include "engine/io/hull_spec.h"

namespace fps::engine {

// Where a value came from in the user's file, for error messages raised after loading.
struct SourceRef {
  std::string path;  // e.g. lines[2].segments[0]
  int line = 0;      // 1-based, 0 unknown
};

struct SeabedSpec {
  // Normal penalty: force per unit line length per unit penetration, per unit contact width
  // (the line's hydrodynamic diameter): F = k * p * D * L_trib. MoorDyn's default kBot.
  double stiffness_Pa_per_m = 3.0e6;
  // Normal damping on penetrating nodes: F = -c * v_z * D * L_trib (MoorDyn's default cBot).
  double damping_Pa_s_per_m = 3.0e5;
  // Regularised Coulomb friction: F_t = -mu * N * tanh(|v_t| / v_reg) * v_t/|v_t|. 0 = frictionless.
  double friction_coefficient = 0.0;
  double friction_velocity_m_s = 0.01;
  // The normal spring and damper blend in (C1 cubics) over this fraction of each node's resting
  // penetration w/(k D); beyond it the law above holds exactly. 0 = the sharp law (whose damping jump
  // at touchdown makes Newton cycle). SeabedModel::smoothing_fraction.
  double smoothing_fraction = 1.0;
};

struct CurrentRow {
  double depth_m = 0.0;  // depth below the mean water level, >= 0
  double speed_m_s = 0.0;
  double direction_deg = 0.0;  // direction the current flows towards, from +x towards +y
};

enum class Stretching { kVertical, kWheeler, kExtrapolation };

struct WaveComponentSpec {
  double height_m = 0.0;  // crest-to-trough height H = 2 * amplitude
  double period_s = 0.0;
  double direction_deg = 0.0;  // direction of propagation, from +x towards +y
  double phase_deg = 0.0;      // eta = (H/2) cos(k.x - w t + phase)
};

// Depth at which the current table is read for a point at elevation z: below the instantaneous
// surface, d = eta - z (the reference paper's convention, §4.1: the profile moves with the waves), or
// below the mean level, d = -z.
enum class CurrentReference { kInstantaneousSurface, kMeanLevel };

enum class SpectrumType { kJonswap, kPiersonMoskowitz, kOchiHubble, kTable };

// How [omega_min, omega_max] is cut into frequency bins, one component per bin (and direction).
enum class Discretisation {
  // The paper's equal period intervals: the period range [2π/omega_max, 2π/omega_min] is cut into n
  // equal intervals; the component sits at the interval's mid-period, ω_j = 2π / T_mid, and its bin
  // is the interval mapped to ω, Δω_j = 2π/T_lo - 2π/T_hi. Deterministic frequencies, locally almost
  // evenly spaced, so the record nearly repeats after about 2π/Δω at the peak.
  kEqualPeriod,
  // Equal frequency bins Δω = (omega_max - omega_min)/n, each component's ω drawn uniformly inside
  // its bin: the frequencies are incommensurate, so the record does not repeat.
  kRandomisedFrequency,
  // Bins of equal energy m0/n (edges from the cumulative spectrum); the component sits at the bin's
  // energy median. Unevenly spaced frequencies: no repetition within practical durations.
  kEqualEnergy,
};

// One irregular sea state (a spectrum, its direction and spreading, and how it is realised).
struct SeaStateSpec {
  SpectrumType type = SpectrumType::kJonswap;
  double Hs_m = 0.0;   // significant wave height (first peak for Ochi–Hubble); unused by kTable
  double Tp_s = 0.0;   // peak period (first peak for Ochi–Hubble); unused by kTable
  double gamma = 3.3;  // JONSWAP peak enhancement, >= 1
  double sigma_a = 0.07, sigma_b = 0.09;  // JONSWAP widths left / right of the peak
  double lambda = 1.0;   // Ochi–Hubble shape of the first peak (> 0; 1 = Pierson–Moskowitz shape)
  double Hs2_m = 0.0;    // Ochi–Hubble second peak (swell or wind sea), Hs2_m >= 0
  double Tp2_s = 0.0;
  double lambda2 = 1.0;
  // kTable: S(ω) [m²s/rad] at strictly increasing ω [rad/s], linear between rows, 0 outside.
  std::vector<double> table_omega_rad_s, table_S_m2_s_rad;
  std::string csv;  // the table's file as the user wrote it ("" = given inline or not a table)
  double direction_deg = 0.0;  // mean direction of propagation, from +x towards +y
  int directions = 1;          // direction bins; 1 = long-crested (no spreading)
  double spreading_s = 0.0;    // cos^2s((β-β0)/2) spreading exponent, used when directions > 1
  int components = 200;        // frequency bins
  double omega_min_rad_s = 0.0;  // 0 = automatic (see ResolveOmegaRange in sea_state.h)
  double omega_max_rad_s = 0.0;
  Discretisation discretisation = Discretisation::kEqualPeriod;
  uint64_t seed = 0;  // SplitMix64 seed of this sea state's draws (phases, frequencies)
  SourceRef source;
};

enum class WindProfile { kUniform, kPowerLaw, kLogarithmic };
enum class GustSpectrum { kNone, kApi, kNpd };

// Wind: mean speed with a height profile, plus optional gusts realised from a spectrum.
struct WindSpec {
  double speed_m_s = 0.0;       // mean speed at reference_height_m; 0 = no wind
  double direction_deg = 0.0;   // direction the wind blows towards, from +x towards +y
  double reference_height_m = 10.0;
  WindProfile profile = WindProfile::kPowerLaw;
  double power_law_exponent = 0.12;   // U(z) = U_ref (z/z_ref)^α
  double roughness_length_m = 1e-4;   // U(z) = U_ref ln(z/z0) / ln(z_ref/z0)
  double air_density_kg_m3 = 1.225;
  GustSpectrum gust = GustSpectrum::kNone;
  double api_a = 0.025;          // API RP 2A peak-frequency factor: f_p = a U(z)/z, 0.01..0.1
  int gust_components = 256;     // harmonics of the gust realisation
  double gust_f_min_hz = 1e-3;   // log-spaced bins over [f_min, f_max]
  double gust_f_max_hz = 1.0;
  uint64_t seed = 0;
};

struct EnvironmentSpec {
  double depth_m = 100.0;
  double water_density_kg_m3 = 1025.0;
  double gravity_m_s2 = 9.81;
  SeabedSpec seabed;
  std::vector<CurrentRow> current;  // empty: no current
  CurrentReference current_reference = CurrentReference::kInstantaneousSurface;
  Stretching stretching = Stretching::kWheeler;
  // Amplitude-weighted depth cut-off of the wave kinematics (AiryWaves): components whose summed
  // velocity and acceleration bound at a point is within this fraction of the sea's surface values
  // are skipped, and points below the wave zone cost nothing. 0 = every component everywhere.
  double kinematics_tolerance = 1e-6;
  // Line nodes' wave kinematics summed every this many seconds and interpolated in time in between
  // (cubic Hermite with exact time derivatives; KinematicsTimeGrid). A positive multiple of
  // analysis.dt_s; 0 = every step.
  double kinematics_interval_s = 0.0;
  // Depth-adaptive grid interval: each line node uses m Δ, m a power of two with m Δ <= this, the
  // largest m whose error bound at the node's depth stays within the bound of Δ at the surface
  // (KinematicsTimeGrid). A power-of-two multiple of kinematics_interval_s; 0 = absent = Δ.
  double kinematics_interval_max_s = 0.0;
  std::vector<WaveComponentSpec> waves;  // regular Airy components; empty: still water
  std::vector<SeaStateSpec> spectra;     // irregular seas, realised into components and summed
  WindSpec wind;
};

enum class LineElementKind { kTruss, kFrame };
// How a frame line's end rotates: pinned (free) or clamped (fixed at the anchor; at the top it follows
// the support, which is fixed in a line-only run and the hull in a coupled one).
enum class LineEndKind { kPinned, kClamped };

struct LineTypeSpec {
  std::string name;
  double diameter_m = 0.0;            // hydrodynamic (drag) diameter
  double buoyancy_diameter_m = 0.0;   // displaced-area diameter; buoyancy, Froude-Krylov, added mass
  double mass_per_length_kg_m = 0.0;  // structural mass in air (with contents)
  double EA_N = 0.0;
  double axial_damping_Ns = 0.0;  // N = EA eps + c deps/dt, c in N*s (per unit strain rate)
  double Cdn = 1.2;
  double Cdt = 0.0;
  double Can = 1.0;
  double Cat = 0.0;
  bool compression = false;  // false: a cable, tension clipped at 0
  // Element kind of the segments of this type: truss (axial only) or frame (axial, bending, torsion;
  // engine/line/frame_element.h). Frame types need EI_Nm2 > 0; GJ_Nm2 defaults to EI/(1 + 0.3) (an
  // isotropic tube: GJ = G 2I = E I/(1 + nu), nu = 0.3). A frame always takes compression.
  LineElementKind element = LineElementKind::kTruss;
  double EI_Nm2 = 0.0;  // bending stiffness (both planes) [N m^2]
  double GJ_Nm2 = 0.0;  // torsional stiffness [N m^2]
  SourceRef source;
};

struct SegmentSpec {
  std::string type;             // a LineTypeSpec name
  double length_m = 0.0;        // unstretched
  double element_length_m = 0;  // target element length; 0 when element_count is given
  int element_count = 0;        // 0 when element_length_m is given
  SourceRef source;
};

// Finer elements near the top and around the touchdown point (from the catenary start shape).
struct RefinementSpec {
  double length_m = 0.0;          // top: the top length refined; touchdown: half-width each side
  double element_length_m = 0.0;  // 0 = no refinement
};

enum class MotionDof { kX, kY, kZ };

struct SinusoidSpec {
  MotionDof dof = MotionDof::kX;
  double amplitude_m = 0.0;
  double period_s = 0.0;
  double phase_deg = 0.0;  // offset = A sin(2 pi t / T + phase)
};

// Prescribed top motion, offsets from the top point: sum of sinusoids, plus an optional time table.
struct TopMotionSpec {
  std::vector<SinusoidSpec> sinusoids;
  std::string table_csv;  // path as written by the user ("" = none); columns t_s,dx_m,dy_m,dz_m
  std::string table_csv_resolved;  // resolved against the scenario's directory
  std::vector<double> table_t, table_dx, table_dy, table_dz;  // loaded rows
  bool ramp = true;  // multiply the motion by the start-up ramp
};

struct LineSpec {
  std::string name;
  Vec3 anchor = Vec3::Zero();  // fixed end, global frame
  Vec3 top = Vec3::Zero();     // mean position of the top (fairlead / hang-off), global frame
  std::vector<SegmentSpec> segments;  // from the anchor up
  RefinementSpec top_refinement;
  RefinementSpec touchdown_refinement;
  TopMotionSpec top_motion;
  // WkC: this line's own time step (> 0; must divide analysis.dt_s); 0 = analysis.dt_s / line_substeps.
  double dt_s = 0.0;
  // Frame lines only (a line with a frame segment): end rotations, and a bend-stiffener-like
  // isotropic rotational spring [N m/rad] tying a pinned top to its support (0 = none).
  LineEndKind anchor_end = LineEndKind::kPinned;
  LineEndKind top_end = LineEndKind::kClamped;
  double top_rotational_stiffness_Nm_rad = 0.0;
  // Write profile_<line>.csv (position, tension, curvature, moment at every node, every output sample)
  // and envelope_<line>.csv. Default (resolved by the loader): on for frame lines, off for trusses.
  bool profile = false;
  SourceRef source;
};

enum class IntegratorKind { kNewmark, kHht, kWbz, kGeneralizedAlpha };

struct IntegratorSpec {
  IntegratorKind kind = IntegratorKind::kHht;
  double alpha = -0.1;   // HHT alpha in [-1/3, 0]; WBZ alpha_B <= 0
  double beta = 0.25;    // Newmark only (HHT/WBZ/gen-alpha derive beta and gamma)
  double gamma = 0.5;    // Newmark only
  double rho_inf = 0.8;  // generalized-alpha spectral radius at infinite frequency, [0, 1]
};

// analysis.newton.convergence_test (NewtonSettings::convergence_test has the equations).
enum class NewtonConvergenceTest { kIncrement, kContractionEstimate };
// analysis.newton.predictor (NewtonSettings::predictor has the equations).
enum class NewtonPredictor { kConstantAcceleration, kLinearAcceleration, kQuadraticAcceleration };

struct NewtonSpec {
  int max_iterations = 25;
  // Converged when the displacement increment's max-norm is below displacement_tolerance_m AND the
  // residual's max-norm is below residual_tolerance times the reference load (max nodal weight/load).
  double displacement_tolerance_m = 1e-6;
  double residual_tolerance = 1e-6;
  bool modified = false;  // modified Newton: reuse the factorisation of the first iteration
  // Reuse the last factorisation in an iteration whose residual fell to at most this fraction of the
  // previous one (NewtonSettings::reuse_contraction); 0 = full Newton.
  double reuse_contraction = 0.1;
  int max_step_cuts = 6;  // halve the step up to this many times when Newton does not converge
  // Keep the factorisation across steps while it contracts by reuse_contraction (> 0 required).
  bool keep_tangent = false;
  NewtonConvergenceTest convergence_test = NewtonConvergenceTest::kIncrement;
  // The state a step's Newton iteration starts from: a_{n+1} = a_n, or extrapolated from the last
  // two or three converged steps of the same size.
  NewtonPredictor predictor = NewtonPredictor::kConstantAcceleration;
};

// Some of NewtonSpec's fields, each set or not (analysis.newton.lines).
struct NewtonOverrides {
  std::optional<int> max_iterations;
  std::optional<double> displacement_tolerance_m, residual_tolerance;
  std::optional<bool> modified;
  std::optional<double> reuse_contraction;
  std::optional<int> max_step_cuts;
  std::optional<bool> keep_tangent;
  std::optional<NewtonConvergenceTest> convergence_test;
  std::optional<NewtonPredictor> predictor;

  // base with the fields that are set replaced.
  NewtonSpec Over(NewtonSpec base) const {
    if (max_iterations) base.max_iterations = *max_iterations;
    if (displacement_tolerance_m) base.displacement_tolerance_m = *displacement_tolerance_m;
    if (residual_tolerance) base.residual_tolerance = *residual_tolerance;
    if (modified) base.modified = *modified;
    if (reuse_contraction) base.reuse_contraction = *reuse_contraction;
    if (max_step_cuts) base.max_step_cuts = *max_step_cuts;
    if (keep_tangent) base.keep_tangent = *keep_tangent;
    if (convergence_test) base.convergence_test = *convergence_test;
    if (predictor) base.predictor = *predictor;
    return base;
  }
};

struct StaticsSpec {
  int max_iterations = 200;
  double tolerance = 1e-8;  // relative residual (to the line's total weight) for equilibrium
  int load_steps = 10;      // current applied in at most this many increments when needed
};

enum class StartMode { kStatics, kCatenary };

struct AnalysisSpec {
  IntegratorSpec integrator;
  double dt_s = 0.01;
  double duration_s = 100.0;
  double ramp_s = 10.0;  // waves and top motion ramp in smoothly over this time (0 = none)
  double output_interval_s = 0.1;
  StartMode start = StartMode::kStatics;
  // The Newton iteration of each step: of the coupled system (strong coupling), or of every line's
  // own step (weak coupling, a prescribed hull, lines alone) unless line_newton says otherwise.
  NewtonSpec newton;
  // analysis.newton.lines: the keys given there replace newton's for the lines' own Newton
  // iterations (weak coupling, a prescribed hull, lines alone; strong coupling has none: its lines
  // are part of the coupled system). LineNewton() applies them. A line step and a coupled step
  // converge differently, so their fastest settings differ (docs/performance.md §13).
  NewtonOverrides line_newton;
  StaticsSpec statics;
  CouplingSpec coupling;
};

// The Newton settings of the lines' own steps: analysis.newton with analysis.newton.lines over it.
inline NewtonSpec LineNewton(const AnalysisSpec& a) { return a.line_newton.Over(a.newton); }

struct Scenario {
  std::string name;
  std::string description;
  std::string file;  // path as given
  EnvironmentSpec environment;
  std::vector<LineTypeSpec> line_types;
  std::vector<LineSpec> lines;
  HullSpec hull;  // hull.present == false: lines only, tops prescribed
  AnalysisSpec analysis;

  const LineTypeSpec* FindLineType(const std::string& n) const {
    for (const auto& t : line_types)
      if (t.name == n) return &t;
    return nullptr;
  }
};

// interval_s is a positive multiple n >= 1 of dt_s within a relative 1e-9 (the grid times of
// environment.waves.kinematics_interval_s must be step times; 1e-9 is far above the rounding of a
// decimal such as 0.1 / 0.01 and far below any real mismatch).
bool IsStepMultiple(double interval_s, double dt_s);

}  // namespace fps::engine
