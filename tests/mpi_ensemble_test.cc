// MPI scale-out (tasks/mpi/mpi_dispatch.h): a 2-rank `mpirun fpsflow ensemble` against the serial
// ensemble, byte for byte (ensemble.json and every replicate's time series, inputs and statistics;
// summary.json differs only in its wall times, so its part from "statistics" on is compared), with
// replicates actually run on both ranks; and a 2-rank batch's index.json against the serial one.
// Skipped (GTEST_SKIP, with the reason) when fpsflow was built without MPI or mpirun is not on PATH.
#include <gtest/gtest.h>

#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <cstdlib>
#include <filesystem>
#include <sstream>

#include "tasks/report/cli_helpers.h"
#include "tests/support/cli_runner.h"

namespace fps::test {
namespace {

namespace fs = std::filesystem;

// As root OpenMPI needs --allow-run-as-root; --oversubscribe lets 2 ranks share fewer cores.
std::string Mpirun(const std::string& mpirun) { return mpirun + " --allow-run-as-root --oversubscribe -np 2 "; }

void SkipWithoutMpi(std::string* mpirun) {
#ifndef FPS_HAVE_MPI
  GTEST_SKIP() << "fpsflow was built without MPI (CMake found no MPI): the MPI dispatch is not compiled";
#endif
  *mpirun = tasks::FindOnPath("mpirun");
  if (mpirun->empty()) GTEST_SKIP() << "mpirun is not on PATH (Debian: openmpi-bin); MPI ensemble not tested";
}

std::string FromStatistics(const std::string& summary) {
  const auto at = summary.find("\"statistics\"");
  EXPECT_NE(at, std::string::npos);
  return at == std::string::npos ? "" : summary.substr(at);
}

TEST(MpiEnsemble, TwoRanksGiveTheSerialEnsembleByteForByte) {
  std::string mpirun;
  SkipWithoutMpi(&mpirun);
  if (IsSkipped()) return;
  const fs::path serial = FreshTempDir("mpi_ensemble", "serial"), mpi = FreshTempDir("mpi_ensemble", "mpi");
  const std::string args = " ensemble " + SourcePath("scenarios/ensemble/moored_column_sea.yaml") +
                           " --seeds 4 --duration 20 --quiet --no-figures --out ";
  // Different thread counts too: results are identical for every thread count.
  CliResult r = RunCli(args + serial.string() + " --threads 2");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  r = RunProgram(Mpirun(mpirun) + FPS_CLI_PATH, args + mpi.string() + " --threads 1");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_EQ(ReadFile(serial / "ensemble.json"), ReadFile(mpi / "ensemble.json"));
  EXPECT_FALSE(ReadFile(mpi / "ensemble.json").empty());
  for (int k = 0; k < 4; ++k) {
    const std::string rep = "replicate_00" + std::to_string(k);
    for (const char* f : {"timeseries.csv", "scenario.yaml", "replicate.json", "scenario.expanded.yaml"}) {
      const std::string a = ReadFile(serial / rep / f), b = ReadFile(mpi / rep / f);
      EXPECT_FALSE(a.empty()) << rep << "/" << f;
      EXPECT_EQ(a, b) << rep << "/" << f;
    }
    EXPECT_EQ(FromStatistics(ReadFile(serial / rep / "summary.json")), FromStatistics(ReadFile(mpi / rep / "summary.json")))
        << rep;
  }
  // Both ranks ran replicates (rank 1's files were gathered and written by rank 0).
  const YAML::Node d = YAML::LoadFile((mpi / "dispatch.json").string());
  EXPECT_EQ(d["ranks"].as<int>(), 2);
  int on_rank1 = 0;
  for (const auto& j : d["jobs"]) on_rank1 += j["rank"].as<int>() == 1;
  EXPECT_GT(on_rank1, 0);
  EXPECT_LT(on_rank1, 4);
  // A rerun under MPI skips everything.
  r = RunProgram(Mpirun(mpirun) + FPS_CLI_PATH, args + mpi.string());
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("0 run, 4 already complete"), std::string::npos) << r.out;
  fs::remove_all(serial);
  fs::remove_all(mpi);
}

TEST(MpiBatch, TwoRanksGiveTheSerialIndex) {
  std::string mpirun;
  SkipWithoutMpi(&mpirun);
  if (IsSkipped()) return;
  const fs::path serial = FreshTempDir("mpi_batch", "serial"), mpi = FreshTempDir("mpi_batch", "mpi");
  const fs::path file = serial.string() + "_batch.yaml";
  WriteFile(file, "scenario: " + SourcePath("scenarios/ensemble/moored_column_sea.yaml") +
                      "\nduration_s: 15\nseeds: 2\ncases:\n  - {name: a, heading_deg: 30}\n  - {name: b, Hs_m: 3}\n"
                      "  - {name: c, seeds: 0}\n");
  CliResult r = RunCli("batch " + file.string() + " --quiet --no-figures --threads 1 --out " + serial.string());
  ASSERT_EQ(r.exit_code, 0) << r.out;
  r = RunProgram(Mpirun(mpirun) + FPS_CLI_PATH, "batch " + file.string() + " --quiet --no-figures --threads 1 --out " + mpi.string());
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_EQ(ReadFile(serial / "index.md"), ReadFile(mpi / "index.md"));
  for (const char* f : {"a/ensemble.json", "b/ensemble.json", "c/timeseries.csv", "a/replicate_001/timeseries.csv"})
    EXPECT_EQ(ReadFile(serial / f), ReadFile(mpi / f)) << f;
  // index.json names the batch file and differs in nothing else.
  EXPECT_EQ(ReadFile(serial / "index.json"), ReadFile(mpi / "index.json"));
  fs::remove_all(serial);
  fs::remove_all(mpi);
  fs::remove(file);
}

}  // namespace
}  // namespace fps::test
