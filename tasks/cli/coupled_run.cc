#include "tasks/cli/coupled_run.h"

#include <unistd.h>

#include <chrono>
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
#include "engine/stats/running_stats.h"
#include "fps/version.h"
#include "tasks/graph/graph_runner.h"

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
    WriteStatics(j, st);
    j.EndObject();
    std::printf("%s\n", j.str().c_str());
    return kExitOk;
  }
  std::printf("Coupled static equilibrium — %s (%d Newton iterations on the hull, residual %.3g N)\n",
              sc.name.c_str(), st.iterations, st.residual_N);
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
  GraphRunner runner(static_cast<int>(sc.lines.size()), o.threads);
  auto sys = Build(sc, &runner);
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

  std::vector<engine::RunningStats> stats(channels.size());
  std::vector<double> row(columns.size(), 0.0);
  auto sample = [&](double t) {
    row[0] = t;
    sys->SampleChannels(row.data() + 1);
    for (std::size_t c = 0; c < channels.size(); ++c) stats[c].Add(row[c + 1]);
    out.AppendRow(row);
  };

  const double dt = ana.dt_s;
  const long steps = std::max(1L, std::lround(ana.duration_s / dt));
  const long out_every = std::max(1L, std::lround(ana.output_interval_s / dt));
  long total_iters = 0, steps_done = 0;
  int max_iters = 0, total_cuts = 0;
  std::optional<NumericalFailure> failure;
  const bool progress = !o.quiet && isatty(fileno(stderr));
  auto last_report = Clock::now();
  const auto loop0 = Clock::now();
  sample(0.0);
  for (long n = 1; n <= steps && !failure; ++n) {
    const double t_before = sys->time();
    engine::CoupledStepReport rep;
    try {
      rep = sys->Step(dt);
    } catch (const NumericalError& e) {
      failure = e.failure();
      break;
    }
    total_iters += rep.newton_iterations;
    max_iters = std::max(max_iters, rep.result.max_iterations);
    total_cuts += rep.result.cuts;
    if (!rep.ok) {
      char what[240];
      std::snprintf(what, sizeof what,
                    "%s in the step from t = %.6g s (%d step cut(s), %d Newton iterations; norm = relative "
                    "residual)",
                    engine::ToString(rep.result.status), t_before, rep.result.cuts, rep.result.iterations);
      NumericalFailure f;
      f.time_s = t_before + dt;
      f.line = rep.failed_line >= 0 ? sys->line(rep.failed_line).model().name : "coupled system";
      f.node = rep.failed_line >= 0 && rep.result.worst_dof >= 0 && sys->coupling() == engine::CouplingKind::kWkc
                   ? sys->line(rep.failed_line).NodeOfDof(rep.result.worst_dof)
                   : -1;
      f.norm = rep.result.residual_norm;
      f.what = what;
      failure = f;
      break;
    }
    steps_done = n;
    if (n % out_every == 0 || n == steps) sample(n * dt);
    if (progress) {
      const auto now = Clock::now();
      const double since = std::chrono::duration<double>(now - last_report).count();
      const double el = std::chrono::duration<double>(now - loop0).count();
      if (since > 0.5 && el > 2.0) {
        last_report = now;
        const double t = n * dt, speed = t / el;
        std::fprintf(stderr, "\r  t = %.1f / %.1f s   %.1fx real time    ", t, ana.duration_s, speed);
      }
    }
  }
  if (progress) std::fprintf(stderr, "\r%80s\r", "");
  const double wall = std::chrono::duration<double>(Clock::now() - wall0).count();
  const double loop_wall = std::chrono::duration<double>(Clock::now() - loop0).count();

  JsonWriter j;
  j.BeginObject();
  j.Key("run").BeginObject();
  j.Field("fpsflow_version", kVersion).Field("scenario", sc.name).Field("scenario_file", o.scenario_file);
  char hash[24];
  std::snprintf(hash, sizeof hash, "%016llx", static_cast<unsigned long long>(engine::ScenarioHash(sc)));
  j.Field("scenario_hash", std::string(hash));
  j.Field("status", failure ? "failed" : "completed");
  j.Field("coupling", engine::CouplingName(sys->coupling()));
  j.Field("wall_time_s", wall).Field("time_loop_wall_s", loop_wall);
  j.Field("simulated_time_s", steps_done * dt).Field("steps", steps_done);
  j.Field("threads", runner.threads());
  j.Field("newton_iterations_total", total_iters).Field("newton_iterations_max_per_step", max_iters);
  j.Field("step_cuts", total_cuts);
  j.Key("phase_times").BeginObject();
  for (const auto& [name, secs] : sys->PhaseTimes()) j.Field(name, secs);
  j.EndObject();
  if (failure) {
    j.Key("failure").BeginObject();
    j.Field("time_s", failure->time_s).Field("line", failure->line).Field("node", failure->node);
    j.Field("norm", failure->norm).Field("what", failure->what).EndObject();
  }
  j.EndObject();
  if (st) WriteStatics(j, *st);
  j.Key("channels").BeginObject();
  for (std::size_t c = 0; c < channels.size(); ++c) {
    j.Key(channels[c]).BeginObject();
    j.Field("mean", stats[c].mean()).Field("std", stats[c].stddev());
    j.Field("min", stats[c].min()).Field("max", stats[c].max()).EndObject();
  }
  j.EndObject();
  j.EndObject();
  out.WriteFile("summary.json", j.str() + "\n");
  out.Commit();

  if (failure) {
    std::fprintf(stderr, "fpsflow: %s\n  outputs up to t = %.4g s kept in %s\n", failure->ToString().c_str(),
                 steps_done * dt, out_dir.c_str());
    return kExitNumericalFailure;
  }
  std::printf("%s (%s): %ld steps of %g s (%g s simulated) in %.2f s wall (%.1fx real time), %d thread(s)\n",
              sc.name.c_str(), engine::CouplingName(sys->coupling()), steps_done, dt, steps_done * dt, loop_wall,
              steps_done * dt / std::max(loop_wall, 1e-9), runner.threads());
  std::printf("Newton: %ld iterations in all, at most %d in a step, %d step cut(s)\n", total_iters, max_iters,
              total_cuts);
  for (int k = 0; k < 6; ++k) {
    const auto& s = stats[k];
    std::printf("  %-18s mean %10.4f  std %9.4f  min %10.4f  max %10.4f\n", channels[k].c_str(), s.mean(),
                s.stddev(), s.min(), s.max());
  }
  for (int i = 0; i < sys->num_lines(); ++i) {
    const auto& s = stats[15 + 7 * i + 3];
    std::printf("  %-18s top tension: mean %9.1f kN  std %8.1f kN  max %9.1f kN\n",
                sys->line(i).model().name.c_str(), s.mean() / 1e3, s.stddev() / 1e3, s.max() / 1e3);
  }
  std::printf("Outputs: %s/{timeseries.csv, summary.json, scenario.expanded.yaml}\n", out_dir.c_str());
  return kExitOk;
}

}  // namespace fps::tasks
