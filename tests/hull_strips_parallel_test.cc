// The hull's Morison strips as a parallel phase (issue 7, MorisonHull::SetRunner): every evaluation's
// per-strip work runs as chunks on a ParallelRunner and the per-strip slots are summed afterwards in
// member order, so the loads must be the same bits for every runner, thread count and chunk count —
// the same as with no runner at all. Checked on the case study's own hull (its members and its
// 200-component sea with the current), for every MorisonParts selection, the hydrostatics and the
// hydrostatic stiffness; then a whole coupled run (WkC and StC-condensed) on the serial runner
// against the oneTBB graph runner at 1, 2 and 3 threads; and that an evaluation does not allocate.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <array>
#include <memory>
#include <mutex>
#include <random>
#include <thread>
#include <vector>

#include "engine/core/ramp.h"
#include "engine/coupling/floating_system.h"
#include "engine/hull/morison_hull.h"
#include "engine/io/scenario_loader.h"
#include "tasks/graph/graph_runner.h"
#include "tests/support/allocation_counter.h"
#include "tests/support/compare.h"

namespace fps::engine {
namespace {

using test::DifferingDoubles;
using test::SameBits;


Scenario CaseStudy8() {
  Scenario sc = LoadScenarioFile(std::string(FPS_SOURCE_DIR) + "/scenarios/case_study/semisub_8.yaml");
  sc.analysis.start = StartMode::kCatenary;
  return sc;
}

// Poses around the case study's draft, heeled and turned far enough that the columns' waterlines,
// the pontoons and the braces cut the surface differently; at a time when the sea is ramped up.
RigidBodyState RandomPose(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  RigidBodyState s;
  s.position = Vec3(5.0 * u(rng), 5.0 * u(rng), 2.0 * u(rng));
  s.euler = Vec3(0.08 * u(rng), 0.08 * u(rng), 0.3 * u(rng));
  s.velocity = Vec3(1.5 * u(rng), 1.5 * u(rng), 0.5 * u(rng));
  s.omega = Vec3(0.05 * u(rng), 0.05 * u(rng), 0.02 * u(rng));
  return s;
}

// Every load the hull computes at a set of poses (all MorisonParts), with `runner` and `chunks`.
struct Results {
  std::vector<HullLoads> loads;
  std::vector<HullHydrostatics> hydrostatics;
  std::vector<Mat6> matrices;  // still-water stiffness and added mass
};
Results Evaluate(const FloatingSystem& sys, ParallelRunner* runner, int chunks) {
  const MorisonHull& built = *sys.hull_build().members;
  const std::vector<HullMemberSpec> members(built.members().begin(), built.members().end());
  const MorisonParts all_parts[] = {MorisonParts::kAll, MorisonParts::kHydrodynamic, MorisonParts::kBuoyancy,
                                    MorisonParts::kDrag, MorisonParts::kBuoyancyAndDrag};
  Results out;
  for (const MorisonParts parts : all_parts) {
    MorisonHull hull(members, built.rho_kg_m3(), built.g_m_s2(), &sys.fluid(), parts);
    if (runner != nullptr) hull.SetRunner(runner, chunks);
    std::mt19937 rng(7 + static_cast<int>(parts));
    for (int trial = 0; trial < 12; ++trial) {
      const RigidBodyState s = RandomPose(rng);
      LoadContext ctx;
      ctx.t_s = 800.0 + 7.3 * trial;  // past the 700 s ramp: the full sea
      out.loads.emplace_back();
      hull.Add(s, ctx, out.loads.back());
      out.hydrostatics.push_back(hull.Hydrostatics(s, ctx));
    }
    // The 12-evaluation stiffness and the still-water added mass go through the same phases.
    const RigidBodyState s0 = RandomPose(rng);
    out.matrices.push_back(hull.StillWaterHydrostaticStiffness(s0));
    out.matrices.push_back(hull.StillWaterAddedMass(s0));
  }
  return out;
}

int DifferingDoubles(const Results& a, const Results& b) {
  int d = 0;
  for (std::size_t k = 0; k < a.loads.size(); ++k) {
    d += DifferingDoubles(a.loads[k], b.loads[k]);
    const HullHydrostatics &p = a.hydrostatics[k], &q = b.hydrostatics[k];
    d += DifferingDoubles(p.force_N, q.force_N) + DifferingDoubles(p.moment_Nm, q.moment_Nm) +
         DifferingDoubles(p.centre_of_buoyancy_m, q.centre_of_buoyancy_m) + (SameBits(p.volume_m3, q.volume_m3) ? 0 : 1) +
         (SameBits(p.waterplane_area_m2, q.waterplane_area_m2) ? 0 : 1);
  }
  for (std::size_t k = 0; k < a.matrices.size(); ++k) d += DifferingDoubles(a.matrices[k], b.matrices[k]);
  return d;
}

TEST(MorisonHullStrips, SameBitsForEveryRunnerThreadCountAndChunkCount) {
  SerialRunner setup;
  FloatingSystem sys(CaseStudy8(), &setup);
  ASSERT_NE(sys.hull_build().members, nullptr);
  const Results want = Evaluate(sys, nullptr, 1);  // no runner: the loop on the calling thread
  SerialRunner serial;
  for (int chunks : {1, 2, 3, 16}) EXPECT_EQ(DifferingDoubles(want, Evaluate(sys, &serial, chunks)), 0) << "serial, " << chunks;
  // One graph runner alive at a time: oneTBB applies the smallest thread limit of all live ones.
  for (int threads : {1, 2, 3})
    for (int chunks : {2, 3, 7, 16}) {
      tasks::GraphRunner graph(16, threads);
      EXPECT_EQ(DifferingDoubles(want, Evaluate(sys, &graph, chunks)), 0) << threads << " threads, " << chunks;
    }
  // The test is only worth something if the loads are not trivial: wet and dry strips, waves.
  EXPECT_GT(want.loads.front().force.norm(), 1e6);
  EXPECT_GT(want.loads.front().added_mass.norm(), 1e6);
}

// Forwards to another runner and notes which threads ran its bodies (a fixed array: no allocation).
class ThreadsSeenRunner final : public ParallelRunner {
 public:
  explicit ThreadsSeenRunner(ParallelRunner* inner) : inner_(inner) {}
  void ForEach(int n, IndexFunctionRef body) override {
    inner_->ForEach(n, [&](int i) {
      Note();
      body(i);
    });
  }
  int threads() const override { return inner_->threads(); }
  int seen() const {
    std::lock_guard<std::mutex> lock(mu_);
    return count_;
  }

