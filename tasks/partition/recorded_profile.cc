#include "tasks/partition/recorded_profile.h"

#include <algorithm>
#include <map>
#include <span>

#include "engine/core/error.h"

namespace fps::tasks {

bool RecordedStepProfile(const TaskRecorder& rec, std::int64_t step, StepProfile* out) {
  const StepRecord* s = rec.step(step);
  if (s == nullptr || !s->done() || s->first_phase < rec.oldest_phase()) return false;
  out->phases.clear();
  std::int64_t last_end = s->begin_ns;
  for (std::int64_t seq = s->first_phase; seq < s->end_phase; ++seq) {
    const PhaseRecord& p = *rec.phase(seq);
    if (p.state != PhaseState::kDone) return false;
    StepProfile::Phase q;
    q.serial_before_s = static_cast<double>(p.begin_ns - last_end) * 1e-9;
    for (const TaskEvent& e : rec.events(seq)) q.cost_s.push_back(static_cast<double>(e.duration_ns()) * 1e-9);
    out->phases.push_back(std::move(q));
    last_end = p.end_ns;
  }
  out->serial_after_s = static_cast<double>(s->end_ns - last_end) * 1e-9;
  return true;
}

namespace {
// Every step still in the ring that `one` accepts, oldest first.
template <class One>
std::vector<StepProfile> EveryStep(const TaskRecorder& rec, One one) {
  std::vector<StepProfile> out;
  for (std::int64_t s = rec.oldest_step(); s < rec.steps_started(); ++s) {
    StepProfile p;
    if (one(rec, s, &p)) out.push_back(std::move(p));
  }
  return out;
}
}  // namespace

std::vector<StepProfile> RecordedStepProfiles(const TaskRecorder& rec) { return EveryStep(rec, RecordedStepProfile); }

bool RecordedHelpFirstProfile(const TaskRecorder& rec, std::int64_t step, StepProfile* out) {
  const StepRecord* s = rec.step(step);
  if (s == nullptr || !s->done() || s->end_phase != s->first_phase + 1 || s->first_phase < rec.oldest_phase())
    return false;
  const PhaseRecord& p = *rec.phase(s->first_phase);
  if (p.state != PhaseState::kDone || p.n < 1) return false;
  const std::span<const TaskEvent> ev = rec.events(s->first_phase);
  constexpr double kS = 1e-9;
  out->phases.clear();
  std::int64_t last_end = ev[0].start_ns;
  bool first = true;
  for (std::int64_t q = rec.oldest_nested(); q < rec.nested_started(); ++q) {
    const NestedPhaseRecord& np = *rec.nested_phase(q);
    if (np.outer_phase != p.seq) continue;
    // The oldest one held may not be the phase's first: an older one of it may have been dropped.
    if (first && q == rec.oldest_nested() && q > 0) return false;
    first = false;
    if (np.state != PhaseState::kDone) return false;
    StepProfile::Phase ph;
    ph.serial_before_s = static_cast<double>(np.begin_ns - last_end) * kS;
    for (const TaskEvent& e : rec.nested_events(q)) ph.cost_s.push_back(static_cast<double>(e.duration_ns()) * kS);
    out->phases.push_back(std::move(ph));
    last_end = np.end_ns;
  }
  StepProfile::Phase lines;
  lines.serial_before_s = static_cast<double>(ev[0].end_ns - last_end) * kS;
  for (std::size_t i = 1; i < ev.size(); ++i) lines.cost_s.push_back(static_cast<double>(ev[i].duration_ns()) * kS);
  out->phases.push_back(std::move(lines));
  out->serial_after_s = static_cast<double>((s->end_ns - p.end_ns) + (p.begin_ns - s->begin_ns)) * kS;
  return true;
}

std::vector<StepProfile> RecordedHelpFirstProfiles(const TaskRecorder& rec) {
  return EveryStep(rec, RecordedHelpFirstProfile);
}

namespace {
double MedianOf(std::vector<double>& v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}
}  // namespace

StepProfile TypicalStep(const std::vector<StepProfile>& steps, int* steps_used) {
  // The shape of a step: n of each phase in order.
  std::map<std::vector<std::size_t>, std::vector<const StepProfile*>> by_shape;
  for (const StepProfile& s : steps) {
    std::vector<std::size_t> shape;
    for (const auto& p : s.phases) shape.push_back(p.cost_s.size());
    by_shape[shape].push_back(&s);
  }
  StepProfile out;
  if (steps_used != nullptr) *steps_used = 0;
  if (by_shape.empty()) return out;
  // Most common shape; ties: the first in map order (deterministic).
  auto best = by_shape.begin();
  for (auto it = by_shape.begin(); it != by_shape.end(); ++it)
    if (it->second.size() > best->second.size()) best = it;
  const std::vector<const StepProfile*>& group = best->second;
  if (steps_used != nullptr) *steps_used = static_cast<int>(group.size());
  std::vector<double> v;
  out.phases.resize(best->first.size());
  for (std::size_t k = 0; k < out.phases.size(); ++k) {
    v.clear();
    for (const StepProfile* s : group) v.push_back(s->phases[k].serial_before_s);
    out.phases[k].serial_before_s = MedianOf(v);
    out.phases[k].cost_s.resize(best->first[k]);
    for (std::size_t i = 0; i < best->first[k]; ++i) {
      v.clear();
      for (const StepProfile* s : group) v.push_back(s->phases[k].cost_s[i]);
      out.phases[k].cost_s[i] = MedianOf(v);
    }
  }
  v.clear();
  for (const StepProfile* s : group) v.push_back(s->serial_after_s);
  out.serial_after_s = MedianOf(v);
  return out;
}

std::vector<double> SlotBusy(const TaskRecorder& rec, std::int64_t phase, int slots) {
  std::vector<double> busy(static_cast<std::size_t>(slots), 0.0);
  for (const TaskEvent& e : rec.events(phase)) {
    FPS_DEMAND(e.slot >= 0 && e.slot < slots, "slot " << e.slot << " outside [0, " << slots << ")");
    if (e.done()) busy[e.slot] += static_cast<double>(e.duration_ns()) * 1e-9;
  }
  return busy;
}

}  // namespace fps::tasks
