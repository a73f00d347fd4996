#pragma once
// Strong coupling (paper §3.2, Fig. 2): every line's free nodes and the hull's six generalized
// coordinates q = (x_G, θ) form ONE implicit system, advanced by the same Newmark-family driver that
// advances a single line. The hull enters as a 6-DOF node:
//   translation:  (m I + A_tt) a_G + A_tr ω̇_g − F + Σ_i R_i = 0
//   rotation:     Gᵀ [ A_rt a_G + (I_g + A_rr) ω̇_g + ω_g × I_g ω_g − M + Σ_i r_i × R_i ] = 0
// with ω_g = G θ̇ (G = Aᵀ B), ω̇_g = G θ̈ + Aᵀ Ḃ θ̇, I_g = Aᵀ I A, loads (F, M, A) from the hull load
// models at the trial state, and R_i = (I + G) of line i at its top node — the force the line needs
// from its support. Large rotations: Newmark integrates the Euler angles themselves as generalized
// coordinates and the rotational equation is projected with Gᵀ (virtual rotation δφ_g = G δθ), which
// is exact for any rotation short of the pitch singularity (checked every evaluation).
// Connection (StcOptions::connection):
//   kConstraint (default): exact kinematic constraint — a line's top node is not an unknown; it
//     follows the hull, x_f = x_G + Aᵀ X_f, and its Newton variation is δx_f = T_f δq, T_f = [I, −[r_f]× G].
//   kStiffElement: the paper's connection element (§3.2.3: "stiffness sufficiently high to assume a
//     rigid behavior, and with negligible mass"): the top node x_t is an unknown (the last block of
//     its line) tied to the fairlead point by a linear 3-DOF spring of stiffness
//       k_c = connection_stiffness_factor × EA/L0 of the line's top element,
//     force k_c (x_t − x_f(q)) on the hull at x_f and its opposite on the top node (the element is
//     massless and has no hydrodynamics; the top node keeps the line's own lumped mass). Energy
//     ½ k_c |x_t − x_f(q)|², so the Newton blocks are k_c I (top), −k_c T (top–hull) and k_c TᵀT plus
//     the geometric term (∂Tᵀ/∂q) F (hull; the latter in the finite-difference hull block, with the
//     connection force held like a line reaction). The constraint is its k_c → ∞ limit; the error
//     in the results is O(1/k_c) (tests/coupling_options_test.cc measures the rate).
//
// Newton matrix (DOFs: lines in order, then q):
//   [ K_II        K_If T      ]   K_II: the line's free-node blocks; K_If, K_fI, K_ff: its couplings to,
//   [ Tᵀ K_fI   K_hh + Tᵀ K_ff T ]  and self-block of, the top node; K_hh: the hull's own block.
// K_hh = w_m M_q + w_x (∂f/∂q + (γ/βΔt) ∂f/∂q̇) with the analytic generalized mass M_q and the
// force part f differentiated by central differences (the line reactions held, so the lever-arm
// terms of r_i × R_i are in it). The position-dependence of the added mass is not linearised.
// With `symmetric` (required by the global Cholesky solver, default) every block is replaced by its
// symmetric part — the residual is unchanged, so converged results are too; Newton just loses the
// (small) nonsymmetric hydrodynamic terms.
//
// Two solvers of the same matrix:
//   kGlobal: one sparse matrix over all DOFs, CHOLMOD LLᵀ, symbolic analysis once, numeric
//            factorisation per Newton iteration (the paper's method).
//   kCondensed: each line's matrix carries its top node as the last block, so its factorisation's
//            last pivot is S_i = K_ff − K_fI K_II⁻¹ K_If and its forward sweep condenses the
//            right-hand side; the hull solves (K_hh + Σ T_iᵀ S_i T_i) δq = b_h + Σ T_iᵀ g_i (6×6) and
//            each line back-substitutes from δx_f = T_i δq. Per-line work runs on the ParallelRunner;
//            reductions run in line order afterwards.
//            With connection elements the whole line (top node included, its pivot now
//            S_i + k I with k = w_x k_c) is the subdomain and the spring the interface: with
//            P_i = (S_i + k I)⁻¹ and y_i the top block after the forward sweep,
//              hull  (K_hh + Σ T_iᵀ (k I − k² P_i) T_i) δq = b_h + Σ k T_iᵀ P_i y_i,
//              top   δx_t = P_i (y_i + k T_i δq), then the line's back substitution.
//            (k I − k² P_i = k P_i S_i: the two springs S_i and k in series.)
//
// Frame lines (frame_line.h, top_end clamped; the constraint connection only): the top is a 6-DOF
// clamp. Its position and the spin of its triad follow the hull, [δx_f; δφ_f] = T_f δq with
//   T_f = [ I  −[r_f]× G ;  0  G ]   (6×6, GeneralizedHull::ClampJacobian),
// the triad itself being Q_top = R Q_top,0, R = A(θ)ᵀ A(θ_ref) (θ_ref: the hull attitude at which the
// lines' start shapes were built), with angular velocity ω_g and acceleration ω̇_g. The line reaction
// is then a force R_i and a moment m_i at the top (the top node's force and moment rows of I + G), and
// the hull's rotational equation gains Gᵀ (r_i × R_i + m_i). Everything above holds with 6×6 blocks:
// the line's factorisation carries its top node as the last 6×6 block (FrameLineSolver::
// EnableTopCoupling), S_i = T_fᵀ S T_f, g_i = T_fᵀ g, and the global matrix holds the line's 6×6
// blocks, coupled to the hull by K_If T_f, with K_hh + T_fᵀ K_ff T_f. The frame line's tangent is
// nonsymmetric (spins are not coordinates); `symmetric` uses its symmetric part, as for trusses.
// Lines over processes (condensed solver, engine/coupling/stc_reduction.h): with an StcReduction this
// object holds only some lines of the system (lines[i] null for the others) and the hull; the sums
// over lines above, ReferenceForce and Newton's norms take every line's term from GatherLines and are
// formed in line order, as without one, so every part follows the single-process run bit for bit.
// Per Newton iteration that is one gather in Evaluate (top reactions, reference forces, status, and
// with a tangent the blocks T_iᵀ S_i T_i), one in Solve (T_iᵀ g_i) and one in Norms (‖r_i‖₂², max |r_i|,
// max |Δx_i|); the DOF vectors are this part's lines then the hull, and Norms reports the worst DOF
// in the single-process numbering (system_offset).
#include <array>
#include <cstdint>
#include <chrono>
#include <limits>
#include <memory>
#include <vector>

