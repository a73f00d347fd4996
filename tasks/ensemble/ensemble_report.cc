#include "tasks/ensemble/ensemble_report.h"

#include <cmath>
#include <filesystem>
#include <limits>

#include <yaml-cpp/yaml.h>

#include "engine/io/json_writer.h"
#include "fps/version.h"
#include "tasks/report/channel_info.h"

namespace fps::tasks {

namespace fs = std::filesystem;
using engine::JsonWriter;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double NumberOrNaN(const YAML::Node& n) {
  if (!n || n.IsNull()) return kNaN;
  return n.as<double>();
}

void WriteAcross(JsonWriter& j, const std::string& key, const engine::AcrossReplicates& a) {
  j.Key(key).BeginObject();
  j.Field("n", a.n).Field("mean", a.mean).Field("sample_std", a.sample_std);
  j.Field("ci_half_width", a.interval.half_width).Field("ci_lo", a.interval.lo).Field("ci_hi", a.interval.hi);
  j.EndObject();
}

void WriteFit(JsonWriter& j, const std::string& key, const std::optional<engine::GumbelFit>& f, bool of_minima) {
  j.Key(key);
  if (!f) {
    j.Value(kNaN);  // null
    return;
  }
  j.BeginObject();
  j.Field("method", f->method).Field("converged", f->converged);
  if (of_minima) {
    // Fitted to −min: F(−x) Gumbel with these parameters; the most probable minimum is −location.
    j.Field("location_of_negated", f->params.location).Field("scale", f->params.scale);
    j.Field("most_probable_min", -f->params.location);
  } else {
    j.Field("location", f->params.location).Field("scale", f->params.scale);
    j.Field("most_probable_max", f->params.location);
  }
  j.EndObject();
}

}  // namespace

long EnsembleResult::completed() const {
  long n = 0;
  for (const auto& r : replicates) n += r.status == "completed";
  return n;
}
long EnsembleResult::failed() const { return static_cast<long>(replicates.size()) - completed(); }

EnsembleResult CollectEnsemble(const std::vector<Job>& jobs, const std::vector<int>& exit_codes, double level) {
  EnsembleResult e;
  e.level = level;
  bool have_channels = false;
  std::vector<std::vector<engine::ReplicateChannelStats>> stats;
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    const Job& job = jobs[i];
    ReplicateResult r;
    r.replicate = job.replicate;
    r.dir = job.dir;
    r.hash = job.hash;
    r.sea_seeds = job.sea_seeds;
    r.wind_seed = job.wind_seed;
    r.exit_code = exit_codes[i];
    try {
      const YAML::Node s = YAML::LoadFile((fs::path(job.dir) / "summary.json").string());
      const YAML::Node run = s["run"];
      r.status = run["status"].as<std::string>();
      if (run["failure"]) r.failure = run["failure"]["what"].as<std::string>();
      if (run["scenario_hash"].as<std::string>() != job.hash) {
        r.status = "error";
        r.failure = "summary.json is of another scenario (hash " + run["scenario_hash"].as<std::string>() + ")";
      }
      if (r.status == "completed") {
        std::vector<std::string> names;
        for (const auto& kv : s["channels"]) {
          names.push_back(kv.first.as<std::string>());
          const YAML::Node w = kv.second["window"];
          r.stats.push_back({NumberOrNaN(w["mean"]), NumberOrNaN(w["std"]), NumberOrNaN(w["min"]), NumberOrNaN(w["max"])});
        }
        if (!have_channels) {
          e.channels = names;
          e.window_from_s = s["statistics"]["window_from_s"].as<double>();
          e.window_to_s = s["statistics"]["window_to_s"].as<double>();
          have_channels = true;
        }
        if (names != e.channels) {
          r.status = "error";
          r.failure = "its channels differ from the other replicates'";
          r.stats.clear();
        }
      }
    } catch (const std::exception& ex) {
      r.status = "error";
      r.failure = "no readable summary.json (exit code " + std::to_string(r.exit_code) + "; see console.log): " + ex.what();
    }
    if (r.status == "completed") stats.push_back(r.stats);
    e.replicates.push_back(std::move(r));
  }
  if (have_channels) e.summary = engine::SummariseEnsemble(e.channels, stats, level);
  return e;
}

