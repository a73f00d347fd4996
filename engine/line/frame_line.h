#pragma once
// A line of frame (and, mixed in, truss) elements as a Newmark system: 6 DOFs per node (position and
// rotation), block-tridiagonal tangent with 6x6 blocks factorised by BlockTridiagonalLu<6>.
//
// Loads: every element's hydrodynamics, mass and wet weight come from the truss kernel EvaluateTruss
// (frame elements call it with EA = c_axial = 0, so it adds only Morison drag, fluid inertia, added
// mass, weight and the structural mass); the seabed from EvaluateSeabedNode; frame elasticity from
// EvaluateFrame (frame_element.h). Loads act on translations only; rotations carry a lumped,
// isotropic rotary inertia j_i (spatial Euler equation j alpha = moment; no gyroscopic term, since
// j is isotropic).
//
// Rotations in the Newmark driver (which updates its DOF vector additively): the rotational DOFs of
// node i are the accumulated incremental rotation vectors of the spatial form of Simo & Vu-Quoc
// (1988, Int. J. Numer. Meth. Engng 26, 2403-2438, and Comput. Methods Appl. Mech. Engrg. 66, 125-161):
// velocity = spatial angular velocity w, acceleration = spatial angular acceleration, and within a
// step from the converged triad Q_n the trial triad is
//   Q(d) = exp([d_rot - d_rot,n]x) Q_n,
// so the Newmark update of d_rot is the update of the incremental rotation vector psi = d - d_n:
//   psi = dt w_n + dt^2 [(1/2 - beta) alpha_n + beta alpha_{n+1}],
//   w_{n+1} = w_n + dt [(1 - gamma) alpha_n + gamma alpha_{n+1}].
// The tangent with respect to d_rot is the spin tangent times the left Jacobian J(psi) of exp
// (frame_element.h), applied column-wise: exact Newton.
//
// End conditions: the anchor (node 0) and the top (node n-1) have prescribed positions; each end's
// rotation is clamped (the triad fixed at the anchor; at the top it follows the support's rotation,
// Q_top = R_support Q_top,0) or pinned (free). A pinned top may carry an isotropic rotational spring
// (bend stiffener) of stiffness k [N m/rad] to the clamped triad R_support Q_top,0: moment
//   m = -k log(Q_top (R_support Q_top,0)^T) on the line (also resists twist).
// Nodes that touch only truss elements keep dummy rotation DOFs (unit mass and stiffness, never
// loaded, always zero), as do prescribed translations of pinned ends, so that every block is 6x6.
//
// The reaction at the top (force and moment the line applies to its support, global frame, moment
// about the top node) is what a coupling needs from a clamped top.
#include <cstdint>
#include <vector>

#include "engine/environment/fluid_field.h"
#include "engine/integrators/newmark_family.h"
#include "engine/line/frame_element.h"
#include "engine/line/line_model.h"
#include "engine/line/line_solver.h"
#include "engine/line/top_motion.h"
#include "engine/solvers/block_tridiagonal.h"

namespace fps::engine {

enum class ElementKind : std::uint8_t { kTruss, kFrame };
enum class EndCondition : std::uint8_t { kPinned, kClamped };

struct FrameLineModel {
  LineModel line;                       // mesh, per-element hydrodynamics/mass/weight, seabed
  std::vector<ElementKind> kind;        // per element
  std::vector<FrameElementProps> frame; // per element (read where kind == kFrame)
  std::vector<double> node_rotary_inertia_kg_m2;  // isotropic lumped rotary inertia per node (> 0 at frame nodes)
  EndCondition anchor_end = EndCondition::kClamped;
  EndCondition top_end = EndCondition::kClamped;
  double top_spring_Nm_rad = 0.0;  // with top_end == kPinned: rotational spring to the support (0 = none)

  int num_nodes() const { return line.num_nodes(); }
  int num_elements() const { return line.num_elements(); }
  bool NodeHasFrame(int node) const;
};

// Builds a frame model from a truss model: every element a frame with the given stiffnesses (EA and
// c_axial from the truss element), rotary inertia m' r^2 L0/2 per node from each adjacent element
// (r2_m2 = squared radius of gyration of the section; isotropic).
FrameLineModel FrameModelFromLine(const LineModel& line, double EI_Nm2, double GJ_Nm2, double r2_m2);

// The rotation of a line's top support from its reference orientation (R = I: the support has not
// rotated), with its spatial angular velocity and acceleration. Line-only runs use none (R = I);
// a coupling gives the hull's rotation R(t) = A(theta(t))^T A(theta_ref).
class TopRotationSource {
 public:
  virtual ~TopRotationSource() = default;
  virtual void Evaluate(double t_s, Mat3* R, Vec3* omega, Vec3* alpha) const = 0;
};

class FrameLineSolver final : public NewmarkSystem {
 public:
  FrameLineSolver(const FrameLineModel& model, const FluidField* fluid, const TopMotionSource* top,
                  LoadSchedule schedule, const TopRotationSource* top_rotation = nullptr);