#include "engine/core/parallel_runner.h"
#include "engine/coupling/hull_kinematics.h"
#include "engine/coupling/hull_model.h"
#include "engine/coupling/stc_reduction.h"
#include "engine/integrators/newmark_family.h"
#include "engine/line/frame_line.h"
#include "engine/line/line_solver.h"
#include "engine/solvers/cholmod_solver.h"

namespace fps::engine {

enum class StcSolver { kCondensed, kGlobal };
const char* ToString(StcSolver s);

// How each line's top is tied to the hull (see the header comment).
enum class StcConnection { kConstraint, kStiffElement };
const char* ToString(StcConnection c);

struct StcOptions {
  StcSolver solver = StcSolver::kCondensed;
  SparseOrdering ordering = SparseOrdering::kAmd;  // global solver only
  SparseFactor factor = SparseFactor::kLdlt;       // global solver only: CHOLMOD's LDLᵀ (default) or LLᵀ
  bool symmetric = true;  // must be true for kGlobal
  // Central-difference steps for the hull block: translations [m] and rotations [rad]. Relative
  // errors ~ (step/L)² from truncation and eps |f| / (step k) from round-off; both < 1e-6 for hulls.
  double fd_step_m = 1e-4;
  double fd_step_rad = 1e-6;
  StcConnection connection = StcConnection::kConstraint;
  // kStiffElement only: k_c = factor × EA/L0 of the line's top element, > 0. The connection then
  // moves the top by |F|/k_c from the fairlead (|F| the top tension): 1e3 makes that 1e-3 of the top
  // element's elastic stretch, and the results differ from the constraint's by O(1/factor) (at 1e3,
  // 8e-8 m of surge over 20 s in waves, with a Newton matrix 3.6× worse conditioned than the
  // constraint's; tests/coupling_options_test.cc).
  double connection_stiffness_factor = 1e3;
  // The hull block's load Jacobian (∂f/∂q + c ∂f/∂q̇, 12 evaluations of every hull load model by
  // central differences) at every Newton iteration (false) or once per time step, at the step's first
  // tangent, and reused by its later iterations (true). The residual is exact either way, so both
  // converge to the same solution within the Newton tolerance; reuse trades a little convergence rate
  // on the hull DOFs for 12 hull evaluations per iteration (the mass part is always current).
  bool hull_jacobian_once_per_step = true;
  // With hull_jacobian_once_per_step: reuse it over this many steps (modified Newton on the hull
  // block across steps; the Newmark weights must be unchanged, i.e. the same Δt, else it is
  // refreshed). 1 = refreshed at every step.
  int hull_jacobian_interval_steps = 10;
  // Seabed refresh of a reused factorisation (condensed solver, truss lines; 0 = off). In an
  // evaluation without a tangent (the Newton iteration may then solve with the factorisation of an
  // earlier iterate: NewtonSettings::reuse_contraction), a line gets a fresh tangent, factorisation
  // and condensed block S_i (and the 6×6 hull matrix is refactorised) when at one of its nodes the
  // seabed contact's tangent block K_sb = w_x ∂G/∂x + w_v ∂G/∂v (EvaluateSeabedNode, with the weights
  // of the last tangent) differs from the one in its factorisation by more than this fraction of the
  // node's inertia term w_m m_j (m_j = half the structural and normal added mass of its elements):
  //   max_ab |K_sb(now) − K_sb(factorised)|_ab > seabed_tangent_refresh × w_m m_j.
  // A node touching down or lifting off changes its diagonal by w_x kA + w_v cA ≈ 2.3 w_m m_j (a
  // riser node on the default seabed, Δt = 0.01 s), and the damper's tangent varies as fast across
  // the touchdown band; the old factorisation then throws the node through the seabed and back
  // (docs/performance.md §19). Only the Newton matrix changes, never the residual.
  // Global solver (its LDLᵀ factor; not with LLᵀ): the same test, node by node, and every node over
  // the limit has its block's change sym(K_sb(now)) − sym(K_sb(factorised)) applied to the global
  // factor by rank-one updates and downdates (CholmodSolver::UpdateBlocks) instead of a new
  // factorisation; the rest of the matrix stays the last tangent's. A refused update (the modified
  // matrix not positive definite) gives a full tangent at the weights of the last one.
  double seabed_tangent_refresh = 0.1;
  // Condensed solver with the symmetric tangent (kSymmetricLdlt lines): what a stale line gets.
  // true: only its stale nodes' blocks change — sym(K_sb(now)) − sym(K_sb(factorised)) added to the
  // line's assembled tangent (the rest stays the last tangent's, as for the global solver) — and its
  // LDLᵀ is redone from the first of them (BlockTridiagonalLdlt::FactorizeFrom); the line's
  // evaluation stays a residual. false: a whole new tangent of the line at the last weights (also
  // what a nonsymmetric tangent, or a failed refactorisation, gets). Both are Newton matrices of the
  // same residual. true is the default (since session 29): 6.3 % fewer instructions over 30 s of the
  // case study (docs/performance.md §43), 6-9 % less time in the full run. Its lines' old element
  // tangents converge linearly, so their iterations end just below the residual tolerance, where a
  // whole tangent's end far below it: at the case study's 1e-4 a four-chain top tension 296 N (of
  // 414 kN) from a tightly converged run against 17 N, a distance set by the residual tolerance that
  // shrinks with it (0.7 N against 0.08 N at 1e-6; tests/stc_root_distance_test.cc, §44).
  bool seabed_refresh_nodes = true;
  // Nested line iterations (either solver; truss lines with the constraint connection; 0 = off): at
  // most this many Newton corrections of a line on its own per whole-system iteration
  // (NewmarkSystem::Refine). When the system's iterate failed the convergence test while
  // the hull's own residual rows pass the residual test, every line whose own rows fail it is
  // corrected with the hull held at the iterate and its top following it: line i solves
  // K_II δx_I = −r_I with its own factorisation (the condensed one: the forward sweep with a zero
  // top block, the back substitution from δx_f = 0), d, v, a of its DOFs move by the Newmark
  // relations, and the line alone is evaluated again (the seabed refresh above applies), until its
  // rows pass; a correction that does not lower ‖r_i‖₂ is undone. The hull's residual changes only
  // through the line's top reaction, by T_iᵀ ΔR_i = GeneralizedForce(X_f, ΔR_i), added to its rows
  // without evaluating the hull. The refined iterate then takes the whole-system test (residual,
  // increment from the last iterate including the lines' own corrections, θ): the converged state
  // meets the same tests as without nesting. Lines over processes: each part nests its lines, and
  // one exchange in Refine gives every part every line's outcome (the same bits as one process).
  // Global solver: a line the nesting corrects factorises its last tangent then (block LDLᵀ, as the
  // condensed solver's; Evaluate only assembles the lines' tangents), with the seabed blocks that
  // Evaluate's refresh put into the global factor added to it (so the line solves with its rows of
  // the global matrix); no refresh is applied inside the nesting (it would change the CHOLMOD factor
  // the next whole-system correction uses), and that factor stays as Evaluate left it (modified
  // Newton): the hull's rows change only through T_iᵀ ΔR_i, as above.
  int line_iterations = 2;
};

// Per-phase wall times [s], summed over the run.
struct StcTimings {
  double line_evaluate = 0.0;  // line assembly + factorisation + condensation (parallel phase)
  double hull = 0.0;           // hull loads and its tangent block
  double reduction = 0.0;      // 6×6 reduction / global assembly
  double factorize = 0.0;      // hull 6×6 or global CHOLMOD factorisation
  double solve = 0.0;          // forward/back substitution (parallel) or global solve
  long evaluations = 0, tangents = 0, solves = 0;
  long hull_jacobians = 0;  // central-difference hull Jacobians computed (12 hull evaluations each)
  long hull_loads_reused = 0;  // Evaluate's hull loads taken from the memo (same state, same step)
  long seabed_refreshes = 0;   // lines refreshed by StcOptions::seabed_tangent_refresh (condensed)
  long seabed_blocks = 0;      // node blocks changed by the same test: the global solver's rank updates
                               // of its factor, the condensed solver's (seabed_refresh_nodes) in lines
  long seabed_block_fallbacks = 0;  // global: updates refused (not positive definite), a full tangent instead
  double exchange = 0.0;    // in StcReduction::GatherLines (lines over processes; waiting included)
  long exchanges = 0;
  double nested = 0.0;      // StcOptions::line_iterations: the lines' own corrections and evaluations
  long nested_lines = 0;        // line refinements (a line corrected on its own in one Refine)
  long nested_corrections = 0;  // their corrections (each one line evaluation)
  long nested_undone = 0;       // corrections undone (the line's residual did not fall)
};

class StrongCoupling final : public NewmarkSystem {
 public:
  // lines[i] must have EnableTopCoupling() called with a mode matching options (done here).
  // fairleads_body[i]: line i's top in body coordinates (from the CG). All pointers outlive this.
  // frames (empty, or one per line): frames[i] != nullptr makes line i that frame line (top clamped;
  // EnableTopCoupling is called here; lines[i] is then ignored and may be null), its top triad turning
  // by A(θ)ᵀ hull_reference_A, hull_reference_A = A(θ_ref) (see the header).
  // reduction: null (every line here), or this part's lines of a system split over processes (see
  // above): lines[i] non-null exactly for i in reduction->local_lines(), fairleads_body for every
  // line; condensed solver only, truss lines only. Then collective (the lines' DOF counts are gathered).
  StrongCoupling(std::vector<LineSolver*> lines, std::vector<Vec3> fairleads_body, HullModel* hull,
                 LoadSchedule schedule, StcOptions options, ParallelRunner* runner,
                 std::vector<FrameLineSolver*> frames = {}, const Mat3& hull_reference_A = Mat3::Identity(),
                 StcReduction* reduction = nullptr);

