#include "engine/coupling/line_analysis.h"

#include <cmath>

#include "engine/environment/ocean.h"

namespace fps::engine {

NewtonSettings NewtonFromSpec(const NewtonSpec& s) {
  NewtonSettings n;
  n.max_iterations = s.max_iterations;
  n.displacement_tolerance = s.displacement_tolerance_m;
  n.residual_tolerance = s.residual_tolerance;
  n.modified = s.modified;
  n.max_step_cuts = s.max_step_cuts;
  return n;
  n.reuse_contraction = s.reuse_contraction;
}

LineAnalysis::LineAnalysis(const Scenario& sc) : scenario_(sc) {
  fluid_ = std::make_unique<Ocean>(scenario_.environment);
  LoadSchedule sched;
  sched.ramp_s = scenario_.analysis.ramp_s;
  // A run that starts from statics has the current in equilibrium already; one that starts from the
  // bare catenary ramps the current in with the waves.
  sched.ramp_current = scenario_.analysis.start == StartMode::kCatenary;
  for (const auto& spec : scenario_.lines) {
    built_.push_back(std::make_unique<BuiltLine>(BuildLine(scenario_, spec)));
    tops_.push_back(std::make_unique<TopMotion>(spec.top_motion, spec.top, scenario_.analysis.ramp_s));
    solvers_.push_back(std::make_unique<LineSolver>(built_.back()->model, fluid_.get(),
                                                    tops_.back().get(), sched));
    solvers_.back()->SetPositions(built_.back()->x0);
  }
}

LineStaticsReport LineAnalysis::SolveStatics(int i) {
  LineSolver& s = *solvers_[i];
  LineStaticsReport r;
  r.name = s.model().name;
  r.num_nodes = s.model().num_nodes();
  r.catenary = built_[i]->catenary;
  r.result = s.SolveStatics(scenario_.analysis.statics, 0.0);
  r.top_force_N = s.top_force();
  r.anchor_force_N = s.anchor_force();
  // Top tension: the support's pull on the line is -top_force.
  const Vec3 t = -r.top_force_N;
  r.H_N = std::hypot(t.x(), t.y());
  r.V_N = t.z();
  r.T_N = t.norm();
  r.angle_deg = std::atan2(r.V_N, r.H_N) / kDegToRad;
  const auto& x = s.positions();
  const auto& m = s.model();
  const double zsb = m.seabed.z_m;
  for (int j = 0; j < m.num_nodes(); ++j) {
    if (x[j].z() < zsb) {
      r.touches_seabed = true;
      r.touchdown_m = x[j];
    }
  }
  for (int e = 0; e < m.num_elements(); ++e)
    if (x[e].z() < zsb && x[e + 1].z() < zsb) r.grounded_length_m += m.elements[e].L0;
  return r;
}

bool LineAnalysis::StartDynamics(int i) {
  return solvers_[i]->StartDynamics(NewmarkParams::FromSpec(scenario_.analysis.integrator),
                                    NewtonFromSpec(scenario_.analysis.newton), 0.0);
}

std::vector<std::string> LineAnalysis::ChannelNames() const {
  std::vector<std::string> c;
  for (const auto& s : solvers_) {
    const std::string& n = s->model().name;
    for (const char* q : {"top_x_m", "top_y_m", "top_z_m", "tension_N", "Fx_N", "Fy_N", "Fz_N"})
      c.push_back(n + "." + q);
  }
  return c;
}

void LineAnalysis::SampleChannels(double* out) const {
  for (const auto& s : solvers_) {
    const Vec3& x = s->positions().back();
    const Vec3& f = s->top_force();
    out[0] = x.x();
    out[1] = x.y();
    out[2] = x.z();
    out[3] = f.norm();
    out[4] = f.x();
    out[5] = f.y();
    out[6] = f.z();
    out += kChannelsPerLine;
  }
}

}  // namespace fps::engine
