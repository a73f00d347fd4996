#pragma once
// One line as a Newmark system: the free nodes 1..n-2 are the unknowns, the anchor (node 0) is fixed
// and the top (node n-1) follows a prescribed motion, exactly as weak coupling drives it from the hull.
// Owns all its work arrays (allocated at construction: the time loop allocates nothing).
#include <array>
#include <optional>
#include <vector>

#include "engine/environment/fluid_field.h"
#include "engine/environment/kinematics_time_grid.h"
#include "engine/integrators/newmark_family.h"
#include "engine/line/line_model.h"
#include "engine/line/top_motion.h"
#include "engine/line/truss_element.h"
#include "engine/solvers/block_tridiagonal.h"
#include "engine/solvers/block_tridiagonal_twisted.h"

namespace fps::engine {

// How environmental loads are scaled in time.
struct LoadSchedule {
  double ramp_s = 0.0;        // waves ramp in over this time
  bool ramp_current = false;  // also ramp the current (a run that does not start from statics)
};

struct LineStaticsResult {
  bool converged = false;
  int iterations = 0;       // Newton iterations over all load steps
  int load_steps = 1;
  double residual = 0.0;    // final relative residual
  int worst_node = -1;
  std::vector<double> residual_history;  // per iteration of the last load step
  std::string message;
};

class LineSolver final : public NewmarkSystem {
 public:
  LineSolver(const LineModel& model, const FluidField* fluid, const TopMotionSource* top,
             LoadSchedule schedule);

  // Touchdown smoothing of the seabed law (SeabedModel::smoothing_fraction, >= 0; 0 = the sharp law).
  // The constructor applies the model's value; outside the time loop (it sizes a per-node array).
  void SetSeabedSmoothing(double fraction);
  double seabed_band_m(int node) const { return seabed_band_m_[node]; }
  const double* seabed_bands_m() const { return seabed_band_m_.data(); }  // per node

  // Places the nodes (anchor first, top last); velocities zero.
  void SetPositions(const std::vector<Vec3>& x);

  // Static equilibrium at time t (top at its position then; waves off; current at full, or at the
  // ramp value when the current is ramped) by Newton with backtracking, from the current positions.
  // Applies the current in load steps when the direct solve fails.
  LineStaticsResult SolveStatics(const StaticsSpec& spec, double t_s = 0.0);

  // Starts the dynamic integration from the current positions and velocities at time t0.
  bool StartDynamics(const NewmarkParams& params, const NewtonSettings& newton, double t0);
  // Advances one step; on failure returns the step result (state at the last converged time).
  StepResult Advance(double dt) { return integrator_.Advance(dt); }
  double time() const { return integrator_.time(); }

  // --- Results (valid after statics, StartDynamics or a converged step) ---
  const LineModel& model() const { return model_; }
  const std::vector<Vec3>& positions() const { return x_; }
  const std::vector<Vec3>& velocities() const { return v_; }
  const std::vector<double>& tensions() const { return tension_; }  // per element
  // Force the line applies to its top support (the vessel), global frame: -(I + G) at the top node
  // (with EnableTopSpring: the connection force k_c (x_t - x_f), equal to it at convergence).
  const Vec3& top_force() const { return top_force_; }
  // Force the anchor applies to the line... as seen by the anchor: -(I + G) at node 0.
  const Vec3& anchor_force() const { return anchor_force_; }

  // --- NewmarkSystem ---
  int num_dofs() const override { return 3 * num_unknown_nodes(); }
  void PrepareStep(double t_new, const double* d_last, const double* v_last) override;
  bool Evaluate(const double* d, const double* v, const double* abar, double* inertia,
                double* force, const TangentWeights* w) override;
  // Evaluate's residual (w = nullptr) with the seabed normal force of every unknown node below the
  // seabed given: seabed_fn[u] for node u + 1 wherever its z < z_b, exactly what EvaluateSeabedNode
  // would subtract from its G_z there (SeabedNormalsStale, engine/coupling/stc_seabed_stale.h, forms
  // them while it tests a line). Friction-free seabeds only (no tangential force is added). The same
  // bits as Evaluate: the same subtraction, of +0.0 where EvaluateSeabedNode subtracts nothing.
  bool EvaluateWithSeabedNormals(const double* d, const double* v, const double* abar, double* inertia,
                                 double* force, const double* seabed_fn);
  void Solve(double* rhs) override {
    if (tangent_mode_ == TangentMode::kSymmetricLdlt)
      ldlt_.Solve(rhs);
    else if (UsesTwistedLu())
      twisted_.Solve(rhs);
    else
      lu_.Solve(rhs);
  }
  double ReferenceForce() const override { return reference_force_; }
  void AcceptStep() override;
  // AcceptStep for a line inside a coupled system whose driver leaves the arrays of the last Evaluate
  // unchanged until the next PrepareStep passes them back as d_last, v_last (StrongCoupling under
  // NewmarkIntegrator, whose converged buffers become the next step's d_n, and stay so through a
  // failed step and its retries): PrepareStep then skips its copies of them, as after this solver's
  // own integrator (the same bits; tests/line_evaluate_inplace_test.cc). A new integrator's
  // Initialize rewrites its buffers: the coupled system must be built anew, or call
  // EnableTopCoupling, which forgets the kept state.
  void AcceptStepKeepingState();

