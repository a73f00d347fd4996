#include "engine/coupling/weak_coupling.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>

#include "engine/core/error.h"
#include "engine/core/ramp.h"
#include "engine/hull/rigid_body.h"

namespace fps::engine {

namespace {
using Clock = std::chrono::steady_clock;
double Seconds(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }

PointMotion PointOf(const BodyPointFrame& f, const Vec3& X) {
  PointMotion p;
  p.x = f.Position(X);
  p.v = f.Velocity(X);
  return p;
}

// Moment about the CG x_G of a force F at the body point X: (x_f − x_G) × F at the frame's pose.
Vec3 MomentAboutCg(const BodyPointFrame& f, const Vec3& x_G, const Vec3& X, const Vec3& F) {
  const Vec3 r = f.Position(X) - x_G;
  return r.cross(F);
}
}  // namespace

namespace {
template <class Line>
StepResult AdvanceLineInSubsteps(Line& line, double dt, int k) {
  const double h = dt / k;
  StepResult total;
  for (int j = 0; j < k; ++j) {
    const StepResult r = line.Advance(h);
    total.iterations += r.iterations;
    total.max_iterations = std::max(total.max_iterations, r.max_iterations);
    total.cuts = std::max(total.cuts, r.cuts);
    total.status = r.status;
    total.residual_norm = r.residual_norm;
    total.increment_norm = r.increment_norm;
    total.worst_dof = r.worst_dof;
    if (!r.ok()) break;
  }
  return total;
}
}  // namespace

StepResult AdvanceInSubsteps(LineSolver& line, double dt, int k) { return AdvanceLineInSubsteps(line, dt, k); }
StepResult AdvanceInSubsteps(FrameLineSolver& line, double dt, int k) { return AdvanceLineInSubsteps(line, dt, k); }

std::vector<int> LineSubstepsFromDt(double hull_dt_s, const std::vector<double>& line_dt_s,
                                    const std::vector<std::string>& names, const std::string& path_prefix) {
  FPS_DEMAND(hull_dt_s > 0.0, "hull dt " << hull_dt_s);
  FPS_DEMAND(names.size() == line_dt_s.size(), names.size() << " names, " << line_dt_s.size() << " dts");
  // A time step typed in decimal (0.1 / 0.025) is not a binary ratio: accept round-off, nothing more.
  constexpr double kDivideTolerance = 1e-9;
  std::vector<int> k(line_dt_s.size(), 1);
  std::vector<InputProblem> problems;
  for (std::size_t i = 0; i < line_dt_s.size(); ++i) {
    const double h = line_dt_s[i];
    if (!(h > 0.0)) continue;  // the hull step
    const double ratio = hull_dt_s / h;
    const double kr = std::round(ratio);
    if (kr >= 1.0 && kr <= 1e6 && std::abs(kr * h - hull_dt_s) <= kDivideTolerance * hull_dt_s) {
      k[i] = static_cast<int>(kr);
      continue;
    }
    char msg[256];
    std::snprintf(msg, sizeof msg,
                  "line '%s': dt_s %.9g s must divide the hull step %.9g s (hull_dt / dt_s = %.9g is not "
                  "a whole number >= 1)",
                  names[i].c_str(), h, hull_dt_s, ratio);
    InputProblem p;
    p.path = path_prefix + "[" + std::to_string(i) + "].dt_s";
    p.message = msg;
    problems.push_back(p);
  }
  if (!problems.empty()) throw InputError(problems);
  return k;
}

// RK4 stage loads: the hull models at the stage state plus the held line loads.
class WeakCoupling::StageLoads final : public RigidBodyLoads {
 public:
  explicit StageLoads(WeakCoupling* w) : w_(w) {}
  void Evaluate(const RigidBodyState& s, double t_s, HullLoads& out) override {
    w_->hull_->Loads(s, w_->ContextAt(t_s), &out);
    w_->last_loads_ = out;
    Vec3 f, m;
    w_->LineLoadsAt(t_s, &f, &m);
    out.force += f;
    out.moment += m;
  }

