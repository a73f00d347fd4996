#pragma once
// Uncoupled line analysis: every line of a scenario with its top following a prescribed motion, as
// weak coupling will drive it from the hull. Plain state and kernels: the serial driver and the
// oneTBB graph (tasks/graph/line_step_graph.h) both call StepLine, so they give identical numbers.
#include <memory>
#include <string>
#include <vector>

#include "engine/environment/fluid_field.h"
#include "engine/io/scenario.h"
#include "engine/line/frame_line.h"
#include "engine/line/line_builder.h"
#include "engine/line/line_solver.h"

namespace fps::engine {

// Per-line static summary, as `fpsflow statics` prints it.
struct LineStaticsReport {
  std::string name;
  LineStaticsResult result;
  Vec3 top_force_N = Vec3::Zero();  // force on the vessel at the top
  double H_N = 0.0, V_N = 0.0, T_N = 0.0, angle_deg = 0.0;  // top tension: horizontal, vertical, total, from horizontal
  Vec3 anchor_force_N = Vec3::Zero();
  bool touches_seabed = false;
  Vec3 touchdown_m = Vec3::Zero();  // highest-arclength node in contact (FE)
  double grounded_length_m = 0.0;   // unstretched length of elements with both nodes in contact (FE)
  CatenarySolution catenary;        // the analytic start shape, for comparison
  int num_nodes = 0;
};

// Quantities along one line at one instant, per node (anchor first): global position, effective
// tension (mean of the adjacent elements'), and for frame lines the bending curvature and moment magnitudes (0 on truss
// lines and at truss-only nodes).
struct LineProfile {
  std::vector<double> s_m;             // unstretched arclength from the anchor
  std::vector<Vec3> x_m;               // node position, global frame
  std::vector<double> tension_N;
  std::vector<double> curvature_1_m;
  std::vector<double> moment_Nm;
};

// Envelopes over the samples taken so far (UpdateEnvelopes), per node.
struct LineEnvelope {
  std::vector<double> s_m;
  std::vector<double> tension_min_N, tension_max_N;
  std::vector<double> curvature_max_1_m, moment_max_Nm;
  int samples = 0;
};

// The building blocks LineAnalysis and FloatingSystem share. An envelope for a line with these node
// arclengths and no sample yet (tension min +inf, max -inf, curvature and moment max 0).
LineEnvelope MakeLineEnvelope(const std::vector<double>& s0_m);
// The profile of a line from its node positions, its per-element tensions and, for a frame line (frame != nullptr), its
// nodal curvature and moment vectors (magnitudes). out is resized to the node count (no allocation
// when it already has that size or the capacity).
void SampleLineProfile(const LineModel& model, const std::vector<Vec3>& positions, const std::vector<double>& tensions,
                       const FrameLineSolver* frame, LineProfile* out);
// Folds one profile into the envelope (same node count). No allocation.
void FoldIntoEnvelope(const LineProfile& p, LineEnvelope* e);

class LineAnalysis {
 public:
  // Builds meshes, catenary start shapes, the ocean. Throws NumericalError when a start shape fails.
  explicit LineAnalysis(const Scenario& scenario);

  int num_lines() const { return static_cast<int>(solvers_.size()); }
  const Scenario& scenario() const { return scenario_; }
  const BuiltLine& built(int i) const { return *built_[i]; }
  // The truss solver of line i. For a frame line (is_frame(i)) it exists (its model() names the line)
  // but is not the one that runs: use frame_solver(i), or the line_* accessors below for either kind.
  LineSolver& solver(int i) { return *solvers_[i]; }
  bool is_frame(int i) const { return frames_[i] != nullptr; }
  FrameLineSolver* frame_solver(int i) { return frames_[i].get(); }
  const std::string& line_name(int i) const { return built_[i]->model.name; }
  double line_time(int i) const { return is_frame(i) ? frames_[i]->time() : solvers_[i]->time(); }
  // The node of DOF dof of line i's Newton system (for failure messages).
  int line_node_of_dof(int i, int dof) const {
    return is_frame(i) ? frames_[i]->first_block_node() + dof / 6 : solvers_[i]->NodeOfDof(dof);
  }
  const std::vector<Vec3>& line_positions(int i) const {
    return is_frame(i) ? frames_[i]->positions() : solvers_[i]->positions();
  }
  const Vec3& line_top_force(int i) const {
    return is_frame(i) ? frames_[i]->top_force() : solvers_[i]->top_force();
  }
  const FluidField& fluid() const { return *fluid_; }

  // Static equilibrium of line i at t = 0 (from its catenary start shape).
  LineStaticsReport SolveStatics(int i);
  // Starts the dynamics of line i at t = 0 from its current state. False if its mass is singular.
  bool StartDynamics(int i);
  // One time step of line i: the kernel every schedule calls.
  StepResult StepLine(int i, double dt) {
    return is_frame(i) ? frames_[i]->Advance(dt) : solvers_[i]->Advance(dt);
  }

  // Tension, curvature and bending moment along line i now (out is resized: call outside the time
  // loop or reuse it — resizing to the same size does not allocate).
  void SampleProfile(int i, LineProfile* out) const;
  // Folds the current state of every line into the envelopes (sized at construction: no allocation).
  // Call at the output interval.
  void UpdateEnvelopes();
  const LineEnvelope& envelope(int i) const { return envelopes_[i]; }

  // Output channels: per line top position, top force magnitude and components.
  static constexpr int kChannelsPerLine = 7;
  std::vector<std::string> ChannelNames() const;
  void SampleChannels(double* out) const;

 private:
  Scenario scenario_;
  std::unique_ptr<FluidField> fluid_;
  std::vector<std::unique_ptr<BuiltLine>> built_;
  std::vector<std::unique_ptr<TopMotion>> tops_;
  std::vector<std::unique_ptr<LineSolver>> solvers_;
  std::vector<std::unique_ptr<FrameLineSolver>> frames_;  // null for truss lines
  std::vector<LineEnvelope> envelopes_;
  LineProfile scratch_;
};

NewtonSettings NewtonFromSpec(const NewtonSpec& s);

}  // namespace fps::engine
