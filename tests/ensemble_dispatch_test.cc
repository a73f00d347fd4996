// The job list of ensembles and batches (tasks/ensemble): seeds per replicate, the largest-first
// dispatch order, and the completion test a rerun relies on.
#include <gtest/gtest.h>

#include <filesystem>

#include "engine/environment/sea_state.h"
#include "engine/io/scenario_loader.h"
#include "tasks/ensemble/dispatch.h"
#include "tasks/ensemble/replicate_job.h"
#include "tests/support/cli_runner.h"

namespace fps::tasks {
namespace {

namespace fs = std::filesystem;

TEST(EnsembleDispatch, LongestFirstIsStable) {
  std::vector<Job> jobs(5);
  const double cost[] = {1.0, 5.0, 5.0, 2.0, 7.0};
  for (int i = 0; i < 5; ++i) jobs[i].cost = cost[i];
  EXPECT_EQ(LongestFirst(jobs), (std::vector<std::size_t>{4, 1, 2, 3, 0}));
}

TEST(EnsembleDispatch, ReplicateSeedsChangeOnlyTheSeeds) {
  engine::Scenario s = engine::LoadScenarioFile(test::SourcePath("scenarios/ensemble/moored_column_sea.yaml"));
  s.environment.spectra.push_back(s.environment.spectra[0]);
  s.environment.spectra[1].seed = 99;
  s.environment.wind.seed = 4;
  EXPECT_TRUE(HasRandomInput(s));
  const engine::Scenario r0 = ReplicateScenario(s, 0), r3 = ReplicateScenario(s, 3);
  EXPECT_EQ(engine::ExpandedScenarioYaml(r0), engine::ExpandedScenarioYaml(s));  // replicate 0: as written
  EXPECT_EQ(r3.environment.spectra[0].seed, engine::ReplicateSeed(1, 3));
  EXPECT_EQ(r3.environment.spectra[1].seed, engine::ReplicateSeed(99, 3));
  EXPECT_EQ(r3.environment.wind.seed, engine::ReplicateSeed(4, 3));
  engine::Scenario back = r3;
  back.environment.spectra[0].seed = 1, back.environment.spectra[1].seed = 99, back.environment.wind.seed = 4;
  EXPECT_EQ(engine::ExpandedScenarioYaml(back), engine::ExpandedScenarioYaml(s));  // nothing else changed
  engine::Scenario calm = s;
  calm.environment.spectra.clear();
  EXPECT_FALSE(HasRandomInput(calm));
  calm.environment.wind.speed_m_s = 10.0;
  calm.environment.wind.gust = engine::GustSpectrum::kApi;
  EXPECT_TRUE(HasRandomInput(calm));
}

TEST(EnsembleDispatch, CompletionNeedsStatusHashAndSeeds) {
  const fs::path dir = test::FreshTempDir("ensemble_dispatch", "complete");
  engine::Scenario s = engine::LoadScenarioFile(test::SourcePath("scenarios/ensemble/moored_column_sea.yaml"));
  s.analysis.duration_s = 2.0;
  const Job job = MakeJob(RoundTrip(s), 2, (dir / "replicate_002").string(), "replicate 2", 1.0);
  EXPECT_FALSE(JobCompleted(job));  // nothing there
  DispatchOptions o;
  o.self_exe = FPS_CLI_PATH;
  o.threads = 1;
  o.verbose = false;
  const auto out = DispatchSerial({job}, o);
  ASSERT_EQ(out[0].exit_code, 0) << test::ReadFile(dir / "replicate_002" / "console.log");
  EXPECT_TRUE(JobCompleted(job));
  // The run's own hash of scenario.yaml is the job's.
  EXPECT_NE(test::ReadFile(dir / "replicate_002" / "summary.json").find("\"scenario_hash\": \"" + job.hash + "\""),
            std::string::npos);
  Job other = job;
  other.hash = "0000000000000000";
  EXPECT_FALSE(JobCompleted(other));
  other = job;
  other.sea_seeds[0] += 1;
  EXPECT_FALSE(JobCompleted(other));
  other = job;
  other.replicate = 3;
  EXPECT_FALSE(JobCompleted(other));
  fs::remove(dir / "replicate_002" / "timeseries.csv");
  EXPECT_FALSE(JobCompleted(job));
  // Rerun: not complete, so it runs again (and the directory is rebuilt).
  const auto again = DispatchSerial({job}, o);
  EXPECT_FALSE(again[0].skipped);
  EXPECT_TRUE(JobCompleted(job));
  EXPECT_TRUE(DispatchSerial({job}, o)[0].skipped);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace fps::tasks
