// Condensed strong coupling over several processes (tasks/mpi/distributed_stc.h): the lines of a moored
// hull split over parts, the hull replicated, the reductions through StcReduction::GatherLines.
//
// 1. In one process, each part a thread and GatherLines a rendezvous of the threads: 1 to 4 parts
//    (one part without lines), partitions even, uneven and interleaved, serial and TBB runners, must give the
//    single-process StC-condensed run (the engine's FloatingSystem) bit for bit at every step —
//    every channel (hull motions, line tensions, Newton iterations) on every part. The rendezvous
//    also checks that the parts call it in step (same slot width at every call), which fails if
//    any Newton decision differs between parts.
// 2. A Newton failure: every part stops at the same step with the single-process status, residual,
//    iterations and worst DOF; the report names the same line.
// 3. StrongCoupling::Norms (the segmented norms every part can reduce) against Eigen's.
// 4. End to end over real MPI ranks: `mpirun -np 2 fpsflow run-distributed --coupling stc-condensed`
//    on 3 lines (2 on one rank, 1 on the other) against `fpsflow run --coupling stc-condensed`,
//    timeseries.csv byte for byte (skipped, saying why, without MPI or mpirun); without mpirun the
//    same command is one process and must give the same bytes too.
#include <gtest/gtest.h>

#include <unistd.h>

#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <mutex>
#include <optional>
#include <random>
#include <sstream>
#include <thread>

#include <yaml-cpp/yaml.h>

#include "engine/io/scenario_loader.h"
#include "tasks/graph/graph_runner.h"
#include "tasks/mpi/distributed_stc.h"
#include "tasks/mpi/distributed_wkc.h"
#include "tasks/report/cli_helpers.h"
#include "tests/support/cli_runner.h"

namespace fps::tasks {
namespace {

namespace fs = std::filesystem;
using engine::FloatingSystem;

constexpr double kDt = 0.1;
// 8 s: through the 10 s ramp's first part, with the hull Jacobian refreshed (every 10 steps) and
// tangent reuse in most iterations.
constexpr int kSteps = 80;

// moored_column_sea with its first `lines` chains (3: an odd count, split unevenly over 2 parts).
engine::Scenario Scenario(int lines) {
  engine::Scenario s = engine::LoadScenarioFile(test::SourcePath("scenarios/ensemble/moored_column_sea.yaml"));
  s.lines.resize(lines);
  s.analysis.coupling.kind = engine::CouplingKind::kStcCondensed;
  s.analysis.duration_s = kSteps * kDt;
  return s;
}

// GatherLines over threads: every part writes its lines' slots into one table, waits for all, copies
// the table out, and waits again (so no part overwrites a slot another has not read yet). A part
// arriving with another slot width than the others, or a part never arriving (the parts' Newton
// decisions differed), is a failure.
class Rendezvous {
 public:
  Rendezvous(std::vector<int> owner, int parts)
      : owner_(std::move(owner)), parts_(parts), table_(owner_.size() * engine::StcReduction::kMaxWidth) {}

  void Gather(const std::vector<int>& mine, const double* in, int width, double* all) {
    std::unique_lock<std::mutex> lock(m_);
    if (arrived_ == 0) width_ = width;
    if (width != width_) diverged_ = true;
    for (std::size_t k = 0; k < mine.size(); ++k)
      std::copy(in + k * width, in + (k + 1) * width, table_.data() + static_cast<std::size_t>(mine[k]) * width);
    Wait(lock);
    std::copy(table_.data(), table_.data() + owner_.size() * width, all);
    Wait(lock);
  }
  bool diverged() const { return diverged_; }
  long calls() const { return generation_ / 2; }

 private:
  void Wait(std::unique_lock<std::mutex>& lock) {
    const long gen = generation_;
    if (++arrived_ == parts_) {
      arrived_ = 0;
      ++generation_;
      cv_.notify_all();
      return;
    }
    if (!cv_.wait_for(lock, std::chrono::seconds(120), [&] { return generation_ != gen; })) {
      std::fprintf(stderr, "mpi_stc_test: a part never reached gather %ld: the parts diverged\n", gen / 2);
      std::abort();
    }
  }

  std::vector<int> owner_;
  int parts_;
  std::vector<double> table_;
  std::mutex m_;
  std::condition_variable cv_;
  int arrived_ = 0, width_ = 0;
  long generation_ = 0;
  bool diverged_ = false;
};

class ThreadExchange final : public engine::StcReduction {
 public:
  ThreadExchange(Rendezvous* r, const std::vector<int>& owner, int part) : r_(r), n_(static_cast<int>(owner.size())) {
    for (int i = 0; i < n_; ++i)
      if (owner[i] == part) mine_.push_back(i);
  }
  int num_lines() const override { return n_; }
  const std::vector<int>& local_lines() const override { return mine_; }
  void GatherLines(const double* mine, int width, double* all) override { r_->Gather(mine_, mine, width, all); }

