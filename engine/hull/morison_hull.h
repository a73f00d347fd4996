#pragma once
// The hull as a set of circular-cylinder members (columns, pontoons, braces) fixed in the body frame:
// Morison loads strip by strip and nonlinear hydrostatics from the instantaneous submerged geometry
// (paper §2.1 and §4.2.3: the Morison / Froude–Krylov part of the hybrid hull model; Jacob 2005).
//
// Geometry at each call, at the instantaneous pose (x_G, θ → A = GlobalToBody(θ)): member end points
// X_a, X_b (body) → global x = x_G + Aᵀ X; axis e = Aᵀ (X_b − X_a)/|X_b − X_a|; the member is cut into
// `strips` equal strips of length dl. The water plane of a strip is horizontal at the instantaneous
// elevation η(x_c, y_c) above the strip centre (FluidField::Elevation; z = 0 in still water); the wet
// part of the strip is the plane cut of the cylinder, integrated exactly (circular_segment.h): wet
// volume V_i, wet centroid p_i, equivalent wet length l_i = V_i / A (A = π D²/4). In still water, and
// for any member in a wave field that is uniform along the strip, the submerged geometry is therefore
// exact for any strip count; in waves the locally flat plane is a midpoint rule in the strip length.
//
// Loads per strip (ρ water density, global components, lever r_i = p_i − x_G, P = I − e eᵀ):
//   kinematics at p_i: strip velocity v_i = v + ω_g × r_i (ω_g = Aᵀ ω); fluid u_f, a_f from ONE batched
//   FluidField::Kinematics call per Add over the wet centroids of the wet strips and closed caps (the
//   dry ones carry no load), FieldScale from the context.
//   drag (normal)       f_D = ½ ρ Cd_normal D l_i |u_rn| u_rn,          u_rn = P (u_f − v_i)
//   Froude–Krylov        f_K = ρ V_i a_f  (the FULL vector: the undisturbed pressure gradient integrated
//                        over the wet volume, −∫∇p dV = ρ ∫ a_f dV; for a closed submerged member its axial
//                        part equals the end-cap pressure difference, and it stays right for ends buried in
//                        another member, whose caps see no water)
//   diffraction          f_A = ρ Ca_normal V_i P a_f
//   added mass           −ρ Ca_normal V_i P a_i,  a_i = a_G + ω̇_g × r_i + ω_g × (ω_g × r_i): the part in
//                        (a_G, ω̇_g) goes to HullLoads::added_mass, the centripetal part to the force.
//                        The strip's added mass is spread uniformly over l_i along the axis, which adds
//                        (m_i l_i²/12) P to the rotational block (exact for uniform sections) and the
//                        matching centripetal moment −(m_i l_i²/12) e × (ω_g × (ω_g × e)).
//   buoyancy             f_B = ρ g V_i ẑ at p_i (members with buoyancy = true; never ramped).
// End caps (closed ends, wet fraction φ = wet area / A of the end disc, point = wet centroid of the disc):
//   axial drag           ½ ρ Cd_axial A φ |u_ra| u_ra e,  u_ra = e · (u_f − v_cap)
//   axial added mass     m_cap = ρ Ca_axial V_cap φ with V_cap = π D³/12, half the DNV-RP-C205 disc
//                        reference volume π D³/6 (a circular disc in free flow has C_A = 2/π on π D³/6,
//                        i.e. ρ D³/3; one face of it is ρ D³/6 = ρ (2/π) π D³/12: Ca_axial = 2/π ≈ 0.64
//                        reproduces a one-sided disc). Diffraction counterpart + m_cap (e · a_f) e and
//                        reaction − m_cap e eᵀ a_cap (added-mass matrix) − centripetal part (force).
// The Froude–Krylov axial part is in f_K; the caps add only drag and the diffraction/added mass.
// Moments about the CG are Σ r × f; strips are summed member by member in input order, caps after each
// member's strips, so the result is deterministic. Gravity is not here (another model adds −m g).
//
// Parallel strips (issue 7). Every evaluation is split in three: (1) serially, the pose (Aᵀ, ω_g) and
// per member the axis e, P = I − e eᵀ, the cut direction and the strip end points; (2) one
// ParallelRunner::ForEach over `chunks` chunks of the "items" (strips 0..S−1, then caps 2 m + end),
// chunk c taking items c, c + C, c + 2C, ... (interleaved, so each chunk gets a share of every
// member's wet and dry strips): per item the water-plane cut (its elevation call), then the fluid
// kinematics of the chunk's wet items in one batched FluidField::Kinematics call (each point's
// kinematics do not depend on the batch), then each wet item's force, moment and added-mass
// contribution, written to that item's slot; (3) serially, the slots summed in the order above
// (member by member, strips then caps). Each slot holds exactly the term the running sum used to
// add, so the sum is the same IEEE operations in the same order for every runner, thread count
// and chunk count. With no runner (or one chunk) step (2) is a loop on the calling thread.
//
// Wave kinematics on a time grid (issue 7, EnableTimeGrid; environment.waves.kinematics_interval_s
// = Δ > 0; off by default, and then every evaluation is the per-call path above, bit for bit). As
// for the lines (kinematics_time_grid.h, whose IntervalOf convention, kGridSnap and Hermite weights
// are used here), the waves are summed only at grid times T_k = k Δ, at one grid point per item
// with a FIXED identity moving with the body: the strip centre c_i (strips), the end-disc centre
// (closed caps). A sample (FluidField::SampleWaves) holds the wave u, a, η and their exact time
// derivatives, ramped by r(T) = Ramp(T, ramp_s) with its rate; between T_k and T_{k+1} they are
// cubic Hermite in time (C¹). What an evaluation on the grid takes from it:
//   (a) the water-plane elevation η above each strip centre and cap centre: the interpolated η
//       (the mean level when potential flow supplies the wave loads, as without the grid);
//   (b) for a strip FULLY under that plane (max(h0, h1) < −R σ: its wet centroid is c_i exactly),
//       and for a closed cap fully under it (h <= −R σ at the disc centre: its wet centroid is the
//       centre), the wave u, a at c_i: interpolated, then the current and the wet test at c_i now
//       (FluidField::CompleteKinematics, with the caller's FieldScale);
//   (c) partly wet strips and caps, and items whose samples are not both in the water (a dry sample
//       has no u, a) or below the wave zone (no η): the per-call path at their wet centroid (and
//       FluidField::Elevation for the cut when the sample has no η).
// Where in space: the samples for T_{k+1} are taken at the first grid evaluation with t in
// (T_k, T_{k+1}], from that evaluation's state (position x_i of the item's point and its velocity
// v_i = v + ω_g × (x_i − x_G)), at the position predicted for T_{k+1}: X_i = x_i + (T_{k+1} − t) v_i
// (= x_i + Δ v_i when t = T_k); the T_k sample is the previous interval's end sample (after a jump
// in time, e.g. the first step or a step cut going back, it is taken afresh at x_i + (T_k − t) v_i).
// Closed caps sample like strips, at the disc centre (until session 25 they sampled η only, above
// the sea, and took u, a per call: 8 of the case-study hull's ≈ 19 per-call points a stage).
// Error (per component of amplitude A, frequency ω, wavenumber k; as in kinematics_time_grid.h):
//   |δu| <= Σ A_u (ω_e Δ)⁴/384 + |∇u| (|v|_max Δ/4 + a_max Δ²/2),  ω_e = ω + √2 k |v|_max,
// A_u = a ω cosh k(z+h)/sinh kh at the strip's depth (|∇u| <= √2 k A_u), one more ω for a; for η,
// A = a and |∇η| <= Σ a k. The first term is the Hermite error along the item's path (encounter
// frequency: the path's phase and depth factor both change; plus small curvature terms), the
// second the slopes being fixed-point derivatives (missing v·∇u; |h10| + |h11| <= 1/4) and the
// predicted positions' error. Which caller gets what:
//   - Add / AddParts with !ctx.statics (RK4 stages t, t + dt/2 twice, t + dt; each StC Newton
//     evaluation at t_{n+1}, its hull-Jacobian central differences, and the StC hull-load memo):
//     the grid. Off-trajectory poses (stage states, Newton iterates, ±δ) are evaluated with the
//     samples of the interval's first evaluation: the kinematics belong to the item's predicted
//     path, not to the trial pose, which is off the path by the pose difference δx; the load then
//     differs from the per-call one by at most |∇u| δx more (the per-call path's own dependence on
//     the pose), the bound above holding on the path. The Jacobian so misses the waves' ∂u/∂x
//     (a Newton tangent only; the residual, hence the converged state, is the grid's), and the memo
//     stays valid: within an interval the loads are a function of (t, state) alone.
//   - ctx.statics, Hydrostatics, HydrostaticStiffness, StillWater*: never the grid (not time-
//     marching, and the samples are not touched).
// The wave part is ramped by Ramp(t, ramp_s) of EnableTimeGrid, which must be the ramp the caller's
// ctx.scale.waves comes from (FPS_DEMAND; the couplings' ContextAt). Each item's samples depend only
// on its own point and the evaluation's state, so the bits are the same for any runner, thread and
// chunk count; no allocation per evaluation (sized by EnableTimeGrid/SetRunner; the field's per-
// thread buffer grows once per thread).
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "engine/core/error.h"
#include "engine/core/parallel_runner.h"
#include "engine/core/types.h"
#include "engine/environment/fluid_field.h"
#include "engine/environment/kinematics_time_grid.h"
#include "engine/hull/hull_types.h"

