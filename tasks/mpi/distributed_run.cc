#include "tasks/mpi/distributed_run.h"

#include <chrono>
#include <cmath>
#include <cstdio>

#include "engine/core/error.h"
#include "engine/coupling/floating_system.h"
#include "engine/io/json_writer.h"
#include "engine/io/run_output.h"
#include "engine/io/scenario_loader.h"
#include "tasks/cli/run_report.h"
#include "tasks/graph/graph_runner.h"
#include "tasks/mpi/distributed_wkc.h"
#include "tasks/mpi/mpi_dispatch.h"

namespace fps::tasks {

namespace {

constexpr const char* kUsage =
    "usage: [mpirun -np K] fpsflow run-distributed SCENARIO [--out DIR] [--duration D] [--threads T] [--quiet]\n"
    "One weak-coupling run of a moored hull with its lines spread over the MPI ranks (hull replicated, one\n"
    "Allreduce of the fairlead loads per hull step); rank 0 writes DIR (default out/<scenario name>) as\n"
    "`fpsflow run --coupling wkc` does, with the same time series.\n";

int Run(const std::vector<std::string>& argv) {
  using Clock = std::chrono::steady_clock;
  const auto wall0 = Clock::now();
  const bool writer = MpiRank() == 0;
  std::string file, out;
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
    } else if ((s == "--out" || s == "--duration" || s == "--threads") && i + 1 < argv.size()) {
      const std::string v = argv[++i];
      if (s == "--out") {
        out = v;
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
  if (sc.analysis.coupling.kind != engine::CouplingKind::kWkc)
    problems.push_back({"analysis.coupling.type", "run-distributed runs weak coupling (wkc) only", file, 0});
  const ResolvedWindow window = ResolveStatsWindow(std::nullopt, std::nullopt, sc.analysis, &problems);
  if (!problems.empty()) throw InputError(problems);

  engine::SerialRunner serial;
  engine::FloatingSystem sys(sc, &serial);
  std::optional<engine::CoupledStaticsReport> st;
  if (sc.analysis.start == engine::StartMode::kStatics) {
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
  const std::vector<int> owner = PartitionLines(elements, MpiRanks());
  GraphRunner runner(std::max(1, sys.num_lines()), threads);
  DistributedWeakCoupling d(&sys, owner, MpiRank(), &runner);
  d.Start();
  AllreduceSum(&d.exchange_buffer());
  d.Finish();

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
    if (!writer) return;
    row[0] = t;
    d.SampleChannels(row.data() + 1);
    report.Add(t, row.data() + 1);
    output.AppendRow(row);
  };
  RunInfo info;
  info.scenario_file = file;
  info.scenario = &sc;
  info.coupling = "wkc";
  info.dt_s = sc.analysis.dt_s;
  info.threads = runner.threads();
  const double dt = sc.analysis.dt_s;
  const long steps = std::max(1L, std::lround(sc.analysis.duration_s / dt));
  const long out_every = std::max(1L, std::lround(sc.analysis.output_interval_s / dt));
  ProgressLine progress(quiet || !writer, sc.analysis.duration_s);
  const auto loop0 = Clock::now();
  double exchange_s = 0.0;
  sample(0.0);
  for (long n = 1; n <= steps; ++n) {
    const double t_before = d.time();
    d.StepLocal(dt);
    const auto x0 = Clock::now();
    AllreduceSum(&d.exchange_buffer());
    exchange_s += std::chrono::duration<double>(Clock::now() - x0).count();
    const engine::WkcStepReport rep = d.Finish();
    info.newton_iterations_total += rep.newton_iterations;
    info.newton_iterations_max = std::max(info.newton_iterations_max, rep.worst.max_iterations);
    info.step_cuts += rep.worst.cuts;
    if (!rep.ok) {
      // The failing line's node needs its mesh: every rank has it.
      char what[240];
      std::snprintf(what, sizeof what,
                    "%s in the step from t = %.6g s (%d step cut(s), %d Newton iterations; norm = relative residual)",
                    engine::ToString(rep.worst.status), t_before, rep.worst.cuts, rep.worst.iterations);
      NumericalFailure f;
      f.time_s = t_before + dt;
      f.line = sys.line(rep.failed_line).model().name;
      f.node = rep.worst.worst_dof >= 0 ? sys.line(rep.failed_line).NodeOfDof(rep.worst.worst_dof) : -1;
      f.norm = rep.worst.residual_norm;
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
  auto run_fields = [&](engine::JsonWriter& j) {
    j.Field("hull_mass_kg", sys.hull_mass_kg()).Field("hull_mass_balanced", sys.hull_mass_balanced());
    j.Key("distributed").BeginObject();
    j.Field("ranks", MpiRanks()).Field("allreduce_s_rank0", exchange_s);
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
