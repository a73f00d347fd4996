#pragma once
// A moored hull and its lines, built from a scenario, advanced by weak or strong coupling (or, with
// no hull, the lines alone with prescribed tops — LineAnalysis). Owns the ocean, the line meshes and
// solvers, the hull model and the coupling driver; every schedule goes through the ParallelRunner it
// is given, so the serial runner and the oneTBB graph runner give the same numbers.
//
// Fairleads: each line's `top` in the scenario is its fairlead at the hull's INPUT pose (hull_spec.h:
// CG at cg_m, attitude euler_deg); it is fixed in the body from there, X_f = A(θ0)(top − cg_m), and
// starts at x_G0 + A(θ0)ᵀ X_f with the initial pose (the input pose moved by initial_offset_m).
// Hull load models: BuildHull (hull_builder.h), in its documented order. With no lines the system is a
// freely floating (or prescribed) hull: weak coupling then integrates the hull alone.
//
// Prescribed hull motion (hull.prescribed_motion): the hull follows PrescribedHullMotion and is not
// integrated; every step, each fairlead follows the cubic Hermite curve through its prescribed
// positions and velocities at t_n and t_{n+1} (FairleadMotion) and the lines advance as in weak
// coupling (their own implicit integrators, line_substeps substeps, ParallelRunner). The statics are
// then the lines' statics with the hull at its prescribed pose at t = 0.
//
// Frame lines (a segment of an `element: frame` line type): a FrameLineSolver (LineAnalysis builds
// the same) whose top follows the fairlead and, clamped, turns with the hull: R = A(θ)ᵀ A(θ_0), θ_0
// the initial (or prescribed t = 0) attitude at which its start shape is built (FairleadRotation in
// WkC and prescribed runs, the 6-DOF clamp in StC). The hull receives the line's top force and its
// top moment, in the statics too. StC supports clamped frame tops with the constraint connection;
// anything else is an input error there. The line_* accessors serve either kind of line.
#include <memory>
#include <string>
#include <vector>

#include "engine/core/error.h"
#include "engine/core/parallel_runner.h"
#include "engine/coupling/fairlead_motion.h"
#include "engine/coupling/hull_builder.h"
#include "engine/coupling/hull_model.h"
#include "engine/coupling/line_analysis.h"
#include "engine/coupling/strong_coupling.h"
#include "engine/coupling/weak_coupling.h"
#include "engine/environment/fluid_field.h"
#include "engine/environment/ocean.h"
#include "engine/hull/prescribed_motion.h"
#include "engine/io/scenario.h"

namespace fps::engine {

struct CoupledStaticsReport {
  bool converged = false;
  int iterations = 0;
  double residual_N = 0.0;            // max |generalized residual| (N or N m) at exit
  RigidBodyState hull;                // equilibrium pose
  std::vector<LineStaticsReport> lines;
  Vec3 line_force_N = Vec3::Zero();   // total line force on the hull
  std::string message;
};

struct CoupledStepReport {
  bool ok = true;
  int failed_line = -1;  // -1: the coupled system (StC) or none
  int failed_node = -1;  // node of the largest residual in the failed line, -1 unknown
  StepResult result;     // the failing/worst result
  int newton_iterations = 0;
};

// StepBlock's K steps: those that completed, the report of the last step run (the failed one, or
// the last), and what a driver sums over steps (the failed step's included).
struct CoupledBlockReport {
  int steps = 0;
  CoupledStepReport last;
  long newton_iterations = 0;
  int max_iterations = 0;  // max over steps of last.result.max_iterations
  long cuts = 0;           // Σ over steps of result.cuts
};

class FloatingSystem {
 public:
  // Tasks per evaluation of the hull's Morison members (MorisonHull::SetRunner): enough for 16 cores.
  static constexpr int kHullStripChunks = 16;

  FloatingSystem(const Scenario& scenario, ParallelRunner* runner);
  ~FloatingSystem();