  // Initial DOF vectors from the lines' current positions/velocities and the hull state.
  Eigen::VectorXd InitialDisplacements(const RigidBodyState& hull) const;
  Eigen::VectorXd InitialVelocities(const RigidBodyState& hull) const;
  // The hull's rigid-body state from DOF vectors.
  RigidBodyState HullState(const Eigen::VectorXd& d, const Eigen::VectorXd& v) const;

  int num_lines() const { return static_cast<int>(lines_.size()); }  // of the system
  bool is_frame(int i) const { return !frames_.empty() && frames_[i] != nullptr; }
  // DOF offset of line i in this object's DOF vectors (-1 for a line held elsewhere), and its DOF count.
  int line_offset(int i) const { return offset_[i]; }
  int line_dofs(int i) const { return is_frame(i) ? frames_[i]->num_dofs() : lines_[i]->num_dofs(); }
  int hull_offset() const { return hull_offset_; }
  // The lines held here (all without a reduction), increasing.
  const std::vector<int>& local_lines() const { return local_; }
  // The single-process DOF numbering (lines in order, then the hull): line i's first DOF, the hull's.
  // Equal to the DOF offsets here without a reduction.
  int system_offset(int i) const { return system_offset_[i]; }
  int system_hull_offset() const { return system_offset_.back(); }
  // The line of a system DOF (-1: a hull DOF) and, through line_dof, the DOF within it.
  int LineOfSystemDof(int dof, int* line_dof) const;
  // The first line (system index) whose evaluation failed (a singular tangent) in the last Evaluate,
  // or -1. The same on every part.
  int failed_line() const { return failed_line_; }
  const StcTimings& timings() const { return timings_; }
  const StcOptions& options() const { return options_; }
  // Loads on the hull at the last evaluation (hull models only, without the lines).
  const HullLoads& hull_loads() const { return loads_; }
  // Sum of the line forces on the hull (global) and their moment about the CG, at the last evaluation.
  const Vec3& line_force() const { return line_force_; }
  const Vec3& line_moment() const { return line_moment_; }
  double global_factor_nnz() const { return cholmod_ ? cholmod_->factor_nnz() : 0.0; }
  // CHOLMOD's reciprocal condition estimate of the last global factorisation (global solver; 0
  // otherwise), and of the last 6×6 reduced hull matrix (condensed solver; 0 otherwise).
  double global_rcond() const { return cholmod_ ? cholmod_->rcond() : 0.0; }
  double reduced_rcond() const { return reduced_rcond_; }
  // The global solver's CHOLMOD object (its DenseMatrix() is the last assembled Newton matrix), or
  // null with the condensed solver. Diagnostics.
  const CholmodSolver* global_solver() const { return cholmod_.get(); }
  // Line i's connection stiffness k_c [N/m] (0 with the exact constraint).
  double connection_stiffness(int i) const { return k_conn_[i]; }