  // The last assembled tangent and its factorisation (for tests and diagnostics). factorization() is
  // the block Thomas LU, which factorises the tangent when UsesTwistedLu() is false (top-coupled kLu).
  const BlockTridiagonalMatrix<3>& tangent() const { return J_; }
  const BlockTridiagonalLu<3>& factorization() const { return lu_; }
  // kLu without top coupling (weak coupling, statics) factorises with the two-ended block LU
  // (engine/solvers/block_tridiagonal_twisted.h, docs/performance.md §21): nothing there needs the last
  // pivot to be the top node's Schur complement. SetTwistedLu(false) selects the Thomas LU instead
  // (for tests and A/B measurements; outside the time loop).
  bool UsesTwistedLu() const { return twisted_enabled_ && tangent_mode_ == TangentMode::kLu && !top_coupled_; }
  void SetTwistedLu(bool enabled) { twisted_enabled_ = enabled; }
  // PrepareStep copies d_last, v_last into the node arrays unless they are the state AcceptStep
  // already copied there from this solver's own integrator (docs/performance.md §26, the same bits);
  // true: copy always (tests, A/B).
  void SetCopyStateInPrepareStep(bool always) { copy_state_always_ = always; }
  const BlockTridiagonalTwistedLu<3>& twisted_factorization() const { return twisted_; }

  // --- Strong coupling (coupling/coupled_system.h) ---
  // How the tangent is factorised after assembly. kLu: the exact (nonsymmetric) tangent, block LU.
  // kSymmetricLdlt: the symmetric part (J + J^T)/2, block LDL^T. kSymmetricAssembleOnly: the
  // symmetric part, not factorised (a global sparse solver reads the blocks).
  enum class TangentMode { kLu, kSymmetricLdlt, kSymmetricAssembleOnly };
  // Coupled mode: the tangent gains the top node as its last block row/column (blocks 0..n_free-1
  // are the free nodes, block n_free the top), so the factorisation's last pivot is the Schur
  // complement of the line onto its top node and the forward sweep condenses a right-hand side.
  // The top's kinematics are then set by SetTopKinematics before every Evaluate, not by the
  // TopMotionSource (which may be null).
  void EnableTopCoupling(TangentMode mode);
  // Strong coupling with the paper's stiff connection element (§3.2.3) instead of the exact
  // constraint: the top node becomes an unknown (the DOFs are nodes 1..n-1, top last) tied to the
  // fairlead point x_f by a linear 3-DOF spring of stiffness_N_m; SetTopKinematics then gives x_f
  // (its v and a are unused). The top node keeps its own lumped line mass and loads. Implies
  // EnableTopCoupling(mode); the tangent's last block is the top node's, including k_c I.
  void EnableTopSpring(TangentMode mode, double stiffness_N_m);
  bool top_coupled() const { return top_coupled_; }
  bool top_free() const { return top_free_; }
  double top_spring_N_m() const { return top_spring_N_m_; }
  // With EnableTopSpring: the connection's force on the hull, k_c (x_t - x_f), at the last Evaluate.
  const Vec3& connection_force() const { return connection_force_; }
  void SetTopKinematics(const Vec3& x, const Vec3& v, const Vec3& a) {
    top_x_ = x;
    top_v_ = v;
    top_a_ = a;
  }
  // Inertia and G at the top node from the last Evaluate (their sum is the support's reaction).
  const Vec3& top_inertia() const { return in_.back(); }
  const Vec3& top_g() const { return g_.back(); }
  const BlockTridiagonalLdlt<3>& ldlt() const { return ldlt_; }
  // kSymmetricAssembleOnly: the block LDLᵀ of the symmetric tangent the last Evaluate with weights
  // assembled, on demand, into ldlt() (StrongCoupling's global solver: its nested line iterations
  // need K_II⁻¹ of only the few lines they correct). The same bits as kSymmetricLdlt's own call
  // (Evaluate without weights leaves the tangent alone). False if a pivot fails; no allocation.
  bool FactorizeAssembledTangent() { return ldlt_.Factorize(J_); }
  // kSymmetricLdlt: after FactorizeAssembledTangent or Evaluate's own factorisation succeeded with
  // SetKeepLdltPivots(true), the assembled tangent changed only in its block rows from `block` on
  // (AddToTangentDiagonal): refactorised from there (BlockTridiagonalLdlt::FactorizeFrom, the same
  // bits as FactorizeAssembledTangent).
  bool FactorizeAssembledTangentFrom(int block) { return ldlt_.FactorizeFrom(J_, block); }
  void SetKeepLdltPivots(bool keep) { ldlt_.SetKeepPivots(keep); }
  // Adds dK (symmetric) to the assembled tangent's diagonal block b, unknown node b: StrongCoupling's
  // global seabed refresh keeps the line's tangent equal to its rows of the global factor. No
  // factorisation is updated (FactorizeAssembledTangent).
  void AddToTangentDiagonal(int b, const Mat3& dK) { J_.diag[b] += dK; }
  TangentMode tangent_mode() const { return tangent_mode_; }

