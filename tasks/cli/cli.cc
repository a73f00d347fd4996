#include "tasks/cli/cli.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "engine/core/error.h"
#include "engine/coupling/line_analysis.h"
#include "engine/io/json_writer.h"
#include "engine/io/run_output.h"
#include "engine/io/scenario_loader.h"
#include "fps/version.h"
#include "tasks/cli/batch_command.h"
#include "tasks/cli/coupled_run.h"
#include "tasks/cli/ensemble_command.h"
#include "tasks/cli/plot_command.h"
#include "tasks/cli/table4_command.h"
#include "tasks/cli/run_report.h"
#include "tasks/cli/waves_command.h"
#include "tasks/graph/line_step_graph.h"
#include "tasks/mpi/distributed_run.h"
#include "tasks/report/cli_helpers.h"

namespace fps::tasks {
namespace {

using engine::JsonWriter;
using engine::LineAnalysis;
using engine::Scenario;

constexpr const char* kHelp = R"(fpsflow — coupled nonlinear time-domain analysis of floating production systems

Usage:
  fpsflow run SCENARIO [--out DIR] [--threads N] [--duration S] [--dt S] [--coupling C]
                      [--stats-from S] [--stats-to S] [--trace FILE] [--quiet]
  fpsflow statics SCENARIO [--json] [--coupling C]
  fpsflow validate SCENARIO
  fpsflow waves SCENARIO --out DIR [--at X,Y] [--duration S] [--dt S]
  fpsflow plot RUN_DIR [RUN_DIR ...] --out DIR [--channels a,b,...] [--from S] [--to S] [--labels A,B,...]
  fpsflow compare RUN_A RUN_B --out DIR [--from S] [--to S] [--labels A,B]
  fpsflow table4 SCENARIO... [--out DIR] [--threads N] [--duration S] [--couplings wkc,stc-global,...]
  fpsflow ensemble SCENARIO --seeds N [--first-seed S] [--level L] [--out DIR] [--threads N] [--duration S]
                           [--no-figures] [--quiet]
  fpsflow batch BATCHFILE [--out DIR] [--threads N] [--level L] [--no-figures] [--quiet]
  [mpirun -np K] fpsflow run-distributed SCENARIO [--coupling wkc|stc-condensed] [--out DIR] [--duration S]
                                               [--threads N] [--quiet]
  fpsflow --help | --version

Commands:
  run        static equilibrium (unless analysis.start is 'catenary'), then the nonlinear dynamic
             response. Writes to DIR (default: out/<scenario name>):
               timeseries.csv          time and, per line, top position, top force |F| and Fx,Fy,Fz
               summary.json            per channel mean, std, min, max and significant amplitude
                                       (2 std) over the whole run and over the statistics window;
                                       run information
               scenario.expanded.yaml  the scenario with every default filled in
               profile_<line>.csv      lines with profile: true (frame lines by default): node
                                       positions, tension, curvature and bending moment along the
                                       line at every output sample; envelope_<line>.csv: their
                                       max/min per node at the end (listed in summary.json)
             Files are written as *.part, flushed as the run goes, and renamed when it ends; a run
             killed part-way leaves timeseries.csv.part parseable up to its last line.
             With a hull: hull motions (x, y, z, roll, pitch, yaw, velocities), the lines' total
             force on it, per line top position/tension/force, Newton iterations per step, and
             per-phase wall times in summary.json. The console shows a table of the hull motions
             (m, deg) and line top tensions (kN) over the statistics window.
  statics    static equilibrium of every line (with a hull: of hull and lines together); prints top tension H, V, T, angle, touchdown point and
             grounded length per line (--json: machine-readable).
  validate   checks the scenario and builds the meshes; prints every problem found.
  waves      the sea the run will see, without the ramp: DIR/elevation.csv (t_s, eta_m at X,Y,
             default 0,0), DIR/spectrum.csv (target vs realised component spectrum, and the Welch
             periodogram of the record), DIR/waves_summary.json (Hs target / components / record,
             Tp, component counts, quasi-repeat period). --duration/--dt default to the analysis'.
  plot       figures (SVG, and PNG when rsvg-convert is on PATH) of one or more runs overlaid, one
             colour per run. Default set for a coupled run: surge (whole run and detail), heave and
             pitch detail, top tension of the most loaded line (largest mean top tension); detail =
             600-1000 s when the run lasts that long, else its last 40 %. --channels: one figure per
             channel instead; --from/--to: the time shown (the detail window of the default set).
  compare    `plot` of two runs, plus the RMS difference of every channel over the window (default:
             RUN_A's statistics window) in DIR/compare.json, printed for hull motions and tensions.
  table4     the reference paper's Table 4 measured here: every scenario (with a hull) run with every
             coupling, each a child `fpsflow run` (cold start; CPU time from wait4). Writes
             DIR/table4.csv (a row per run, as it ends) and DIR/table4.md (wall/CPU, steps, Newton
             iterations, ns per element-step, CPU ratio to WkC, beside the paper's numbers).
             Default DIR out/table4; --duration shortens every run (labelled in the table).
  ensemble   N realisations differing only in the wave and wind seeds (replicate k: every seed becomes
             ReplicateSeed(seed, k), k = S..S+N-1), each a child `fpsflow run` in DIR/replicate_XXX/;
             DIR/ensemble.json: per channel, across replicates, the mean of each statistic (mean, std,
             max, min) with its Student-t interval (--level, default 0.95) and Gumbel fits of the
             maxima/minima (most probable extremes); a table and figures. A rerun skips completed
             replicates. `mpirun -np K fpsflow ensemble ...` spreads them over K ranks. docs/ensembles.md
  batch      the load cases of a batch file (scenarios and variations: heading, Hs, Tp, current
             speed, line subset; each once or with seeds) as one job: DIR/<case>/ per case and
             DIR/index.json, index.md. Under mpirun the runs of all cases share the ranks.
  run-distributed  one coupled run with its lines spread over the MPI ranks (hull replicated): WkC
             (one Allreduce of the fairlead loads per hull step) or, with --coupling stc-condensed,
             condensed StC (the lines' 6x6 contributions and Newton's norms gathered every Newton
             iteration); the same time series as `run --coupling C`, bit for bit. docs/ensembles.md

Options:
  --out DIR       output directory for `run`
  --threads N     worker threads (default: all cores); results are identical for every N
  --duration S    override analysis.duration_s
  --dt S          override analysis.dt_s
  --coupling C    override analysis.coupling.type: wkc | stc-global | stc-condensed | none
  --stats-from S  start of the statistics window (default: the end of the ramp, analysis.ramp_s)
  --stats-to S    end of the statistics window (default: the end of the run)
  --trace FILE    `run` with a hull: every parallel task (start, end, thread) as Chrome-trace JSON, for
                  chrome://tracing or ui.perfetto.dev; valid JSON after every flush, so a killed run
                  leaves a readable trace
  --quiet         no progress on stderr (progress is shown only on a terminal anyway)
  --json          `statics`: print JSON

Exit codes:
  0  success
  2  invalid input (every problem is listed, with its path and line in the file; nothing is written)
  3  numerical failure (time, line, node and norm reported; outputs up to that point are kept)

Examples:
  fpsflow validate scenarios/taut_mooring.yaml
  fpsflow statics scenarios/taut_mooring.yaml
  fpsflow run scenarios/taut_mooring.yaml --out out/taut --duration 60
  fpsflow run scenarios/verification/taut_string.yaml --threads 1 --quiet
  fpsflow waves scenarios/taut_mooring.yaml --out out/taut_waves --duration 1200
  fpsflow run scenarios/verification/moored_hull_decay.yaml --coupling stc-condensed --out out/decay_stc
  fpsflow run scenarios/verification/moored_hull_decay.yaml --coupling wkc --out out/decay_wkc
  fpsflow compare out/decay_wkc out/decay_stc --out out/decay_figures
)";

struct Args {
  std::string command, scenario, out;
  int threads = 0;
  std::optional<double> duration, dt, stats_from, stats_to;
  std::optional<std::string> coupling;
  std::string trace;  // --trace FILE ("" none)
  bool quiet = false, json = false;
};

bool Coupled(const Scenario& sc) { return sc.hull.present && sc.analysis.coupling.kind != engine::CouplingKind::kNone; }

CoupledRunOptions CoupledOptions(const Args& a, const ResolvedWindow& window) {
  CoupledRunOptions o;
  o.stats_window = window;
  o.scenario_file = a.scenario;
  o.out_dir = a.out;
  o.threads = a.threads;
  o.quiet = a.quiet;
  o.json = a.json;
  o.trace_file = a.trace;
  return o;
}

int Usage(const std::string& msg) {
  std::fprintf(stderr, "fpsflow: %s\nRun 'fpsflow --help' for usage.\n", msg.c_str());
  return kExitInvalidInput;
}

// Problems with command-line overrides are reported like problems in the file. Returns the statistics
// window, resolved against the (overridden) analysis.
ResolvedWindow ApplyOverrides(const Args& a, Scenario* sc) {
  std::vector<InputProblem> problems;
  if (a.duration) {
    if (*a.duration > 0) sc->analysis.duration_s = *a.duration;
    else problems.push_back({"--duration", "must be > 0, got " + std::to_string(*a.duration), "", 0});
  }
  if (a.dt) {
    if (*a.dt > 0) sc->analysis.dt_s = *a.dt;
    else problems.push_back({"--dt", "must be > 0, got " + std::to_string(*a.dt), "", 0});
    const double iv = sc->environment.kinematics_interval_s;
    if (*a.dt > 0 && iv > 0.0 && !engine::IsStepMultiple(iv, *a.dt)) {
      char what[200];
      std::snprintf(what, sizeof what,
                    "environment.waves.kinematics_interval_s = %g s must be a multiple of the time step, got %g",
                    iv, *a.dt);
      problems.push_back({"--dt", what, "", 0});
    }
  }
  if (a.coupling) {
    const std::vector<std::pair<std::string, engine::CouplingKind>> kinds = {
        {"none", engine::CouplingKind::kNone}, {"wkc", engine::CouplingKind::kWkc},
        {"stc-global", engine::CouplingKind::kStcGlobal}, {"stc-condensed", engine::CouplingKind::kStcCondensed}};
    bool found = false;
    for (const auto& [w, k] : kinds)
      if (*a.coupling == w) {
        sc->analysis.coupling.kind = k;
        found = true;
      }
    if (!found)
      problems.push_back({"--coupling", "must be one of none, wkc, stc-global, stc-condensed, got '" + *a.coupling + "'", "", 0});
    else if (!sc->hull.present && sc->analysis.coupling.kind != engine::CouplingKind::kNone)
      problems.push_back({"--coupling", "the scenario has no hull to couple", "", 0});
    else if (sc->analysis.coupling.kind == engine::CouplingKind::kStcGlobal && !sc->analysis.coupling.symmetric_tangent)
      problems.push_back({"--coupling", "stc-global needs analysis.coupling.symmetric_tangent: true", "", 0});
  }
  if (sc->analysis.output_interval_s < sc->analysis.dt_s) sc->analysis.output_interval_s = sc->analysis.dt_s;
  const ResolvedWindow window = ResolveStatsWindow(a.stats_from, a.stats_to, sc->analysis, &problems);
  if (!problems.empty()) throw InputError(problems);
  return window;
}

// A line whose catenary start shape does not exist is an input problem (geometry or lengths).
std::unique_ptr<LineAnalysis> BuildAnalysis(const Scenario& sc) {
  try {
    return std::make_unique<LineAnalysis>(sc);
  } catch (const NumericalError& e) {
    std::string path;
    int line = 0;
    for (std::size_t i = 0; i < sc.lines.size(); ++i)
      if (sc.lines[i].name == e.failure().line) {
        path = "lines[" + std::to_string(i) + "]";
        line = sc.lines[i].source.line;
      }
    throw InputError({{path, e.failure().what, sc.file, line}});
  }
}

void WriteStaticsJson(JsonWriter& j, const engine::LineStaticsReport& r) {
  j.BeginObject();
  j.Field("name", r.name).Field("converged", r.result.converged);
  j.Field("newton_iterations", r.result.iterations).Field("load_steps", r.result.load_steps);
  j.Field("relative_residual", r.result.residual);
  j.Field("H_N", r.H_N).Field("V_N", r.V_N).Field("T_N", r.T_N).Field("angle_deg", r.angle_deg);
  j.Key("top_force_on_vessel_N").BeginArray();
  for (int k = 0; k < 3; ++k) j.Value(r.top_force_N(k));
  j.EndArray();
  j.Field("touches_seabed", r.touches_seabed);
  j.Key("touchdown_m").BeginArray();
  for (int k = 0; k < 3; ++k) j.Value(r.touches_seabed ? r.touchdown_m(k) : std::nan(""));
  j.EndArray();
  j.Field("grounded_length_m", r.grounded_length_m);
  j.Field("nodes", r.num_nodes);
  j.Key("catenary").BeginObject();
  j.Field("H_N", r.catenary.H_N).Field("V_top_N", r.catenary.V_top_N);
  j.Field("V_anchor_N", r.catenary.V_anchor_N).Field("grounded_length_m", r.catenary.grounded_length_m);
  j.EndObject();
  j.EndObject();
}

std::vector<engine::LineStaticsReport> RunStatics(LineAnalysis& an) {
  std::vector<engine::LineStaticsReport> reps;
  for (int i = 0; i < an.num_lines(); ++i) {
    reps.push_back(an.SolveStatics(i));
    if (!reps.back().result.converged) {
      NumericalFailure f;
      f.time_s = 0.0;
      f.line = reps.back().name;
      f.node = reps.back().result.worst_node;
      f.norm = reps.back().result.residual;
      f.what = "statics: " + reps.back().result.message;
      throw NumericalError(f);
    }
  }
  return reps;
}

int CmdValidate(const Args& a) {
  Scenario sc = engine::LoadScenarioFile(a.scenario);
  ApplyOverrides(a, &sc);
  auto an = BuildAnalysis(sc);
  int nodes = 0;
  for (int i = 0; i < an->num_lines(); ++i) nodes += an->built(i).model.num_nodes();
  std::printf("%s: valid — %d line(s), %zu line type(s), %d nodes in all\n", a.scenario.c_str(),
              an->num_lines(), sc.line_types.size(), nodes);
  return kExitOk;
}

int CmdStatics(const Args& a) {
  Scenario sc = engine::LoadScenarioFile(a.scenario);
  const ResolvedWindow window = ApplyOverrides(a, &sc);
  if (Coupled(sc)) return StaticsCoupled(sc, CoupledOptions(a, window));
  auto an = BuildAnalysis(sc);
  const auto reps = RunStatics(*an);
  if (a.json) {
    JsonWriter j;
    j.BeginObject().Field("scenario", sc.name).Key("lines").BeginArray();
    for (const auto& r : reps) WriteStaticsJson(j, r);
    j.EndArray().EndObject();
    std::printf("%s\n", j.str().c_str());
    return kExitOk;
  }
  std::printf("Static equilibrium — %s\n", sc.name.c_str());
  std::printf("%-14s %12s %12s %12s %8s %30s %10s %6s\n", "line", "H [kN]", "V [kN]", "T [kN]",
              "angle", "touchdown x,y,z [m]", "grounded", "iter");
  for (const auto& r : reps) {
    char td[64] = "—";
    if (r.touches_seabed)
      std::snprintf(td, sizeof td, "%.1f, %.1f, %.1f", r.touchdown_m.x(), r.touchdown_m.y(), r.touchdown_m.z());
    std::printf("%-14s %12.3f %12.3f %12.3f %7.2f° %30s %8.1f m %6d\n", r.name.c_str(), r.H_N / 1e3,
                r.V_N / 1e3, r.T_N / 1e3, r.angle_deg, td, r.grounded_length_m, r.result.iterations);
  }
  std::printf("(analytic elastic catenary, for comparison)\n");
  for (const auto& r : reps)
    std::printf("%-14s %12.3f %12.3f %12.3f %8s %30s %8.1f m\n", r.name.c_str(), r.catenary.H_N / 1e3,
                r.catenary.V_top_N / 1e3, std::hypot(r.catenary.H_N, r.catenary.V_top_N) / 1e3, "", "",
                r.catenary.grounded_length_m);
  return kExitOk;
}

int CmdRun(const Args& a) {
  using Clock = std::chrono::steady_clock;
  const auto wall0 = Clock::now();
  Scenario sc = engine::LoadScenarioFile(a.scenario);
  const ResolvedWindow window = ApplyOverrides(a, &sc);
  if (Coupled(sc)) return RunCoupled(sc, CoupledOptions(a, window));
  if (!a.trace.empty())
    throw InputError({InputProblem{"--trace", "traces are recorded for coupled runs (a scenario with a hull)",
                                   a.scenario, 0}});
  auto an = BuildAnalysis(sc);
  const std::string out_dir = a.out.empty() ? "out/" + sc.name : a.out;
  const auto& ana = sc.analysis;

  // Statics before anything is written: a failure here leaves no files behind.
  std::vector<engine::LineStaticsReport> statics;
  if (ana.start == engine::StartMode::kStatics) statics = RunStatics(*an);

  const std::vector<std::string> channels = an->ChannelNames();
  std::vector<std::string> columns{"time_s"};
  columns.insert(columns.end(), channels.begin(), channels.end());
  columns.push_back("newton_iterations");
  engine::RunOutput out;
  out.Open(out_dir, columns);
  out.WriteFile("scenario.expanded.yaml", engine::ExpandedScenarioYaml(sc));

  // Row: time, the channels, the step's Newton iterations (not a statistics channel).
  RunReport report(channels, window);
  std::vector<double> row(columns.size(), 0.0);
  // Lines with `profile: true` (frame lines by default): profiles along the line at every output
  // sample, envelopes at the end.
  LineProfileFiles profiles(out, sc, [&](int i) { return an->built(i).model.num_nodes(); });
  engine::LineProfile profile;
  auto sample = [&](double t, long iters) {
    row[0] = t;
    an->SampleChannels(row.data() + 1);
    row.back() = static_cast<double>(iters);
    report.Add(t, row.data() + 1);
    out.AppendRow(row);
    an->UpdateEnvelopes();
    for (std::size_t k = 0; k < profiles.lines().size(); ++k) {
      an->SampleProfile(profiles.lines()[k], &profile);
      profiles.Write(static_cast<int>(k), t, profile);
    }
  };

  RunInfo info;
  info.scenario_file = a.scenario;
  info.scenario = &sc;
  for (int i = 0; i < an->num_lines(); ++i)
    if (!an->StartDynamics(i)) {
      info.failure = NumericalFailure{0.0, an->line_name(i), -1, 0.0, "singular mass matrix at start"};
      break;
    }

  const double dt = ana.dt_s;
  const long steps = std::max(1L, std::lround(ana.duration_s / dt));
  const long out_every = std::max(1L, std::lround(ana.output_interval_s / dt));
  LineStepGraph graph(an.get(), a.threads);
  ProgressLine progress(a.quiet, ana.duration_s);
  const auto loop0 = Clock::now();
  if (!info.failure) sample(0.0, 0);
  for (long n = 1; n <= steps && !info.failure; ++n) {
    graph.Step(dt);
    long it = 0;
    for (int i = 0; i < an->num_lines(); ++i) {
      const engine::StepResult& r = graph.results()[i];
      it += r.iterations;
      info.newton_iterations_max = std::max(info.newton_iterations_max, r.max_iterations);
      info.step_cuts += r.cuts;
      if (!r.ok() && !info.failure) {
        const double t_line = an->line_time(i);
        char what[200];
        std::snprintf(what, sizeof what,
                      "%s in the step from t = %.6g s to %.6g s (%d step cut(s), %d Newton iterations; "
                      "norm = relative residual)",
                      engine::ToString(r.status), t_line, t_line + dt / (1 << r.cuts), r.cuts, r.iterations);
        info.failure = NumericalFailure{t_line + dt / (1 << r.cuts), an->line_name(i),
                                        r.worst_dof >= 0 ? an->line_node_of_dof(i, r.worst_dof) : -1,
                                        r.residual_norm, what};
      }
    }
    info.newton_iterations_total += it;
    if (info.failure) break;
    info.steps = n;
    if (n % out_every == 0 || n == steps) sample(n * dt, it);
    progress.Update(n * dt);
  }
  progress.Clear();
  info.wall_s = std::chrono::duration<double>(Clock::now() - wall0).count();
  info.loop_wall_s = std::chrono::duration<double>(Clock::now() - loop0).count();
  info.dt_s = dt;
  info.threads = graph.threads();

  const auto p = engine::NewmarkParams::FromSpec(ana.integrator);
  auto run_fields = [&](JsonWriter& j) {
    j.Key("integrator").BeginObject();
    j.Field("scheme", p.name).Field("dt_s", dt).Field("beta", p.beta).Field("gamma", p.gamma);
    j.Field("alpha_m", p.alpha_m).Field("alpha_f", p.alpha_f);
    j.Field("newton", ana.newton.modified ? "modified" : "full");
    j.EndObject();
  };
  std::vector<const engine::LineEnvelope*> envelopes;
  for (int i : profiles.lines()) envelopes.push_back(&an->envelope(i));
  profiles.WriteEnvelopes(envelopes);
  info.extra_outputs = profiles.files();
  auto sections = [&](JsonWriter& j) {
    j.Key("statics").BeginArray();
    for (const auto& r : statics) WriteStaticsJson(j, r);
    j.EndArray();
    if (!profiles.lines().empty()) profiles.Summary(j);
  };
  return FinishRun(out, report, info, run_fields, sections);
}

}  // namespace

int CliMain(int argc, char** argv) {
  std::vector<std::string> v(argv + 1, argv + argc);
  if (v.empty()) return Usage("no command given");
  if (v[0] == "waves") return WavesMain(std::vector<std::string>(v.begin() + 1, v.end()));
  if (v[0] == "plot") return PlotMain(std::vector<std::string>(v.begin() + 1, v.end()));
  if (v[0] == "compare") return CompareMain(std::vector<std::string>(v.begin() + 1, v.end()));
  if (v[0] == "run-distributed") return DistributedRunMain(std::vector<std::string>(v.begin() + 1, v.end()));
  if (v[0] == "table4" || v[0] == "ensemble" || v[0] == "batch") {
    // The runs are child processes of this very executable.
    std::error_code ec;
    const std::string self = std::filesystem::read_symlink("/proc/self/exe", ec).string();
    const std::vector<std::string> rest(v.begin() + 1, v.end());
    if (v[0] == "ensemble") return EnsembleMain(rest, ec ? std::string(argv[0]) : self);
    if (v[0] == "batch") return BatchMain(rest, ec ? std::string(argv[0]) : self);
    return Table4Main(rest, ec ? std::string(argv[0]) : self);
  }
  Args a;
  std::vector<std::string> positional;
  for (std::size_t i = 0; i < v.size(); ++i) {
    const std::string& s = v[i];
    auto value = [&](const char* name) -> std::optional<std::string> {
      if (i + 1 >= v.size()) return std::nullopt;
      (void)name;
      return v[++i];
    };
    if (s == "--help" || s == "-h") {
      std::fputs(kHelp, stdout);
      return kExitOk;
    } else if (s == "--version") {
      std::printf("fpsflow %s\n", kVersion);
      return kExitOk;
    } else if (s == "--quiet") {
      a.quiet = true;
    } else if (s == "--json") {
      a.json = true;
    } else if (s == "--coupling") {
      auto val = value(s.c_str());
      if (!val) return Usage(s + " needs a value");
      a.coupling = *val;
    } else if (s == "--trace") {
      auto val = value(s.c_str());
      if (!val || val->empty()) return Usage(s + " needs a file name");
      a.trace = *val;
    } else if (s == "--out" || s == "--threads" || s == "--duration" || s == "--dt" || s == "--stats-from" ||
               s == "--stats-to") {
      auto val = value(s.c_str());
      if (!val) return Usage(s + " needs a value");
      double d = 0;
      if (s == "--out") {
        a.out = *val;
      } else if (!ParseNumber(*val, &d)) {
        return Usage(s + ": expected a number, got '" + *val + "'");
      } else if (s == "--threads") {
        if (d < 1 || d != std::floor(d)) return Usage("--threads: expected an integer >= 1, got '" + *val + "'");
        a.threads = static_cast<int>(d);
      } else if (s == "--duration") {
        a.duration = d;
      } else if (s == "--stats-from") {
        a.stats_from = d;
      } else if (s == "--stats-to") {
        a.stats_to = d;
      } else {
        a.dt = d;
      }
    } else if (!s.empty() && s[0] == '-') {
      return Usage("unknown option '" + s + "'");
    } else {
      positional.push_back(s);
    }
  }
  if (positional.empty()) return Usage("no command given");
  a.command = positional[0];
  if (a.command != "run" && a.command != "statics" && a.command != "validate")
    return Usage("unknown command '" + a.command + "' (expected run, statics, validate, waves, plot, compare, table4, ensemble or batch)");
  if (positional.size() != 2) return Usage(a.command + " takes exactly one SCENARIO file");
  a.scenario = positional[1];
  try {
    if (a.command == "validate") return CmdValidate(a);
    if (a.command == "statics") return CmdStatics(a);
    return CmdRun(a);
  } catch (const InputError& e) {
    std::fprintf(stderr, "fpsflow: %s\n", e.what());
    return kExitInvalidInput;
  } catch (const NumericalError& e) {
    std::fprintf(stderr, "fpsflow: %s\n", e.what());
    return kExitNumericalFailure;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fpsflow: error: %s\n", e.what());
    return 1;
  }
}

}  // namespace fps::tasks