  // --- NewmarkSystem ---
  int num_dofs() const override { return num_dofs_; }
  void PrepareStep(double t_new, const double* d_last, const double* v_last) override;
  bool Evaluate(const double* d, const double* v, const double* abar, double* inertia, double* force,
                const TangentWeights* w) override;
  void Solve(double* rhs) override;
  double ReferenceForce() const override;
  void AcceptStep() override;
  // Newton's norms over every DOF. The hull's three rotation rows are put in the units of the others
  // first: the moment residual divided by the hull's radius of gyration about that axis, r_k =
  // sqrt(I_kk / m) (the force at r_k that gives the same angular acceleration), and the rotation
  // increment multiplied by r_k (the displacement of a point at r_k). Without it a moment in N m was
  // judged against the lines' reference force in N and a rotation in rad against the tolerance in m:
  // the pitch moment had to fall below ~0.1 N m, which cost the case-study models a Newton iteration
  // in most steps, while a rotation of 1e-6 rad (3e-5 m at a fairlead 30 m away) passed.
  NewtonNorms Norms(const Eigen::VectorXd& r, const Eigen::VectorXd* dx) override;
  bool AllFinite(const Eigen::VectorXd& x) override;
  // StcOptions::line_iterations.
  RefineStatus Refine(const NewmarkIterate& iterate) override;

