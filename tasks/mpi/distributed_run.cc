#include "tasks/mpi/distributed_run.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>

#include "engine/core/error.h"
#include "engine/coupling/floating_system.h"
#include "engine/line/line_builder.h"
#include "engine/io/hull_loader.h"
#include "engine/io/json_writer.h"
#include "engine/io/run_output.h"
#include "engine/io/scenario_loader.h"
#include "tasks/cli/run_report.h"
#include "tasks/graph/graph_runner.h"
#include "tasks/mpi/distributed_stc.h"
#include "tasks/mpi/distributed_wkc.h"
#include "tasks/mpi/line_exchange.h"
#include "tasks/mpi/mpi_dispatch.h"

namespace fps::tasks {

namespace {

constexpr const char* kUsage =
    "usage: [mpirun -np K] fpsflow run-distributed SCENARIO [--coupling wkc|stc-condensed] [--out DIR]\n"
    "                                              [--duration D] [--threads T] [--quiet]\n"
    "One coupled run of a moored hull with its lines spread over the MPI ranks and the hull replicated:\n"
    "weak coupling (one Allreduce of the fairlead loads per hull step) or condensed strong coupling (per\n"
    "Newton iteration, gathers of the lines' condensed 6x6 contributions and norms). --coupling: default\n"
    "the scenario's. Rank 0 writes DIR (default out/<scenario name>) as `fpsflow run --coupling C` does,\n"
    "with the same time series, bit for bit.\n";

int Run(const std::vector<std::string>& argv) {
  using Clock = std::chrono::steady_clock;
  const auto wall0 = Clock::now();
  const bool writer = MpiRank() == 0;
  std::string file, out, coupling;
  double duration = 0.0;
  int threads = 0;
  bool quiet = false;
  for (std::size_t i = 0; i < argv.size(); ++i) {
    const std::string& s = argv[i];
    if (s == "--help" || s == "-h") {
      if (writer) std::fputs(kUsage, stdout);
      return kExitOk;
    } else if (s == "--quiet") {
      quiet = true;
    } else if ((s == "--out" || s == "--duration" || s == "--threads" || s == "--coupling") && i + 1 < argv.size()) {
      const std::string v = argv[++i];
      if (s == "--out" || s == "--coupling") {
        (s == "--out" ? out : coupling) = v;
        continue;
      }
      char* end = nullptr;
      const double d = std::strtod(v.c_str(), &end);
      if (v.empty() || *end != '\0' || !(d > 0.0) || (s == "--threads" && d != std::floor(d))) {
        if (writer) std::fprintf(stderr, "fpsflow run-distributed: %s: bad value '%s'\n%s", s.c_str(), v.c_str(), kUsage);
        return kExitInvalidInput;
      }
      if (s == "--duration") duration = d;
      else threads = static_cast<int>(d);
    } else if (!s.empty() && s[0] != '-' && file.empty()) {
      file = s;
    } else {
      if (writer) std::fprintf(stderr, "fpsflow run-distributed: unexpected '%s'\n%s", s.c_str(), kUsage);
      return kExitInvalidInput;
    }
  }
  if (file.empty()) {
    if (writer) std::fprintf(stderr, "fpsflow run-distributed: no scenario given\n%s", kUsage);
    return kExitInvalidInput;
  }
  engine::Scenario sc = engine::LoadScenarioFile(file);
  if (duration > 0.0) sc.analysis.duration_s = duration;
  // As `fpsflow run`: an output interval shorter than the step is the step.
  if (sc.analysis.output_interval_s < sc.analysis.dt_s) sc.analysis.output_interval_s = sc.analysis.dt_s;
  std::vector<InputProblem> problems;
  if (!sc.hull.present) problems.push_back({"hull", "run-distributed needs a hull (a coupled system)", file, 0});
  else if (sc.hull.prescribed_motion.present)
    problems.push_back({"hull.prescribed_motion", "run-distributed integrates a free hull", file, sc.hull.line});
  if (coupling == "wkc") sc.analysis.coupling.kind = engine::CouplingKind::kWkc;
  else if (coupling == "stc-condensed") sc.analysis.coupling.kind = engine::CouplingKind::kStcCondensed;
  else if (!coupling.empty())
    problems.push_back({"--coupling", "run-distributed runs wkc or stc-condensed, got '" + coupling + "'", "", 0});
  const bool stc = sc.analysis.coupling.kind == engine::CouplingKind::kStcCondensed;
  if (coupling.empty() && !stc && sc.analysis.coupling.kind != engine::CouplingKind::kWkc)
    problems.push_back({"analysis.coupling.type",
                        "run-distributed runs wkc or stc-condensed (the global StC solver is not distributed)", file,
                        0});
  if (stc)
    for (const auto& l : sc.lines)
      if (l.dt_s > 0.0)
        problems.push_back({l.source.path + ".dt_s",
                            "a line's own time step needs weak coupling (StC advances every line with the system step)",
                            file, l.source.line});
  if (!stc && sc.analysis.coupling.pipelined)
    problems.push_back({"analysis.coupling.pipelined",
                        "run-distributed runs the paper's weak coupling (held line loads); the pipelined scheme runs "
                        "in one process (use fpsflow run)",
                        file, 0});
  for (const auto& l : sc.lines)
    if (engine::LineHasFrames(sc, l))
      problems.push_back({l.source.path, "line '" + l.name + "' has frame elements: run-distributed runs truss lines "
                                         "only (use fpsflow run)", file, l.source.line});
  const ResolvedWindow window = ResolveStatsWindow(std::nullopt, std::nullopt, sc.analysis, &problems);
  if (!problems.empty()) throw InputError(problems);

  engine::SerialRunner serial;
  engine::FloatingSystem sys(sc, &serial);
  std::optional<engine::CoupledStaticsReport> st;
  const auto statics0 = Clock::now();
  if (sc.analysis.start == engine::StartMode::kStatics) {
    // Replicated: every rank solves the whole statics (see docs/ensembles.md for its cost).
    st = sys.SolveStatics();
    if (!st->converged) {
      NumericalFailure f;
      f.norm = st->residual_N;
      f.what = "coupled statics: " + st->message;
      throw NumericalError(f);
    }
  }
  std::vector<int> elements;
  for (int i = 0; i < sys.num_lines(); ++i) elements.push_back(sys.line(i).model().num_elements());
  const double statics_s = std::chrono::duration<double>(Clock::now() - statics0).count();
  const std::vector<int> owner = PartitionLines(elements, MpiRanks());
  GraphRunner runner(std::max(1, sys.num_lines()), threads);
  // Weak coupling: one Allreduce of the per-line slots per hull step. Strong coupling: the
  // StrongCoupling of this rank's lines, its reductions through the line exchange.
  std::unique_ptr<DistributedWeakCoupling> wkc;
  std::unique_ptr<DistributedStrongCoupling> stcd;
  MpiLineExchange exchange(owner, MpiRank(), MpiRanks());
  double exchange_s = 0.0;
  if (stc) {
    stcd = std::make_unique<DistributedStrongCoupling>(&sys, &exchange, &runner);
    stcd->Start();
  } else {
    wkc = std::make_unique<DistributedWeakCoupling>(&sys, owner, MpiRank(), &runner);
    wkc->Start();
    AllreduceSum(&wkc->exchange_buffer());
    wkc->Finish();
  }
  auto time_now = [&] { return stc ? stcd->time() : wkc->time(); };
  // One step of either; the report in FloatingSystem's form, and the node of the largest residual.
  auto step = [&](double dt, int* node) {
    engine::CoupledStepReport rep;
    if (stc) {
      rep = stcd->Step(dt);
      *node = rep.ok ? -1 : stcd->FailedNode(rep);
      return rep;
    }
    wkc->StepLocal(dt);
    const auto x0 = Clock::now();
    AllreduceSum(&wkc->exchange_buffer());
    exchange_s += std::chrono::duration<double>(Clock::now() - x0).count();
    const engine::WkcStepReport w = wkc->Finish();
    rep.ok = w.ok;
    rep.failed_line = w.failed_line;
    rep.result = w.worst;
    rep.newton_iterations = w.newton_iterations;
    // The failing line's node needs its mesh: every rank has it.
    *node = !w.ok && w.worst.worst_dof >= 0 ? sys.line(w.failed_line).NodeOfDof(w.worst.worst_dof) : -1;
    return rep;
  };

  const std::vector<std::string> channels = sys.ChannelNames();
  std::vector<std::string> columns{"time_s"};
  columns.insert(columns.end(), channels.begin(), channels.end());
  engine::RunOutput output;
  const std::string out_dir = out.empty() ? "out/" + sc.name : out;
  if (writer) {
    output.Open(out_dir, columns);
    output.WriteFile("scenario.expanded.yaml", engine::ExpandedScenarioYaml(sc));
    std::fprintf(stderr, "fpsflow run-distributed: %d line(s) over %d rank(s)\n", sys.num_lines(), MpiRanks());
  }
  RunReport report(channels, window);
  std::vector<double> row(columns.size(), 0.0);
  auto sample = [&](double t) {
    // StC gathers the lines' channels: every rank takes part.
    if (stc) stcd->SampleChannels(row.data() + 1);
    if (!writer) return;
    row[0] = t;
    if (!stc) wkc->SampleChannels(row.data() + 1);
    report.Add(t, row.data() + 1);
    output.AppendRow(row);
  };
  RunInfo info;
  info.scenario_file = file;
  info.scenario = &sc;
  info.coupling = engine::CouplingName(sc.analysis.coupling.kind);
  info.dt_s = sc.analysis.dt_s;
  info.threads = runner.threads();
  const double dt = sc.analysis.dt_s;
  const long steps = std::max(1L, std::lround(sc.analysis.duration_s / dt));
  const long out_every = std::max(1L, std::lround(sc.analysis.output_interval_s / dt));
  ProgressLine progress(quiet || !writer, sc.analysis.duration_s);
  const auto loop0 = Clock::now();
  sample(0.0);
  for (long n = 1; n <= steps; ++n) {
    const double t_before = time_now();
    engine::CoupledStepReport rep;
    int node = -1;
    try {
      rep = step(dt, &node);
    } catch (const NumericalError& e) {
      // Thrown from replicated hull numbers (the pitch singularity), so on every rank alike.
      info.failure = e.failure();
      break;
    }
    info.newton_iterations_total += rep.newton_iterations;
    info.newton_iterations_max = std::max(info.newton_iterations_max, rep.result.max_iterations);
    info.step_cuts += rep.result.cuts;
    if (!rep.ok) {
      // The same report on every rank (the step's decisions are replicated); line: the system's
      // index and name, node: of the largest residual when it is on that line.
      char what[300];
      std::snprintf(what, sizeof what,
                    "%s in the step from t = %.6g s (%d step cut(s), %d Newton iterations; norm = relative residual)%s",
                    engine::ToString(rep.result.status), t_before, rep.result.cuts, rep.result.iterations,
                    rep.failed_line >= 0 ? (", line " + std::to_string(rep.failed_line) + " of the system (rank " +
                                            std::to_string(owner[rep.failed_line]) + ")").c_str()
                                         : "");
      NumericalFailure f;
      f.time_s = t_before + dt;
      f.line = rep.failed_line >= 0 ? sys.line(rep.failed_line).model().name : "coupled system";
      f.node = node;
      f.norm = rep.result.residual_norm;
      f.what = what;
      info.failure = f;
      break;
    }
    info.steps = n;
    if (n % out_every == 0 || n == steps) sample(n * dt);
    progress.Update(n * dt);
  }
  progress.Clear();
  if (!writer) return info.failure ? kExitNumericalFailure : kExitOk;
  info.wall_s = std::chrono::duration<double>(Clock::now() - wall0).count();
  info.loop_wall_s = std::chrono::duration<double>(Clock::now() - loop0).count();
  if (stc) exchange_s = exchange.seconds();
  auto run_fields = [&](engine::JsonWriter& j) {
    j.Field("hull_mass_kg", sys.hull_mass_kg()).Field("hull_mass_balanced", sys.hull_mass_balanced());
    if (stc) {
      const engine::StcTimings& t = stcd->strong().timings();
      j.Key("phase_times").BeginObject();
      j.Field("line_evaluate_s", t.line_evaluate).Field("hull_s", t.hull).Field("reduction_s", t.reduction);
      j.Field("factorize_s", t.factorize).Field("solve_s", t.solve).Field("exchange_s", t.exchange);
      j.EndObject();
    }
    j.Key("distributed").BeginObject();
    j.Field("ranks", MpiRanks()).Field("statics_s", statics_s);
    // Rank 0's wall time in the exchanges (waiting for the other ranks included): WkC's Allreduce
    // per hull step; StC's gathers (Newton iterations and output samples).
    j.Field(stc ? "gather_s_rank0" : "allreduce_s_rank0", exchange_s);
    if (stc) j.Field("gathers", exchange.calls());
    j.Key("line_rank").BeginArray();
    for (int o : owner) j.Value(o);
    j.EndArray().EndObject();
  };
  return FinishRun(output, report, info, run_fields, nullptr);
}

}  // namespace

int DistributedRunMain(const std::vector<std::string>& args) {
  MpiScope mpi;
  if (mpi.should_exit()) return kExitOk;
  try {
    return Run(args);
  } catch (const InputError& e) {
    if (MpiRank() == 0) std::fprintf(stderr, "fpsflow: %s\n", e.what());
    return kExitInvalidInput;
  } catch (const NumericalError& e) {
    if (MpiRank() == 0) std::fprintf(stderr, "fpsflow: %s\n", e.what());
    return kExitNumericalFailure;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fpsflow: error: %s\n", e.what());
    AbortOtherRanks(1);
    return 1;
  }
}

}  // namespace fps::tasks
