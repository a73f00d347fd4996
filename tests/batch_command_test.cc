// `fpsflow batch` end to end: two cases of the small moored hull (an ensemble of 2 seeds with a
// variation, and a single run as written) plus a case that fails numerically: every case gets its
// folder, the failure is reported (exit 3) and does not stop the others, index.json / index.md list
// them, and a rerun skips what is complete. An invalid batch file: exit 2, nothing written.
#include <gtest/gtest.h>

#include <yaml-cpp/yaml.h>

#include <filesystem>

#include "tests/support/cli_runner.h"

namespace fps::test {
namespace {

namespace fs = std::filesystem;

TEST(BatchCommand, RunsEveryCaseIntoOneFolderWithAnIndex) {
  const fs::path dir = FreshTempDir("batch", "cases");
  const fs::path file = dir.string() + "_batch.yaml";
  WriteFile(file, "name: small\nscenario: " + SourcePath("scenarios/ensemble/moored_column_sea.yaml") +
                      "\nduration_s: 20\ncases:\n"
                      "  - {name: head45, heading_deg: 45, seeds: 2}\n"
                      "  - {name: plain}\n"
                      "  - {name: broken, scenario: " + SourcePath("tests/data/cli/diverging.yaml") + "}\n");
  CliResult r = RunCli("batch " + file.string() + " --threads 1 --quiet --out " + dir.string());
  EXPECT_EQ(r.exit_code, 3) << r.out;  // one run failed; the others completed
  for (const char* f : {"head45/replicate_000/timeseries.csv", "head45/replicate_001/summary.json", "head45/ensemble.json",
                        "plain/timeseries.csv", "plain/summary.json", "broken/summary.json", "index.json", "index.md"})
    EXPECT_TRUE(fs::is_regular_file(dir / f)) << f;
  const YAML::Node idx = YAML::LoadFile((dir / "index.json").string());
  ASSERT_EQ(idx["cases"].size(), 3u);
  EXPECT_EQ(idx["cases"][0]["name"].as<std::string>(), "head45");
  EXPECT_EQ(idx["cases"][0]["completed"].as<int>(), 2);
  EXPECT_EQ(idx["cases"][0]["variations"].as<std::string>(), "heading_deg=45, duration_s=20");
  EXPECT_EQ(idx["cases"][1]["completed"].as<int>(), 1);
  EXPECT_EQ(idx["cases"][2]["failed"].as<int>(), 1);
  EXPECT_NE(idx["cases"][2]["failures"][0]["what"].as<std::string>().find("Newton"), std::string::npos);
  // The heading reached the waves of the case's runs.
  const YAML::Node sc = YAML::LoadFile((dir / "head45" / "replicate_001" / "scenario.yaml").string());
  EXPECT_DOUBLE_EQ(sc["environment"]["waves"]["spectra"][0]["direction_deg"].as<double>(), 45.0);
  // The index's numbers are the runs': plain's max surge is its summary's window max.
  const YAML::Node s = YAML::LoadFile((dir / "plain" / "summary.json").string());
  EXPECT_DOUBLE_EQ(idx["cases"][1]["key_results"]["hull.x_m"]["max"].as<double>(),
                   s["channels"]["hull.x_m"]["window"]["max"].as<double>());
  const std::string md = ReadFile(dir / "index.md");
  EXPECT_NE(md.find("| head45 | heading_deg=45, duration_s=20, seeds 2 | 2/2 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| broken | duration_s=20 | 0/1 |"), std::string::npos) << md;
  // Rerun: the completed runs are skipped, only the failed one runs again; same index.
  const std::string index = ReadFile(dir / "index.json");
  const auto t = fs::last_write_time(dir / "plain" / "timeseries.csv");
  r = RunCli("batch " + file.string() + " --threads 1 --quiet --no-figures --out " + dir.string());
  EXPECT_EQ(r.exit_code, 3) << r.out;
  EXPECT_EQ(fs::last_write_time(dir / "plain" / "timeseries.csv"), t);
  EXPECT_EQ(ReadFile(dir / "index.json"), index);
  fs::remove_all(dir);
  fs::remove(file);
}

TEST(BatchCommand, LongestRunsGoFirst) {
  // Estimated cost = steps × elements: the 12 s case (120 steps) before the 4 s one, whatever the
  // order in the file.
  const fs::path dir = FreshTempDir("batch", "order");
  const fs::path file = dir.string() + "_batch.yaml";
  WriteFile(file, "scenario: " + SourcePath("scenarios/ensemble/moored_column_sea.yaml") +
                      "\ncases:\n  - {name: short, duration_s: 4}\n  - {name: long, duration_s: 12}\n");
  const CliResult r = RunCli("batch " + file.string() + " --threads 1 --no-figures --out " + dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto l = r.out.find("case long ..."), s = r.out.find("case short ...");
  ASSERT_NE(l, std::string::npos) << r.out;
  ASSERT_NE(s, std::string::npos) << r.out;
  EXPECT_LT(l, s) << r.out;
  fs::remove_all(dir);
  fs::remove(file);
}

TEST(BatchCommand, InvalidBatchFileIsRejectedWithEveryProblem) {
  const fs::path dir = FreshTempDir("batch", "bad");
  const fs::path file = dir.string() + "_batch.yaml";
  WriteFile(file, "scenario: " + SourcePath("scenarios/ensemble/moored_column_sea.yaml") +
                      "\ncases:\n  - {name: a, Hs_m: 0}\n  - {name: b, lines: [nope]}\n");
  const CliResult r = RunCli("batch " + file.string() + " --out " + dir.string());
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("cases[0].Hs_m: must be > 0"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("cases[1].lines: unknown line 'nope'"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(dir));
  fs::remove(file);
}

}  // namespace
}  // namespace fps::test
