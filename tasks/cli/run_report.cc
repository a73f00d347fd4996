#include "tasks/cli/run_report.h"

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cmath>

#include "engine/io/scenario_loader.h"
#include "fps/version.h"
#include "tasks/report/channel_info.h"

namespace fps::tasks {
namespace {

using engine::JsonWriter;
using engine::RunningStats;

std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

void WriteStats(JsonWriter& j, const RunningStats& s) {
  j.Field("mean", s.mean()).Field("std", s.stddev());
  j.Field("min", s.min()).Field("max", s.max());
  j.Field("significant_amplitude", s.significant_amplitude());
}

std::string FormatDuration(double s) {
  char buf[32];
  if (!std::isfinite(s)) return "?";
  if (s < 60) std::snprintf(buf, sizeof buf, "%.0f s", s);
  else if (s < 3600) std::snprintf(buf, sizeof buf, "%dm%02ds", int(s) / 60, int(s) % 60);
  else std::snprintf(buf, sizeof buf, "%dh%02dm", int(s) / 3600, (int(s) % 3600) / 60);
  return buf;
}

}  // namespace

ResolvedWindow ResolveStatsWindow(std::optional<double> from_s, std::optional<double> to_s,
                                  const engine::AnalysisSpec& analysis, std::vector<InputProblem>* problems) {
  const double T = analysis.duration_s;
  ResolvedWindow r;
  r.is_default = !from_s && !to_s;
  // Default: the statistics of the response once every load is fully applied.
  r.window.from_s = analysis.ramp_s < T ? analysis.ramp_s : 0.0;
  r.window.to_s = T;
  if (from_s) {
    if (*from_s < 0.0 || *from_s >= T)
      problems->push_back({"--stats-from", "must be >= 0 and < the duration " + Num(T) + " s, got " + Num(*from_s), "", 0});
    r.window.from_s = *from_s;
  }
  if (to_s) {
    if (*to_s > T)
      problems->push_back({"--stats-to", "must be <= the duration " + Num(T) + " s, got " + Num(*to_s), "", 0});
    r.window.to_s = *to_s;
  }
  if (r.window.to_s <= r.window.from_s && (from_s || to_s))
    problems->push_back({to_s ? "--stats-to" : "--stats-from",
                         "the statistics window must end after it starts, got " + Num(r.window.from_s) + " to " +
                             Num(r.window.to_s) + " s",
                         "", 0});
  return r;
}

RunReport::RunReport(std::vector<std::string> channels, const ResolvedWindow& window)
    : stats_(std::move(channels), window.window), window_is_default_(window.is_default) {}

std::string RunReport::SummaryJson(const RunInfo& info, const JsonSection& run_fields,
                                   const JsonSection& sections) const {
  const engine::Scenario& sc = *info.scenario;
  JsonWriter j;
  j.BeginObject();
  j.Key("run").BeginObject();
  j.Field("fpsflow_version", kVersion).Field("scenario", sc.name).Field("scenario_file", info.scenario_file);
  char hash[24];
  std::snprintf(hash, sizeof hash, "%016llx", static_cast<unsigned long long>(engine::ScenarioHash(sc)));
  j.Field("scenario_hash", std::string(hash));
  j.Field("status", info.failure ? "failed" : "completed");
  if (!info.coupling.empty()) j.Field("coupling", info.coupling);
  j.Field("wall_time_s", info.wall_s).Field("time_loop_wall_s", info.loop_wall_s);
  j.Field("simulated_time_s", info.steps * info.dt_s).Field("steps", info.steps);
  j.Field("threads", info.threads);
  j.Field("newton_iterations_total", info.newton_iterations_total);
  j.Field("newton_iterations_max_per_step", info.newton_iterations_max);
  j.Field("step_cuts", info.step_cuts);
  if (run_fields) run_fields(j);
  if (info.failure) {
    const NumericalFailure& f = *info.failure;
    j.Key("failure").BeginObject();
    j.Field("time_s", f.time_s).Field("line", f.line).Field("node", f.node);
    j.Field("norm", f.norm).Field("what", f.what).EndObject();
  }
  j.EndObject();
  if (sections) sections(j);

  j.Key("statistics").BeginObject();
  j.Field("window_from_s", stats_.window().from_s).Field("window_to_s", stats_.window().to_s);
  j.Field("window_default", window_is_default_);
  j.Field("samples", stats_.samples()).Field("window_samples", stats_.window_samples());
  j.Key("definitions").BeginObject();
  j.Field("std", "population standard deviation of the output samples");
  j.Field("significant_amplitude",
          "2 std: the significant single amplitude of a narrow-band Gaussian process (mean of the highest "
          "third of its Rayleigh-distributed amplitudes about the mean); sqrt(2) a for a sinusoid of amplitude a");
  j.Field("window",
          "statistics of the samples with window_from_s <= t <= window_to_s; default from the end of the "
          "ramp (analysis.ramp_s) to the end of the run");
  j.EndObject();
  j.EndObject();

  j.Key("channels").BeginObject();
  for (int c = 0; c < stats_.num_channels(); ++c) {
    j.Key(stats_.channels()[c]).BeginObject();
    WriteStats(j, stats_.whole(c));
    j.Key("window").BeginObject();
    WriteStats(j, stats_.windowed(c));
    j.EndObject();
    j.EndObject();
  }
  j.EndObject();
  j.EndObject();
  return j.str() + "\n";
}

void RunReport::PrintTable(std::FILE* f) const {
  const bool use_window = stats_.window_samples() > 0;
  struct Row {
    std::string label;
    ChannelInfo info;
    int c;
  };
  std::vector<Row> rows;
  std::size_t width = 7;
  for (int c = 0; c < stats_.num_channels(); ++c) {
    const std::string& name = stats_.channels()[c];
    ChannelInfo info = DescribeChannel(name);
    if (!info.key) continue;
    std::string q = info.quantity;
    if (!q.empty()) q[0] = static_cast<char>(std::tolower(static_cast<unsigned char>(q[0])));
    rows.push_back({info.object + " " + q + " (" + name + ")", info, c});
    width = std::max(width, rows.back().label.size());
  }
  if (rows.empty()) return;
  if (use_window)
    std::fprintf(f, "Statistics from t = %g to %g s (%s; %ld samples; the whole run and every channel in summary.json):\n",
                 stats_.window().from_s, stats_.window().to_s,
                 window_is_default_ ? "the end of the ramp to the end" : "--stats-from/--stats-to", stats_.window_samples());
  else
    std::fprintf(f, "Statistics of the whole run (%ld samples; none in the window %g to %g s):\n", stats_.samples(),
                 stats_.window().from_s, stats_.window().to_s);
  const int w = static_cast<int>(width);
  std::fprintf(f, "  %-*s %-4s %11s %11s %11s %11s %11s\n", w, "channel", "unit", "mean", "std", "min", "max",
               "sig. ampl.");
  for (const Row& r : rows) {
    const RunningStats& s = use_window ? stats_.windowed(r.c) : stats_.whole(r.c);
    const double k = r.info.scale;
    // kN to 0.1 kN, metres and degrees to 0.001: finer than the model's accuracy, coarse enough to read.
    const int d = r.info.unit == "kN" ? 1 : 3;
    // Values that round to zero print as 0, not -0.
    const double half = 0.5 * std::pow(10.0, -d);
    auto v = [&](double x) { return std::abs(k * x) < half ? 0.0 : k * x; };
    std::fprintf(f, "  %-*s %-4s %11.*f %11.*f %11.*f %11.*f %11.*f\n", w, r.label.c_str(), r.info.unit.c_str(), d,
                 v(s.mean()), d, v(s.stddev()), d, v(s.min()), d, v(s.max()), d, v(s.significant_amplitude()));
  }
  std::fprintf(f, "  (std: of the samples; sig. ampl. = 2 std, the significant single amplitude)\n");
}

ProgressLine::ProgressLine(bool quiet, double duration_s)
    : on_(!quiet && isatty(fileno(stderr))), duration_s_(duration_s), start_(Clock::now()), last_(start_) {}

void ProgressLine::Update(double t_s) {
  if (!on_) return;
  const auto now = Clock::now();
  const double since = std::chrono::duration<double>(now - last_).count();
  const double el = std::chrono::duration<double>(now - start_).count();
  if (since <= 0.5 || el <= 2.0) return;
  last_ = now;
  const double speed = t_s / el;
  std::fprintf(stderr, "\r  t = %.1f / %.1f s   %.1fx real time   ETA %s    ", t_s, duration_s_, speed,
               FormatDuration((duration_s_ - t_s) / speed).c_str());
}

void ProgressLine::Clear() {
  if (on_) std::fprintf(stderr, "\r%80s\r", "");
}

namespace {
constexpr int kProfileColumns = 9;  // the header written by LineProfileFiles' constructor
std::string FileSafe(const std::string& name) {
  std::string s = name;
  for (char& c : s)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_' && c != '.') c = '_';
  return s;
}
}  // namespace

LineProfileFiles::LineProfileFiles(engine::RunOutput& out, const engine::Scenario& sc,
                                   const std::function<int(int)>& num_nodes) {
  for (std::size_t i = 0; i < sc.lines.size(); ++i)
    if (sc.lines[i].profile) {
      lines_.push_back(static_cast<int>(i));
      names_.push_back(sc.lines[i].name);
    }
  int max_nodes = 0;
  for (std::size_t k = 0; k < lines_.size(); ++k) {
    profile_files_.push_back("profile_" + FileSafe(names_[k]) + ".csv");
    envelope_files_.push_back("envelope_" + FileSafe(names_[k]) + ".csv");
    handles_.push_back(out.OpenCsv(profile_files_.back(),
                                   {"time_s", "node", "s_m", "x_m", "y_m", "z_m", "tension_N", "curvature_1_m",
                                    "moment_Nm"}));
    max_nodes = std::max(max_nodes, num_nodes(lines_[k]));
  }
  rows_.assign(static_cast<std::size_t>(kProfileColumns * max_nodes), 0.0);
  out_ = &out;
}

void LineProfileFiles::Write(int k, double t_s, const engine::LineProfile& p) {
  const int nn = static_cast<int>(p.s_m.size());
  for (int j = 0; j < nn; ++j) {
    double* r = rows_.data() + kProfileColumns * j;
    r[0] = t_s;
    r[1] = j;
    r[2] = p.s_m[j];
    r[3] = p.x_m[j].x();
    r[4] = p.x_m[j].y();
    r[5] = p.x_m[j].z();
    r[6] = p.tension_N[j];
    r[7] = p.curvature_1_m[j];
    r[8] = p.moment_Nm[j];
  }
  out_->AppendRows(handles_[k], rows_.data(), nn);
}

void LineProfileFiles::WriteEnvelopes(const std::vector<const engine::LineEnvelope*>& envelopes) {
  envelopes_.clear();
  for (std::size_t k = 0; k < lines_.size(); ++k) {
    const engine::LineEnvelope& e = *envelopes[k];
    envelopes_.push_back(e);
    std::string text = "node,s_m,tension_min_N,tension_max_N,curvature_max_1_m,moment_max_Nm\n";
    char buf[200];
    for (std::size_t j = 0; j < e.s_m.size(); ++j) {
      // No sample (a run that failed before its first output): empty fields, as a CSV's missing value.
      if (e.samples == 0) {
        std::snprintf(buf, sizeof buf, "%zu,%.10g,,,,\n", j, e.s_m[j]);
      } else {
        std::snprintf(buf, sizeof buf, "%zu,%.10g,%.10g,%.10g,%.10g,%.10g\n", j, e.s_m[j], e.tension_min_N[j],
                      e.tension_max_N[j], e.curvature_max_1_m[j], e.moment_max_Nm[j]);
      }
      text += buf;
    }
    out_->WriteFile(envelope_files_[k], text);
  }
}

void LineProfileFiles::Summary(engine::JsonWriter& j) const {
  j.Key("line_profiles").BeginArray();
  for (std::size_t k = 0; k < lines_.size(); ++k) {
    j.BeginObject().Field("line", names_[k]).Field("profile_file", profile_files_[k]);
    j.Field("envelope_file", envelope_files_[k]);
    if (k < envelopes_.size()) {
      const engine::LineEnvelope& e = envelopes_[k];
      j.Field("nodes", static_cast<int>(e.s_m.size())).Field("samples", e.samples);
      // Extremes along the line and where (unstretched arclength from the anchor).
      auto extreme = [&](const char* name, const std::vector<double>& v, bool max) {
        std::size_t at = 0;
        for (std::size_t n = 1; n < v.size(); ++n)
          if (max ? v[n] > v[at] : v[n] < v[at]) at = n;
        j.Key(name).BeginObject();
        j.Field("value", e.samples > 0 && !v.empty() ? v[at] : std::nan(""));
        j.Field("s_m", v.empty() ? std::nan("") : e.s_m[at]).Field("node", static_cast<int>(at));
        j.EndObject();
      };
      extreme("tension_max_N", e.tension_max_N, true);
      extreme("tension_min_N", e.tension_min_N, false);
      extreme("curvature_max_1_m", e.curvature_max_1_m, true);
      extreme("moment_max_Nm", e.moment_max_Nm, true);
    }
    j.EndObject();
  }
  j.EndArray();
}

std::vector<std::string> LineProfileFiles::files() const {
  std::vector<std::string> f;
  for (std::size_t k = 0; k < lines_.size(); ++k) {
    f.push_back(profile_files_[k]);
    f.push_back(envelope_files_[k]);
  }
  return f;
}

int FinishRun(engine::RunOutput& out, const RunReport& report, const RunInfo& info,
              const RunReport::JsonSection& run_fields, const RunReport::JsonSection& sections) {
  out.WriteFile("summary.json", report.SummaryJson(info, run_fields, sections));
  out.Commit();
  const double simulated = info.steps * info.dt_s;
  if (info.failure) {
    std::fprintf(stderr, "fpsflow: %s\n  outputs up to t = %.4g s kept in %s\n", info.failure->ToString().c_str(),
                 simulated, out.dir().c_str());
    return kExitNumericalFailure;
  }
  const std::string coupling = info.coupling.empty() ? "" : " (" + info.coupling + ")";
  std::printf("%s%s: %ld steps of %g s (%g s simulated) in %.2f s wall (%.1fx real time), %d thread(s)\n",
              info.scenario->name.c_str(), coupling.c_str(), info.steps, info.dt_s, simulated, info.loop_wall_s,
              simulated / std::max(info.loop_wall_s, 1e-9), info.threads);
  std::printf("Newton: %ld iterations in all, at most %d in a step, %d step cut(s)\n", info.newton_iterations_total,
              info.newton_iterations_max, info.step_cuts);
  report.PrintTable(stdout);
  std::string extra;
  for (const auto& f : info.extra_outputs) extra += ", " + f;
  std::printf("Outputs: %s/{timeseries.csv, summary.json, scenario.expanded.yaml%s}\n", out.dir().c_str(),
              extra.c_str());
  return kExitOk;
}

}  // namespace fps::tasks
