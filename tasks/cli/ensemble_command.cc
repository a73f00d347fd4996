#include "tasks/cli/ensemble_command.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "engine/core/error.h"
#include "engine/io/json_writer.h"
#include "engine/io/scenario_loader.h"
#include "tasks/ensemble/dispatch.h"
#include "tasks/ensemble/ensemble_report.h"
#include "tasks/ensemble/run_set_args.h"
#include "tasks/mpi/mpi_dispatch.h"
#include "tasks/report/cli_helpers.h"

namespace fps::tasks {

namespace fs = std::filesystem;

namespace {

constexpr const char* kUsage =
    "usage: fpsflow ensemble SCENARIO --seeds N [--first-seed S] [--level L] [--out DIR] [--threads T]\n"
    "                        [--duration D] [--no-figures] [--quiet]\n"
    "N realisations differing only in the wave and wind seeds (replicate k = S..S+N-1: every sea state's\n"
    "and the wind's seed becomes ReplicateSeed(seed, k); k = 0 is the scenario as written), each a child\n"
    "`fpsflow run` in DIR/replicate_XXX (default DIR out/<scenario name>_ensemble); then DIR/ensemble.json,\n"
    "a table and figures. --level: of the Student-t intervals (default 0.95). A rerun skips completed\n"
    "replicates. Under `mpirun -np K` the replicates are spread over the ranks.\n";

int Usage(const std::string& why) {
  std::fprintf(stderr, "fpsflow ensemble: %s\n%s", why.c_str(), kUsage);
  return kExitInvalidInput;
}

}  // namespace

namespace {
int EnsembleMainImpl(const std::vector<std::string>& argv, const std::string& self_exe);
}  // namespace

int EnsembleMain(const std::vector<std::string>& argv, const std::string& self_exe) {
  return RunOnEveryRank([&] { return EnsembleMainImpl(argv, self_exe); });
}

namespace {

int EnsembleMainImpl(const std::vector<std::string>& argv, const std::string& self_exe) {
  const bool writer = IsWriterRank();
  using Kind = NumberOption::Kind;
  RunSetArgs args;
  const std::string problem =
      ParseRunSetArgs(argv, {{"--seeds", Kind::kCount}, {"--first-seed", Kind::kIndex}, {"--duration", Kind::kPositive}},
                      {"SCENARIO file", "scenario"}, &args);
  if (!problem.empty()) return writer ? Usage(problem) : kExitInvalidInput;
  if (args.help) {
    if (writer) std::fputs(kUsage, stdout);
    return kExitOk;
  }
  if (!args.numbers.count("--seeds")) return writer ? Usage("--seeds N is required") : kExitInvalidInput;
  const std::string scenario = args.positional[0];
  std::string out = args.out;
  const long seeds = static_cast<long>(args.numbers["--seeds"]);
  const long first = args.numbers.count("--first-seed") ? static_cast<long>(args.numbers["--first-seed"]) : 0;
  const double duration = args.numbers.count("--duration") ? args.numbers["--duration"] : 0.0;
  const double level = args.level;

  std::vector<Job> jobs;
  engine::Scenario sc;
  try {
    sc = engine::LoadScenarioFile(scenario);
    if (duration > 0.0) {
      sc.analysis.duration_s = duration;
      // As `fpsflow run --duration`: only the duration changes (a ramp longer than the run is allowed).
    }
    if (!HasRandomInput(sc))
      throw InputError({{"environment", "an ensemble needs random input (environment.waves.spectra, or wind with "
                                        "gusts): every replicate of this scenario would be the same run",
                         scenario, 0}});
    if (out.empty()) out = "out/" + sc.name + "_ensemble";
    const double cost = EstimatedCost(sc);
    const engine::Scenario base = RoundTrip(sc);
    for (long k = first; k < first + seeds; ++k) {
      char dir[32];
      std::snprintf(dir, sizeof dir, "replicate_%03ld", k);
      jobs.push_back(MakeJob(base, k, (fs::path(out) / dir).string(), "replicate " + std::to_string(k), cost));
    }
  } catch (const InputError& e) {
    if (writer) std::fprintf(stderr, "fpsflow: %s\n", e.what());
    return kExitInvalidInput;
  } catch (const NumericalError& e) {
    // A line whose catenary start shape does not exist: the geometry is wrong.
    if (writer) std::fprintf(stderr, "fpsflow: %s: %s\n", scenario.c_str(), e.what());
    return kExitInvalidInput;
  }
  if (writer) {
    fs::create_directories(out);
    WriteFileAtomically(fs::path(out) / "scenario.expanded.yaml", engine::ExpandedScenarioYaml(sc));
    std::fprintf(stderr, "fpsflow ensemble: %ld replicate(s) of %s in %s, %d rank(s)\n", seeds, sc.name.c_str(),
                 out.c_str(), DispatchRanks());
  }
  const std::vector<JobOutcome> outcomes = DispatchJobs(jobs, args.Dispatch(self_exe));
  if (!writer) return kExitOk;

  std::vector<int> codes;
  long skipped = 0, ran = 0;
  engine::JsonWriter log;
  log.BeginObject().Field("ranks", DispatchRanks()).Key("jobs").BeginArray();
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    codes.push_back(outcomes[i].exit_code);
    skipped += outcomes[i].skipped;
    ran += !outcomes[i].skipped;
    log.BeginObject().Field("replicate", jobs[i].replicate).Field("skipped", outcomes[i].skipped);
    log.Field("exit_code", outcomes[i].exit_code).Field("wall_s", outcomes[i].wall_s).Field("rank", outcomes[i].rank);
    log.EndObject();
  }
  log.EndArray().EndObject();
  EnsembleResult r = CollectEnsemble(jobs, codes, level);
  r.scenario_name = sc.name;
  r.scenario_file = scenario;
  char hash[24];
  std::snprintf(hash, sizeof hash, "%016llx", static_cast<unsigned long long>(engine::ScenarioHash(sc)));
  r.base_hash = hash;
  r.first_seed = first;
  r.seeds = seeds;
  WriteFileAtomically(fs::path(out) / "ensemble.json", EnsembleJson(r));
  // Wall times and ranks: useful, but not results, so not in ensemble.json.
  WriteFileAtomically(fs::path(out) / "dispatch.json", log.str() + "\n");
  PrintEnsembleTable(stdout, r);
  const auto figs = args.figures ? WriteEnsembleFigures(out, r) : std::vector<std::string>{};
  std::printf("Replicates: %ld run, %ld already complete (skipped), %ld failed\n", ran, skipped, r.failed());
  std::printf("Outputs: %s/{ensemble.json, dispatch.json, replicate_*/}", out.c_str());
  for (const auto& f : figs) std::printf(" %s.svg", f.c_str());
  std::printf("\n");
  return r.failed() > 0 ? kExitNumericalFailure : kExitOk;
}

}  // namespace

}  // namespace fps::tasks
