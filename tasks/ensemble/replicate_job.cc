#include "tasks/ensemble/replicate_job.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "engine/environment/sea_state.h"
#include "engine/io/json_writer.h"
#include "engine/io/scenario_loader.h"
#include "engine/line/line_builder.h"

namespace fps::tasks {

namespace fs = std::filesystem;

std::string SeedText(std::uint64_t seed) { return std::to_string(static_cast<unsigned long long>(seed)); }

engine::Scenario ReplicateScenario(const engine::Scenario& base, long replicate) {
  engine::Scenario s = base;
  const auto k = static_cast<std::uint64_t>(replicate);
  for (auto& sea : s.environment.spectra) sea.seed = engine::ReplicateSeed(sea.seed, k);
  s.environment.wind.seed = engine::ReplicateSeed(s.environment.wind.seed, k);
  return s;
}

bool HasRandomInput(const engine::Scenario& s) {
  const auto& w = s.environment.wind;
  return !s.environment.spectra.empty() || (w.speed_m_s > 0.0 && w.gust != engine::GustSpectrum::kNone);
}

double EstimatedCost(const engine::Scenario& s) {
  double elements = 0.0;
  for (const auto& l : s.lines) elements += engine::BuildLine(s, l).model.num_elements();
  const double steps = std::max(1.0, std::round(s.analysis.duration_s / s.analysis.dt_s));
  return steps * (elements + 1.0);
}

engine::Scenario RoundTrip(const engine::Scenario& s) {
  engine::Scenario back = engine::LoadScenarioText(engine::ExpandedScenarioYaml(s), s.file, "");
  back.file = s.file;
  return back;
}

Job MakeJob(const engine::Scenario& base, long replicate, const std::string& dir, const std::string& label,
            double cost) {
  const engine::Scenario s = ReplicateScenario(base, replicate);
  Job j;
  j.label = label;
  j.dir = dir;
  j.replicate = replicate;
  j.cost = cost;
  j.scenario_yaml = engine::ExpandedScenarioYaml(s);
  char hash[24];
  std::snprintf(hash, sizeof hash, "%016llx", static_cast<unsigned long long>(engine::ScenarioHash(s)));
  j.hash = hash;
  for (const auto& sea : s.environment.spectra) j.sea_seeds.push_back(sea.seed);
  j.wind_seed = s.environment.wind.seed;
  return j;
}

std::string ManifestJson(const Job& job) {
  engine::JsonWriter w;
  w.BeginObject();
  w.Field("replicate", job.replicate).Field("scenario_hash", job.hash);
  w.Key("sea_state_seeds").BeginArray();
  for (auto s : job.sea_seeds) w.Value(SeedText(s));
  w.EndArray();
  w.Field("wind_seed", SeedText(job.wind_seed));
  w.Field("seed_rule", "seed(k) = ReplicateSeed(scenario seed, k) for every sea state and the wind; k = replicate");
  w.EndObject();
  return w.str() + "\n";
}

void PrepareJobDir(const Job& job, const std::string& run_dir) {
  fs::create_directories(run_dir);
  auto write = [&](const std::string& name, const std::string& text) {
    std::ofstream f(fs::path(run_dir) / name, std::ios::binary);
    f << text;
    if (!f) throw std::runtime_error("cannot write " + (fs::path(run_dir) / name).string());
  };
  write("scenario.yaml", job.scenario_yaml);
  write("replicate.json", ManifestJson(job));
}

bool JobCompleted(const Job& job) {
  try {
    const fs::path d(job.dir);
    if (!fs::is_regular_file(d / "timeseries.csv") || !fs::is_regular_file(d / "summary.json") ||
        !fs::is_regular_file(d / "replicate.json"))
      return false;
    // JSON is YAML: yaml-cpp reads both.
    const YAML::Node run = YAML::LoadFile((d / "summary.json").string())["run"];
    if (!run || run["status"].as<std::string>() != "completed" || run["scenario_hash"].as<std::string>() != job.hash)
      return false;
    const YAML::Node m = YAML::LoadFile((d / "replicate.json").string());
    if (m["replicate"].as<long>() != job.replicate || m["scenario_hash"].as<std::string>() != job.hash) return false;
    const YAML::Node seeds = m["sea_state_seeds"];
    if (!seeds.IsSequence() || seeds.size() != job.sea_seeds.size()) return false;
    for (std::size_t i = 0; i < job.sea_seeds.size(); ++i)
      if (seeds[i].as<std::string>() != SeedText(job.sea_seeds[i])) return false;
    return m["wind_seed"].as<std::string>() == SeedText(job.wind_seed);
  } catch (const std::exception&) {
    return false;
  }
}

}  // namespace fps::tasks
