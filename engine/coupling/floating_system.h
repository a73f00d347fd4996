#pragma once
// A moored hull and its lines, built from a scenario, advanced by weak or strong coupling (or, with
// no hull, the lines alone with prescribed tops — LineAnalysis). Owns the ocean, the line meshes and
// solvers, the hull model and the coupling driver; every schedule goes through the ParallelRunner it
// is given, so the serial runner and the oneTBB graph runner give the same numbers.
//
// Fairleads: each line's `top` in the scenario is its fairlead at the hull's initial pose; it is
// fixed in the body from there (X_f = A(θ0)(top − x_G0)).
#include <memory>
#include <string>
#include <vector>

#include "engine/core/parallel_runner.h"
#include "engine/coupling/fairlead_motion.h"
#include "engine/coupling/hull_model.h"
#include "engine/coupling/line_analysis.h"
#include "engine/coupling/strong_coupling.h"
#include "engine/coupling/weak_coupling.h"
#include "engine/environment/fluid_field.h"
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
  StepResult result;     // the failing/worst result
  int newton_iterations = 0;
};

class FloatingSystem {
 public:
  FloatingSystem(const Scenario& scenario, ParallelRunner* runner);
  ~FloatingSystem();

  const Scenario& scenario() const { return scenario_; }
  int num_lines() const { return static_cast<int>(solvers_.size()); }
  CouplingKind coupling() const { return scenario_.analysis.coupling.kind; }
  LineSolver& line(int i) { return *solvers_[i]; }
  HullModel& hull_model() { return *hull_; }
  const std::vector<Vec3>& fairleads_body() const { return fairleads_; }
  const FluidField& fluid() const { return *fluid_; }

  // Static equilibrium of hull and lines together (weight, buoyancy, hydrostatics, current, mean
  // environmental loads from the hull models at t = 0 with waves off). Outer Newton on the six hull
  // DOFs (Jacobian by central differences, line statics re-solved at each pose), inner: each line's
  // statics with its fairlead at the trial pose. Leaves lines and hull at the equilibrium.
  CoupledStaticsReport SolveStatics();
  // Line statics at the current hull pose only (no hull equilibrium).
  std::vector<LineStaticsReport> SolveLineStatics();

  // Starts the dynamics at t = 0 from the current state (after statics, or from the catenary).
  void StartDynamics();
  // Advances by dt (the hull step for WkC, the system step for StC).
  CoupledStepReport Step(double dt);
  double time() const;
  RigidBodyState hull_state() const;

  // Output channels: hull (6 positions/angles in deg, 6 velocities), line forces on the hull, then 7
  // per line (as LineAnalysis), then Newton iterations of the last step.
  std::vector<std::string> ChannelNames() const;
  void SampleChannels(double* out) const;
  int num_channels() const;

  // Per-phase timings for summary.json (names, seconds).
  std::vector<std::pair<std::string, double>> PhaseTimes() const;
  const StrongCoupling* strong() const { return strong_.get(); }
  const WeakCoupling* weak() const { return weak_.get(); }

 private:
  void PlaceTops(const RigidBodyState& s);
  Vec6 StaticResidual(const RigidBodyState& s, bool* lines_ok, std::string* msg);

  Scenario scenario_;
  ParallelRunner* runner_;
  std::unique_ptr<FluidField> fluid_;
  std::vector<std::unique_ptr<BuiltLine>> built_;
  std::vector<std::unique_ptr<FairleadMotion>> tops_;
  std::vector<std::unique_ptr<LineSolver>> solvers_;
  std::vector<Vec3> fairleads_;
  std::unique_ptr<HullModel> hull_;
  RigidBodyState hull0_;
  LoadSchedule schedule_;
  std::unique_ptr<WeakCoupling> weak_;
  std::unique_ptr<StrongCoupling> strong_;
  std::unique_ptr<NewmarkIntegrator> stc_integrator_;
  int last_iterations_ = 0;
};

// Builds the hull's load models from the scenario (gravity, hydrostatics, constant coefficients...).
std::unique_ptr<HullModel> BuildHullModel(const Scenario& scenario, const FluidField* fluid);

}  // namespace fps::engine