  // Unknown-node DOF vector from the current state (for the integrator): nodes 1..n-2, and the top
  // node n-1 too with EnableTopSpring.
  Eigen::VectorXd FreeDofs(const std::vector<Vec3>& nodal) const;
  int num_unknown_nodes() const { return num_free_ + (top_free_ ? 1 : 0); }
  // The node of a free DOF index.
  int NodeOfDof(int dof) const { return dof / 3 + 1; }
  // Fluid kinematics at the nodes for time t at the current positions, summed now (the per-step
  // path; PrepareStep uses the time grid instead when model.kinematics_interval_s > 0).
  void UpdateFluid(double t_s);
  // The node kinematics' time grid (null when the interval is 0).
  const KinematicsTimeGrid* kinematics_grid() const { return grid_ ? &*grid_ : nullptr; }
  const std::vector<Vec3>& fluid_velocities() const { return uf_; }
  const std::vector<Vec3>& fluid_accelerations() const { return af_; }
  FieldScale ScaleAt(double t_s) const;

 private:
  void SymmetrizeTangent();
  // step_inputs_: the element properties, with the cable clip as allow_compression_ says.
  void PackElementProperties();
  // step_inputs_: the fluid kinematics uf_, af_ (after every change of them: fluid_packed_ = false).
  void PackFluid();
  void SetAllowCompression(bool allow);

  LineModel model_;
  const FluidField* fluid_;
  const TopMotionSource* top_;
  LoadSchedule schedule_;
  int num_free_ = 0;
  double max_node_weight_ = 0.0;

  std::vector<Vec3> x_, v_, uf_, af_, g_, in_;
  // The arrays of the last Evaluate (d, v), copied into x_, v_ by AcceptStep.
  const double* eval_d_ = nullptr;
  const double* eval_v_ = nullptr;
  // The arrays AcceptStep last copied into x_, v_ when they were integrator_'s own d_, v_ (else null):
  // PrepareStep then finds d_last, v_last in x_, v_ already.
  void Accept(bool state_kept);
  const double* accepted_d_ = nullptr;
  const double* accepted_v_ = nullptr;
  bool copy_state_always_ = false;
  // Evaluate's staging of a full block that touches the anchor or the prescribed top: x, v, abar, g,
  // M a of its kTrussLanes + 1 nodes.
  std::array<double, 5 * 3 * (kTrussLanes + 1)> stage_{};
  std::vector<double> tension_;
  std::vector<double> seabed_band_m_;  // per node: touchdown smoothing band (SeabedModel)
  const double* seabed_fn_ = nullptr;  // EvaluateWithSeabedNormals' f_n, during its Evaluate only
  Vec3 top_x_ = Vec3::Zero(), top_v_ = Vec3::Zero(), top_a_ = Vec3::Zero();
  Vec3 top_force_ = Vec3::Zero(), anchor_force_ = Vec3::Zero();
  double reference_force_ = 1.0;
  bool allow_compression_ = false;  // statics iterations only; see SolveStatics
  BlockTridiagonalMatrix<3> J_;
  BlockTridiagonalLu<3> lu_;
  BlockTridiagonalLdlt<3> ldlt_;
  BlockTridiagonalTwistedLu<3> twisted_;
  bool twisted_enabled_ = true;
  bool top_coupled_ = false;
  bool top_free_ = false;        // EnableTopSpring: the top node is an unknown
  double top_spring_N_m_ = 0.0;  // its connection stiffness
  Vec3 connection_force_ = Vec3::Zero();
  TangentMode tangent_mode_ = TangentMode::kLu;
  NewmarkIntegrator integrator_;
  Eigen::VectorXd work_d_, work_v_, work_a_, work_i_, work_g_, work_r_;
  std::optional<KinematicsTimeGrid> grid_;  // model_.kinematics_interval_s > 0
  TrussBlock block_;  // Evaluate's elements, kTrussLanes at a time (EvaluateTrussBlock)
  // Per block of kTrussLanes elements (the last one's unused lanes repeat its last element): what the
  // block reads that is fixed over a step, packed once (properties) and once per change of uf_, af_.
  std::vector<TrussBlockStepInputs> step_inputs_;
  bool fluid_packed_ = false;  // step_inputs_ holds the current uf_, af_
};

}  // namespace fps::engine
