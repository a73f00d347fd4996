// `fpsflow ensemble` end to end on a small moored hull in a JONSWAP sea (scenarios/ensemble/
// moored_column_sea.yaml, 30 s per replicate): replicate directories and seeds, replicate 0 equal to
// the scenario as written, the ensemble statistics recomputed from the replicates' summary.json files,
// resuming (completed replicates skipped, a broken one rerun, the same ensemble.json), numerical
// failure reported, bad input rejected before anything is written.
#include <gtest/gtest.h>

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>

#include "engine/environment/sea_state.h"
#include "tests/support/cli_runner.h"

namespace fps::test {
namespace {

namespace fs = std::filesystem;

const std::string kScenario = "scenarios/ensemble/moored_column_sea.yaml";

std::string Ensemble(const fs::path& dir, const std::string& extra, const std::string& duration = "30") {
  return "ensemble " + SourcePath(kScenario) + " --duration " + duration + " --threads 1 --out " + dir.string() + " " +
         extra;
}

class EnsembleCommand : public ::testing::Test {
 protected:
  // One 4-replicate ensemble shared by the tests that only read it.
  static void SetUpTestSuite() {
    dir_ = new fs::path(FreshTempDir("ensemble", "shared"));
    result_ = new CliResult(RunCli(Ensemble(*dir_, "--seeds 4")));
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
    delete result_;
  }
  static fs::path* dir_;
  static CliResult* result_;
};
fs::path* EnsembleCommand::dir_ = nullptr;
CliResult* EnsembleCommand::result_ = nullptr;

TEST_F(EnsembleCommand, WritesAReplicateRunPerSeedAndTheEnsemble) {
  ASSERT_EQ(result_->exit_code, 0) << result_->out;
  for (int k = 0; k < 4; ++k) {
    const fs::path r = *dir_ / ("replicate_00" + std::to_string(k));
    for (const char* f : {"timeseries.csv", "summary.json", "scenario.expanded.yaml", "scenario.yaml", "replicate.json",
                          "console.log"})
      EXPECT_TRUE(fs::is_regular_file(r / f)) << r / f;
    // Seeds: the scenario's sea state has seed 1; replicate k gets ReplicateSeed(1, k).
    const YAML::Node m = YAML::LoadFile((r / "replicate.json").string());
    EXPECT_EQ(m["sea_state_seeds"][0].as<std::string>(), std::to_string(engine::ReplicateSeed(1, k)));
    const YAML::Node sc = YAML::LoadFile((r / "scenario.yaml").string());
    EXPECT_EQ(sc["environment"]["waves"]["spectra"][0]["seed"].as<unsigned long long>(), engine::ReplicateSeed(1, k));
  }
  for (const char* f : {"ensemble.json", "dispatch.json", "maxima_hull_x_m.svg", "intervals_kN.svg"})
    EXPECT_TRUE(fs::is_regular_file(*dir_ / f)) << f;
  EXPECT_NE(result_->out.find("4 of 4 replicate(s) completed"), std::string::npos) << result_->out;
  EXPECT_NE(result_->out.find("chain1.tension_N"), std::string::npos) << result_->out;
  // Different seeds, different seas.
  EXPECT_NE(ReadFile(*dir_ / "replicate_000" / "timeseries.csv"), ReadFile(*dir_ / "replicate_001" / "timeseries.csv"));
}

TEST_F(EnsembleCommand, ReplicateZeroIsTheScenarioAsWritten) {
  ASSERT_EQ(result_->exit_code, 0) << result_->out;
  const fs::path run = FreshTempDir("ensemble", "plain_run");
  const CliResult r = RunCli("run " + SourcePath(kScenario) + " --duration 30 --threads 1 --quiet --out " + run.string());
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_EQ(ReadFile(run / "timeseries.csv"), ReadFile(*dir_ / "replicate_000" / "timeseries.csv"));
  EXPECT_EQ(ReadFile(run / "scenario.expanded.yaml"), ReadFile(*dir_ / "replicate_000" / "scenario.expanded.yaml"));
  fs::remove_all(run);
}

TEST_F(EnsembleCommand, StatisticsAreThoseOfTheReplicateSummaries) {
  ASSERT_EQ(result_->exit_code, 0) << result_->out;
  // Recomputed here from the four summary.json files: the mean of the window maxima of chain1's top
  // tension, its sample std, and the 95 % half-width t_{0.975,3} s/√4 with the tabulated
  // t_{0.975,3} = 3.182 (NIST e-Handbook; three decimals, so relative tolerance 0.5e-3/3.182).
  std::vector<double> mx;
  for (int k = 0; k < 4; ++k) {
    const YAML::Node s = YAML::LoadFile((*dir_ / ("replicate_00" + std::to_string(k)) / "summary.json").string());
    mx.push_back(s["channels"]["chain1.tension_N"]["window"]["max"].as<double>());
  }
  double mean = 0, ss = 0;
  for (double v : mx) mean += v / 4;
  for (double v : mx) ss += (v - mean) * (v - mean);
  const double s = std::sqrt(ss / 3);
  const YAML::Node e = YAML::LoadFile((*dir_ / "ensemble.json").string());
  const YAML::Node c = e["channels"]["chain1.tension_N"];
  EXPECT_EQ(e["ensemble"]["completed"].as<int>(), 4);
  EXPECT_EQ(c["max"]["n"].as<int>(), 4);
  EXPECT_NEAR(c["max"]["mean"].as<double>(), mean, 1e-9 * mean);
  EXPECT_NEAR(c["max"]["sample_std"].as<double>(), s, 1e-9 * s);
  EXPECT_NEAR(c["max"]["ci_half_width"].as<double>(), 3.182 * s / 2, (0.5e-3 / 3.182 + 1e-9) * 3.182 * s / 2);
  for (int k = 0; k < 4; ++k) EXPECT_DOUBLE_EQ(c["replicate_max"][k].as<double>(), mx[k]);
  // The Gumbel fit's mode lies within the replicate maxima.
  const double mpm = c["max_gumbel"]["most_probable_max"].as<double>();
  EXPECT_EQ(c["max_gumbel"]["method"].as<std::string>(), "mle");
  EXPECT_GT(mpm, *std::min_element(mx.begin(), mx.end()));
  EXPECT_LT(mpm, *std::max_element(mx.begin(), mx.end()));
}

TEST(EnsembleResume, SkipsCompletedRerunsBrokenAndExtends) {
  const fs::path dir = FreshTempDir("ensemble", "resume");
  CliResult r = RunCli(Ensemble(dir, "--seeds 3 --quiet --no-figures", "15"));
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const std::string first = ReadFile(dir / "ensemble.json");
  const auto t1 = fs::last_write_time(dir / "replicate_001" / "timeseries.csv");
  r = RunCli(Ensemble(dir, "--seeds 3 --quiet --no-figures", "15"));
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("0 run, 3 already complete"), std::string::npos) << r.out;
  EXPECT_EQ(fs::last_write_time(dir / "replicate_001" / "timeseries.csv"), t1);
  // A replicate whose summary no longer says "completed" (killed, failed, edited) is run again.
  std::string s = ReadFile(dir / "replicate_002" / "summary.json");
  s.replace(s.find("\"completed\""), 11, "\"failed\"");
  WriteFile(dir / "replicate_002" / "summary.json", s);
  // And one whose seed does not match (replicate.json of another replicate).
  WriteFile(dir / "replicate_000" / "replicate.json", ReadFile(dir / "replicate_001" / "replicate.json"));
  r = RunCli(Ensemble(dir, "--seeds 3 --quiet --no-figures", "15"));
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("2 run, 1 already complete"), std::string::npos) << r.out;
  EXPECT_EQ(ReadFile(dir / "ensemble.json"), first);
  // More seeds: only the new replicate runs.
  r = RunCli(Ensemble(dir, "--seeds 4 --quiet --no-figures", "15"));
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("1 run, 3 already complete"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::is_regular_file(dir / "replicate_003" / "summary.json"));
  // Another duration is another scenario (hash): everything runs again.
  r = RunCli(Ensemble(dir, "--seeds 4 --quiet --no-figures", "12"));
  EXPECT_FALSE(fs::exists(dir / "intervals_kN.svg"));
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("4 run, 0 already complete"), std::string::npos) << r.out;
  fs::remove_all(dir);
}

