// Batch files (tasks/ensemble/batch_file.h): the variations applied to the scenario (heading turns
// every wave direction by the same angle, Hs/Tp of the chosen sea state, current scaled, line subset),
// defaults inherited from the top of the file, and every problem reported at once with its path and
// line.
#include "tasks/ensemble/batch_file.h"

#include <gtest/gtest.h>

#include "engine/core/error.h"
#include "engine/io/scenario_loader.h"
#include "tests/support/cli_runner.h"

namespace fps::tasks {
namespace {

using test::SourcePath;

TEST(BatchFile, AppliesVariationsAndDefaults) {
  // A two-sea-state scenario with a current, written on the fly.
  const auto dir = test::FreshTempDir("batch_file", "ok");
  std::string sc = test::ReadFile(SourcePath("scenarios/ensemble/moored_column_sea.yaml"));
  sc.replace(sc.find("    spectra:\n"), 12,
             "    spectra:\n      - {type: jonswap, Hs_m: 1.5, Tp_s: 16.0, direction_deg: 30, seed: 7}\n");
  sc.replace(sc.find("  waves:\n"), 9,
             "  current:\n    - {depth_m: 0, speed_m_s: 0.8, direction_deg: 10}\n"
             "    - {depth_m: 100, speed_m_s: 0.2, direction_deg: 10}\n  waves:\n");
  test::WriteFile(dir / "two_seas.yaml", sc);
  const Batch b = LoadBatchText(R"(
scenario: two_seas.yaml
seeds: 4
first_seed: 10
duration_s: 50
cases:
  - {name: turned, heading_deg: 120}
  - {name: sea2, Hs_m: 5, Tp_s: 11, sea_state: 1, seeds: 0}
  - {name: current, current_speed_m_s: 1.2, duration_s: 20}
  - {name: two_lines, lines: [chain3, chain1], first_seed: 0}
)",
                                "study.yaml", dir.string());
  EXPECT_EQ(b.name, "study");
  ASSERT_EQ(b.cases.size(), 4u);
  const auto& base = engine::LoadScenarioFile((dir / "two_seas.yaml").string());
  // heading: the first sea state (30°) goes to 120°, the second (0°) keeps its offset: 90°.
  const auto& t = b.cases[0];
  EXPECT_DOUBLE_EQ(t.scenario.environment.spectra[0].direction_deg, 120.0);
  EXPECT_DOUBLE_EQ(t.scenario.environment.spectra[1].direction_deg, 90.0);
  EXPECT_EQ(t.seeds, 4);
  EXPECT_EQ(t.first_seed, 10);
  EXPECT_DOUBLE_EQ(t.scenario.analysis.duration_s, 50.0);
  EXPECT_EQ(t.Variations(), "heading_deg=120, duration_s=50");
  // Hs/Tp of sea state 1 only.
  const auto& s2 = b.cases[1];
  EXPECT_EQ(s2.seeds, 0);
  EXPECT_DOUBLE_EQ(s2.scenario.environment.spectra[1].Hs_m, 5.0);
  EXPECT_DOUBLE_EQ(s2.scenario.environment.spectra[1].Tp_s, 11.0);
  EXPECT_DOUBLE_EQ(s2.scenario.environment.spectra[0].Hs_m, base.environment.spectra[0].Hs_m);
  // Current scaled by 1.2/0.8: 0.8 → 1.2 and 0.2 → 0.3, directions kept.
  const auto& cu = b.cases[2].scenario.environment.current;
  EXPECT_DOUBLE_EQ(cu[0].speed_m_s, 1.2);
  EXPECT_NEAR(cu[1].speed_m_s, 0.3, 1e-15);
  EXPECT_DOUBLE_EQ(cu[1].direction_deg, 10.0);
  EXPECT_DOUBLE_EQ(b.cases[2].scenario.analysis.duration_s, 20.0);
  // Line subset, in the scenario's order.
  const auto& l = b.cases[3].scenario.lines;
  ASSERT_EQ(l.size(), 2u);
  EXPECT_EQ(l[0].name, "chain1");
  EXPECT_EQ(l[1].name, "chain3");
  EXPECT_EQ(b.cases[3].first_seed, 0);
  // Everything else is the scenario as written.
  EXPECT_EQ(b.cases[3].scenario.environment.spectra[0].seed, base.environment.spectra[0].seed);
  std::filesystem::remove_all(dir);
}

TEST(BatchFile, ReportsEveryProblemWithPathAndLine) {
  const std::string text = R"(name: bad
scenario: )" + SourcePath("scenarios/ensemble/moored_column_sea.yaml") +
                           R"(
seeds: -1
cases:
  - {name: a, heading_deg: 10}
  - {name: a, Hs_m: -2}
  - {name: "bad/name", lines: [chain1, chian2]}
  - {name: c, sea_state: 3, Tp_s: 9}
  - {name: d, current_speed_m_s: 1.0}
  - {name: e, headng_deg: 5}
  - {name: f, scenario: no_such_file.yaml}
  - {heading_deg: 1}
)";
  try {
    LoadBatchText(text, "bad.yaml", "");
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    std::string all;
    for (const auto& p : e.problems()) all += p.ToString() + "\n";
    auto has = [&](const std::string& s) { return all.find(s) != std::string::npos; };
    EXPECT_TRUE(has("seeds: must be >= 0")) << all;
    EXPECT_TRUE(has("cases[1].name: duplicate case name 'a' (bad.yaml:6)")) << all;
    EXPECT_TRUE(has("cases[1].Hs_m: must be > 0")) << all;
    EXPECT_TRUE(has("cases[2].name: must be a directory name")) << all;
    EXPECT_TRUE(has("cases[2].lines: unknown line 'chian2'")) << all;
    EXPECT_TRUE(has("did you mean 'chain2'?")) << all;
    EXPECT_TRUE(has("cases[3].Tp_s: the scenario")) << all;
    EXPECT_TRUE(has("sea_state 3 does not exist")) << all;
    EXPECT_TRUE(has("cases[4].current_speed_m_s: the scenario")) << all;
    EXPECT_TRUE(has("cases[5].headng_deg: unknown key")) << all;
    EXPECT_TRUE(has("did you mean 'heading_deg'?")) << all;
    EXPECT_TRUE(has("cases[6].scenario: file not found (no_such_file.yaml)")) << all;
    EXPECT_TRUE(has("cases[7].name: required key missing")) << all;
    EXPECT_EQ(e.problems().size(), 10u) << all;  // each problem once
  }
}

TEST(BatchFile, MissingScenarioAndSyntaxErrors) {
  try {
    LoadBatchText("cases:\n  - {name: a}\n", "x.yaml", "");
    FAIL();
  } catch (const InputError& e) {
    ASSERT_EQ(e.problems().size(), 1u);
    EXPECT_EQ(e.problems()[0].path, "cases[0].scenario");
    EXPECT_EQ(e.problems()[0].line, 2);
  }
  EXPECT_THROW(LoadBatchText("cases: [a, {b\n", "x.yaml", ""), InputError);
  EXPECT_THROW(LoadBatchText("name: x\n", "x.yaml", ""), InputError);  // cases required
}

}  // namespace
}  // namespace fps::tasks