  // The indices the runner of a FloatingSystem of this scenario must be built for (GraphRunner's
  // max_n): one per line (at least 1), and one more for the pipelined weak coupling's hull task.
  static int RunnerIndices(const Scenario& scenario);

  const Scenario& scenario() const { return scenario_; }
  int num_lines() const { return static_cast<int>(solvers_.size()); }
  CouplingKind coupling() const { return scenario_.analysis.coupling.kind; }
  // The truss solver of line i; a frame line (is_frame(i)) has none that runs: use frame_line(i) or the
  // line_* accessors (demanded, so that a caller that knows only trusses cannot run a frame line as one).
  LineSolver& line(int i) {
    FPS_DEMAND(!is_frame(i), "line '" << line_name(i) << "' is a frame line: FloatingSystem::frame_line(i)");
    return *solvers_[i];
  }
  bool is_frame(int i) const { return frames_[i] != nullptr; }
  FrameLineSolver& frame_line(int i) { return *frames_[i]; }
  const std::string& line_name(int i) const { return built_[i]->model.name; }
  const LineModel& line_model(int i) const { return built_[i]->model; }
  const std::vector<Vec3>& line_positions(int i) const {
    return is_frame(i) ? frames_[i]->positions() : solvers_[i]->positions();
  }
  const Vec3& line_top_force(int i) const { return is_frame(i) ? frames_[i]->top_force() : solvers_[i]->top_force(); }
  // The moment (about the top node) line i applies to the hull: 0 for truss lines.
  Vec3 line_top_moment(int i) const { return is_frame(i) ? frames_[i]->top_moment() : Vec3::Zero(); }
  const std::vector<double>& line_tensions(int i) const {
    return is_frame(i) ? frames_[i]->tensions() : solvers_[i]->tensions();
  }
  // The node of DOF dof of line i's own Newton system (WkC, prescribed; StC: see failed_node).
  int line_node_of_dof(int i, int dof) const {
    return is_frame(i) ? frames_[i]->NodeOfDof(dof) : solvers_[i]->NodeOfDof(dof);
  }
  int line_num_dofs(int i) const { return is_frame(i) ? frames_[i]->num_dofs() : solvers_[i]->num_dofs(); }
  HullModel& hull_model() { return *hull_.model; }
  const HullBuild& hull_build() const { return hull_; }
  bool prescribed() const { return prescribed_ != nullptr; }
  const PrescribedHullMotion* prescribed_motion() const { return prescribed_.get(); }
  const std::vector<Vec3>& fairleads_body() const { return fairleads_; }
  const FluidField& fluid() const { return *fluid_; }

  // Static equilibrium of hull and lines together under weight, buoyancy, current, mean wind and mean
  // drift: the hull models at t = 0 with LoadContext{scale {waves 0, current 1}, wind 1, statics}
  // (statics makes WaveDrift add its mean Σ a² D and WindLoad use the mean wind, see hull_types.h).
  // Outer Newton on the free hull DOFs (Jacobian by central differences, line statics re-solved at
  // each pose), inner: each line's statics with its fairlead at the trial pose. Leaves lines and hull
  // at the equilibrium. With a prescribed hull: the lines' statics at the pose q(0).
  CoupledStaticsReport SolveStatics();
  // Line statics at the current hull pose only (no hull equilibrium).
  std::vector<LineStaticsReport> SolveLineStatics();

  // Starts the dynamics at t = 0 from the current state (after statics, or from the catenary).
  void StartDynamics();
  // Advances by dt (the hull step for WkC, the system step for StC).
  CoupledStepReport Step(double dt);
  // True for the pipelined weak coupling with analysis.coupling.wavefront and lines: StepBlock then
  // runs K steps as one wavefront graph (WeakCoupling::StepBlock), the same bits as K Steps.
  bool runs_blocks() const;
  // K steps of dt, stopping after a failed one: one wavefront where runs_blocks(), else K Steps.
  // ReserveBlock(K) before the time loop allocates the wavefront's rings and graph.
  CoupledBlockReport StepBlock(double dt, int K);
  void ReserveBlock(int K);
  double time() const;
  RigidBodyState hull_state() const;

