// End-to-end `fpsflow run|statics` with a hull: every coupling runs, writes the hull channels and
// per-phase times, gives byte-identical time series for 1, 2 and 4 threads, and bad hull input is
// rejected with every problem listed (exit 2).
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "tests/support/cli_runner.h"

namespace {

namespace fs = std::filesystem;

using Result = fps::test::CliResult;
using fps::test::ReadFile;
using fps::test::RunCli;

const std::string kDecay = std::string(FPS_SOURCE_DIR) + "/scenarios/verification/moored_hull_decay.yaml";

fs::path TempDir(const std::string& name) { return fps::test::FreshTempDir("fpsflow_coupled_cli", name); }

TEST(CoupledCli, EveryCouplingRunsAndIsThreadCountIndependent) {
  for (const char* c : {"wkc", "stc-condensed", "stc-global"}) {
    std::string first;
    for (int threads : {1, 2, 4}) {
      const fs::path d = TempDir(std::string(c) + std::to_string(threads));
      const Result r = RunCli("run " + kDecay + " --duration 20 --quiet --coupling " + c + " --threads " +
                              std::to_string(threads) + " --out " + d.string());
      ASSERT_EQ(r.exit_code, 0) << r.out;
      const std::string csv = ReadFile(d / "timeseries.csv");
      ASSERT_NE(csv.find("hull.x_m"), std::string::npos);
      const std::string summary = ReadFile(d / "summary.json");
      EXPECT_NE(summary.find("\"phase_times\""), std::string::npos);
      EXPECT_NE(summary.find(std::string("\"coupling\": \"") + c + "\""), std::string::npos) << summary.substr(0, 400);
      // Strong coupling's work counts, and none for weak coupling.
      EXPECT_EQ(summary.find("\"stc_counts\"") != std::string::npos, std::string(c) != "wkc") << c;
      if (std::string(c) != "wkc") {
        EXPECT_NE(summary.find("\"seabed_refreshes\""), std::string::npos);
      }
      if (threads == 1)
        first = csv;
      else
        EXPECT_EQ(csv, first) << c << " with " << threads << " threads differs from 1 thread";
      fs::remove_all(d);
    }
  }
}

// --trace: the Chrome trace has one complete event per step, per parallel phase and per task (WkC on
// four lines: one phase of four tasks per step), and recording changes nothing in the results.
TEST(CoupledCli, TraceRecordsEveryTaskAndLeavesTheResultsUnchanged) {
  auto count = [](const std::string& text, const std::string& what) {
    std::size_t n = 0;
    for (std::size_t p = text.find(what); p != std::string::npos; p = text.find(what, p + 1)) ++n;
    return n;
  };
  const fs::path plain = TempDir("trace_off"), traced = TempDir("trace_on");
  const Result a = RunCli("run " + kDecay + " --duration 2 --quiet --threads 2 --out " + plain.string());
  ASSERT_EQ(a.exit_code, 0) << a.out;
  const Result b = RunCli("run " + kDecay + " --duration 2 --quiet --threads 2 --out " + traced.string() +
                          " --trace " + (traced / "trace" / "run.json").string());
  ASSERT_EQ(b.exit_code, 0) << b.out;
  EXPECT_EQ(ReadFile(plain / "timeseries.csv"), ReadFile(traced / "timeseries.csv"));
  const std::string trace = ReadFile(traced / "trace" / "run.json");
  ASSERT_EQ(trace.rfind("{\"traceEvents\":[", 0), 0u) << trace.substr(0, 80);
  ASSERT_GE(trace.size(), 3u);
  EXPECT_EQ(trace.substr(trace.find_last_not_of("\n") - 1, 2), "]}");
  constexpr std::size_t kSteps = 20, kLines = 4;  // 2 s at the scenario's 0.1 s
  EXPECT_EQ(count(trace, "\"cat\":\"step\""), kSteps);
  EXPECT_EQ(count(trace, "\"cat\":\"phase\""), kSteps);
  EXPECT_EQ(count(trace, "\"cat\":\"task\""), kSteps * kLines);
  // A line-only scenario has no coupled step to trace: an input error, nothing written.
  const fs::path none = TempDir("trace_lines");
  const Result c = RunCli("run " + std::string(FPS_SOURCE_DIR) + "/scenarios/taut_mooring.yaml --trace " +
                          (none / "t.json").string() + " --out " + none.string());
  EXPECT_EQ(c.exit_code, 2) << c.out;
  EXPECT_FALSE(fs::exists(none));
  fs::remove_all(plain);
  fs::remove_all(traced);
}

// The pipelined WkC's wavefront (analysis.coupling.wavefront: true; docs/performance.md
// §36): the same time series as one phase per step, at 1 and 2 threads, with blocks that end at
// the output samples (0.5 s = 5 steps here) and with the 100-step cap (an output every 20 s =
// 200 steps: blocks of 100); --trace records one "wavefront" phase per step.
// text with its first `from` replaced by `to` (`from` must occur).
std::string Replaced(const std::string& text, const std::string& from, const std::string& to) {
  const std::size_t p = text.find(from);
  EXPECT_NE(p, std::string::npos) << from;
  return p == std::string::npos ? text : text.substr(0, p) + to + text.substr(p + from.size());
}

TEST(CoupledCli, ThePipelinedWavefrontGivesThePhasesTimeSeries) {
  const std::string text = ReadFile(kDecay);
  const std::string from = "coupling: {type: wkc, line_substeps: 1}";
  const fs::path d = TempDir("wavefront");
  fs::create_directories(d);
  for (const char* interval : {"0.5", "20"}) {
    const std::string base = Replaced(text, "output_interval_s: 0.5", std::string("output_interval_s: ") + interval);
    const std::string phases =
        Replaced(base, from, "coupling: {type: wkc, line_substeps: 1, pipelined: true, wavefront: false}");
    const std::string wave =
        Replaced(base, from, "coupling: {type: wkc, line_substeps: 1, pipelined: true, wavefront: true}");
    std::ofstream(d / "phases.yaml") << phases;
    std::ofstream(d / "wave.yaml") << wave;
    const Result a = RunCli("run " + (d / "phases.yaml").string() + " --duration 40 --quiet --threads 1 --out " +
                            (d / "a").string());
    ASSERT_EQ(a.exit_code, 0) << a.out;
    const std::string ref = ReadFile(d / "a" / "timeseries.csv");
    for (int threads : {1, 2}) {
      const fs::path o = d / (threads == 1 ? "w1" : "w2");
      const Result b = RunCli("run " + (d / "wave.yaml").string() + " --duration 40 --quiet --threads " +
                              std::to_string(threads) + " --out " + o.string() + " --trace " + (o / "t.json").string());
      ASSERT_EQ(b.exit_code, 0) << b.out;
      EXPECT_EQ(ReadFile(o / "timeseries.csv"), ref) << "interval " << interval << " threads " << threads;
      const std::string trace = ReadFile(o / "t.json");
      std::size_t phases_seen = 0;
      for (std::size_t p = trace.find("\"name\":\"wavefront\""); p != std::string::npos;
           p = trace.find("\"name\":\"wavefront\"", p + 1))
        ++phases_seen;
      EXPECT_EQ(phases_seen, 399u) << "400 steps at 0.1 s, the first one before any wavefront";
    }
  }
  fs::remove_all(d);
}

TEST(CoupledCli, StaticsReportsTheHullEquilibrium) {
  const Result r = RunCli("statics " + kDecay);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("Coupled static equilibrium"), std::string::npos);
  const Result j = RunCli("statics " + kDecay + " --json");
  ASSERT_EQ(j.exit_code, 0) << j.out;
  EXPECT_NE(j.out.find("\"hull_cg_m\""), std::string::npos);
}

