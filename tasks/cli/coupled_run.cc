#include "tasks/cli/coupled_run.h"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>

#include "engine/core/error.h"
#include "engine/coupling/floating_system.h"
#include "engine/io/hull_loader.h"
#include "engine/io/json_writer.h"
#include "engine/io/run_output.h"
#include "engine/io/scenario_loader.h"
#include "fps/version.h"
#include "tasks/graph/graph_runner.h"
#include "tasks/observe/chrome_trace_writer.h"
#include "tasks/observe/task_recorder.h"

namespace fps::tasks {

namespace {

using engine::FloatingSystem;
using engine::JsonWriter;

// A line whose catenary start shape does not exist is an input problem (geometry or lengths).
std::unique_ptr<FloatingSystem> Build(const engine::Scenario& sc, engine::ParallelRunner* runner) {
  try {
    return std::make_unique<FloatingSystem>(sc, runner);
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

void WriteVec(JsonWriter& j, const std::string& k, const Vec3& v) {
  j.Key(k).BeginArray();
  for (int i = 0; i < 3; ++i) j.Value(v(i));
  j.EndArray();
}

void WriteStatics(JsonWriter& j, const engine::CoupledStaticsReport& st) {
  j.Key("statics").BeginObject();
  j.Field("converged", st.converged).Field("iterations", st.iterations).Field("residual_N", st.residual_N);
  WriteVec(j, "hull_cg_m", st.hull.position);
  WriteVec(j, "hull_euler_deg", st.hull.euler / kDegToRad);
  WriteVec(j, "line_force_on_hull_N", st.line_force_N);
  j.Key("lines").BeginArray();
  for (const auto& r : st.lines) {
    j.BeginObject().Field("name", r.name).Field("converged", r.result.converged);
    j.Field("H_N", r.H_N).Field("V_N", r.V_N).Field("T_N", r.T_N).Field("angle_deg", r.angle_deg);
    WriteVec(j, "top_force_on_vessel_N", r.top_force_N);
    j.EndObject();
  }
  j.EndArray().EndObject();
}

engine::CoupledStaticsReport Statics(FloatingSystem& sys) {
  engine::CoupledStaticsReport st = sys.SolveStatics();
  if (!st.converged) {
    NumericalFailure f;
    f.norm = st.residual_N;
    f.what = "coupled statics: " + st.message;
    throw NumericalError(f);
  }
  return st;
}

}  // namespace

int StaticsCoupled(const engine::Scenario& sc, const CoupledRunOptions& o) {
  engine::SerialRunner serial;
  auto sys = Build(sc, &serial);
  const engine::CoupledStaticsReport st = Statics(*sys);
  if (o.json) {
    JsonWriter j;
    j.BeginObject().Field("scenario", sc.name);
    j.Field("hull_mass_kg", sys->hull_mass_kg()).Field("hull_mass_balanced", sys->hull_mass_balanced());
    WriteStatics(j, st);
    j.EndObject();
    std::printf("%s\n", j.str().c_str());
    return kExitOk;
  }
  std::printf("Coupled static equilibrium — %s (%d Newton iterations on the hull, residual %.3g N)\n",
              sc.name.c_str(), st.iterations, st.residual_N);
  std::printf("  hull mass %.6g kg%s\n", sys->hull_mass_kg(),
              sys->hull_mass_balanced() ? " (mass_kg: balance — floats at its given draft with the lines)" : "");
  std::printf("  hull CG   x %10.4f  y %10.4f  z %10.4f m\n", st.hull.position.x(), st.hull.position.y(),
              st.hull.position.z());
  std::printf("  hull      roll %8.4f°  pitch %8.4f°  yaw %8.4f°\n", st.hull.euler.x() / kDegToRad,
              st.hull.euler.y() / kDegToRad, st.hull.euler.z() / kDegToRad);
  std::printf("  line force on hull  %10.1f %10.1f %10.1f kN\n", st.line_force_N.x() / 1e3,
              st.line_force_N.y() / 1e3, st.line_force_N.z() / 1e3);
  std::printf("%-14s %12s %12s %12s %8s\n", "line", "H [kN]", "V [kN]", "T [kN]", "angle");
  for (const auto& r : st.lines)
    std::printf("%-14s %12.3f %12.3f %12.3f %7.2f°\n", r.name.c_str(), r.H_N / 1e3, r.V_N / 1e3, r.T_N / 1e3,
                r.angle_deg);
  return kExitOk;
}

int RunCoupled(const engine::Scenario& sc, const CoupledRunOptions& o) {
  using Clock = std::chrono::steady_clock;
  const auto wall0 = Clock::now();
  const int indices = engine::FloatingSystem::RunnerIndices(sc);  // a pipelined WkC hull's task too
  GraphRunner runner(indices, o.threads);
  // --trace: the recorder wraps the graph runner (the same schedule; it only timestamps each task)
  // and streams finished phases to the trace, which is complete JSON after every flush.
  std::unique_ptr<TaskRecorder> recorder;
  std::unique_ptr<ChromeTraceWriter> trace;
  if (!o.trace_file.empty()) {
    const std::filesystem::path parent = std::filesystem::path(o.trace_file).parent_path();
    std::error_code ec;
    if (!parent.empty()) std::filesystem::create_directories(parent, ec);  // the writer reports failures
    trace = std::make_unique<ChromeTraceWriter>(o.trace_file);
    recorder = std::make_unique<TaskRecorder>(&runner, indices);
    recorder->AttachTrace(trace.get());
  }
  engine::ParallelRunner* used = recorder ? static_cast<engine::ParallelRunner*>(recorder.get()) : &runner;
  auto sys = Build(sc, used);
  const auto& ana = sc.analysis;
  const std::string out_dir = o.out_dir.empty() ? "out/" + sc.name : o.out_dir;

  // Statics before anything is written: a failure here leaves no files behind.
  std::optional<engine::CoupledStaticsReport> st;
  if (ana.start == engine::StartMode::kStatics) st = Statics(*sys);
  sys->StartDynamics();

  const std::vector<std::string> channels = sys->ChannelNames();
  std::vector<std::string> columns{"time_s"};
  columns.insert(columns.end(), channels.begin(), channels.end());
  engine::RunOutput out;
  out.Open(out_dir, columns);
  out.WriteFile("scenario.expanded.yaml", engine::ExpandedScenarioYaml(sc));

  RunReport report(channels, o.stats_window);
  std::vector<double> row(columns.size(), 0.0);
  // Lines with `profile: true` (frame lines by default): profiles along the line at every output
  // sample, envelopes at the end.
  LineProfileFiles profiles(out, sc, [&](int i) { return sys->line_model(i).num_nodes(); });
  engine::LineProfile profile;
  auto sample = [&](double t) {
    row[0] = t;
    sys->SampleChannels(row.data() + 1);
    report.Add(t, row.data() + 1);
    out.AppendRow(row);
    sys->UpdateEnvelopes();
    for (std::size_t k = 0; k < profiles.lines().size(); ++k) {
      sys->SampleProfile(profiles.lines()[k], &profile);
      profiles.Write(static_cast<int>(k), t, profile);
    }
  };

  RunInfo info;
  info.scenario_file = o.scenario_file;
  info.scenario = &sc;
  info.coupling = engine::CouplingName(sys->coupling());
  info.dt_s = ana.dt_s;
  info.threads = runner.threads();
  const double dt = ana.dt_s;
  const long steps = std::max(1L, std::lround(ana.duration_s / dt));
  const long out_every = std::max(1L, std::lround(ana.output_interval_s / dt));
  ProgressLine progress(o.quiet, ana.duration_s);
  const auto loop0 = Clock::now();
  sample(0.0);
  // A failed step (its start time, report): the failure the summary names.
  auto record_failure = [&](double t_before, const engine::CoupledStepReport& rep) {
    char what[240];
    std::snprintf(what, sizeof what,
                  "%s in the step from t = %.6g s (%d step cut(s), %d Newton iterations; norm = relative "
                  "residual)",
                  engine::ToString(rep.result.status), t_before, rep.result.cuts, rep.result.iterations);
    NumericalFailure f;
    f.time_s = t_before + dt;
    f.line = rep.failed_line >= 0 ? sys->line_name(rep.failed_line) : "coupled system";
    f.node = rep.failed_node;
    f.norm = rep.result.residual_norm;
    f.what = what;
    info.failure = f;
  };
  if (sys->runs_blocks()) {
    // The pipelined WkC's wavefront: the steps up to the next output sample as one graph (no
    // barrier per step; the same bits as step by step), at most kMaxBlock of them (the graph has
    // K (n + 2) nodes; one join per 100 steps costs nothing), outputs sampled between blocks.
    constexpr long kMaxBlock = 100;
    sys->ReserveBlock(static_cast<int>(std::min({out_every, steps, kMaxBlock})));
    for (long n = 0; n < steps;) {
      const long next = std::min({steps, (n / out_every + 1) * out_every, n + kMaxBlock});
      const int K = static_cast<int>(next - n);
      const double t_block = sys->time();
      engine::CoupledBlockReport b;
      try {
        if (recorder) recorder->BeginStep();
        b = sys->StepBlock(dt, K);
        if (recorder) recorder->EndStep();
      } catch (const NumericalError& e) {
        info.failure = e.failure();
        break;
      }
      info.newton_iterations_total += b.newton_iterations;
      info.newton_iterations_max = std::max(info.newton_iterations_max, b.max_iterations);
      info.step_cuts += b.cuts;
      if (!b.last.ok) {
        info.steps = n + b.steps;
        record_failure(t_block + b.steps * dt, b.last);
        break;
      }
      n = next;
      info.steps = n;
      if (n % out_every == 0 || n == steps) sample(n * dt);
      progress.Update(n * dt);
    }
  } else {
    for (long n = 1; n <= steps; ++n) {
      const double t_before = sys->time();
      engine::CoupledStepReport rep;
      try {
        if (recorder) recorder->BeginStep();
        rep = sys->Step(dt);
        if (recorder) recorder->EndStep();
      } catch (const NumericalError& e) {
        info.failure = e.failure();
        break;
      }
      info.newton_iterations_total += rep.newton_iterations;
      info.newton_iterations_max = std::max(info.newton_iterations_max, rep.result.max_iterations);
      info.step_cuts += rep.result.cuts;
      if (!rep.ok) {
        record_failure(t_before, rep);
        break;
      }
      info.steps = n;
      if (n % out_every == 0 || n == steps) sample(n * dt);
      progress.Update(n * dt);
    }
  }
  progress.Clear();
  info.wall_s = std::chrono::duration<double>(Clock::now() - wall0).count();
  info.loop_wall_s = std::chrono::duration<double>(Clock::now() - loop0).count();

  auto run_fields = [&](JsonWriter& j) {
    j.Field("hull_mass_kg", sys->hull_mass_kg()).Field("hull_mass_balanced", sys->hull_mass_balanced());
    j.Key("phase_times").BeginObject();
    for (const auto& [name, secs] : sys->PhaseTimes()) j.Field(name, secs);
    j.EndObject();
    if (const auto counts = sys->StcCounts(); !counts.empty()) {
      // What strong coupling's Newton did (docs/performance.md §35 reads the seabed refreshes here).
      j.Key("stc_counts").BeginObject();
      for (const auto& [name, n] : counts) j.Field(name, n);
      j.EndObject();
    }
  };
  std::vector<const engine::LineEnvelope*> envelopes;
  for (int i : profiles.lines()) envelopes.push_back(&sys->envelope(i));
  profiles.WriteEnvelopes(envelopes);
  info.extra_outputs = profiles.files();
  auto sections = [&](JsonWriter& j) {
    if (st) WriteStatics(j, *st);
    if (!profiles.lines().empty()) profiles.Summary(j);
  };
  if (trace) {
    trace->Flush(*recorder);
    trace->Close();
  }
  return FinishRun(out, report, info, run_fields, sections);
}

}  // namespace fps::tasks