namespace fps::engine {

struct HullMemberSpec {
  std::string name;
  Vec3 end_a_body_m = Vec3::Zero();  // member axis end points in BODY coordinates (origin at the CG)
  Vec3 end_b_body_m = Vec3::Zero();
  double diameter_m = 0.0;
  double Cd_normal = 1.0, Ca_normal = 1.0;  // transverse drag and added-mass coefficients
  double Cd_axial = 0.0, Ca_axial = 0.0;    // end-cap (axial) drag and added mass, per closed end
  bool cap_a = true, cap_b = true;          // which ends are closed/exposed (inside another member: false)
  int strips = 20;                          // strips along the axis, >= 1
  bool buoyancy = true;                     // contributes to buoyancy (false: e.g. heave plates elsewhere)
};

// Problems in a member list (for the scenario loader: it adds file and line). path names the list,
// e.g. "hull.members"; problems are reported as path[i].field.
std::vector<InputProblem> CheckHullMembers(std::span<const HullMemberSpec> members,
                                           const std::string& path);

// Which loads MorisonHull::Add contributes. kHydrodynamic: drag, Froude–Krylov, diffraction, added
// mass (for the linear-hydrostatics option, where a stiffness matrix replaces the buoyancy);
// kBuoyancy: the nonlinear hydrostatic force only. kDrag: the viscous drag only (normal strip drag and
// axial end-cap drag), for a hull whose inertia, Froude–Krylov and diffraction loads come from
// potential flow (OpenFAST HydroDyn's PropPot members); kBuoyancyAndDrag: kDrag plus the buoyancy.
// With kDrag and kBuoyancyAndDrag the wetted geometry (strip cuts, end caps) is taken below the MEAN
// water level, not the incident wave's surface: the potential-flow excitation already contains the
// whole incident-wave pressure (Froude–Krylov, its hydrostatic part ρ g η included), so a buoyancy
// cut at the wave surface would count that part twice (it did: pitch 3.3°/m instead of the panel
// data's 0.13°/m at T = 12.57 s on the case-study hull, tests/hull_rao_test.cc).
enum class MorisonParts { kAll, kHydrodynamic, kBuoyancy, kDrag, kBuoyancyAndDrag };

// Submerged geometry of the buoyant members at a pose, and their buoyancy loads.
struct HullHydrostatics {
  double volume_m3 = 0.0;                        // submerged volume
  Vec3 centre_of_buoyancy_m = Vec3::Zero();      // global; x_G when nothing is submerged
  double waterplane_area_m2 = 0.0;               // dV/d(water level): area cut by the water planes
  Vec3 force_N = Vec3::Zero();                   // ρ g V ẑ
  Vec3 moment_Nm = Vec3::Zero();                 // about the CG, global components
};

// Central-difference steps for HydrostaticStiffness. Buoyancy loads are piecewise smooth (kinks only
// where the water line reaches a member end or a horizontal member's top/bottom generator), so the
// truncation error is δ² |f'''| / 6: with the hull's length scales ≥ 1 m and angles ≤ O(1) rad,
// δx = 1e-3 m and δθ = 1e-4 rad give relative truncation ≤ ~1e-7 and round-off ~ eps |f| / (δ |f'|)
// ≤ ~1e-10 (|f| / |f'| ~ draft or lever ~ 10–100 m). Keep the steps below the distance to any kink.
struct HydrostaticSteps {
  double translation_m = 1e-3;
  double rotation_rad = 1e-4;
};

class MorisonHull final : public HullLoadModel {
 public:
  // rho_kg_m3, g_m_s2 > 0; fluid must outlive the hull (nullptr = still water). Members are checked
  // with FPS_DEMAND (the loader reports user errors through CheckHullMembers first). parts selects what
  // Add contributes.
  MorisonHull(std::vector<HullMemberSpec> members, double rho_kg_m3, double g_m_s2,
              const FluidField* fluid, MorisonParts parts = MorisonParts::kAll);

