#pragma once
// The report of a `fpsflow run`, one implementation for the line-only and the coupled run: the
// per-channel statistics (whole run and statistics window, accumulated per output sample), the
// summary.json they go into, the console table, the progress line and the end-of-run messages.
//
// summary.json:
//   run         version, scenario, hash, status, times, steps, threads, Newton counts, failure (+ the
//               caller's run fields: integrator, coupling, phase_times)
//   (caller's sections, e.g. statics)
//   statistics  {window_from_s, window_to_s, window_default, samples, window_samples, definitions}
//   channels    per channel {mean, std, min, max, significant_amplitude, window: {the same five}}
// std is the population standard deviation of the samples; significant_amplitude = 2·std (the
// significant single amplitude of a narrow-band Gaussian process, engine/stats/running_stats.h).
#include <chrono>
#include <cstdio>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "engine/core/error.h"
#include "engine/coupling/line_analysis.h"
#include "engine/io/json_writer.h"
#include "engine/io/run_output.h"
#include "engine/io/scenario.h"
#include "engine/stats/channel_statistics.h"

namespace fps::tasks {

// The statistics window from --stats-from / --stats-to (nullopt: the default). Default: from the end
// of the ramp (analysis.ramp_s; 0 when the ramp lasts the whole run) to the end of the run. Problems
// are appended to *problems with the option as path; the returned window is then meaningless.
struct ResolvedWindow {
  engine::StatsWindow window;
  bool is_default = true;
};
ResolvedWindow ResolveStatsWindow(std::optional<double> from_s, std::optional<double> to_s,
                                  const engine::AnalysisSpec& analysis, std::vector<InputProblem>* problems);

// What every summary.json's "run" object says.
struct RunInfo {
  std::string scenario_file;
  const engine::Scenario* scenario = nullptr;
  std::string coupling;  // engine::CouplingName; "" for a line-only run (then not written)
  double wall_s = 0.0, loop_wall_s = 0.0;
  long steps = 0;
  double dt_s = 0.0;
  int threads = 1;
  long newton_iterations_total = 0;
  int newton_iterations_max = 0;
  int step_cuts = 0;
  std::optional<NumericalFailure> failure;
  std::vector<std::string> extra_outputs;  // further files in the output directory (listed at the end)
};

// The along-the-line outputs of the frame lines of a run (line-only or coupled), beside the time
// series in the run's directory:
//   profile_<line>.csv   columns time_s, node, s_m, tension_N, curvature_1_m, moment_Nm: one row per
//                        node (anchor first; s_m the unstretched arclength from the anchor) per output
//                        sample, flushed after every sample, so a killed run leaves whole samples up to
//                        its last line (as profile_<line>.csv.part);
//   envelope_<line>.csv  columns node, s_m, tension_min_N, tension_max_N, curvature_max_1_m,
//                        moment_max_Nm: per node over all samples, written when the run ends (also after
//                        a failure, over the samples up to it).
// tension_N is the effective tension (the mean of the adjacent elements'), curvature and moment the
// magnitudes of the bending curvature and moment vectors (FrameLineSolver). summary.json lists them
// under "line_profiles" with each envelope's extremes along the line and their arclengths.
// <line> is the line's name with characters other than letters, digits, '-', '_' and '.' as '_'.
class LineProfileFiles {
 public:
  // Opens one profile file per line of the scenario with `profile: true` (line i of the run is
  // sc.lines[i]; num_nodes(i) is its node count).
  LineProfileFiles(engine::RunOutput& out, const engine::Scenario& sc, const std::function<int(int)>& num_nodes);
  const std::vector<int>& lines() const { return lines_; }
  // Appends line k's (= lines()[k]) profile at t_s. No allocation.
  void Write(int k, double t_s, const engine::LineProfile& p);
  // Writes the envelope files (envelopes[k] of lines()[k]) and remembers them for Summary.
  void WriteEnvelopes(const std::vector<const engine::LineEnvelope*>& envelopes);
  // The "line_profiles" array of summary.json.
  void Summary(engine::JsonWriter& j) const;
  // The file names, for the end-of-run listing.
  std::vector<std::string> files() const;

 private:
  std::vector<int> lines_;
  std::vector<std::string> names_, profile_files_, envelope_files_;
  std::vector<int> handles_;
  std::vector<engine::LineEnvelope> envelopes_;  // copies taken by WriteEnvelopes
  std::vector<double> rows_;                     // sized for the longest line
  engine::RunOutput* out_ = nullptr;
};

class RunReport {
 public:
  using JsonSection = std::function<void(engine::JsonWriter&)>;

  RunReport(std::vector<std::string> channels, const ResolvedWindow& window);
  // One output sample at t_s: values[c] for every channel. No allocation.
  void Add(double t_s, const double* values) { stats_.Add(t_s, values); }
  const engine::ChannelStatistics& stats() const { return stats_; }

  // The whole summary.json text. run_fields writes extra fields into "run" (before "failure"),
  // sections writes top-level keys between "run" and "statistics". Either may be empty.
  std::string SummaryJson(const RunInfo& info, const JsonSection& run_fields, const JsonSection& sections) const;
  // The readable table of the hull motions (m, deg) and the line top tensions (kN) over the window.
  void PrintTable(std::FILE* f) const;

 private:
  engine::ChannelStatistics stats_;
  bool window_is_default_;
};

// "t = 120.0 / 600.0 s  3.2x real time  ETA 2m41s" on stderr, at most twice a second, only on a
// terminal and when not quiet.
class ProgressLine {
 public:
  ProgressLine(bool quiet, double duration_s);
  void Update(double t_s);
  void Clear();

 private:
  using Clock = std::chrono::steady_clock;
  bool on_;
  double duration_s_;
  Clock::time_point start_, last_;
};

// Ends a run: writes summary.json, commits the outputs, then prints either the failure (exit 3) or
// the run line, the Newton line, the statistics table and the output files (exit 0).
int FinishRun(engine::RunOutput& out, const RunReport& report, const RunInfo& info,
              const RunReport::JsonSection& run_fields, const RunReport::JsonSection& sections);

}  // namespace fps::tasks