 private:
  Rendezvous* r_;
  int n_;
  std::vector<int> mine_;
};

struct Record {
  std::vector<std::vector<double>> rows;  // channels at t = 0 and after every step
  std::vector<engine::StepResult> results;
  std::vector<int> failed_line;
};

Record SingleProcess(const engine::Scenario& sc, int steps) {
  engine::SerialRunner serial;
  FloatingSystem sys(sc, &serial);
  EXPECT_TRUE(sys.SolveStatics().converged);
  sys.StartDynamics();
  Record r;
  r.rows.emplace_back(sys.num_channels());
  sys.SampleChannels(r.rows.back().data());
  for (int n = 1; n <= steps; ++n) {
    const engine::CoupledStepReport rep = sys.Step(kDt);
    r.results.push_back(rep.result);
    r.failed_line.push_back(rep.failed_line);
    if (!rep.ok) break;
    r.rows.emplace_back(sys.num_channels());
    sys.SampleChannels(r.rows.back().data());
  }
  return r;
}

// Every part in its own thread, each with its own copy of the system (as every rank has), stopping
// at the first failed step as run-distributed does. tbb_threads > 0: part 0 runs its lines on a TBB
// graph runner with that many threads.
std::vector<Record> Distributed(const engine::Scenario& sc, const std::vector<int>& owner, int parts, int steps,
                                int tbb_threads, Rendezvous* rv) {
  std::vector<Record> out(parts);
  std::vector<std::thread> threads;
  for (int p = 0; p < parts; ++p)
    threads.emplace_back([&, p] {
      engine::SerialRunner serial;
      std::optional<GraphRunner> graph;
      if (p == 0 && tbb_threads > 0) graph.emplace(static_cast<int>(sc.lines.size()), tbb_threads);
      engine::ParallelRunner* runner = graph ? static_cast<engine::ParallelRunner*>(&*graph) : &serial;
      FloatingSystem sys(sc, &serial);
      if (!sys.SolveStatics().converged) std::abort();  // replicated: the reference checks it
      ThreadExchange ex(rv, owner, p);
      DistributedStrongCoupling d(&sys, &ex, runner);
      d.Start();
      Record& r = out[p];
      r.rows.emplace_back(sys.num_channels());
      d.SampleChannels(r.rows.back().data());
      for (int n = 1; n <= steps; ++n) {
        const engine::CoupledStepReport rep = d.Step(kDt);
        r.results.push_back(rep.result);
        r.failed_line.push_back(rep.failed_line);
        if (!rep.ok) break;
        r.rows.emplace_back(sys.num_channels());
        d.SampleChannels(r.rows.back().data());
      }
    });
  for (auto& t : threads) t.join();
  return out;
}

void ExpectSameResults(const engine::StepResult& a, const engine::StepResult& b, const std::string& where) {
  EXPECT_EQ(a.status, b.status) << where;
  EXPECT_EQ(a.iterations, b.iterations) << where;
  EXPECT_EQ(a.max_iterations, b.max_iterations) << where;
  EXPECT_EQ(a.cuts, b.cuts) << where;
  EXPECT_EQ(a.worst_dof, b.worst_dof) << where;
  EXPECT_EQ(std::memcmp(&a.residual_norm, &b.residual_norm, sizeof(double)), 0) << where;
  EXPECT_EQ(std::memcmp(&a.increment_norm, &b.increment_norm, sizeof(double)), 0) << where;
}

struct Case {
  int lines, parts;
  std::vector<int> owner;
  int tbb_threads;
};

// Every part of every case against the single-process run of the same scenario, bit for bit.
void ExpectPartsGiveTheSingleProcessRun(const std::vector<Case>& cases,
                                        const std::function<void(engine::Scenario*)>& variant) {
  for (int lines : {3, 4}) {
    engine::Scenario sc = Scenario(lines);
    variant(&sc);
    const Record ref = SingleProcess(sc, kSteps);
    ASSERT_EQ(ref.rows.size(), static_cast<std::size_t>(kSteps + 1)) << "the reference run failed";
    long iterations = 0;
    for (const auto& r : ref.results) iterations += r.iterations;
    EXPECT_GT(iterations, kSteps) << "more than one Newton iteration per step on average";
    for (const Case& c : cases) {
      if (c.lines != lines) continue;
      std::ostringstream name;
      name << lines << " lines over " << c.parts << " part(s), owners";
      for (int o : c.owner) name << " " << o;
      Rendezvous rv(c.owner, c.parts);
      const std::vector<Record> parts = Distributed(sc, c.owner, c.parts, kSteps, c.tbb_threads, &rv);
      EXPECT_FALSE(rv.diverged()) << name.str();
      for (int p = 0; p < c.parts; ++p) {
        ASSERT_EQ(parts[p].rows.size(), ref.rows.size()) << name.str() << ", part " << p;
        for (std::size_t n = 0; n < ref.rows.size(); ++n)
          ASSERT_EQ(std::memcmp(parts[p].rows[n].data(), ref.rows[n].data(), sizeof(double) * ref.rows[n].size()), 0)
              << name.str() << ", part " << p << ", step " << n;
        for (std::size_t n = 0; n < ref.results.size(); ++n)
          ExpectSameResults(parts[p].results[n], ref.results[n], name.str() + ", step " + std::to_string(n + 1));
      }
      if (c.parts > 1) {
        EXPECT_GT(rv.calls(), 3 * iterations) << "gathers happen in every Newton iteration";
      }
    }
  }
}

TEST(DistributedStrongCoupling, PartsGiveTheSingleProcessRunBitForBit) {
  ExpectPartsGiveTheSingleProcessRun(
      {
          {3, 1, {0, 0, 0}, 0},
          {3, 2, PartitionLines({32, 32, 32}, 2), 0},  // LPT: 2 lines on part 0, 1 on part 1
          {3, 2, {1, 0, 1}, 2},                         // interleaved; part 0 on 2 TBB threads
          {3, 3, {2, 0, 1}, 0},
          {3, 4, {3, 0, 2}, 0},                         // more parts than lines: part 1 holds none
          {4, 3, PartitionLines({32, 32, 32, 32}, 3), 0},
      },
      [](engine::Scenario*) {});
}

TEST(DistributedStrongCoupling, ConnectionElementsAndTheNonsymmetricTangentToo) {
  // The other condensation (the stiff connection element: the top node an unknown, P_i = (S_i + k I)⁻¹),
  // the nonsymmetric tangent (block LU) and the hull Jacobian at every iteration.
  ExpectPartsGiveTheSingleProcessRun({{3, 2, {1, 0, 1}, 0}, {4, 3, {0, 1, 2, 0}, 0}}, [](engine::Scenario* sc) {
    sc->analysis.coupling.connection = engine::ConnectionKind::kStiffElement;
    sc->analysis.coupling.symmetric_tangent = false;
    sc->analysis.coupling.hull_jacobian_per_step = false;
  });
}

// Tolerances below round-off, three iterations and no step cut: the first step cannot converge; its
// largest residual is then at a node of a line (chain2, line 1, checked below).
engine::Scenario FailingScenario() {
  engine::Scenario sc = Scenario(3);
  sc.analysis.newton.max_iterations = 3;
  sc.analysis.newton.residual_tolerance = 1e-30;
  sc.analysis.newton.displacement_tolerance_m = 1e-30;
  sc.analysis.newton.max_step_cuts = 0;
  return sc;
}

TEST(DistributedStrongCoupling, NewtonFailureStopsEveryPartAtTheSameStep) {
  const engine::Scenario sc = FailingScenario();
  const Record ref = SingleProcess(sc, 3);
  ASSERT_EQ(ref.results.size(), 1u);
  ASSERT_EQ(ref.results[0].status, engine::StepResult::Status::kNotConverged);
  ASSERT_EQ(ref.failed_line[0], 1) << "the scenario no longer fails on that line";
  // The failing line on part 1, then on part 0.
  for (const std::vector<int>& owner : {std::vector<int>{0, 1, 0}, std::vector<int>{1, 0, 1}}) {
    Rendezvous rv(owner, 2);
    const std::vector<Record> parts = Distributed(sc, owner, 2, 3, 0, &rv);
    for (int p = 0; p < 2; ++p) {
      const std::string where = "part " + std::to_string(p) + " of owners " + std::to_string(owner[0]) +
                                std::to_string(owner[1]) + std::to_string(owner[2]);
      ASSERT_EQ(parts[p].results.size(), 1u) << where << " did not stop at the first step";
      ExpectSameResults(parts[p].results[0], ref.results[0], where);
      EXPECT_EQ(parts[p].failed_line[0], ref.failed_line[0]) << where;
    }
  }
}

TEST(StrongCouplingNorms, SegmentedNormsAgreeWithEigen) {
  // The norms summed line by line (every part can reduce them) against Eigen's over the whole
  // vector: the 2-norm differs only by summation order, |Δ| <= n ε ‖r‖₂ (Higham, Accuracy and
  // Stability of Numerical Algorithms, §4.2: |error of a sum of n terms| <= (n−1) ε Σ|terms|);
  // the max-norm, its DOF and the increment's max-norm are exact. The hull's rotation rows (the last
  // three DOFs) enter as moment / r_k and rotation × r_k (StrongCoupling::Norms), r_k = sqrt(I_kk / m).
  engine::Scenario sc = Scenario(4);
  engine::SerialRunner serial;
  FloatingSystem sys(sc, &serial);
  ASSERT_TRUE(sys.SolveStatics().converged);
  sys.StartDynamics();
  auto* stc = const_cast<engine::StrongCoupling*>(sys.strong());
  const int n = stc->num_dofs();
  std::mt19937_64 rng(7);
  std::normal_distribution<double> g(0.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::VectorXd r(n), dx(n);
    for (int k = 0; k < n; ++k) r(k) = g(rng) * std::exp(3.0 * g(rng)), dx(k) = g(rng);
    const engine::NewtonNorms a = stc->Norms(r, &dx);
    Eigen::VectorXd rs = r, dxs = dx;  // the reference with the hull's rows so scaled
    for (int k = 0; k < 3; ++k) {
      rs(n - 3 + k) /= stc->hull_gyration_radius_m(k);
      dxs(n - 3 + k) *= stc->hull_gyration_radius_m(k);
    }
    const double l2 = rs.norm();
    const double kSumBound = n * std::numeric_limits<double>::epsilon() * l2;  // see above
    EXPECT_LE(std::abs(a.residual_l2 - l2), kSumBound) << trial;
    Eigen::Index worst = 0;
    EXPECT_EQ(a.residual_max, rs.cwiseAbs().maxCoeff(&worst)) << trial;
    EXPECT_EQ(a.worst_dof, worst) << trial;
    EXPECT_EQ(a.increment_max, dxs.cwiseAbs().maxCoeff()) << trial;
    EXPECT_EQ(stc->Norms(r, nullptr).increment_max, 0.0);
  }
  const engine::RigidBodyProperties& hp = sys.hull_model().properties();
  for (int k = 0; k < 3; ++k)
    EXPECT_DOUBLE_EQ(stc->hull_gyration_radius_m(k),
                     std::max(engine::StrongCoupling::kMinGyrationRadius_m,
                              std::sqrt(hp.inertia_body_kg_m2(k, k) / hp.mass_kg)));
  // A NaN anywhere is the max-norm (the driver then stops with a non-finite residual), found at its DOF.
  Eigen::VectorXd r = Eigen::VectorXd::Ones(n);
  r(n / 2) = std::nan("");
  const engine::NewtonNorms a = stc->Norms(r, nullptr);
  EXPECT_TRUE(std::isnan(a.residual_max));
  EXPECT_EQ(a.worst_dof, n / 2);
  EXPECT_FALSE(stc->AllFinite(r));
  EXPECT_TRUE(stc->AllFinite(Eigen::VectorXd::Ones(n)));
}

// moored_column_sea.yaml without chain4: three lines.
fs::path ThreeLineScenario(const fs::path& dir) {
  std::ifstream in(test::SourcePath("scenarios/ensemble/moored_column_sea.yaml"));
  std::ostringstream out;
  bool skip_next = false;
  int dropped = 0;
  for (std::string l; std::getline(in, l);) {
    if (skip_next) {
      skip_next = false;
      ++dropped;
      continue;
    }
    if (l.find("{name: chain4") != std::string::npos) {
      skip_next = true;  // its segments line follows
      ++dropped;
      continue;
    }
    out << l << "\n";
  }
  EXPECT_EQ(dropped, 2);
  fs::create_directories(dir);
  const fs::path p = dir / "three_lines.yaml";
  std::ofstream(p) << out.str();
  return p;
}

TEST(MpiStc, OneProcessRunDistributedIsTheStcRun) {
  const fs::path dir = test::FreshTempDir("mpi_stc", "one");
  const std::string sc = ThreeLineScenario(dir).string();
  test::CliResult r =
      test::RunCli("run " + sc + " --coupling stc-condensed --duration 10 --quiet --out " + (dir / "a").string());
  ASSERT_EQ(r.exit_code, 0) << r.out;
  r = test::RunCli("run-distributed " + sc + " --coupling stc-condensed --duration 10 --quiet --out " +
                   (dir / "b").string());
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const std::string a = test::ReadFile(dir / "a" / "timeseries.csv"), b = test::ReadFile(dir / "b" / "timeseries.csv");
  EXPECT_FALSE(a.empty());
  EXPECT_EQ(a, b);
  EXPECT_NE(test::ReadFile(dir / "b" / "summary.json").find("\"coupling\": \"stc-condensed\""), std::string::npos);
  // The global solver is not distributed: an input error, nothing run.
  r = test::RunCli("run-distributed " + sc + " --coupling stc-global --quiet --out " + (dir / "c").string());
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("--coupling"), std::string::npos) << r.out;
  fs::remove_all(dir);
}

TEST(MpiStc, TwoRanksGiveTheSingleProcessStcRun) {
#ifndef FPS_HAVE_MPI
  GTEST_SKIP() << "fpsflow was built without MPI (CMake found no MPI)";
#endif
  const std::string mpirun = FindOnPath("mpirun");
  if (mpirun.empty()) GTEST_SKIP() << "mpirun is not on PATH (Debian: openmpi-bin)";
  const fs::path dir = test::FreshTempDir("mpi_stc", "two");
  const std::string sc = ThreeLineScenario(dir).string();
  test::CliResult r =
      test::RunCli("run " + sc + " --coupling stc-condensed --duration 20 --quiet --out " + (dir / "serial").string());
  ASSERT_EQ(r.exit_code, 0) << r.out;
  r = test::RunProgram(mpirun + " --allow-run-as-root --oversubscribe -np 2 " FPS_CLI_PATH,
                       "run-distributed " + sc + " --coupling stc-condensed --duration 20 --threads 1 --quiet --out " +
                           (dir / "mpi").string());
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("3 line(s) over 2 rank(s)"), std::string::npos) << r.out;
  const std::string a = test::ReadFile(dir / "serial" / "timeseries.csv");
  const std::string b = test::ReadFile(dir / "mpi" / "timeseries.csv");
  EXPECT_FALSE(a.empty());
  EXPECT_EQ(a, b);
  const std::string summary = test::ReadFile(dir / "mpi" / "summary.json");
  // Three lines of 32 elements over two ranks: lines 0 and 2 on rank 0, line 1 on rank 1.
  EXPECT_EQ(PartitionLines({32, 32, 32}, 2), (std::vector<int>{0, 1, 0}));
  EXPECT_NE(summary.find("\"gathers\""), std::string::npos) << summary;
  fs::remove_all(dir);
}

