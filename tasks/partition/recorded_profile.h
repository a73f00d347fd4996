#pragma once
// From a recorded run (TaskRecorder with BeginStep/EndStep around each coupled step) to the
// simulator's input: one StepProfile per step, whose serial parts are the measured gaps between the
// step's phases (hull, line-top prescriptions, reductions, the hull/6×6 solve) and whose task costs
// are the recorded body times. No TBB.
#include <cstdint>
#include <vector>

#include "tasks/observe/task_recorder.h"
#include "tasks/partition/schedule_sim.h"

namespace fps::tasks {

// Step `step` of the recording: phase k's serial_before = begin of phase k − end of phase k−1 (the
// step's begin for k = 0), serial_after = step end − end of its last phase, costs = recorded
// durations. The ForEach's own overhead (phase wall − Σ bodies) is NOT in the profile: it is the
// runner's, and the simulator adds its own model of it. False when the step is open, no longer in
// the ring, or contains a failed phase.
bool RecordedStepProfile(const TaskRecorder& recorder, std::int64_t step, StepProfile* out);

// Every complete step still in the ring, oldest first.
std::vector<StepProfile> RecordedStepProfiles(const TaskRecorder& recorder);

// A pipelined weak-coupling step recorded on a runner with a nested phase (docs/performance.md
// §33): ONE outer phase whose task 0 ran the hull's chain, its nested phases (the members' chunks)
// inside it. Written in the shape OverlapChain reads: one phase per nested phase, serial_before =
// its begin − the end of the nested phase before it (task 0's start for the first), then the line
// phase (tasks 1..n), whose serial_before is the chain's tail (task 0's end − the last nested
// end); serial_after = the step's serial parts before and after its phase. So
// OverlapChain(profile, n) gives the SimulateHelpFirstStep input. False when the step is open, not
// held (or its nested phases are not), has another number of phases, or a phase failed.
bool RecordedHelpFirstProfile(const TaskRecorder& recorder, std::int64_t step, StepProfile* out);
std::vector<StepProfile> RecordedHelpFirstProfiles(const TaskRecorder& recorder);

// A typical step of a recording: among the steps with the most common shape (number of phases and
// n of each), the element-wise MEDIAN of every serial part and of every (phase, index) cost. On a
// shared machine a preemption of milliseconds lands inside some task of most long steps; it is not a
// property of the work, and the median over steps removes it where a mean or a per-step maximum
// (the critical path) would keep it. `steps_used` (optional) receives how many steps had that shape.
StepProfile TypicalStep(const std::vector<StepProfile>& steps, int* steps_used = nullptr);

// Busy time [s] per thread slot (size slots; slots >= every recorded slot + 1) in phase seq: the sum
// of the durations of the tasks that slot ran.
std::vector<double> SlotBusy(const TaskRecorder& recorder, std::int64_t phase, int slots);

}  // namespace fps::tasks