  // Adds the selected loads at state s, time ctx.t_s, fields scaled by ctx.scale. No allocation.
  void Add(const RigidBodyState& s, const LoadContext& ctx, HullLoads& out) override;
  void AddParts(const RigidBodyState& s, const LoadContext& ctx, MorisonParts parts, HullLoads& out);

  // Submerged geometry and buoyancy at a pose (velocities ignored): under the fluid's instantaneous
  // surface at ctx, or under still water (z = 0).
  HullHydrostatics Hydrostatics(const RigidBodyState& pose, const LoadContext& ctx);
  HullHydrostatics StillWaterHydrostatics(const RigidBodyState& pose);

  // 6×6 hydrostatic stiffness K = −∂[F; M]/∂[x_G; θ] of the buoyancy loads (global force, moment about
  // the CG) with respect to the hull DOFs (x_G, Euler angles θ) at a reference pose, by central finite
  // differences with the given steps (12 evaluations, no allocation). At θ = 0 the Euler angles are the
  // small rotations about the global axes. Gravity is not included (its moment about the CG is zero).
  Mat6 HydrostaticStiffness(const RigidBodyState& pose, const LoadContext& ctx,
                            HydrostaticSteps steps = {});
  Mat6 StillWaterHydrostaticStiffness(const RigidBodyState& pose, HydrostaticSteps steps = {});