  // Places the nodes (anchor first) with zero-twist triads: tangent = the chord direction at the ends
  // and the mean of the adjacent chord directions inside, second axis parallel-transported from the
  // anchor (rotation-minimising frame). Velocities zero. The line's stress-free shape is straight, so a
  // curved start is bent.
  void SetPositions(const std::vector<Vec3>& x);
  void SetState(const std::vector<Vec3>& x, const std::vector<Mat3>& triads);
  // Restarts from another shape without moving the clamps' reference triads Q_0 (the coupled statics'
  // predictors; the clamped ends keep the orientation they were built with): MoveNodes keeps every
  // node's triad, SetShape gives the nodes the zero-twist triads of the new shape (as SetPositions).
  // Velocities zero.
  void MoveNodes(const std::vector<Vec3>& x);
  void SetShape(const std::vector<Vec3>& x);
  // A constant external load (force [N], moment [N m], global frame) at a node (tests, buoys, clamps).
  void SetNodalLoad(int node, const Vec3& force, const Vec3& moment);

  // Static equilibrium at time t by Newton with backtracking from the current state (waves off,
  // current as in LineSolver::SolveStatics).
  LineStaticsResult SolveStatics(const StaticsSpec& spec, double t_s = 0.0);

  bool StartDynamics(const NewmarkParams& params, const NewtonSettings& newton, double t0);
  StepResult Advance(double dt) { return integrator_.Advance(dt); }
  double time() const { return integrator_.time(); }

  // --- Results (valid after statics, StartDynamics or a converged step) ---
  const FrameLineModel& model() const { return model_; }
  const std::vector<Vec3>& positions() const { return x_; }
  const std::vector<Vec3>& velocities() const { return v_; }
  const std::vector<Mat3>& triads() const { return Q_; }
  const std::vector<Vec3>& angular_velocities() const { return w_; }
  const std::vector<double>& tensions() const { return tension_; }  // per element, N
  // Per node: bending curvature vector [1/m] and bending moment vector [N m] (global frame), the
  // mean of the adjacent frame elements' end values (Hermite: kappa_1 = -(4 th1 + 2 th2)/L0,
  // kappa_2 = (2 th1 + 4 th2)/L0 in the bending components; moment EI kappa). Zero at truss-only nodes.
  const std::vector<Vec3>& curvatures() const { return kappa_; }
  const std::vector<Vec3>& bending_moments() const { return moment_; }
  // Reaction on the top support: force and moment (about the top node) the line applies to it.
  const Vec3& top_force() const { return top_force_; }
  const Vec3& top_moment() const { return top_moment_; }
  const Vec3& anchor_force() const { return anchor_force_; }
  const Vec3& anchor_moment() const { return anchor_moment_; }

  // --- Coupling: the top's translation when top == nullptr (or with EnableTopCoupling), and the
  // support's rotation when top_rotation == nullptr (or with EnableTopCoupling) (R from the reference
  // orientation, spatial w and alpha). Set before every step (they are read by PrepareStep and
  // Evaluate); in coupled mode before every Evaluate.
  void SetTopKinematics(const Vec3& x, const Vec3& v, const Vec3& a) {
    top_x_ = x;
    top_v_ = v;
    top_a_ = a;
  }
  void SetTopRotation(const Mat3& R, const Vec3& omega, const Vec3& alpha) {
    top_R_ = R;
    top_w_ = omega;
    top_alpha_ = alpha;
  }

