#include "engine/coupling/line_analysis.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "engine/environment/ocean.h"

namespace fps::engine {

LineEnvelope MakeLineEnvelope(const std::vector<double>& s0_m) {
  LineEnvelope env;
  const std::size_t nn = s0_m.size();
  env.s_m = s0_m;
  env.tension_min_N.assign(nn, std::numeric_limits<double>::infinity());
  env.tension_max_N.assign(nn, -std::numeric_limits<double>::infinity());
  env.curvature_max_1_m.assign(nn, 0.0);
  env.moment_max_Nm.assign(nn, 0.0);
  return env;
}

void SampleLineProfile(const LineModel& m, const std::vector<Vec3>& x, const std::vector<double>& T,
                       const FrameLineSolver* f, LineProfile* out) {
  const int nn = m.num_nodes();
  out->s_m.assign(m.s0_m.begin(), m.s0_m.end());
  out->x_m.assign(x.begin(), x.begin() + nn);
  out->tension_N.resize(nn);
  out->curvature_1_m.assign(nn, 0.0);
  out->moment_Nm.assign(nn, 0.0);
  for (int j = 0; j < nn; ++j) {
    const int a = std::max(j - 1, 0), b = std::min(j, nn - 2);
    out->tension_N[j] = 0.5 * (T[a] + T[b]);
  }
  if (f == nullptr) return;
  for (int j = 0; j < nn; ++j) {
    out->curvature_1_m[j] = f->curvatures()[j].norm();
    out->moment_Nm[j] = f->bending_moments()[j].norm();
  }
}

void FoldIntoEnvelope(const LineProfile& p, LineEnvelope* e) {
  for (std::size_t j = 0; j < e->s_m.size(); ++j) {
    e->tension_min_N[j] = std::min(e->tension_min_N[j], p.tension_N[j]);
    e->tension_max_N[j] = std::max(e->tension_max_N[j], p.tension_N[j]);
    e->curvature_max_1_m[j] = std::max(e->curvature_max_1_m[j], p.curvature_1_m[j]);
    e->moment_max_Nm[j] = std::max(e->moment_max_Nm[j], p.moment_Nm[j]);
  }
  ++e->samples;
}

NewtonSettings NewtonFromSpec(const NewtonSpec& s) {
  NewtonSettings n;
  n.max_iterations = s.max_iterations;
  n.displacement_tolerance = s.displacement_tolerance_m;
  n.residual_tolerance = s.residual_tolerance;
  n.modified = s.modified;
  n.reuse_contraction = s.reuse_contraction;
  n.max_step_cuts = s.max_step_cuts;
  n.keep_tangent = s.keep_tangent;
  n.convergence_test = s.convergence_test;
  n.predictor = s.predictor;
  return n;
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
    frames_.emplace_back();
    if (LineHasFrames(scenario_, spec)) {
      frames_.back() = std::make_unique<FrameLineSolver>(BuildFrameLine(scenario_, spec, *built_.back()),
                                                         fluid_.get(), tops_.back().get(), sched);
      frames_.back()->SetPositions(built_.back()->x0);
    }
    envelopes_.push_back(MakeLineEnvelope(built_.back()->model.s0_m));
  }
  std::size_t max_nodes = 0;
  for (const auto& b : built_) max_nodes = std::max<std::size_t>(max_nodes, b->model.num_nodes());
  for (auto* v : {&scratch_.s_m, &scratch_.tension_N, &scratch_.curvature_1_m, &scratch_.moment_Nm})
    v->reserve(max_nodes);
  scratch_.x_m.reserve(max_nodes);
}

void LineAnalysis::SampleProfile(int i, LineProfile* out) const {
  SampleLineProfile(built_[i]->model, is_frame(i) ? frames_[i]->positions() : solvers_[i]->positions(),
                    is_frame(i) ? frames_[i]->tensions() : solvers_[i]->tensions(), frames_[i].get(), out);
}

void LineAnalysis::UpdateEnvelopes() {
  for (int i = 0; i < num_lines(); ++i) {
    SampleProfile(i, &scratch_);
    FoldIntoEnvelope(scratch_, &envelopes_[i]);
  }
}

LineStaticsReport LineAnalysis::SolveStatics(int i) {
  LineSolver& s = *solvers_[i];
  LineStaticsReport r;
  r.name = s.model().name;
  r.num_nodes = s.model().num_nodes();
  r.catenary = built_[i]->catenary;
  if (is_frame(i)) {
    r.result = frames_[i]->SolveStatics(scenario_.analysis.statics, 0.0);
    r.top_force_N = frames_[i]->top_force();
    r.anchor_force_N = frames_[i]->anchor_force();
  } else {
    r.result = s.SolveStatics(scenario_.analysis.statics, 0.0);
    r.top_force_N = s.top_force();
    r.anchor_force_N = s.anchor_force();
  }
  // Top tension: the support's pull on the line is -top_force.
  const Vec3 t = -r.top_force_N;
  r.H_N = std::hypot(t.x(), t.y());
  r.V_N = t.z();
  r.T_N = t.norm();
  r.angle_deg = std::atan2(r.V_N, r.H_N) / kDegToRad;
  const auto& x = line_positions(i);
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
  if (is_frame(i))
    return frames_[i]->StartDynamics(NewmarkParams::FromSpec(scenario_.analysis.integrator),
                                     NewtonFromSpec(LineNewton(scenario_.analysis)), 0.0);
  return solvers_[i]->StartDynamics(NewmarkParams::FromSpec(scenario_.analysis.integrator),
                                    NewtonFromSpec(LineNewton(scenario_.analysis)), 0.0);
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
  for (int i = 0; i < num_lines(); ++i) {
    const Vec3& x = line_positions(i).back();
    const Vec3& f = line_top_force(i);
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