  // Added-mass 6×6 (global, about the CG, on [a_G; ω̇_g]) at a pose in still water: Add's added_mass
  // with zero velocity and no waves.
  Mat6 StillWaterAddedMass(const RigidBodyState& pose);

  // Runs every later evaluation's per-strip work as `chunks` parallel tasks on runner (nullptr: on
  // the calling thread). The runner must accept ForEach(chunks) and outlive the hull, and no
  // evaluation may be called from inside one of its ForEach bodies. Sizes the chunks' work arrays
  // (allocation here, none per evaluation). chunks >= 1.
  void SetRunner(ParallelRunner* runner, int chunks);
  int chunks() const { return chunks_; }

  // Look-ahead (weak coupling, WeakCoupling::SetLookahead): Add(s, ctx) evaluated in advance, its
  // per-strip work split into chunks() pieces that the caller runs as tasks of its own phase.
  // BeginAhead does the serial part (pose, axes, strip end points; the time grid's interval at
  // ctx.t_s), AheadChunk(c) chunk c's cuts, kinematics and contributions, as Add's phase would. The
  // next Add (or AddParts with the hull's own parts) at bit-identical s and equal ctx then only sums
  // them in member order: the same operations on the same values in another order of time, so the
  // same bits. Any other evaluation in between drops the look-ahead (and recomputes). Every chunk
  // must have run before that Add (checked); no other call on this hull may overlap the chunks.
  void BeginAhead(const RigidBodyState& s, const LoadContext& ctx);
  void AheadChunk(int c);