  // --- Strong coupling (engine/coupling/strong_coupling.h): a top clamped to the hull ---
  using TangentMode = LineSolver::TangentMode;
  // Coupled mode (top_end clamped only): the tangent gains the top node as its last 6x6 block row and
  // column (translations and the spin of its triad), so the factorisation's last pivot is the line's
  // Schur complement onto its top, S = K_tt - K_tI K_II^-1 K_It (6x6), and the forward sweep
  // condenses a right-hand side, exactly as LineSolver::EnableTopCoupling with 3x3 blocks. The top's
  // columns are with respect to its spatial variations [dx; dphi] (no J(psi) factor: the coupling maps
  // the hull's DOFs to them, dphi = G dtheta). The top's position and rotation then come from
  // SetTopKinematics / SetTopRotation before every Evaluate, never from the sources. A top node
  // without frame elements has a zero rotational part; its singular last pivot is accepted (the
  // condensation does not invert it).
  void EnableTopCoupling(TangentMode mode);
  bool top_coupled() const { return top_coupled_; }
  TangentMode tangent_mode() const { return tangent_mode_; }
  const BlockTridiagonalLu<6>& factorization() const { return lu_; }
  const BlockTridiagonalLdlt<6>& ldlt() const { return ldlt_; }
  // Inertia and G at the top node from the last Evaluate ([force; moment]; their sum is the reaction
  // the line needs from its support).
  const Vec6& top_inertia() const { return in_[nn_ - 1]; }
  const Vec6& top_g() const { return g_[nn_ - 1]; }
  // The node of a DOF index of this system.
  int NodeOfDof(int dof) const { return first_ + dof / 6; }

  // --- NewmarkSystem ---
  int num_dofs() const override { return 6 * num_blocks_; }
  void PrepareStep(double t_new, const double* d_last, const double* v_last) override;
  bool Evaluate(const double* d, const double* v, const double* abar, double* inertia,
                double* force, const TangentWeights* w) override;
  void Solve(double* rhs) override {
    if (tangent_mode_ == TangentMode::kSymmetricLdlt)
      ldlt_.Solve(rhs);
    else
      lu_.Solve(rhs);
  }
  double ReferenceForce() const override { return reference_force_; }
  void AcceptStep() override;

  // DOF layout: block b is node first_block_node() + b; DOFs [x y z rx ry rz].
  int first_block_node() const { return first_; }
  int num_blocks() const { return num_blocks_; }
  const BlockTridiagonalMatrix<6>& tangent() const { return J_; }
  Eigen::VectorXd FreeDofs() const;      // positions and zero rotations (start of dynamics)
  Eigen::VectorXd FreeVelocities() const;
  void UpdateFluid(double t_s);

 private:
  bool TranslationPrescribed(int node) const { return node == 0 || node == nn_ - 1; }
  void AddBlock(int row_node, int col_node, const Mat6& blk);
  void ComputeBendingOutput();
  void SymmetrizeTangent();
  bool FactorizeTangent();

  FrameLineModel model_;
  const FluidField* fluid_;
  const TopMotionSource* top_;
  const TopRotationSource* top_rotation_;
  LoadSchedule schedule_;
  int nn_ = 0, first_ = 1, num_blocks_ = 0;
  std::vector<std::uint8_t> has_frame_;
  std::vector<ElementProps> hydro_;    // truss-kernel props: frame elements with EA = c_axial = 0
  std::vector<double> rot_reg_;        // statics: tangent-only rotational regularisation per node
  std::vector<Vec3> x_, v_, abar_, w_, alpha_, uf_, af_;
  std::vector<Mat3> Q_, Qc_, Q0_;      // trial, last converged and initial triads
  std::vector<Vec3> psi_base_, psi_cur_;  // d_rot at the last converged state / last Evaluate
  std::vector<Vec6> g_, in_, load_;
  std::vector<double> tension_, seabed_band_m_;
  std::vector<FrameResult> fres_;
  std::vector<Vec3> kappa_, moment_;
  Vec3 top_x_ = Vec3::Zero(), top_v_ = Vec3::Zero(), top_a_ = Vec3::Zero();
  Mat3 top_R_ = Mat3::Identity();
  Vec3 top_w_ = Vec3::Zero(), top_alpha_ = Vec3::Zero();
  Vec3 top_force_ = Vec3::Zero(), top_moment_ = Vec3::Zero();
  Vec3 anchor_force_ = Vec3::Zero(), anchor_moment_ = Vec3::Zero();
  double reference_force_ = 1.0, max_node_weight_ = 0.0, max_load_ = 0.0;
  bool statics_ = false, allow_compression_ = false;
  bool top_coupled_ = false;
  TangentMode tangent_mode_ = TangentMode::kLu;
  BlockTridiagonalMatrix<6> J_;
  BlockTridiagonalLu<6> lu_;
  BlockTridiagonalLdlt<6> ldlt_;
  NewmarkIntegrator integrator_;
  Eigen::VectorXd work_d_, work_v_, work_a_, work_i_, work_g_, work_r_;
};

}  // namespace fps::engine
