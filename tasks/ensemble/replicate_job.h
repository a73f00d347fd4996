#pragma once
// One run of an ensemble or a batch (a "job"): a scenario, with its seeds set, run as a normal
// `fpsflow run` in its own directory. How replicate seeds are derived, what a job directory holds and
// how a finished one is recognised, so a rerun skips it.
//
// Seeds. Replicate k (k = first_seed, first_seed + 1, ...) of a scenario gets, for every sea state j
// of environment.waves.spectra and for the wind's gusts,
//   seed_j(k) = ReplicateSeed(seed_j, k),   wind.seed(k) = ReplicateSeed(wind.seed, k)
// (engine/environment/sea_state.h: k = 0 returns the seed unchanged, so replicate 0 is the scenario
// as written; k > 0 is a SplitMix64 output of seed + k·0xD1B54A32D192ED03). Nothing else changes.
//
// A job directory (DIR/replicate_007/ for replicate 7) holds the run's own files (timeseries.csv,
// summary.json, scenario.expanded.yaml), console.log (the run's stdout and stderr), scenario.yaml
// (the job's input: the expanded scenario with the replicate's seeds) and replicate.json (replicate
// number, seeds, scenario hash). It is complete when summary.json says status "completed" with the
// job's scenario hash, replicate.json names the same replicate and seeds, and timeseries.csv exists.
#include <cstdint>
#include <string>
#include <vector>

#include "engine/io/scenario.h"

namespace fps::tasks {

struct Job {
  std::string label;          // for messages: "replicate 7", "case hs6 replicate 2"
  std::string dir;            // the job's directory (final place of its files)
  std::string scenario_yaml;  // the job's input (ExpandedScenarioYaml of the replicate's scenario)
  std::string hash;           // ScenarioHash of the scenario as it loads from scenario_yaml, 16 hex digits
  long replicate = 0;         // k in ReplicateSeed(seed, k)
  std::vector<std::uint64_t> sea_seeds;  // per sea state, after ReplicateSeed
  std::uint64_t wind_seed = 0;
  double cost = 0.0;          // estimated work, steps × (elements + 1): the dispatcher runs the largest first
};

// The scenario of replicate k (seeds as above).
engine::Scenario ReplicateScenario(const engine::Scenario& base, long replicate);
// True when the scenario draws random numbers (a sea state, or wind gusts); otherwise every
// replicate would be the same run.
bool HasRandomInput(const engine::Scenario& s);
// Estimated work of a run of s: time steps × (elements of all lines + 1). Builds the line meshes.
double EstimatedCost(const engine::Scenario& s);

// The scenario as a run will see it: loaded back from its expanded YAML (what a job's scenario.yaml
// holds). Call once per scenario and give the result to MakeJob.
engine::Scenario RoundTrip(const engine::Scenario& s);

// The job for replicate k of base (a RoundTrip result; cost as given, shared by the replicates of one
// scenario). The job's hash is ScenarioHash of its scenario, which the run computes again from
// scenario.yaml (the expanded form loads back to the same scenario, scenario_loader.h).
Job MakeJob(const engine::Scenario& base, long replicate, const std::string& dir, const std::string& label,
            double cost);

// replicate.json of a job.
std::string ManifestJson(const Job& job);
// Writes scenario.yaml and replicate.json into run_dir (created).
void PrepareJobDir(const Job& job, const std::string& run_dir);
// See the header comment. Never throws (an unreadable directory is "not complete").
bool JobCompleted(const Job& job);

// A seed as decimal text (JSON numbers lose integers above 2^53).
std::string SeedText(std::uint64_t seed);

}  // namespace fps::tasks