  // Puts the items' wave kinematics on a time grid of interval_s (> 0; see the header comment),
  // ramped by Ramp(t, ramp_s). Needs a fluid with wave samples. Sizes the per-item samples.
  void EnableTimeGrid(double interval_s, double ramp_s);
  double grid_interval_s() const { return grid_interval_s_; }
  // For tests. Per item (strips, then caps): the fluid velocity and acceleration of the last
  // evaluation with kinematics (valid where that item was wet), whether they came from the grid,
  // how many items did; sampling passes (one per grid interval entered, two samples after a jump).
  std::span<const Vec3> item_fluid_velocity() const { return u_fluid_; }
  std::span<const Vec3> item_fluid_acceleration() const { return a_fluid_; }
  bool item_on_grid(int item) const { return on_grid_[item] != 0; }
  int grid_items() const;
  std::int64_t grid_sample_passes() const { return grid_passes_; }

  std::span<const HullMemberSpec> members() const { return specs_; }
  int strip_count() const { return static_cast<int>(strips_.size()); }
  double rho_kg_m3() const { return rho_; }
  double g_m_s2() const { return g_; }

 private:
  // Per member, precomputed in the body frame.
  struct Member {
    Vec3 a_body = Vec3::Zero();
    Vec3 b_body = Vec3::Zero();
    Vec3 e_body = Vec3::Zero();
    double length = 0.0;
    double dl = 0.0;
    double radius = 0.0;
    double area = 0.0;        // π D²/4
    double cap_volume = 0.0;  // π D³/12
    int first_strip = 0;
    int first_node = 0;
  };
  // Per strip and per cap, refreshed by every evaluation.
  struct Wet {
    Vec3 point = Vec3::Zero();  // wet centroid (global); the geometric centre when dry
    double volume = 0.0;        // wet volume (strip) or wet area fraction φ (cap)
    double wet_length = 0.0;    // V / A (strips)
  };

  // Per item (strip or cap), written by the chunk that owns it: the term the ordered sum adds.
  struct Contribution {
    Vec3 force = Vec3::Zero();
    Vec3 moment = Vec3::Zero();
    Mat6 added = Mat6::Zero();  // PointAddedMass: the added-mass increment (valid when has_added)
    bool has_added = false;
  };
  enum class Hydro { kNone, kDragOnly, kFull };
  // What one evaluation takes from the time grid (on = false: the per-call path).
  struct GridStep {
    bool on = false;
    int resample = 0;  // 0: the samples hold; 1: take the T_{k+1} ones; 2: both (a jump)
    double t_k = 0.0, t_k1 = 0.0;
    double r0 = 0.0, dr0 = 0.0, r1 = 0.0, dr1 = 0.0;  // wave ramp and its rate at T_k, T_{k+1}
    KinematicsTimeGrid::HermiteWeights w{};
  };

  // Positions, submerged geometry and (hydro != kNone) the fluid kinematics and each wet item's
  // hydrodynamic contribution (kDragOnly: the drag terms only, for kDrag).
  // grid: take what the time grid gives (only with EnableTimeGrid; the fluid is fluid_).
  void Evaluate(const FluidField& field, const RigidBodyState& s, double t_s, FieldScale scale, Hydro hydro,
                bool grid = false);
  // Evaluate's serial step (1); returns the grid step and whether the surface is the mean one.
  GridStep EvaluateSetup(const FluidField& field, const RigidBodyState& s, double t_s, FieldScale scale,
                         Hydro hydro, bool grid, bool* mean_surface);
  // AddParts' evaluation arguments for ctx and parts.
  static Hydro HydroOf(MorisonParts parts);
  bool GridFor(const LoadContext& ctx) const { return grid_interval_s_ > 0.0 && !ctx.statics; }
  // Step (2) for chunk c of chunks_ (items c, c + chunks_, ...).
  void EvaluateChunk(int c, const FluidField& field, const RigidBodyState& s, double t_s, FieldScale scale,
                     Hydro hydro, bool mean_surface, const GridStep& g);
  void CutItem(int k, const FluidField& field, double t_s, FieldScale scale, bool mean_surface,
               const GridStep& g);
  // The grid's interval at t (serial, before the chunks): swaps or marks the samples to take.
  GridStep BeginGridStep(double t_s);
  // Item k's samples for g at the state s (its point moving with the body).
  void SampleItem(int k, const FluidField& field, const RigidBodyState& s, double t_s, const GridStep& g,
                  bool mean_surface);
  bool GridEtaKnown(int k) const { return grid_s0_[k].eta_known && grid_s1_[k].eta_known; }
  double GridEta(int k, const GridStep& g) const;
  WaveState GridWaves(int k, const GridStep& g) const;
  void ContributeItem(int k, const RigidBodyState& s, bool inertia);
  void AccumulateBuoyancy(const RigidBodyState& s, HullLoads& out, HullHydrostatics* diag) const;
  // The contributions of the last Evaluate (hydro != kNone), summed in member order.
  void AccumulateHydrodynamic(HullLoads& out) const;
  Vec6 BuoyancyLoads(const FluidField& field, const RigidBodyState& pose, double t_s, FieldScale scale);
  Mat6 Stiffness(const FluidField& field, const RigidBodyState& pose, double t_s, FieldScale scale,
                 HydrostaticSteps steps);