  // Floor of r_k (a point-mass hull would otherwise give 0).
  static constexpr double kMinGyrationRadius_m = 1.0;
  // r_k of Norms for axis k = 0, 1, 2.
  double hull_gyration_radius_m(int k) const { return hull_gyration_m_[k]; }

 private:
  // Hull residual parts at the generalized state h (line reactions frozen in top_in_/top_g_).
  // memo: Evaluate's own call, whose hull loads are kept and reused while the state is the same.
  void HullParts(const GeneralizedHull& h, const LoadContext& ctx, Vec6* inertia, Vec6* force, bool memo = false);
  void HullForceOnly(const GeneralizedHull& h, const LoadContext& ctx, Vec6* force);
  void HullTangent(const double* q, const double* qd, const double* qdd, const LoadContext& ctx,
                   const TangentWeights& w);
  // StcOptions::seabed_tangent_refresh: line i's seabed tangent blocks at its unknown nodes at (d, v)
  // (the line's own DOF arrays) with weights w, compared with seabed_kt_[i] (true: stale); with
  // store, written there instead (after a tangent). No allocation. Without store, on a friction-free
  // seabed, a false result leaves the nodes' normal forces in seabed_fn_[i] (SeabedNormalsStale).
  bool SeabedTangentStale(int i, const double* d, const double* v, const TangentWeights& w, bool store);
  // The global solver's form: every stale node of line i (the same test) has its block's change
  // recorded in seabed_dk_[i] (symmetric part, the global matrix's) and its stored block renewed.
  void CollectSeabedBlocks(int i, const double* d, const double* v, const TangentWeights& w);
  // Applies the recorded changes of every line, in line order, to the global factor; false if refused.
  bool UpdateGlobalSeabedBlocks();
  // Evaluate's part for truss line i (its top kinematics set): the line's Evaluate at the system
  // arrays d ... force (offset here), with the seabed refresh when refresh_on (sets refreshed_[i]),
  // and after a tangent its T_i, k_w_, S_i. False if the line's factorisation failed.
  bool EvaluateTrussLine(int i, const double* d, const double* v, const double* abar, double* inertia,
                         double* force, const TangentWeights* w, bool refresh_on);
  // S_i (and P_i) from line i's factorisation's last pivot, with its T_i and k_w_ (condensed solver).
  void CondenseLine(int i);
  // StcOptions::seabed_refresh_nodes: every stale node's block change added to line i's assembled
  // tangent and its stored block renewed (on a friction-free seabed also seabed_fn_[i] filled:
  // *normals = true). Returns the first stale node (-1: none).
  int RefreshSeabedBlocks(int i, const double* d, const double* v, bool* normals);
  // StcOptions::line_iterations: line i's own corrections within Refine (see there).
  struct NestedLine {
    int corrections = 0;     // 0: the line passed (or cannot be nested) and is unchanged
    bool ok = true;          // its evaluations succeeded
    bool undone = false;     // its last correction was undone
  };
  NestedLine RefineLine(int i, const NewmarkIterate& it, double tolerance_N, bool refresh_on);
  // The condensed hull matrix K_hh + Σ S_i (line order) and its LU; false if singular or not finite.
  bool FactorizeReducedHull();
  void BuildGlobalPattern();
  void FillGlobal();
  LoadContext ContextAt(double t) const;
  // With a reduction: pack(i, slot) writes held line i's `width` values, unpack(i, slot) reads line
  // i's for every line in line order (StcReduction::GatherLines in between).
  template <class Pack, class Unpack>
  void Exchange(int width, Pack&& pack, Unpack&& unpack);