 private:
  WeakCoupling* w_;
};

WeakCoupling::WeakCoupling(std::vector<LineSolver*> lines, std::vector<FairleadMotion*> tops,
                           std::vector<Vec3> fairleads_body, std::vector<int> substeps, HullModel* hull,
                           LoadSchedule schedule, ParallelRunner* runner, std::vector<FrameLineSolver*> frames,
                           std::vector<FairleadRotation*> rotations)
    : lines_(std::move(lines)),
      tops_(std::move(tops)),
      frames_(std::move(frames)),
      rotations_(std::move(rotations)),
      fairleads_(std::move(fairleads_body)),
      substeps_(std::move(substeps)),
      hull_(hull),
      schedule_(schedule),
      runner_(runner),
      results_(lines_.size()),
      line_moments_(lines_.size(), Vec3::Zero()) {
  FPS_DEMAND(lines_.size() == tops_.size() && lines_.size() == fairleads_.size() &&
                 lines_.size() == substeps_.size(),
             "lines " << lines_.size() << " tops " << tops_.size() << " fairleads " << fairleads_.size());
  for (int k : substeps_) FPS_DEMAND(k >= 1, "substeps " << k);
  FPS_DEMAND(frames_.empty() || (frames_.size() == lines_.size() && rotations_.size() == lines_.size()),
             "frames " << frames_.size() << " rotations " << rotations_.size() << " lines " << lines_.size());
  for (std::size_t i = 0; i < lines_.size(); ++i)
    FPS_DEMAND(is_frame(static_cast<int>(i)) ? rotations_[i] != nullptr : lines_[i] != nullptr, "line " << i);
}

void WeakCoupling::SetPipelined(bool on) {
  FPS_DEMAND(!on || ahead_ == nullptr, "a pipelined weak coupling has no look-ahead");
  pipelined_ = on;
}

void WeakCoupling::LineLoadsAt(double t, Vec3* force, Vec3* moment) const {
  *force = line_force_;
  *moment = line_moment_;
  if (!pipelined_ || !have_prev_) return;
  // F_n + (t − t_n) (F_n − F_{n−1}) / (t_n − t_{n−1}), t_n = t_ (the loads were reduced at t_).
  const double w = (t - t_) / (t_ - t_prev_loads_);
  *force += w * (line_force_ - prev_force_);
  *moment += w * (line_moment_ - prev_moment_);
}

void WeakCoupling::SetLookahead(MorisonHull* members) {
  FPS_DEMAND(members == nullptr || !pipelined_, "a pipelined weak coupling has no look-ahead");
  FPS_DEMAND(members == nullptr || members->chunks() <= std::max<int>(1, static_cast<int>(lines_.size())),
             "look-ahead chunks " << members->chunks() << " for " << lines_.size() << " lines");
  ahead_ = members;
}

LoadContext WeakCoupling::ContextAt(double t) const {
  const double r = Ramp(t, schedule_.ramp_s).r;
  LoadContext c;
  c.t_s = t;
  c.scale = {r, schedule_.ramp_current ? r : 1.0};
  c.wind = schedule_.ramp_current ? r : 1.0;
  return c;
}

void WeakCoupling::PlaceFairleads(const RigidBodyState& s0) {
  for (std::size_t i = 0; i < lines_.size(); ++i) {
    tops_[i]->Hold(BodyPointPosition(s0, fairleads_[i]));
    if (is_frame(static_cast<int>(i))) rotations_[i]->Hold(s0);
  }
}

// Sums in line order the top forces and their moments (line_moments_, formed per line beforehand).
void WeakCoupling::ReduceLineLoads() {
  line_force_.setZero();
  line_moment_.setZero();
  for (std::size_t i = 0; i < lines_.size(); ++i) {
    line_force_ += is_frame(static_cast<int>(i)) ? frames_[i]->top_force() : lines_[i]->top_force();
    line_moment_ += line_moments_[i];
  }
}

void WeakCoupling::Start(const RigidBodyState& s0, double t0) {
  state_ = s0;
  t_ = t0;
  have_ahead_ = have_prev_ = false;
  const BodyPointFrame frame(state_);
  for (std::size_t i = 0; i < lines_.size(); ++i) {
    if (is_frame(static_cast<int>(i))) {
      const FrameLineSolver& L = *frames_[i];
      line_moments_[i] = MomentAboutCg(frame, state_.position, fairleads_[i], L.top_force()) + L.top_moment();
    } else {
      line_moments_[i] = MomentAboutCg(frame, state_.position, fairleads_[i], lines_[i]->top_force());
    }
  }
  ReduceLineLoads();
}

// Line i's task over [t0, t0 + dt]: its fairlead (and a frame line's top rotation) on the curve from
// s0 to s1, its substeps, its result, and its top force and that force's moment about the CG at
// t0 + dt (plus a frame line's clamp moment).
void WeakCoupling::AdvanceLine(int i, double t0, double dt, const RigidBodyState& s0, const RigidBodyState& s1,
                               const BodyPointFrame& f0, const BodyPointFrame& f1, StepResult* result,
                               Vec3* force, Vec3* moment) {
  const double t_new = t0 + dt;
  tops_[i]->SetSegment(t0, PointOf(f0, fairleads_[i]), t_new, PointOf(f1, fairleads_[i]));
  if (is_frame(i)) {
    rotations_[i]->SetSegment(t0, s0, t_new, s1);
    *result = AdvanceInSubsteps(*frames_[i], dt, substeps_[i]);
    const FrameLineSolver& L = *frames_[i];
    if (force != nullptr) *force = L.top_force();
    *moment = MomentAboutCg(f1, s1.position, fairleads_[i], L.top_force()) + L.top_moment();
    return;
  }
  *result = AdvanceInSubsteps(*lines_[i], dt, substeps_[i]);
  if (force != nullptr) *force = lines_[i]->top_force();
  *moment = MomentAboutCg(f1, s1.position, fairleads_[i], lines_[i]->top_force());
}

void WeakCoupling::AdvanceLine(int i, double t0, double dt, const RigidBodyState& s0, const RigidBodyState& s1,
                               const BodyPointFrame& f0, const BodyPointFrame& f1) {
  AdvanceLine(i, t0, dt, s0, s1, f0, f1, &results_[i], nullptr, &line_moments_[i]);
}

WkcStepReport WeakCoupling::Step(double dt) {
  if (pipelined_ && !lines_.empty()) return StepPipelined(dt);
  const auto t0 = Clock::now();
  const RigidBodyState s0 = state_;
  StageLoads stage(this);
  const RigidBodyState s1 = Rk4Step(hull_->properties(), s0, t_, dt, stage);
  const double t_new = t_ + dt;
  const auto t1 = Clock::now();
  timings_.hull += Seconds(t0, t1);

  // Each line's task also prescribes its own fairlead (and a frame line's top rotation) and, once
  // advanced, forms the moment of its top force about the CG at t_{n+1} (plus a frame line's clamp
  // moment; its own slots only): what stays serial is the RK4 and the ordered sums. The hull models
  // with memory (the radiation convolution) take the accepted state in line 0's task: AcceptStep
  // needs s1 only and no line reads the hull models, so it overlaps the line phase (the same call
  // with the same arguments as after the join: the same bits). The last line's task also computes
  // the time-only hull loads (wave excitation, drift) at the next step's two new stage times,
  // t_{n+1} + dt/2 and t_{n+1} + dt as Rk4Step will form them (HullLoadModel::Prefetch: memo entries
  // of the same function, so the same bits; a next step of another size just misses them): they
  // leave the serial RK4. No model's AcceptStep touches those memos, so the two tasks may overlap.
  // With a look-ahead (SetLookahead) the members' evaluation for the next step's first stage runs
  // here too: its serial part now, its chunks in line tasks 1, 2, ... (no line reads the hull).
  const BodyPointFrame f0(s0), f1(s1);
  const int n = static_cast<int>(lines_.size());
  const int ahead_chunks = ahead_ != nullptr && n > 0 ? ahead_->chunks() : 0;
  if (ahead_chunks > 0) ahead_->BeginAhead(s1, ContextAt(t_new));
  runner_->ForEach(n, [&](int i) {
    if (i == 0) hull_->AcceptStep(s1, t_new);
    if (i == n - 1) {
      hull_->Prefetch(t_new + 0.5 * dt);
      hull_->Prefetch(t_new + dt);
    }
    for (int c = (i + n - 1) % n; c < ahead_chunks; c += n) ahead_->AheadChunk(c);
    AdvanceLine(i, t_, dt, s0, s1, f0, f1);
  });
  const auto t2 = Clock::now();
  timings_.lines += Seconds(t1, t2);

  state_ = s1;
  t_ = t_new;
  if (n == 0) hull_->AcceptStep(state_, t_);  // a free hull: no line task to carry it
  ReduceLineLoads();
  timings_.reduction += Seconds(t2, Clock::now());
  ++timings_.steps;
  return Report();
}

WkcStepReport WeakCoupling::StepPipelined(double dt) {
  const auto t0 = Clock::now();
  const double t_new = t_ + dt;
  if (!have_ahead_ || ahead_dt_ != dt) {
    // The hull's step [t_n, t_{n+1}] here, before the phase (the first step, or another step size).
    StageLoads stage(this);
    hull_ahead_ = Rk4Step(hull_->properties(), state_, t_, dt, stage);
    ahead_dt_ = dt;
    have_ahead_ = true;
  }
  const RigidBodyState s0 = state_, s1 = hull_ahead_;
  RigidBodyState s2;
  const auto t1 = Clock::now();
  timings_.hull += Seconds(t0, t1);
  // One phase of n + 1 tasks: task 0 accepts s_{n+1} into the hull models with memory and
  // integrates the hull over [t_{n+1}, t_{n+2}] with the extrapolated line loads (StageLoads reads
  // line_force_, line_moment_, prev_*: no task writes them; it writes last_loads_, which no task
  // reads); task i >= 1 advances line i - 1 as Step's phase does. The hull's task is spawned first
  // and its members' chunks run as the runner's nested phase where it has one (FloatingSystem).
  const BodyPointFrame f0(s0), f1(s1);
  const int n = static_cast<int>(lines_.size());
  // Task 0 first accepts s_{n+1}: the radiation memory's convolution sums (≈ 26 µs on the case
  // study, its 8 blocks of lags: HullLoadModel::BeginAccept) as chunks of the runner's nested phase,
  // and beside them, one chunk per hull model, that model's time-only loads at the step's two new
  // stage times (the memos of HullLoadModel::Prefetch, as Step's last line task fills them; no
  // AcceptStep touches them, and each model only its own). On a runner without a nested phase they
  // run in that order. The blocks' sums are added in block order by EndAccept, and a prefetched
  // load is the value the RK4 would compute: the same bits either way.
  runner_->ForEach(n + 1, [&](int i) {
    if (i == 0) {
      HullAhead(s1, t_new, dt, &s2);
      return;
    }
    AdvanceLine(i - 1, t_, dt, s0, s1, f0, f1);
  });
  const auto t2 = Clock::now();
  timings_.lines += Seconds(t1, t2);  // the hull's overlapped step included
  prev_force_ = line_force_;
  prev_moment_ = line_moment_;
  t_prev_loads_ = t_;
  have_prev_ = true;
  state_ = s1;
  hull_ahead_ = s2;
  t_ = t_new;
  ReduceLineLoads();
  timings_.reduction += Seconds(t2, Clock::now());
  ++timings_.steps;
  return Report();
}

void WeakCoupling::HullAhead(const RigidBodyState& s1, double t1, double dt, RigidBodyState* s2) {
  ParallelRunner* nested = runner_->Nested();
  SerialRunner serial;
  hull_->BeginAccept(s1, t1);
  const int parts = hull_->AcceptParts();
  (nested != nullptr ? nested : static_cast<ParallelRunner*>(&serial))
      ->ForEach(parts + hull_->num_models(), [&](int c) {
        if (c < parts) {
          hull_->AcceptPart(c);
        } else {
          hull_->PrefetchModel(c - parts, t1 + 0.5 * dt);
          hull_->PrefetchModel(c - parts, t1 + dt);
        }
      });
  hull_->EndAccept();
  StageLoads stage(this);
  *s2 = Rk4Step(hull_->properties(), s1, t1, dt, stage);
}

WkcStepReport WeakCoupling::ReportOf(const StepResult* results) const {
  WkcStepReport rep;
  for (std::size_t i = 0; i < lines_.size(); ++i) {
    rep.newton_iterations += results[i].iterations;
    if (!results[i].ok() && rep.ok) {
      rep.ok = false;
      rep.failed_line = static_cast<int>(i);
      rep.worst = results[i];
    } else if (rep.ok && results[i].max_iterations >= rep.worst.max_iterations) {
      rep.worst = results[i];
    }
  }
  return rep;
}

WkcStepReport WeakCoupling::Report() const { return ReportOf(results_.data()); }


// The pipelined scheme's K steps as a wavefront (StepBlock). Block step k is the step from T(k) =
// block_times_[k] (T(0) = t_, T(k + 1) = T(k) + dt, the per-step accumulation); the hull's states
// S(k) = s at T(k) live in block_states_[k mod 4], S(0) = state_, S(1) = hull_ahead_ (one step
// ahead). Per task, what StepPipelined's phase and epilogue do for that step:
//   Chain(k): HullAhead(S(k+1) at T(k+1)) -> S(k+2) and its frame (reads t_, line_force_, prev_*);
//   Item(i, k): line i over [T(k), T(k+1)] from S(k), S(k+1) -> its result, top force and moment,
//     in the slots of step k mod 2;
//   Join(k): prev_* = line_*, t_prev_loads_ = t_ = T(k), then t_ = T(k+1) and line_* = the slots'
//     sums in line order (ReduceLineLoads' order and arithmetic), and the step's report.
// The rings are large enough: Chain(k) overwrites S(k−2)'s slot (3 would do), which only items of
// steps <= k−2 read, all finished before Join(k−1); Item(i, k + 2) overwrites step k's line slots
// after Chain(k+1), so after Join(k) read them. Chain(k) reads what Join(k−1) wrote, and Join(k)
// writes what Chain(k) reads only after it (Join(k) after Chain(k)). A failed line sets stop_ to
// the least failed step: tasks of later steps return at once (or are discarded), every task of the
// first failed step runs, so its report is deterministic.
class WeakCoupling::BlockBody final : public WavefrontBody {
 public:
  BlockBody(WeakCoupling* w, double dt, int K) : w_(w), dt_(dt), stop_(K) {}
  const RigidBodyState& S(int k) const { return w_->block_states_[static_cast<std::size_t>(k % kStateRing)]; }
  RigidBodyState& S(int k) { return w_->block_states_[static_cast<std::size_t>(k % kStateRing)]; }
  const BodyPointFrame& F(int k) const { return w_->block_frames_[static_cast<std::size_t>(k % kStateRing)]; }
  double T(int k) const { return w_->block_times_[static_cast<std::size_t>(k)]; }

