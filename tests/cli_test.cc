// End-to-end tests of the `fpsflow` command: exit codes, error reports, outputs, and identical
// results for every thread count.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>

#include "engine/io/scenario_loader.h"
#include "tests/support/cli_runner.h"

namespace {

namespace fs = std::filesystem;

using Result = fps::test::CliResult;
using fps::test::ReadFile;
using fps::test::RunCli;

std::string Data(const std::string& name) { return fps::test::SourcePath("tests/data/cli/" + name); }
fs::path TempDir(const std::string& name) { return fps::test::FreshTempDir("fpsflow_cli_test", name); }

TEST(Cli, HelpDocumentsCommandsAndExitCodes) {
  const Result r = RunCli("--help");
  EXPECT_EQ(r.exit_code, 0);
  for (const char* s : {"run SCENARIO", "statics SCENARIO", "validate SCENARIO", "--threads", "Exit codes", "Examples"})
    EXPECT_NE(r.out.find(s), std::string::npos) << s;
  EXPECT_EQ(RunCli("--version").exit_code, 0);
  EXPECT_EQ(RunCli("frobnicate x.yaml").exit_code, 2);
  EXPECT_EQ(RunCli("run").exit_code, 2);
  EXPECT_EQ(RunCli("run " + Data("small_chain.yaml") + " --threads zero").exit_code, 2);
}

TEST(Cli, BadInputReportsEveryProblemWithLineAndWritesNothing) {
  const fs::path out = TempDir("bad");
  const Result r = RunCli("run " + Data("bad_input.yaml") + " --out " + out.string());
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("environment.gravty_m_s2: unknown key"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("did you mean 'gravity_m_s2'"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("line_types[0].EA_N: must be > 0, got -5 ("), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("bad_input.yaml:6)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("unknown line type 'chian'"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("analysis.dt_s: expected a number, got 'abc'"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_EQ(RunCli("validate " + Data("bad_input.yaml")).exit_code, 2);
  EXPECT_EQ(RunCli("validate " + Data("does_not_exist.yaml")).exit_code, 2);
}

// --dt overrides analysis.dt_s after the file's checks, so the rule that the kinematics time grid is a
// multiple of the step (environment.waves.kinematics_interval_s) is checked again for it: exit 2,
// nothing written; a --dt that divides the interval runs.
TEST(Cli, DtOverrideMustDivideTheKinematicsInterval) {
  const fs::path d = TempDir("dt_grid");
  std::string text = ReadFile(fps::test::SourcePath("scenarios/taut_mooring.yaml"));
  const std::string waves = "  waves:\n    stretching: wheeler\n";
  const auto at = text.find(waves);
  ASSERT_NE(at, std::string::npos);
  text.insert(at + waves.size(), "    kinematics_interval_s: 0.1\n");
  const fs::path scenario = d / "grid.yaml";
  fps::test::WriteFile(scenario, text);
  const fs::path out = d / "out";
  const Result bad = RunCli("run " + scenario.string() + " --dt 0.03 --duration 0.3 --quiet --out " + out.string());
  EXPECT_EQ(bad.exit_code, 2) << bad.out;
  EXPECT_NE(bad.out.find("--dt"), std::string::npos) << bad.out;
  EXPECT_NE(bad.out.find("kinematics_interval_s = 0.1 s must be a multiple of the time step, got 0.03"),
            std::string::npos)
      << bad.out;
  EXPECT_FALSE(fs::exists(out));
  const Result good = RunCli("run " + scenario.string() + " --dt 0.05 --duration 0.3 --quiet --out " + out.string());
  EXPECT_EQ(good.exit_code, 0) << good.out;
  fs::remove_all(d);
}

TEST(Cli, RunWritesParseableOutputsAndExpandedScenarioRoundTrips) {
  const fs::path out = TempDir("run");
  const Result r = RunCli("run " + Data("small_chain.yaml") + " --out " + out.string() + " --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  for (const char* f : {"timeseries.csv", "summary.json", "scenario.expanded.yaml"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  EXPECT_FALSE(fs::exists(out / "timeseries.csv.part"));
  // Every row has as many fields as the header; 10 s at 0.1 s output gives 101 rows.
  std::ifstream csv(out / "timeseries.csv");
  std::string line;
  std::getline(csv, line);
  const auto fields = [](const std::string& s) { return std::count(s.begin(), s.end(), ',') + 1; };
  const long ncol = fields(line);
  EXPECT_EQ(ncol, 1 + 2 * 7 + 1);
  int rows = 0;
  while (std::getline(csv, line)) {
    ++rows;
    EXPECT_EQ(fields(line), ncol);
  }
  EXPECT_EQ(rows, 101);
  const std::string summary = ReadFile(out / "summary.json");
  EXPECT_NE(summary.find("\"status\": \"completed\""), std::string::npos);
  EXPECT_NE(summary.find("\"west.tension_N\""), std::string::npos);
  // The expanded scenario loads back to the same scenario (same expanded text).
  const auto a = fps::engine::LoadScenarioFile(Data("small_chain.yaml"));
  const auto b = fps::engine::LoadScenarioFile((out / "scenario.expanded.yaml").string());
  EXPECT_EQ(fps::engine::ExpandedScenarioYaml(a), fps::engine::ExpandedScenarioYaml(b));
}

TEST(Cli, OutputsAreBitIdenticalForEveryThreadCount) {
  std::string reference;
  for (int threads : {1, 2, 4}) {
    const fs::path out = TempDir("threads" + std::to_string(threads));
    const Result r = RunCli("run " + Data("small_chain.yaml") + " --out " + out.string() +
                            " --quiet --threads " + std::to_string(threads));
    ASSERT_EQ(r.exit_code, 0) << r.out;
    const std::string csv = ReadFile(out / "timeseries.csv");
    if (reference.empty()) reference = csv;
    else EXPECT_TRUE(csv == reference) << "threads " << threads << " differ from 1 thread";
  }
}

TEST(Cli, NumericalFailureExitsThreeAndKeepsOutputs) {
  const fs::path out = TempDir("fail");
  const Result r = RunCli("run " + Data("diverging.yaml") + " --out " + out.string() + " --quiet");
  EXPECT_EQ(r.exit_code, 3) << r.out;
  EXPECT_NE(r.out.find("line 'west'"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("node "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("norm "), std::string::npos) << r.out;
  ASSERT_TRUE(fs::exists(out / "timeseries.csv"));
  ASSERT_TRUE(fs::exists(out / "summary.json"));
  const std::string summary = ReadFile(out / "summary.json");
  EXPECT_NE(summary.find("\"status\": \"failed\""), std::string::npos);
  EXPECT_NE(summary.find("\"line\": \"west\""), std::string::npos);
}

TEST(Cli, StaticsPrintsTableAndJson) {
  Result r = RunCli("statics " + Data("small_chain.yaml"));
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("west"), std::string::npos);
  EXPECT_NE(r.out.find("H [kN]"), std::string::npos);
  r = RunCli("statics " + Data("small_chain.yaml") + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("\"H_N\""), std::string::npos);
  EXPECT_NE(r.out.find("\"grounded_length_m\""), std::string::npos);
  EXPECT_EQ(RunCli("validate " + Data("small_chain.yaml")).exit_code, 0);
}

}  // namespace