std::string EnsembleJson(const EnsembleResult& r) {
  JsonWriter j;
  j.BeginObject();
  j.Key("ensemble").BeginObject();
  j.Field("fpsflow_version", kVersion).Field("scenario", r.scenario_name).Field("scenario_file", r.scenario_file);
  j.Field("scenario_hash", r.base_hash);
  j.Field("replicates_requested", r.seeds).Field("first_seed", r.first_seed);
  j.Field("completed", r.completed()).Field("failed", r.failed());
  j.Field("level", r.level);
  j.Field("window_from_s", r.window_from_s).Field("window_to_s", r.window_to_s);
  j.EndObject();
  j.Key("definitions").BeginObject();
  j.Field("seeds", "replicate k = first_seed ... first_seed + replicates - 1; every sea state's seed and the wind's "
                   "seed become ReplicateSeed(seed, k) (engine/environment/sea_state.h); k = 0 is the scenario as written");
  j.Field("statistics", "per channel, each replicate's statistics over its statistics window (summary.json "
                        "channels.*.window); across the completed replicates: mean, sample_std (n - 1), and the "
                        "Student-t interval mean +- t_{(1+level)/2, n-1} sample_std / sqrt(n) of the expected value");
  j.Field("gumbel", "maximum-likelihood Gumbel fit F(x) = exp(-exp(-(x - location)/scale)) of the replicate maxima "
                    "(of the negated minima for min); its mode, the location, is the most probable extreme of one run");
  j.EndObject();
  j.Key("replicates").BeginArray();
  for (const auto& x : r.replicates) {
    j.BeginObject();
    j.Field("replicate", x.replicate).Field("dir", fs::path(x.dir).filename().string());
    j.Field("status", x.status).Field("scenario_hash", x.hash);
    j.Key("sea_state_seeds").BeginArray();
    for (auto s : x.sea_seeds) j.Value(SeedText(s));
    j.EndArray();
    j.Field("wind_seed", SeedText(x.wind_seed));
    if (!x.failure.empty()) j.Field("failure", x.failure);
    j.EndObject();
  }
  j.EndArray();
  j.Key("channels").BeginObject();
  for (std::size_t c = 0; c < r.summary.size(); ++c) {
    const auto& s = r.summary[c];
    j.Key(s.name).BeginObject();
    WriteAcross(j, "mean", s.mean);
    WriteAcross(j, "std", s.std);
    WriteAcross(j, "max", s.max);
    WriteAcross(j, "min", s.min);
    WriteFit(j, "max_gumbel", s.max_fit, false);
    WriteFit(j, "min_gumbel", s.min_fit, true);
    j.Key("replicate_max").BeginArray();
    for (const auto& x : r.replicates)
      if (x.status == "completed") j.Value(x.stats[c].max);
    j.EndArray();
    j.Key("replicate_min").BeginArray();
    for (const auto& x : r.replicates)
      if (x.status == "completed") j.Value(x.stats[c].min);
    j.EndArray();
    j.EndObject();
  }
  j.EndObject();
  j.EndObject();
  return j.str() + "\n";
}

void PrintEnsembleTable(std::FILE* f, const EnsembleResult& r) {
  std::fprintf(f, "Ensemble %s: %ld of %ld replicate(s) completed (seeds %ld..%ld); statistics from t = %g to %g s\n",
               r.scenario_name.c_str(), r.completed(), r.seeds, r.first_seed, r.first_seed + r.seeds - 1,
               r.window_from_s, r.window_to_s);
  for (const auto& x : r.replicates)
    if (x.status != "completed")
      std::fprintf(f, "  replicate %ld %s: %s\n", x.replicate, x.status.c_str(), x.failure.c_str());
  if (r.summary.empty()) return;
  std::fprintf(f, "Across replicates: ensemble mean +- half-width of its %g %% Student-t interval; MPM = most probable "
                  "extreme (Gumbel MLE mode)\n",
               100.0 * r.level);
  std::size_t width = 7;
  for (const auto& s : r.summary)
    if (DescribeChannel(s.name).key) width = std::max(width, s.name.size());
  const int w = static_cast<int>(width);
  std::fprintf(f, "  %-*s %-4s %19s %19s %19s %10s %19s %10s\n", w, "channel", "unit", "mean", "std", "max", "MPM max",
               "min", "MPM min");
  for (const auto& s : r.summary) {
    const ChannelInfo info = DescribeChannel(s.name);
    if (!info.key) continue;
    const double k = info.scale;
    const int d = info.unit == "kN" ? 1 : 3;
    // Values that round to zero print as 0, not -0.
    const double half = 0.5 * std::pow(10.0, -d);
    auto z = [&](double x) { return std::abs(k * x) < half ? 0.0 : k * x; };
    auto pm = [&](const engine::AcrossReplicates& a) {
      char b[64];
      if (std::isnan(a.interval.half_width)) std::snprintf(b, sizeof b, "%.*f", d, z(a.mean));
      else std::snprintf(b, sizeof b, "%.*f +- %.*f", d, z(a.mean), d, z(a.interval.half_width));
      return std::string(b);
    };
    auto one = [&](double v) {
      char b[32];
      if (std::isnan(v)) return std::string("-");
      std::snprintf(b, sizeof b, "%.*f", d, z(v));
      return std::string(b);
    };
    std::fprintf(f, "  %-*s %-4s %19s %19s %19s %10s %19s %10s\n", w, s.name.c_str(), info.unit.c_str(),
                 pm(s.mean).c_str(), pm(s.std).c_str(), pm(s.max).c_str(), one(s.most_probable_max).c_str(),
                 pm(s.min).c_str(), one(s.most_probable_min).c_str());
  }
}

}  // namespace fps::tasks