  void Chain(int k) override {
    if (stop_.load(std::memory_order_acquire) < k) return;
    w_->HullAhead(S(k + 1), T(k + 1), dt_, &S(k + 2));
    w_->block_frames_[static_cast<std::size_t>((k + 2) % kStateRing)] = BodyPointFrame(S(k + 2));
  }
  void Item(int i, int k) override {
    if (stop_.load(std::memory_order_acquire) < k) return;
    const int r = k & 1;
    StepResult& res = w_->block_results_[r][static_cast<std::size_t>(i)];
    w_->AdvanceLine(i, T(k), dt_, S(k), S(k + 1), F(k), F(k + 1), &res, &w_->block_forces_[r][static_cast<std::size_t>(i)],
                    &w_->block_moments_[r][static_cast<std::size_t>(i)]);
    if (!res.ok()) {
      int s = stop_.load(std::memory_order_relaxed);
      while (k < s && !stop_.compare_exchange_weak(s, k, std::memory_order_acq_rel)) {
      }
    }
  }
  void Join(int k) override {
    if (stop_.load(std::memory_order_acquire) < k) return;
    const int r = k & 1;
    w_->prev_force_ = w_->line_force_;
    w_->prev_moment_ = w_->line_moment_;
    w_->t_prev_loads_ = T(k);
    w_->have_prev_ = true;
    w_->t_ = T(k + 1);
    w_->line_force_.setZero();
    w_->line_moment_.setZero();
    const std::size_t n = w_->lines_.size();
    for (std::size_t i = 0; i < n; ++i) {
      w_->line_force_ += w_->block_forces_[r][i];
      w_->line_moment_ += w_->block_moments_[r][i];
    }
    const WkcStepReport rep = w_->ReportOf(w_->block_results_[r].data());
    report.last = rep;
    report.newton_iterations += rep.newton_iterations;
    report.max_iterations = std::max(report.max_iterations, rep.worst.max_iterations);
    report.cuts += rep.worst.cuts;
    report.steps = rep.ok ? k + 1 : k;
    last_run = k;
  }

