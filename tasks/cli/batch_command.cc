#include "tasks/cli/batch_command.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "engine/core/error.h"
#include "engine/io/json_writer.h"
#include "engine/io/scenario_loader.h"
#include "fps/version.h"
#include "tasks/ensemble/batch_file.h"
#include "tasks/ensemble/dispatch.h"
#include "tasks/ensemble/ensemble_report.h"
#include "tasks/ensemble/run_set_args.h"
#include "tasks/mpi/mpi_dispatch.h"
#include "tasks/report/channel_info.h"
#include "tasks/report/cli_helpers.h"

namespace fps::tasks {

namespace fs = std::filesystem;

namespace {

constexpr const char* kUsage =
    "usage: fpsflow batch BATCHFILE [--out DIR] [--threads T] [--level L] [--no-figures] [--quiet]\n"
    "Runs every case of the batch file (scenarios and variations: heading_deg, Hs_m, Tp_s,\n"
    "current_speed_m_s, lines; each once or with seeds) as one job; DIR (default out/<batch name>)\n"
    "gets a folder per case and index.json / index.md. Format: docs/ensembles.md.\n";

int Usage(const std::string& why) {
  std::fprintf(stderr, "fpsflow batch: %s\n%s", why.c_str(), kUsage);
  return kExitInvalidInput;
}

struct CaseJobs {
  std::size_t first = 0, count = 0;  // range in the job list
};

std::string Fmt(double v, int d) {
  if (!std::isfinite(v)) return "—";
  char b[48];
  std::snprintf(b, sizeof b, "%.*f", d, std::abs(v) < 0.5 * std::pow(10.0, -d) ? 0.0 : v);
  return b;
}

}  // namespace

namespace {
int BatchMainImpl(const std::vector<std::string>& argv, const std::string& self_exe);
}  // namespace

int BatchMain(const std::vector<std::string>& argv, const std::string& self_exe) {
  return RunOnEveryRank([&] { return BatchMainImpl(argv, self_exe); });
}

namespace {

int BatchMainImpl(const std::vector<std::string>& argv, const std::string& self_exe) {
  const bool writer = IsWriterRank();
  RunSetArgs args;
  const std::string problem = ParseRunSetArgs(argv, {}, {"BATCHFILE", "batch file"}, &args);
  if (!problem.empty()) return writer ? Usage(problem) : kExitInvalidInput;
  if (args.help) {
    if (writer) std::fputs(kUsage, stdout);
    return kExitOk;
  }
  const std::string file = args.positional[0];
  std::string out = args.out;
  const double level = args.level;
  const bool figures = args.figures;

  Batch batch;
  std::vector<Job> jobs;
  std::vector<CaseJobs> ranges;
  try {
    batch = LoadBatchFile(file);
    if (out.empty()) out = "out/" + batch.name;
    std::vector<InputProblem> problems;
    for (const BatchCase& c : batch.cases) {
      double cost = 0.0;
      try {
        cost = EstimatedCost(c.scenario);
      } catch (const NumericalError& e) {
        problems.push_back({"cases: " + c.name, std::string("the lines' start shapes: ") + e.what(), file, c.source_line});
        continue;
      }
      const fs::path dir = fs::path(out) / c.name;
      const engine::Scenario base = RoundTrip(c.scenario);
      CaseJobs r{jobs.size(), 0};
      if (c.seeds == 0) {
        jobs.push_back(MakeJob(base, 0, dir.string(), "case " + c.name, cost));
      } else {
        for (long k = c.first_seed; k < c.first_seed + c.seeds; ++k) {
          char rep[32];
          std::snprintf(rep, sizeof rep, "replicate_%03ld", k);
          jobs.push_back(MakeJob(base, k, (dir / rep).string(),
                                 "case " + c.name + " replicate " + std::to_string(k), cost));
        }
      }
      r.count = jobs.size() - r.first;
      ranges.push_back(r);
    }
    if (!problems.empty()) throw InputError(problems);
  } catch (const InputError& e) {
    if (writer) std::fprintf(stderr, "fpsflow: %s\n", e.what());
    return kExitInvalidInput;
  }
  if (writer) {
    fs::create_directories(out);
    std::fprintf(stderr, "fpsflow batch: %zu case(s), %zu run(s) in %s, %d rank(s)\n", batch.cases.size(), jobs.size(),
                 out.c_str(), DispatchRanks());
  }
  const std::vector<JobOutcome> outcomes = DispatchJobs(jobs, args.Dispatch(self_exe));
  if (!writer) return kExitOk;

  engine::JsonWriter j;
  j.BeginObject();
  j.Key("batch").BeginObject();
  j.Field("fpsflow_version", kVersion).Field("name", batch.name).Field("file", file);
  j.Field("cases", static_cast<long>(batch.cases.size())).Field("runs", static_cast<long>(jobs.size()));
  j.Field("level", level);
  j.EndObject();
  j.Key("cases").BeginArray();
  std::ostringstream md;
  md << "# Batch " << batch.name << "\n\n" << "From `" << file << "`: " << batch.cases.size() << " case(s), "
     << jobs.size() << " run(s). Maxima: the run's, or for an ensemble the mean over its replicates ± the half-width "
     << "of the " << 100.0 * level << " % Student-t interval; MPM: most probable maximum (Gumbel fit of the "
     << "replicate maxima).\n\n"
     << "| case | variations | runs ok | max surge m | max heave m | max pitch deg | most loaded line | max tension kN "
        "| MPM tension kN | folder |\n|---|---|---|---|---|---|---|---|---|---|\n";
  long failed = 0;
  for (std::size_t ci = 0; ci < batch.cases.size(); ++ci) {
    const BatchCase& c = batch.cases[ci];
    const CaseJobs& rg = ranges[ci];
    std::vector<Job> cj(jobs.begin() + rg.first, jobs.begin() + rg.first + rg.count);
    std::vector<int> codes;
    for (std::size_t k = 0; k < rg.count; ++k) codes.push_back(outcomes[rg.first + k].exit_code);
    EnsembleResult r = CollectEnsemble(cj, codes, level);
    r.scenario_name = c.scenario.name;
    r.scenario_file = c.scenario_file;
    char hash[24];
    std::snprintf(hash, sizeof hash, "%016llx", static_cast<unsigned long long>(engine::ScenarioHash(c.scenario)));
    r.base_hash = hash;
    r.first_seed = c.seeds ? c.first_seed : 0;
    r.seeds = c.seeds ? c.seeds : 1;
    failed += r.failed();
    const fs::path dir = fs::path(out) / c.name;
    if (c.seeds > 0) {
      WriteFileAtomically(dir / "scenario.expanded.yaml", engine::ExpandedScenarioYaml(c.scenario));
      WriteFileAtomically(dir / "ensemble.json", EnsembleJson(r));
      if (figures) WriteEnsembleFigures(dir.string(), r);
    }
    // Key results: the hull's surge, heave and pitch maxima and the most loaded line.
    auto find = [&](const std::string& n) -> const engine::ChannelEnsemble* {
      for (const auto& s : r.summary)
        if (s.name == n) return &s;
      return nullptr;
    };
    const engine::ChannelEnsemble* loaded = nullptr;
    for (const auto& s : r.summary) {
      const ChannelInfo info = DescribeChannel(s.name);
      if (info.key && info.unit == "kN" && (!loaded || s.mean.mean > loaded->mean.mean)) loaded = &s;
    }
    auto max_text = [&](const engine::ChannelEnsemble* s, double scale, int d) {
      if (!s) return std::string("—");
      std::string t = Fmt(scale * s->max.mean, d);
      if (std::isfinite(s->max.interval.half_width)) t += " ± " + Fmt(scale * s->max.interval.half_width, d);
      return t;
    };
    j.BeginObject();
    j.Field("name", c.name).Field("dir", c.name).Field("scenario_file", c.scenario_file);
    j.Field("scenario", c.scenario.name).Field("scenario_hash", r.base_hash).Field("variations", c.Variations());
    j.Field("seeds", c.seeds).Field("first_seed", c.first_seed);
    j.Field("runs", static_cast<long>(rg.count)).Field("completed", r.completed()).Field("failed", r.failed());
    j.Key("failures").BeginArray();
    for (const auto& x : r.replicates)
      if (x.status != "completed")
        j.BeginObject().Field("replicate", x.replicate).Field("status", x.status).Field("what", x.failure).EndObject();
    j.EndArray();
    j.Key("key_results").BeginObject();
    for (const auto& s : r.summary) {
      if (!DescribeChannel(s.name).key) continue;
      j.Key(s.name).BeginObject();
      j.Field("mean", s.mean.mean).Field("max", s.max.mean).Field("max_ci_half_width", s.max.interval.half_width);
      j.Field("most_probable_max", s.most_probable_max).Field("min", s.min.mean);
      j.EndObject();
    }
    j.EndObject();
    j.EndObject();
    const ChannelInfo li = loaded ? DescribeChannel(loaded->name) : ChannelInfo{};
    md << "| " << c.name << " | " << c.Variations() << (c.seeds ? ", seeds " + std::to_string(c.seeds) : "") << " | "
       << r.completed() << "/" << rg.count << " | " << max_text(find("hull.x_m"), 1.0, 3) << " | "
       << max_text(find("hull.z_m"), 1.0, 3) << " | " << max_text(find("hull.pitch_deg"), 1.0, 3) << " | "
       << (loaded ? li.object : "—") << " | " << max_text(loaded, 1e-3, 1) << " | "
       << (loaded ? Fmt(1e-3 * loaded->most_probable_max, 1) : "—") << " | [" << c.name << "](" << c.name << "/) |\n";
  }
  j.EndArray();
  j.EndObject();
  WriteFileAtomically(fs::path(out) / "index.json", j.str() + "\n");
  // Wall times and ranks: useful, but not results, so not in index.json.
  engine::JsonWriter log;
  log.BeginObject().Field("ranks", DispatchRanks()).Key("jobs").BeginArray();
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    log.BeginObject().Field("job", jobs[i].label).Field("dir", jobs[i].dir).Field("skipped", outcomes[i].skipped);
    log.Field("exit_code", outcomes[i].exit_code).Field("wall_s", outcomes[i].wall_s).Field("rank", outcomes[i].rank);
    log.EndObject();
  }
  log.EndArray().EndObject();
  WriteFileAtomically(fs::path(out) / "dispatch.json", log.str() + "\n");
  WriteFileAtomically(fs::path(out) / "index.md", md.str());
  std::fputs(md.str().c_str(), stdout);
  std::printf("\nOutputs: %s/{index.json, index.md, dispatch.json, <case>/}; %ld run(s) failed\n", out.c_str(), failed);
  return failed > 0 ? kExitNumericalFailure : kExitOk;
}

}  // namespace

}  // namespace fps::tasks