TEST(CoupledCli, BadHullInputListsEveryProblem) {
  const fs::path d = TempDir("bad");
  const Result r = RunCli("run " + std::string(FPS_SOURCE_DIR) + "/tests/data/cli/bad_hull.yaml --out " + d.string());
  EXPECT_EQ(r.exit_code, 2) << r.out;
  for (const char* s : {"hull.mass_kg", "hull.cg_m", "added_mass_matrix", "statics_fixed_dofs[1]", "top_motion",
                        "analysis.coupling.ordering", "symmetric_tangent"})
    EXPECT_NE(r.out.find(s), std::string::npos) << s << "\n" << r.out;
  EXPECT_FALSE(fs::exists(d));
  EXPECT_EQ(RunCli("run " + kDecay + " --coupling bogus --out " + d.string()).exit_code, 2);
}

// The hull keys through the CLI (hull helper): a free-floating hull without lines runs and writes
// its channels; a file with many bad hull values is rejected with every problem and its line, the
// problems of the WAMIT file it names included, and nothing is written.
TEST(CoupledCli, FreeFloatingOc4DecayRunsWithoutLines) {
  const fs::path d = TempDir("oc4");
  const Result r = RunCli("run " + std::string(FPS_SOURCE_DIR) + "/scenarios/verification/oc4_decay.yaml --duration 10 "
                          "--quiet --out " + d.string());
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(ReadFile(d / "timeseries.csv").find("oc4.pitch_deg"), std::string::npos);
  EXPECT_NE(ReadFile(d / "scenario.expanded.yaml").find("radiation_file:"), std::string::npos);
  fs::remove_all(d);
}

TEST(CoupledCli, BadHullModelsListEveryProblemWithItsLine) {
  const fs::path d = TempDir("bad_models");
  const Result r =
      RunCli("run " + std::string(FPS_SOURCE_DIR) + "/tests/data/cli/bad_hull_models.yaml --out " + d.string());
  EXPECT_EQ(r.exit_code, 2) << r.out;
  for (const char* s : {"hull.initial_offset_m", "bad_hull_models.yaml:10", "hull.members[1].end_b_m",
                        "hull.potential_flow.excitation_file", "did you mean 'memory'", "hull.wind.coefficients",
                        "hull.prescribed_motion.sinusoids[1].amplitude_m", "bad_radiation.1:4", "bad_radiation.1:5"})
    EXPECT_NE(r.out.find(s), std::string::npos) << s << "\n" << r.out;
  EXPECT_FALSE(fs::exists(d));
}

}  // namespace