  std::vector<LineSolver*> lines_;
  std::vector<FrameLineSolver*> frames_;  // empty, or per line (null: a truss line)
  Mat3 A_ref_ = Mat3::Identity();         // A(θ_ref) for the frame lines' top rotation
  std::vector<Vec3> fairleads_;
  HullModel* hull_;
  LoadSchedule schedule_;
  StcOptions options_;
  ParallelRunner* runner_;
  StcReduction* reduction_;
  std::vector<int> local_;           // the lines held here
  std::vector<int> system_offset_;   // per line, then the hull: single-process DOF offsets

  std::vector<int> offset_;  // DOF offset of each line (held here)
  int hull_offset_ = 0, num_dofs_ = 0;
  double t_ = 0.0;
  double hull_reference_force_ = 1.0;
  double hull_gyration_m_[3] = {1.0, 1.0, 1.0};  // r_k of Norms

  GeneralizedHull h_;
  HullLoads loads_, loads_work_;
  Vec3 line_force_ = Vec3::Zero(), line_moment_ = Vec3::Zero();
  std::vector<Vec3> top_in_, top_g_;                    // per line, frozen for the hull tangent
  std::vector<Vec3> top_min_, top_mg_;                  // per frame line: the top moments (0 for trusses)
  std::vector<Eigen::Matrix<double, 3, 6>> T_;           // per line at the last tangent
  std::vector<Mat6> Tf_;                                 // per frame line: the 6×6 clamp T_f
  std::vector<Mat6> S_;                                  // per line condensed 6×6
  std::vector<Vec6> g_;                                  // per line condensed rhs
  std::vector<double> k_conn_;                           // per line k_c (0: constraint)
  std::vector<double> k_w_;                              // per line w_x k_c at the last tangent
  std::vector<Mat3> P_;                                  // per line (S_i + k I)⁻¹ (connection elements)
  double reduced_rcond_ = 0.0;
  std::vector<Eigen::VectorXd> ext_;                     // per line extended work vector
  std::vector<Eigen::VectorXd> nest_x_;                  // per line its last nested correction
  std::vector<NestedLine> nested_;                       // per line the last Refine's
  std::vector<Vec3> nest_in_, nest_g_;                   // per nested line its new top reaction
  std::vector<double> nest_ref_;                         // and reference force
  std::vector<char> line_ok_;
  // StcOptions::seabed_tangent_refresh: per line, per unknown node, the seabed tangent block in the
  // line's factorisation, and w_m m_j's mass m_j; the weights of the last tangent; per line, whether
  // the last Evaluate refreshed its tangent.
  std::vector<std::vector<Mat3>> seabed_kt_;
  std::vector<std::vector<std::uint8_t>> seabed_kt_nonzero_;  // seabed_kt_[i][u] != 0
  std::vector<int> seabed_kt_end_;  // per line: 1 + the last u with seabed_kt_nonzero_ (0: none)
  // Friction-free seabed: per line, the zz entries of seabed_kt_ (its only nonzero ones there), and
  // the normal forces of its nodes below the seabed from the last test that found it not stale
  // (SeabedNormalsStale), for its EvaluateWithSeabedNormals; seabed_know_ the test's scratch (the
  // nodes' K_zz now).
  std::vector<std::vector<double>> seabed_kzz_, seabed_fn_, seabed_know_;
  std::vector<std::vector<double>> node_mass_;
  TangentWeights w_last_;
  bool have_w_last_ = false;
  std::vector<char> refreshed_;
  std::vector<int> line_blocks_;  // per line: node blocks its last refresh changed (seabed_refresh_nodes)
  // Global solver: per line, the stale nodes of the last Evaluate and their blocks' changes; all of
  // them in line order for CholmodSolver::UpdateBlocks.
  std::vector<std::vector<int>> seabed_du_;
  std::vector<std::vector<Mat3>> seabed_dk_;
  std::vector<int> update_first_;
  std::vector<Mat3> update_dk_;
  bool global_refresh_ = false;  // the global solver's seabed refresh is on (LDLᵀ, threshold > 0)
  int failed_line_ = -1;
  bool nesting_ = false;  // StcOptions::line_iterations > 0 with the constraint connection
  // Per line: its ldlt()/factorization() holds the factorisation of its last tangent (always with the
  // condensed solver; global: once RefineLine has factorised it, LineSolver::FactorizeAssembledTangent).
  std::vector<char> line_factored_;
  std::vector<double> ref_;                              // per line ReferenceForce at the last Evaluate
  std::vector<std::array<double, 4>> norms_;             // per line Σ r², max |r|, its DOF, max |Δx|
  std::vector<double> send_, recv_;                      // GatherLines buffers (with a reduction)
  Mat6 K_hh_ = Mat6::Zero(), K_red_ = Mat6::Zero();
  Mat6 J_force_ = Mat6::Zero();  // the hull load Jacobian of the last refresh (see StcOptions)
  double J_time_ = std::numeric_limits<double>::quiet_NaN(), J_wx_ = 0.0, J_wv_ = 0.0;  // its key
  double J_seen_time_ = std::numeric_limits<double>::quiet_NaN();  // the last step time seen
  long J_steps_seen_ = 0, J_refresh_step_ = 0;  // steps seen; the step of the last refresh
  Eigen::PartialPivLU<Mat6> red_lu_;
  // The hull models' loads at Evaluate's last hull state, keyed by the bits of (t, x_G, θ, v, ω).
  // Newton evaluates the residual alone and then, at the SAME state, the tangent; between PrepareStep
  // and AcceptStep the models' Loads(s, ctx) is a function of (s, t) only (the radiation history, the
  // load caches' memo, the members' geometry depend on nothing else), so the memo gives the same
  // bits as evaluating again. Cleared by PrepareStep and AcceptStep.
  HullLoads memo_loads_;
  std::array<double, 13> memo_key_{};
  bool memo_valid_ = false;

  std::unique_ptr<CholmodSolver> cholmod_;
  std::vector<int> col_ptr_, row_index_;
  StcTimings timings_;
};

}  // namespace fps::engine