TEST(EnsembleFailure, FailedReplicatesAreReportedWithExitCode3) {
  const fs::path dir = FreshTempDir("ensemble", "diverging");
  const CliResult r = RunCli("ensemble " + SourcePath("scenarios/ensemble/diverging_sea.yaml") +
                             " --seeds 2 --quiet --threads 1 --out " + dir.string());
  EXPECT_EQ(r.exit_code, 3) << r.out;
  EXPECT_NE(r.out.find("replicate 1 failed: Newton did not converge"), std::string::npos) << r.out;
  const YAML::Node e = YAML::LoadFile((dir / "ensemble.json").string());
  EXPECT_EQ(e["ensemble"]["failed"].as<int>(), 2);
  EXPECT_EQ(e["replicates"][1]["status"].as<std::string>(), "failed");
  // Each failed replicate keeps its outputs up to the failure, like any failed run.
  EXPECT_TRUE(fs::is_regular_file(dir / "replicate_001" / "timeseries.csv"));
  fs::remove_all(dir);
}

TEST(EnsembleInput, BadInputIsRejectedBeforeAnythingIsWritten) {
  const fs::path dir = FreshTempDir("ensemble", "bad");
  CliResult r = RunCli(Ensemble(dir, "--seeds 0"));
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("--seeds"), std::string::npos) << r.out;
  r = RunCli(Ensemble(dir, "--seeds 2 --level 1.5"));
  EXPECT_EQ(r.exit_code, 2) << r.out;
  r = RunCli(Ensemble(dir, ""));
  EXPECT_EQ(r.exit_code, 2) << r.out;
  // No random input: every replicate would be the same run.
  r = RunCli("ensemble " + SourcePath("scenarios/verification/moored_hull_decay.yaml") + " --seeds 2 --out " + dir.string());
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("random input"), std::string::npos) << r.out;
  // An invalid scenario: the loader's problems, exit 2.
  r = RunCli("ensemble " + SourcePath("tests/data/cli/bad_input.yaml") + " --seeds 2 --out " + dir.string());
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_FALSE(fs::exists(dir));
}

}  // namespace
}  // namespace fps::test