  // Output channels: hull (6 positions/angles in deg, 6 velocities), line forces on the hull, then 7
  // per line (as LineAnalysis), then Newton iterations of the last step.
  std::vector<std::string> ChannelNames() const;
  void SampleChannels(double* out) const;
  int num_channels() const;

  // Tension, curvature and bending moment along line i now (LineAnalysis::SampleProfile), and the
  // envelopes over the samples folded in by UpdateEnvelopes (call at the output interval; no
  // allocation).
  void SampleProfile(int i, LineProfile* out) const;
  void UpdateEnvelopes();
  const LineEnvelope& envelope(int i) const { return envelopes_[i]; }

  // Per-phase timings for summary.json (names, seconds).
  std::vector<std::pair<std::string, double>> PhaseTimes() const;
  // Strong coupling's work counts for summary.json (StcTimings: whole-system evaluations, tangents
  // and solves, hull Jacobians and memo hits, seabed tangent refreshes, nested line work); empty for
  // the other couplings.
  std::vector<std::pair<std::string, long>> StcCounts() const;
  const StrongCoupling* strong() const { return strong_.get(); }
  const WeakCoupling* weak() const { return weak_.get(); }
  WeakCoupling* weak() { return weak_.get(); }

  // The hull's mass [kg]: as given, or found by `mass_kg: balance` (BalanceMass).
  double hull_mass_kg() const { return scenario_.hull.mass_kg; }
  bool hull_mass_balanced() const { return scenario_.hull.mass_balance; }

 private:
  void BalanceMass();
  void PlaceTops(const RigidBodyState& s);
  void MoveTopsWithShapes(const RigidBodyState& s);
  bool PlaceOnCatenary(int i, const Vec3& top);
  LineStaticsResult SolveOneLineStatics(int i);
  bool StartLineDynamics(int i, const NewmarkParams& params, const NewtonSettings& newton);
  StepResult AdvanceLine(int i, double dt, int substeps);
  std::vector<int> LineSubsteps() const;
  Vec6 StaticResidual(const RigidBodyState& s, bool* lines_ok, std::string* msg);
  CoupledStepReport PrescribedStep(double dt);

  Scenario scenario_;
  ParallelRunner* runner_;
  SerialRunner members_serial_;  // a pipelined WkC hull's members' runner where runner_ has no Nested()
  std::unique_ptr<Ocean> fluid_;
  std::vector<std::unique_ptr<BuiltLine>> built_;
  std::vector<std::unique_ptr<FairleadMotion>> tops_;
  std::vector<std::unique_ptr<LineSolver>> solvers_;
  std::vector<std::unique_ptr<FrameLineSolver>> frames_;      // null for truss lines
  std::vector<std::unique_ptr<FairleadRotation>> rotations_;  // null for truss lines
  std::vector<LineEnvelope> envelopes_;
  Mat3 frame_reference_A_ = Mat3::Identity();  // A(θ_0): the attitude of the frame lines' start shapes
  LineProfile profile_scratch_;
  std::vector<Vec3> fairleads_;
  HullBuild hull_;
  RigidBodyState hull0_;
  std::unique_ptr<PrescribedHullMotion> prescribed_;
  double prescribed_t_ = 0.0;
  std::vector<StepResult> prescribed_results_;
  double prescribed_lines_s_ = 0.0;  // wall time of the line phase (prescribed runs)
  LoadSchedule schedule_;
  std::unique_ptr<WeakCoupling> weak_;
  std::unique_ptr<StrongCoupling> strong_;
  std::unique_ptr<NewmarkIntegrator> stc_integrator_;
  int last_iterations_ = 0;
  std::vector<Vec3> shape_buffer_;
  std::vector<int> prescribed_substeps_;  // per line, set by StartDynamics
};

}  // namespace fps::engine
