// One system over several processes (tasks/mpi/distributed_wkc.h): the lines of a moored hull split
// over 1, 2, 3 and 4 parts, the parts' exchange buffers summed as MPI_Allreduce would (in two
// different orders), must give the single-process weak-coupling run (the engine's FloatingSystem)
// bit for bit at every step. Then the same over real MPI ranks, end to end: `mpirun -np 2 fpsflow
// run-distributed` against `fpsflow run --coupling wkc`, time series byte for byte (skipped, saying
// why, without MPI or mpirun).
#include "tasks/mpi/distributed_wkc.h"

#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <sstream>

#include "engine/io/scenario_loader.h"
#include "tasks/report/cli_helpers.h"
#include "tests/support/cli_runner.h"

namespace fps::tasks {
namespace {

namespace fs = std::filesystem;

engine::Scenario Scenario(double duration_s) {
  engine::Scenario s = engine::LoadScenarioFile(test::SourcePath("scenarios/ensemble/moored_column_sea.yaml"));
  s.analysis.duration_s = duration_s;
  return s;
}

TEST(PartitionLines, LongestFirstToTheLeastLoaded) {
  EXPECT_EQ(PartitionLines({10, 30, 20, 5}, 2), (std::vector<int>{1, 0, 1, 0}));
  EXPECT_EQ(PartitionLines({4, 4, 4}, 3), (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(PartitionLines({4, 4}, 1), (std::vector<int>{0, 0}));
}

TEST(DistributedWeakCoupling, PartsGiveTheSerialRunBitForBit) {
  constexpr double kDt = 0.1;
  constexpr int kSteps = 80;  // 8 s, through the ramp
  const engine::Scenario sc = Scenario(kSteps * kDt);
  engine::SerialRunner serial;
  engine::FloatingSystem ref(sc, &serial);
  ASSERT_TRUE(ref.SolveStatics().converged);
  ref.StartDynamics();
  const int nc = ref.num_channels();
  std::vector<std::vector<double>> expected(kSteps + 1, std::vector<double>(nc));
  ref.SampleChannels(expected[0].data());
  for (int n = 1; n <= kSteps; ++n) {
    ASSERT_TRUE(ref.Step(kDt).ok);
    ref.SampleChannels(expected[n].data());
  }
  for (int parts : {1, 2, 3, 4}) {
    for (bool reverse : {false, true}) {
      std::vector<std::unique_ptr<engine::FloatingSystem>> sys;
      std::vector<std::unique_ptr<DistributedWeakCoupling>> d;
      std::vector<int> elements;
      for (int i = 0; i < 4; ++i) elements.push_back(10 + i);  // any partition must do
      const std::vector<int> owner = PartitionLines(elements, parts);
      for (int p = 0; p < parts; ++p) {
        sys.push_back(std::make_unique<engine::FloatingSystem>(sc, &serial));
        ASSERT_TRUE(sys.back()->SolveStatics().converged);
        d.push_back(std::make_unique<DistributedWeakCoupling>(sys.back().get(), owner, p, &serial));
      }
      // The Allreduce: element-wise sum over the parts, in rank order or reversed.
      auto exchange = [&]() {
        std::vector<double> sum(d[0]->exchange_buffer().size(), -0.0);
        for (int q = 0; q < parts; ++q) {
          const auto& b = d[reverse ? parts - 1 - q : q]->exchange_buffer();
          for (std::size_t k = 0; k < sum.size(); ++k) sum[k] += b[k];
        }
        for (auto& x : d) x->exchange_buffer() = sum;
      };
      for (auto& x : d) x->Start();
      exchange();
      for (auto& x : d) x->Finish();
      std::vector<double> row(nc);
      for (int n = 0; n <= kSteps; ++n) {
        if (n > 0) {
          for (auto& x : d) x->StepLocal(kDt);
          exchange();
          for (auto& x : d) ASSERT_TRUE(x->Finish().ok);
        }
        for (int p = 0; p < parts; ++p) {
          d[p]->SampleChannels(row.data());
          ASSERT_EQ(std::memcmp(row.data(), expected[n].data(), sizeof(double) * nc), 0)
              << parts << " part(s), part " << p << ", step " << n << (reverse ? " (reversed sum)" : "");
        }
      }
      int owned = 0;
      for (auto& x : d) owned += x->owned_lines();
      EXPECT_EQ(owned, 4);
    }
  }
}

TEST(MpiSystem, TwoRanksGiveTheSerialWeakCouplingRun) {
#ifndef FPS_HAVE_MPI
  GTEST_SKIP() << "fpsflow was built without MPI (CMake found no MPI)";
#endif
  const std::string mpirun = FindOnPath("mpirun");
  if (mpirun.empty()) GTEST_SKIP() << "mpirun is not on PATH (Debian: openmpi-bin)";
  const fs::path serial = test::FreshTempDir("mpi_system", "serial"), mpi = test::FreshTempDir("mpi_system", "mpi");
  const std::string sc = test::SourcePath("scenarios/ensemble/moored_column_sea.yaml");
  test::CliResult r = test::RunCli("run " + sc + " --coupling wkc --duration 20 --quiet --out " + serial.string());
  ASSERT_EQ(r.exit_code, 0) << r.out;
  r = test::RunProgram(mpirun + " --allow-run-as-root --oversubscribe -np 2 " FPS_CLI_PATH,
                       "run-distributed " + sc + " --duration 20 --threads 1 --quiet --out " + mpi.string());
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("2 rank(s)"), std::string::npos) << r.out;
  const std::string a = test::ReadFile(serial / "timeseries.csv"), b = test::ReadFile(mpi / "timeseries.csv");
  EXPECT_FALSE(a.empty());
  EXPECT_EQ(a, b);
  EXPECT_EQ(test::ReadFile(serial / "scenario.expanded.yaml"), test::ReadFile(mpi / "scenario.expanded.yaml"));
  fs::remove_all(serial);
  fs::remove_all(mpi);
}

}  // namespace
}  // namespace fps::tasks