 private:
  void Note() {
    const std::thread::id me = std::this_thread::get_id();
    std::lock_guard<std::mutex> lock(mu_);
    for (int k = 0; k < count_; ++k)
      if (ids_[k] == me) return;
    if (count_ < static_cast<int>(ids_.size())) ids_[count_++] = me;
  }
  ParallelRunner* inner_;
  mutable std::mutex mu_;
  std::array<std::thread::id, 16> ids_{};
  int count_ = 0;
};

// An evaluation with the runner and its chunks allocates nothing once warm (the chunks' work arrays
// are sized by SetRunner; each worker's kinematics buffer, and its arena slot, on its first use).
// Warm means every thread of the runner has run a chunk: 50 evaluations, then more until each has
// (under a loaded machine a worker may sleep through the first 50; the count then caught its first
// use, once in a session-25 suite run).
TEST(MorisonHullStrips, NoAllocationPerEvaluation) {
  SerialRunner setup;
  FloatingSystem sys(CaseStudy8(), &setup);
  const MorisonHull& built = *sys.hull_build().members;
  const std::vector<HullMemberSpec> members(built.members().begin(), built.members().end());
  SerialRunner serial;
  tasks::GraphRunner graph(16, 2);
  for (ParallelRunner* inner : {static_cast<ParallelRunner*>(&serial), static_cast<ParallelRunner*>(&graph)}) {
    ThreadsSeenRunner seen(inner);
    ParallelRunner* runner = &seen;
    MorisonHull hull(members, built.rho_kg_m3(), built.g_m_s2(), &sys.fluid(), MorisonParts::kAll);
    hull.SetRunner(runner, 16);
    std::mt19937 rng(3);
    LoadContext ctx;
    ctx.t_s = 750.0;
    HullLoads loads;
    for (int k = 0; k < 50 || (seen.seen() < runner->threads() && k < 200000); ++k)
      hull.Add(RandomPose(rng), ctx, loads);  // warm: every worker's buffers
    ASSERT_EQ(seen.seen(), runner->threads()) << "a worker never ran a chunk in the warm-up";
    g_allocations = 0;
    g_counting = true;
    for (int k = 0; k < 20; ++k) hull.Add(RandomPose(rng), ctx, loads);
    g_counting = false;
    EXPECT_EQ(g_allocations.load(), 0) << "runner threads " << runner->threads();
  }
}

// Doubles that differ between two coupled systems: the hull state, every line's nodes and top force.
int DifferingRunDoubles(const FloatingSystem& p, const FloatingSystem& q) {
  const RigidBodyState a = p.hull_state(), b = q.hull_state();
  int d = DifferingDoubles(a.position, b.position) + DifferingDoubles(a.euler, b.euler) +
          DifferingDoubles(a.velocity, b.velocity) + DifferingDoubles(a.omega, b.omega);
  for (int i = 0; i < p.num_lines(); ++i) {
    for (std::size_t j = 0; j < p.line_positions(i).size(); ++j)
      d += DifferingDoubles(p.line_positions(i)[j], q.line_positions(i)[j]);
    d += DifferingDoubles(p.line_top_force(i), q.line_top_force(i));
  }
  return d;
}

// The look-ahead (MorisonHull::BeginAhead / AheadChunk, weak coupling's next first RK4 stage in the
// line phase) is the evaluation Add would make: over 60 RK4 steps of a moving hull on the time grid
// (0.1 s, so intervals are entered and samples taken inside look-ahead chunks), a hull that looks
// ahead for every step's first stage gives every Add the bits of one that does not. Its chunks run
// in reverse order; every fifth step a hydrostatics query, and every seventh an Add at another pose,
// comes between the look-ahead and its Add (both drop it: that Add evaluates afresh). A skipped
// chunk is caught.
TEST(MorisonHullStrips, LookAheadGivesTheBitsOfTheEvaluation) {
  SerialRunner setup;
  FloatingSystem sys(CaseStudy8(), &setup);
  const MorisonHull& built = *sys.hull_build().members;
  const std::vector<HullMemberSpec> members(built.members().begin(), built.members().end());
  constexpr double kRamp = 20.0, kDt = 0.01;
  constexpr int kChunks = 8;
  SerialRunner serial;
  MorisonHull plain(members, built.rho_kg_m3(), built.g_m_s2(), &sys.fluid(), MorisonParts::kAll);
  MorisonHull ahead(members, built.rho_kg_m3(), built.g_m_s2(), &sys.fluid(), MorisonParts::kAll);
  MorisonHull other(members, built.rho_kg_m3(), built.g_m_s2(), &sys.fluid(), MorisonParts::kAll);
  for (MorisonHull* h : {&plain, &ahead, &other}) {
    h->SetRunner(&serial, kChunks);
    h->EnableTimeGrid(0.1, kRamp);
  }
  auto pose = [](double t) {
    RigidBodyState s;
    s.position = Vec3(3.0 * std::sin(0.3 * t), 1.0 * std::cos(0.2 * t), 1.5 * std::sin(0.9 * t));
    s.euler = Vec3(0.05 * std::sin(0.7 * t), 0.04 * std::cos(0.5 * t), 0.1 * std::sin(0.1 * t));
    s.velocity = Vec3(0.9 * std::cos(0.3 * t), -0.2 * std::sin(0.2 * t), 1.35 * std::cos(0.9 * t));
    s.omega = Vec3(0.035 * std::cos(0.7 * t), -0.02 * std::sin(0.5 * t), 0.01 * std::cos(0.1 * t));
    return s;
  };
  auto context = [&](double t) {
    LoadContext c;
    c.t_s = t;
    c.scale.waves = c.scale.current = Ramp(t, kRamp).r;
    return c;
  };
  int differing = 0, adds = 0;
  double t = 30.0;  // past the ramp
  for (int step = 0; step < 60; ++step) {
    const RigidBodyState s0 = pose(t);
    if (step > 0) {
      // What WeakCoupling::Step does after the previous step's RK4: the next first stage ahead.
      ahead.BeginAhead(s0, context(t));
      for (int c = kChunks - 1; c >= 0; --c) ahead.AheadChunk(c);
      if (step % 5 == 0) (void)ahead.Hydrostatics(s0, context(t));
      if (step % 7 == 0) {
        HullLoads scratch;
        ahead.Add(pose(t + 1.0), context(t), scratch);
      }
    }
    const double h2 = 0.5 * kDt;
    const double times[] = {t, t + h2, t + h2, t + kDt};
    for (int k = 0; k < 4; ++k) {
      // Stage poses: s0 at the first, perturbed like RK4's trial states at the others.
      const RigidBodyState s = k == 0 ? s0 : pose(times[k] + 1e-4 * k);
      HullLoads a, b;
      plain.Add(s, context(times[k]), a);
      ahead.Add(s, context(times[k]), b);
      differing += DifferingDoubles(a, b);
      ++adds;
    }
    t = t + kDt;
  }
  EXPECT_EQ(differing, 0) << "over " << adds << " evaluations";
  EXPECT_GT(plain.grid_sample_passes(), 5);  // intervals were entered (some inside look-ahead chunks)
  // A look-ahead whose chunks did not all run is refused at its Add.
  other.BeginAhead(pose(t), context(t));
  for (int c = 0; c < kChunks - 1; ++c) other.AheadChunk(c);
  HullLoads loads;
  EXPECT_THROW(other.Add(pose(t), context(t), loads), std::logic_error);
}

// The same through the weak coupling: 30 steps of the 8-line case study with and without the
// look-ahead (WeakCoupling::SetLookahead(nullptr): the members' four stages as phases of their own),
// on the graph runner at 2 threads: the hull state and every line's nodes and top force the same
// bits.
TEST(MorisonHullStrips, WeakCouplingLookAheadLeavesTheRunBitForBit) {
  Scenario sc = CaseStudy8();
  sc.analysis.coupling.kind = CouplingKind::kWkc;
  tasks::GraphRunner graph(8, 2);
  FloatingSystem with(sc, &graph), without(sc, &graph);
  with.StartDynamics();
  without.StartDynamics();
  ASSERT_NE(without.weak(), nullptr);
  without.weak()->SetLookahead(nullptr);
  for (int k = 0; k < 30; ++k) {
    ASSERT_TRUE(with.Step(sc.analysis.dt_s).ok);
    ASSERT_TRUE(without.Step(sc.analysis.dt_s).ok);
  }
  EXPECT_EQ(DifferingRunDoubles(with, without), 0);
  EXPECT_GT(with.hull_state().velocity.norm(), 0.0);
}

// Whole coupled steps: the 8-line case study from the catenary (hull strips in 8 chunks, one per
// line), 30 steps, on the serial runner and on the graph runner at 1, 2 and 3 threads: the hull
// state and every line's nodes and top force the same bits.
void ExpectSameRunsForEveryThreadCount(CouplingKind coupling, int steps) {
  Scenario sc = CaseStudy8();
  sc.analysis.coupling.kind = coupling;
  SerialRunner serial;
  FloatingSystem ref(sc, &serial);
  EXPECT_EQ(ref.hull_build().members->chunks(), 8);
  ref.StartDynamics();
  for (int k = 0; k < steps; ++k) ASSERT_TRUE(ref.Step(sc.analysis.dt_s).ok);
  for (int threads : {1, 2, 3}) {
    tasks::GraphRunner graph(ref.num_lines(), threads);
    FloatingSystem sys(sc, &graph);
    sys.StartDynamics();
    for (int k = 0; k < steps; ++k) ASSERT_TRUE(sys.Step(sc.analysis.dt_s).ok);
    EXPECT_EQ(DifferingRunDoubles(ref, sys), 0) << "threads " << threads;
  }
  EXPECT_GT(ref.hull_state().velocity.norm(), 0.0);
}

TEST(MorisonHullStrips, WeakCouplingRunsAreTheSameBitsForEveryThreadCount) {
  ExpectSameRunsForEveryThreadCount(CouplingKind::kWkc, 30);
}

TEST(MorisonHullStrips, CondensedStrongCouplingRunsAreTheSameBitsForEveryThreadCount) {
  ExpectSameRunsForEveryThreadCount(CouplingKind::kStcCondensed, 20);
}

}  // namespace
}  // namespace fps::engine