  std::vector<HullMemberSpec> specs_;
  std::vector<Member> members_;
  double rho_;
  double g_;
  const FluidField* fluid_;
  MorisonParts parts_;

  // Work arrays, sized at construction.
  Mat3 body_to_global_ = Mat3::Identity();  // Aᵀ at the last evaluated pose
  std::vector<Vec3> nodes_;      // strip end points, Σ (strips + 1), global
  std::vector<Wet> strips_;      // Σ strips
  std::vector<Wet> caps_;        // 2 per member (index 2 m: end a, 2 m + 1: end b); unused if open
  std::vector<Vec3> axis_;       // per member: e (global)
  std::vector<Vec3> u_fluid_;    // per item (strips, then caps): fluid velocity at its wet centroid
  std::vector<Vec3> a_fluid_;
  // Per chunk, its wet items (wet strips, wet closed caps), where the fluid is needed, compacted
  // into the chunk's range [c chunk_capacity_, (c + 1) chunk_capacity_).
  std::vector<std::size_t> wet_index_;  // their item numbers
  std::vector<Vec3> wet_points_, wet_u_, wet_a_;
  std::vector<double> waterplane_;  // per strip: waterplane area (diagnostics)
  // Parallel strips: per member (refreshed by step (1)), per item, per chunk.
  std::vector<int> strip_member_;     // member of each strip
  std::vector<double> sigma_;         // |e_h|
  std::vector<Vec3> down_;            // the in-section downward direction m
  std::vector<Mat3> projector_;       // P = I − e eᵀ
  std::vector<Vec3> centripetal_axis_;  // ω_g × (ω_g × e)
  Vec3 omega_g_ = Vec3::Zero();
  std::vector<Contribution> contribution_;  // per item
  ParallelRunner* runner_ = nullptr;
  int chunks_ = 1;
  // Look-ahead (BeginAhead): the evaluation's arguments, and which chunks have run.
  bool ahead_ = false;
  RigidBodyState ahead_state_;
  double ahead_t_s_ = 0.0;
  FieldScale ahead_scale_;
  Hydro ahead_hydro_ = Hydro::kNone;
  bool ahead_mean_surface_ = false;
  bool ahead_grid_on_ = false;
  GridStep ahead_grid_;
  std::vector<unsigned char> ahead_done_;  // per chunk
  int chunk_capacity_ = 0;  // items per chunk at most: chunk c's wet arrays are [c cap, (c + 1) cap)
  // Time grid (EnableTimeGrid): per item, the samples at T_k, T_{k+1} and whether each was taken in
  // the water (its u, a valid); per item, the last evaluation's strip-fully-wet flag and source.
  double grid_interval_s_ = 0.0;  // 0: off
  double grid_ramp_s_ = 0.0;
  std::int64_t grid_k_ = 0;
  bool grid_valid_ = false;
  std::int64_t grid_passes_ = 0;
  std::vector<WaveSample> grid_s0_, grid_s1_;
  std::vector<unsigned char> grid_wet0_, grid_wet1_;
  std::vector<unsigned char> fully_wet_;  // strips, closed caps: wholly under the plane (wet centroid = centre)
  std::vector<unsigned char> on_grid_;    // u, a from the grid at the last evaluation
  // Per chunk, its grid items compacted like the wet ones, and how many there were.
  std::vector<std::size_t> grid_index_;
  std::vector<Vec3> grid_points_, grid_u_, grid_a_;
  std::vector<WaveState> grid_state_;
  std::vector<int> chunk_grid_items_;
};

}  // namespace fps::engine