TEST(MpiStc, AFailingLineStopsBothRanksWithOneReport) {
#ifndef FPS_HAVE_MPI
  GTEST_SKIP() << "fpsflow was built without MPI (CMake found no MPI)";
#endif
  const std::string mpirun = FindOnPath("mpirun");
  if (mpirun.empty()) GTEST_SKIP() << "mpirun is not on PATH (Debian: openmpi-bin)";
  // FailingScenario's Newton settings in the three-line file: chain2 (line 1, on rank 1) fails.
  const fs::path dir = test::FreshTempDir("mpi_stc", "fail");
  std::string text = test::ReadFile(ThreeLineScenario(dir));
  const std::string wkc = "  coupling: {type: wkc, line_substeps: 1}\n";
  ASSERT_NE(text.find(wkc), std::string::npos);
  text.replace(text.find(wkc), wkc.size(),
               "  coupling: {type: stc-condensed}\n  newton: {max_iterations: 3, residual_tolerance: 1.0e-30, "
               "displacement_tolerance_m: 1.0e-30, max_step_cuts: 0}\n");
  std::ofstream(dir / "failing.yaml") << text;
  const test::CliResult r =
      test::RunProgram(mpirun + " --allow-run-as-root --oversubscribe -np 2 " FPS_CLI_PATH,
                       "run-distributed " + (dir / "failing.yaml").string() + " --duration 5 --threads 1 --quiet --out " +
                           (dir / "mpi").string());
  EXPECT_NE(r.exit_code, 0) << r.out;
  const YAML::Node f = YAML::LoadFile((dir / "mpi" / "summary.json").string())["run"]["failure"];
  ASSERT_TRUE(f) << r.out;
  EXPECT_EQ(f["line"].as<std::string>(), "chain2");
  EXPECT_DOUBLE_EQ(f["time_s"].as<double>(), 0.1);
  EXPECT_GE(f["node"].as<int>(), 1);
  EXPECT_GT(f["norm"].as<double>(), 0.0);
  EXPECT_NE(f["what"].as<std::string>().find("line 1 of the system (rank 1)"), std::string::npos);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace fps::tasks