  WkcBlockReport report;
  int last_run = -1;  // the last step whose Join ran

 private:
  WeakCoupling* w_;
  double dt_;
  std::atomic<int> stop_;
};

void WeakCoupling::ReserveBlock(int K) {
  FPS_DEMAND(K >= 1, "block of " << K << " steps");
  const std::size_t n = lines_.size();
  if (block_capacity_ < K) {
    block_states_.assign(kStateRing, RigidBodyState{});
    block_frames_.assign(kStateRing, BodyPointFrame(RigidBodyState{}));
    block_times_.assign(static_cast<std::size_t>(K) + 1, 0.0);
    for (int r = 0; r < 2; ++r) {
      block_results_[r].assign(n, StepResult{});
      block_forces_[r].assign(n, Vec3::Zero());
      block_moments_[r].assign(n, Vec3::Zero());
    }
    block_capacity_ = K;
  }
  if (n > 0) runner_->ReserveWavefront(static_cast<int>(n), K);
}

WkcBlockReport WeakCoupling::StepBlock(double dt, int K) {
  FPS_DEMAND(pipelined_ && !lines_.empty(), "StepBlock runs the pipelined weak coupling with lines");
  FPS_DEMAND(K >= 1, "block of " << K << " steps");
  WkcBlockReport out;
  auto add = [&out](const WkcStepReport& r) {
    out.last = r;
    out.newton_iterations += r.newton_iterations;
    out.max_iterations = std::max(out.max_iterations, r.worst.max_iterations);
    out.cuts += r.worst.cuts;
  };
  if (!have_ahead_ || ahead_dt_ != dt) {  // the hull's first step comes before any phase: Step's path
    const WkcStepReport r = StepPipelined(dt);
    add(r);
    if (!r.ok) return out;
    out.steps = 1;
    if (--K == 0) return out;
  }
  ReserveBlock(K);
  const auto t0 = Clock::now();
  block_times_[0] = t_;
  for (int k = 0; k < K; ++k) block_times_[static_cast<std::size_t>(k) + 1] = block_times_[static_cast<std::size_t>(k)] + dt;
  block_states_[0] = state_;
  block_states_[1] = hull_ahead_;
  block_frames_[0] = BodyPointFrame(state_);
  block_frames_[1] = BodyPointFrame(hull_ahead_);
  BlockBody body(this, dt, K);
  runner_->Wavefront(static_cast<int>(lines_.size()), K, body);
  const int run = body.last_run + 1;  // steps whose join ran (>= 1: step 0's always does)
  state_ = body.S(run);
  hull_ahead_ = body.S(run + 1);
  const int r = (run - 1) & 1;
  for (std::size_t i = 0; i < lines_.size(); ++i) {
    results_[i] = block_results_[r][i];
    line_moments_[i] = block_moments_[r][i];
  }
  timings_.lines += Seconds(t0, Clock::now());  // the hull's overlapped steps and the joins included
  timings_.steps += run;
  const WkcBlockReport& b = body.report;
  out.last = b.last;
  out.newton_iterations += b.newton_iterations;
  out.max_iterations = std::max(out.max_iterations, b.max_iterations);
  out.cuts += b.cuts;
  out.steps += b.steps;
  return out;
}

}  // namespace fps::engine
