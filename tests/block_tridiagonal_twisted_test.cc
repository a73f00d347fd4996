// The two-ended (twisted) block LU, B = 3 (engine/solvers/block_tridiagonal_twisted.h):
//   - solutions against Eigen's dense PartialPivLU and against the block Thomas LU
//     (BlockTridiagonalLu<3>) on random block diagonally dominant nonsymmetric systems, n = 1 .. 201,
//     with the default meeting block and with every meeting block of small systems;
//   - with the meeting block at an end it is the Thomas algorithm (m = n-1) or the Thomas algorithm on
//     the block-reversed system (m = 0), bit for bit;
//   - singular, badly conditioned and non-finite pivots above, at and below the meeting block are
//     reported at their block;
//   - nothing allocates after Reserve;
//   - a line (LineSolver, weak-coupling path) integrated with the twisted and with the Thomas LU gives
//     the same motion within the Newton tolerance, and its time loop does not allocate.
#include "engine/solvers/block_tridiagonal_twisted.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "engine/coupling/line_analysis.h"
#include "engine/environment/fluid_field.h"
#include "engine/line/line_builder.h"
#include "engine/line/line_solver.h"
#include "engine/line/top_motion.h"
#include "engine/solvers/block_tridiagonal.h"
#include "tests/support/allocation_counter.h"
#include "tests/support/line_cases.h"

namespace fps::engine {
namespace {

using Dense = Eigen::MatrixXd;
using DenseVec = Eigen::VectorXd;
using Block = Eigen::Matrix3d;
using Twisted = BlockTridiagonalTwistedLu<3>;
using Thomas = BlockTridiagonalLu<3>;

constexpr double kEps = std::numeric_limits<double>::epsilon();

// Forward error ||x - x_dense|| / ||x_dense|| <= kForwardErrorFactor * eps * cond(A) (cond in the
// 1-norm from Eigen's rcond estimate). Block elimination without pivoting is backward stable for block
// diagonally dominant matrices (Higham, Accuracy and Stability of Numerical Algorithms, 2nd ed., §13.1,
// for any elimination order: the twisted one is the Thomas algorithm on two halves plus one Schur
// complement), and a backward error of c eps gives a forward error <= c eps cond; the factor also
// covers the dense reference's own error and rcond() being an estimate. The same value as in
// tests/block_tridiagonal_test.cc; the measured worst ratio is recorded as a test property (0.55).
// A wrong recurrence gives O(1) errors.
constexpr double kForwardErrorFactor = 10.0;
// Normwise backward error ||b - A x||_inf / (||A||_inf ||x||_inf + ||b||_inf) <= kBackwardErrorFactor
// * eps: no element growth for these matrices, and each entry of A x is a sum of 9 rounded products
// (typical error 3 eps), as in tests/block_tridiagonal_test.cc.
constexpr double kBackwardErrorFactor = 8.0;

// Fixed-seed generator with our own [lo, hi) mapping (std::uniform_real_distribution is
// implementation-defined).
class Random {
 public:
  explicit Random(std::uint64_t seed) : engine_(seed) {}
  double Uniform(double lo, double hi) {
    return lo + (hi - lo) * (static_cast<double>(engine_() >> 11) * 0x1.0p-53);
  }
  Block RandomBlock() {
    Block m;
    for (int c = 0; c < 3; ++c)
      for (int r = 0; r < 3; ++r) m(r, c) = Uniform(-1.0, 1.0);
    return m;
  }

 private:
  std::mt19937_64 engine_;
};

// Nonsymmetric, strictly (pointwise) row diagonally dominant with random diagonal signs: the dynamic
// tangent's class (mass / (beta dt^2) dominates), as in tests/block_tridiagonal_test.cc.
BlockTridiagonalMatrix<3> MakeDominant(int n, Random& rng) {
  BlockTridiagonalMatrix<3> a;
  a.Resize(n);
  for (int i = 0; i < n; ++i) a.diag[i] = rng.RandomBlock();
  for (int i = 0; i + 1 < n; ++i) {
    a.lower[i] = rng.RandomBlock();
    a.upper[i] = rng.RandomBlock();
  }
  for (int i = 0; i < n; ++i) {
    for (int r = 0; r < 3; ++r) {
      double off = a.diag[i].row(r).cwiseAbs().sum() - std::abs(a.diag[i](r, r));
      if (i > 0) off += a.lower[i - 1].row(r).cwiseAbs().sum();
      if (i + 1 < n) off += a.upper[i].row(r).cwiseAbs().sum();
      const double sign = rng.Uniform(0.0, 1.0) < 0.5 ? -1.0 : 1.0;
      a.diag[i](r, r) = sign * (off + rng.Uniform(0.5, 1.5));
    }
  }
  return a;
}

Dense ToDense(const BlockTridiagonalMatrix<3>& a) {
  const int n = a.size();
  Dense d = Dense::Zero(3 * n, 3 * n);
  for (int i = 0; i < n; ++i) d.block<3, 3>(3 * i, 3 * i) = a.diag[i];
  for (int i = 0; i + 1 < n; ++i) {
    d.block<3, 3>(3 * (i + 1), 3 * i) = a.lower[i];
    d.block<3, 3>(3 * i, 3 * (i + 1)) = a.upper[i];
  }
  return d;
}

DenseVec RandomRhs(int n, Random& rng) {
  DenseVec b(3 * n);
  for (int i = 0; i < 3 * n; ++i) b(i) = rng.Uniform(-1.0, 1.0);
  return b;
}

double RelativeError(const DenseVec& x, const DenseVec& ref) { return (x - ref).norm() / ref.norm(); }

double BackwardError(const Dense& a, const DenseVec& x, const DenseVec& b) {
  const double norm_a = a.cwiseAbs().rowwise().sum().maxCoeff();
  return (b - a * x).lpNorm<Eigen::Infinity>() /
         (norm_a * x.lpNorm<Eigen::Infinity>() + b.lpNorm<Eigen::Infinity>());
}

// The block-reversed system J A J (J reverses the block order): diag'[k] = diag[n-1-k],
// lower'[k] = A(n-2-k, n-1-k) = upper[n-2-k], upper'[k] = lower[n-2-k].
BlockTridiagonalMatrix<3> Reversed(const BlockTridiagonalMatrix<3>& a) {
  const int n = a.size();
  BlockTridiagonalMatrix<3> r;
  r.Resize(n);
  for (int k = 0; k < n; ++k) r.diag[k] = a.diag[n - 1 - k];
  for (int k = 0; k + 1 < n; ++k) {
    r.lower[k] = a.upper[n - 2 - k];
    r.upper[k] = a.lower[n - 2 - k];
  }
  return r;
}

DenseVec ReverseBlocks(const DenseVec& v) {
  const int n = static_cast<int>(v.size()) / 3;
  DenseVec r(v.size());
  for (int k = 0; k < n; ++k) r.segment<3>(3 * k) = v.segment<3>(3 * (n - 1 - k));
  return r;
}

struct Worst {
  double dense = 0.0;   // max error vs dense / (eps cond)
  double thomas = 0.0;  // max difference vs the Thomas LU / (eps cond)
  double backward = 0.0;
};

// One system: twisted (meeting block m, or the default when m < 0) against dense and Thomas.
void CheckSystem(const BlockTridiagonalMatrix<3>& a, int m, Random& rng, Worst& worst) {
  const int n = a.size();
  const Dense dense = ToDense(a);
  const DenseVec b = RandomRhs(n, rng);
  const Eigen::PartialPivLU<Dense> dense_lu(dense);
  const DenseVec x_ref = dense_lu.solve(b);
  const double cond = 1.0 / dense_lu.rcond();

  Twisted twisted;
  twisted.Reserve(n);
  const bool ok = m < 0 ? twisted.Factorize(a) : twisted.Factorize(a, m);
  ASSERT_TRUE(ok) << "failed_block=" << twisted.failed_block();
  EXPECT_EQ(twisted.failed_block(), -1);
  EXPECT_EQ(twisted.meeting_block(), m < 0 ? Twisted::DefaultMeetingBlock(n) : m);
  DenseVec x = b;
  twisted.Solve(x.data());

  Thomas thomas;
  thomas.Reserve(n);
  ASSERT_TRUE(thomas.Factorize(a));
  DenseVec x_thomas = b;
  thomas.Solve(x_thomas.data());

  const double e_dense = RelativeError(x, x_ref), e_thomas = RelativeError(x, x_thomas);
  const double e_back = BackwardError(dense, x, b);
  EXPECT_LE(e_dense, kForwardErrorFactor * kEps * cond) << "cond=" << cond;
  // Both solutions are within kForwardErrorFactor eps cond of the exact one.
  EXPECT_LE(e_thomas, 2.0 * kForwardErrorFactor * kEps * cond) << "cond=" << cond;
  EXPECT_LE(e_back, kBackwardErrorFactor * kEps);
  worst.dense = std::max(worst.dense, e_dense / (kEps * cond));
  worst.thomas = std::max(worst.thomas, e_thomas / (kEps * cond));
  worst.backward = std::max(worst.backward, e_back / kEps);
}

void Record(const Worst& w) {
  ::testing::Test::RecordProperty("worst_error_vs_dense_over_eps_cond", std::to_string(w.dense));
  ::testing::Test::RecordProperty("worst_difference_vs_thomas_over_eps_cond", std::to_string(w.thomas));
  ::testing::Test::RecordProperty("worst_backward_error_over_eps", std::to_string(w.backward));
  std::printf("worst: error vs dense %.3f eps cond, vs Thomas %.3f eps cond, backward %.3f eps\n", w.dense,
              w.thomas, w.backward);
}

TEST(BlockTridiagonalTwistedLu, DefaultMeetingBlockMatchesDenseAndThomas) {
  Random rng(0x7a157001);
  Worst worst;
  for (int n : {1, 2, 3, 4, 5, 50, 201}) {
    for (int repeat = 0; repeat < 4; ++repeat) {
      SCOPED_TRACE(::testing::Message() << "n=" << n << " repeat=" << repeat);
      CheckSystem(MakeDominant(n, rng), -1, rng, worst);
    }
  }
  Record(worst);
}

// Every meeting block, including both ends of the range, and the chains' uneven lengths.
TEST(BlockTridiagonalTwistedLu, EveryMeetingBlockMatchesDenseAndThomas) {
  Random rng(0x7a157002);
  Worst worst;
  for (int n : {1, 2, 3, 4, 5, 6, 7, 50}) {
    const auto a = MakeDominant(n, rng);
    for (int m = 0; m < n; ++m) {
      SCOPED_TRACE(::testing::Message() << "n=" << n << " m=" << m);
      CheckSystem(a, m, rng, worst);
    }
  }
  Record(worst);
}

TEST(BlockTridiagonalTwistedLu, DefaultMeetingBlockBalancesTheChains) {
  for (int n = 1; n <= 300; ++n) {
    const int m = Twisted::DefaultMeetingBlock(n);
    ASSERT_GE(m, 0);
    ASSERT_LT(m, n);
    EXPECT_LE(std::abs((n - 1 - m) - m), 1) << "n=" << n;  // elimination steps from below vs above
  }
}

// m = n-1 runs only the top chain with the Thomas LU's kernels in its order: the same bits. m = 0 runs
// only the bottom chain: the Thomas LU of the block-reversed system, bit for bit.
TEST(BlockTridiagonalTwistedLu, EndMeetingBlocksAreTheThomasAlgorithmBitForBit) {
  Random rng(0x7a157003);
  for (int n : {1, 2, 3, 4, 5, 50, 201}) {
    SCOPED_TRACE(::testing::Message() << "n=" << n);
    const auto a = MakeDominant(n, rng);
    const DenseVec b = RandomRhs(n, rng);
    Twisted twisted;
    Thomas thomas;
    ASSERT_TRUE(thomas.Factorize(a));
    DenseVec x_thomas = b;
    thomas.Solve(x_thomas.data());
    ASSERT_TRUE(twisted.Factorize(a, n - 1));
    DenseVec x = b;
    twisted.Solve(x.data());
    EXPECT_EQ(x, x_thomas);

    const auto r = Reversed(a);
    ASSERT_TRUE(thomas.Factorize(r));
    DenseVec x_reversed = ReverseBlocks(b);
    thomas.Solve(x_reversed.data());
    ASSERT_TRUE(twisted.Factorize(a, 0));
    x = b;
    twisted.Solve(x.data());
    EXPECT_EQ(x, ReverseBlocks(x_reversed));
  }
}

// The default meeting block runs the two chains in the two lanes of an SSE2 register (SolvePaired);
// every lane operation is the scalar kernels' operation, so Solve and SolveScalar agree bit for bit
// (every n up to 60: odd and even n, with and without the unpaired block m+1).
TEST(BlockTridiagonalTwistedLu, PairedSolveIsTheScalarSolveBitForBit) {
  Random rng(0x7a157009);
  for (int n = 1; n <= 60; ++n) {
    SCOPED_TRACE(::testing::Message() << "n=" << n);
    const auto a = MakeDominant(n, rng);
    const DenseVec b = RandomRhs(n, rng);
    Twisted twisted;
    ASSERT_TRUE(twisted.Factorize(a));
    DenseVec x = b, x_scalar = b;
    twisted.Solve(x.data());
    twisted.SolveScalar(x_scalar.data());
    EXPECT_EQ(x, x_scalar);
  }
}

// The blocks whose Schur complement onto block k is the twisted factorisation's pivot at k: the blocks
// before k above the meeting block, those after k below it, all others at it.
enum class Region { kTop, kMeeting, kBottom };
Region RegionOf(int k, int m) { return k < m ? Region::kTop : k == m ? Region::kMeeting : Region::kBottom; }

// Sets diag[k] so that the twisted pivot at block k is exactly r in exact arithmetic:
// diag[k] = A_kJ A_JJ^{-1} A_Jk + r with J the region's blocks (dense; diag[k] is not in A_JJ).
void PlacePivot(BlockTridiagonalMatrix<3>& a, int k, int m, const Block& r) {
  const int n = a.size();
  std::vector<int> blocks;
  for (int j = 0; j < n; ++j) {
    const Region reg = RegionOf(k, m);
    if (j == k) continue;
    if ((reg == Region::kTop && j < k) || (reg == Region::kBottom && j > k) || reg == Region::kMeeting)
      blocks.push_back(j);
  }
  Block coupling = Block::Zero();
  if (!blocks.empty()) {
    const Dense dense = ToDense(a);
    const int nj = static_cast<int>(blocks.size());
    Dense a_jj(3 * nj, 3 * nj), a_jk(3 * nj, 3), a_kj(3, 3 * nj);
    for (int p = 0; p < nj; ++p) {
      for (int q = 0; q < nj; ++q) a_jj.block<3, 3>(3 * p, 3 * q) = dense.block<3, 3>(3 * blocks[p], 3 * blocks[q]);
      a_jk.block<3, 3>(3 * p, 0) = dense.block<3, 3>(3 * blocks[p], 3 * k);
      a_kj.block<3, 3>(0, 3 * p) = dense.block<3, 3>(3 * k, 3 * blocks[p]);
    }
    coupling = a_kj * Eigen::PartialPivLU<Dense>(a_jj).solve(a_jk);
  }
  a.diag[k] = coupling + r;
}

constexpr int kPivotN = 17;  // default meeting block 8: blocks 0..7 above, 9..16 below
constexpr int kPivotBlocks[] = {0, 3, 7, 8, 9, 13, 16};

TEST(BlockTridiagonalTwistedLu, SingularPivotIsReportedAtItsBlock) {
  Random rng(0x7a157004);
  const int m = Twisted::DefaultMeetingBlock(kPivotN);
  ASSERT_EQ(m, 8);
  for (int k : kPivotBlocks) {
    SCOPED_TRACE(::testing::Message() << "k=" << k);
    auto a = MakeDominant(kPivotN, rng);
    // Rank 2: rounding leaves rcond ~ eps * O(10) in the computed pivot, far below 1e3 eps.
    const Eigen::Vector3d v1 = rng.RandomBlock().col(0), v2 = rng.RandomBlock().col(0);
    const Eigen::Vector3d w1 = rng.RandomBlock().col(0), w2 = rng.RandomBlock().col(0);
    PlacePivot(a, k, m, v1 * w1.transpose() + v2 * w2.transpose());
    Twisted twisted;
    twisted.Reserve(kPivotN);
    EXPECT_FALSE(twisted.Factorize(a));
    EXPECT_EQ(twisted.failed_block(), k);
    // Above the meeting block the pivots are the Thomas algorithm's: it fails at the same block.
    if (k < m) {
      Thomas thomas;
      EXPECT_FALSE(thomas.Factorize(a));
      EXPECT_EQ(thomas.failed_block(), k);
    }
  }
}

// A pivot R = Q diag(1, 1, delta) Q^T (Q a random orthonormal basis) placed at block k, so the computed
// pivot is R + O(eps) and its rcond ~ delta / 3 (the 1-norm condition of R is within a factor 3 of
// 1/delta). With min_pivot_rcond = 1e-6 (far above the rounding): delta = 1e-8 is rejected at k, and
// delta = 1e-4 accepted. (No accuracy check on the accepted one: a pivot of rcond 1e-4 makes the
// elimination without pivoting grow entries by up to ~1/delta, and the solution then loses up to that
// factor against eps cond(A) — measured 600 .. 3e5 here, for either elimination order. That is what
// min_pivot_rcond trades against.)
TEST(BlockTridiagonalTwistedLu, IllConditionedPivotIsReportedAtItsBlock) {
  BlockTridiagonalParams params;
  params.min_pivot_rcond = 1e-6;
  Random rng(0x7a157005);
  const int m = Twisted::DefaultMeetingBlock(kPivotN);
  for (int k : kPivotBlocks) {
    for (double delta : {1e-8, 1e-4}) {
      SCOPED_TRACE(::testing::Message() << "k=" << k << " delta=" << delta);
      auto a = MakeDominant(kPivotN, rng);
      const Block q = Eigen::HouseholderQR<Block>(rng.RandomBlock()).householderQ();
      PlacePivot(a, k, m, q * Eigen::Vector3d(1.0, 1.0, delta).asDiagonal() * q.transpose());
      Twisted twisted(params);
      twisted.Reserve(kPivotN);
      const bool ok = twisted.Factorize(a);
      if (delta < params.min_pivot_rcond) {
        EXPECT_FALSE(ok);
        EXPECT_EQ(twisted.failed_block(), k);
      } else {
        EXPECT_TRUE(ok) << "failed_block=" << twisted.failed_block();
        EXPECT_EQ(twisted.failed_block(), -1);
      }
    }
  }
}

TEST(BlockTridiagonalTwistedLu, NonFiniteEntryIsReportedWhereItFirstReachesAPivot) {
  constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
  constexpr double kInf = std::numeric_limits<double>::infinity();
  Random rng(0x7a157006);
  const auto a = MakeDominant(kPivotN, rng);
  Twisted twisted;
  twisted.Reserve(kPivotN);
  ASSERT_TRUE(twisted.Factorize(a));
  struct Case {
    const char* what;
    int diag = -1, coupling = -1;  // which diag[k] / lower[k] and upper[k] is spoiled
    double value;
    int expected;
  };
  // Above m a coupling A(k+1,k) first reaches P_{k+1}, below m it first reaches Q_k (the elimination
  // runs upwards there); a diagonal block fails its own pivot.
  for (const Case& c : {Case{"diag top", 5, -1, kNan, 5}, Case{"coupling top", -1, 5, kNan, 6},
                        Case{"diag meeting", 8, -1, kInf, 8}, Case{"coupling at meeting", -1, 8, kNan, 8},
                        Case{"coupling bottom", -1, 11, kNan, 11}, Case{"diag bottom", 12, -1, kNan, 12},
                        Case{"diag last", kPivotN - 1, -1, kInf, kPivotN - 1},
                        Case{"diag first", 0, -1, -kInf, 0}}) {
    SCOPED_TRACE(c.what);
    auto bad = a;
    if (c.diag >= 0) bad.diag[c.diag](1, 2) = c.value;
    if (c.coupling >= 0) {
      bad.lower[c.coupling](0, 2) = c.value;
      bad.upper[c.coupling](2, 0) = c.value;
    }
    EXPECT_FALSE(twisted.Factorize(bad));
    EXPECT_EQ(twisted.failed_block(), c.expected);
  }
  // The solver recovers: a good matrix factorises again and clears failed_block.
  EXPECT_TRUE(twisted.Factorize(a));
  EXPECT_EQ(twisted.failed_block(), -1);
}

TEST(BlockTridiagonalTwistedLu, FactorizeAndSolveDoNotAllocateAfterReserve) {
  constexpr int kN = 130;
  Random rng(0x7a157007);
  auto a = MakeDominant(kN, rng);
  std::vector<double> b(3 * kN, 1.0);
  Twisted reserved, unreserved;
  reserved.Reserve(kN);
  ASSERT_TRUE(unreserved.Factorize(a));  // the first Factorize of a size allocates
  g_allocations = 0;
  g_counting = true;
  const bool ok = reserved.Factorize(a) && unreserved.Factorize(a) && reserved.Factorize(a, 0) &&
                  reserved.Factorize(a, kN - 1);
  reserved.Solve(b.data());
  unreserved.Solve(b.data());
  unreserved.SolveScalar(b.data());
  a.SetZero();
  const bool zero_fails = !reserved.Factorize(a);  // a failing refactorisation reuses the storage too
  g_counting = false;
  EXPECT_TRUE(ok);
  EXPECT_TRUE(zero_fails);
  EXPECT_EQ(g_allocations.load(), 0);
}

// --- A line (the weak-coupling path of LineSolver) ------------------------------------------------------

struct Rig {
  BuiltLine built;
  StillWater water;
  TopMotion top;
  std::unique_ptr<LineSolver> solver;
};

// The deep-water taut leg (20 m elements: 143 free nodes, the case study's line size) with a 2 m / 12 s
// heave at the top, ramped over 10 s.
std::unique_ptr<Rig> MakeHeaveRig(bool twisted) {
  Scenario sc = test::DeepWaterTautScenario(20.0);
  sc.analysis.ramp_s = 10.0;
  SinusoidSpec heave;
  heave.dof = MotionDof::kZ;
  heave.amplitude_m = 2.0;
  heave.period_s = 12.0;
  sc.lines[0].top_motion.sinusoids = {heave};
  sc.lines[0].top_motion.ramp = true;
  auto r = std::make_unique<Rig>();
  const LineSpec& ls = sc.lines.at(0);
  r->built = BuildLine(sc, ls);
  r->top = TopMotion(ls.top_motion, ls.top, sc.analysis.ramp_s);
  r->solver = std::make_unique<LineSolver>(r->built.model, &r->water, &r->top, LoadSchedule{});
  r->solver->SetTwistedLu(twisted);
  r->solver->SetPositions(r->built.x0);
  return r;
}

// Two integrations of the same line differing only in the block LU: each step's Newton iteration stops
// when the increment's max-norm is below displacement_tolerance_m (1e-6 m) and the residual below its
// tolerance, so each converged state lies within about that tolerance of the exact step solution
// (Newton contracts quadratically near the solution, so typically far closer). The two states then
// differ by at most twice that; HHT(-0.1) is dissipative, so step-to-step propagation does not amplify
// the difference. kLineAgreement_m = 2 * 1e-6 m; a wrong solve (an error well above round-off in the
// correction) would show as a failed step or a difference of the order of the motion (metres).
constexpr double kLineAgreement_m = 2e-6;

TEST(BlockTridiagonalTwistedLu, LineStepsMatchTheThomasLuWithinTheNewtonTolerance) {
  constexpr double kDt_s = 0.05;
  constexpr int kSteps = 400;  // 20 s: ramp and two heave periods
  auto twisted = MakeHeaveRig(true), thomas = MakeHeaveRig(false);
  ASSERT_TRUE(twisted->solver->UsesTwistedLu());
  ASSERT_FALSE(thomas->solver->UsesTwistedLu());
  Scenario sc = test::DeepWaterTautScenario(20.0);
  NewtonSettings newton = NewtonFromSpec(sc.analysis.newton);
  ASSERT_EQ(newton.displacement_tolerance, 1e-6);
  newton.keep_tangent = true;  // the case study's setting: most corrections reuse a factorisation
  newton.reuse_contraction = 0.1;
  for (Rig* r : {twisted.get(), thomas.get()}) {
    const LineStaticsResult st = r->solver->SolveStatics(sc.analysis.statics);
    ASSERT_TRUE(st.converged) << st.message;
    ASSERT_TRUE(r->solver->StartDynamics(NewmarkParams::Hht(-0.1), newton, 0.0));
  }
  double statics_diff = 0.0;
  for (std::size_t j = 0; j < twisted->solver->positions().size(); ++j)
    statics_diff = std::max(statics_diff,
                            (twisted->solver->positions()[j] - thomas->solver->positions()[j]).cwiseAbs().maxCoeff());
  EXPECT_LE(statics_diff, kLineAgreement_m);

  double max_diff = 0.0, max_force_rel = 0.0;
  long iterations_twisted = 0, iterations_thomas = 0;
  for (int k = 0; k < kSteps; ++k) {
    // The twisted run's time loop allocates nothing.
    g_allocations = 0;
    g_counting = true;
    const StepResult a = twisted->solver->Advance(kDt_s);
    g_counting = false;
    ASSERT_EQ(g_allocations.load(), 0) << "step " << k;
    const StepResult b = thomas->solver->Advance(kDt_s);
    ASSERT_TRUE(a.ok() && b.ok()) << "step " << k;
    iterations_twisted += a.iterations;
    iterations_thomas += b.iterations;
    const auto& xa = twisted->solver->positions();
    const auto& xb = thomas->solver->positions();
    for (std::size_t j = 0; j < xa.size(); ++j) max_diff = std::max(max_diff, (xa[j] - xb[j]).cwiseAbs().maxCoeff());
    const Vec3& fa = twisted->solver->top_force();
    const Vec3& fb = thomas->solver->top_force();
    max_force_rel = std::max(max_force_rel, (fa - fb).norm() / fb.norm());
  }
  std::printf("line: statics max |dx| = %.3e m; %d steps: max |dx| = %.3e m, max |dF_top| / |F_top| = %.3e, "
              "Newton iterations %ld (twisted) / %ld (Thomas)\n",
              statics_diff, kSteps, max_diff, max_force_rel, iterations_twisted, iterations_thomas);
  ::testing::Test::RecordProperty("max_position_difference_m", std::to_string(max_diff));
  EXPECT_LE(max_diff, kLineAgreement_m);
}

// One correction on a real line tangent (the last one the heave run assembled): the twisted solve
// against the Thomas LU and a dense LU of the same matrix.
TEST(BlockTridiagonalTwistedLu, LineTangentSolveMatchesDenseAndThomas) {
  auto rig = MakeHeaveRig(true);
  Scenario sc = test::DeepWaterTautScenario(20.0);
  ASSERT_TRUE(rig->solver->SolveStatics(sc.analysis.statics).converged);
  ASSERT_TRUE(rig->solver->StartDynamics(NewmarkParams::Hht(-0.1), NewtonFromSpec(sc.analysis.newton), 0.0));
  for (int k = 0; k < 40; ++k) ASSERT_TRUE(rig->solver->Advance(0.05).ok());
  const BlockTridiagonalMatrix<3>& a = rig->solver->tangent();
  const Dense dense = ToDense(a);
  Random rng(0x7a157008);
  const DenseVec b = RandomRhs(a.size(), rng);
  const Eigen::PartialPivLU<Dense> dense_lu(dense);
  const DenseVec x_ref = dense_lu.solve(b);
  const double cond = 1.0 / dense_lu.rcond();
  DenseVec x = b;
  rig->solver->Solve(x.data());  // the line's own (twisted) factorisation of that tangent
  Thomas thomas;
  ASSERT_TRUE(thomas.Factorize(a));
  DenseVec x_thomas = b;
  thomas.Solve(x_thomas.data());
  std::printf("line tangent: n = %d blocks, cond = %.3e, twisted vs dense %.3e, vs Thomas %.3e, Thomas vs "
              "dense %.3e\n",
              a.size(), cond, RelativeError(x, x_ref), RelativeError(x, x_thomas), RelativeError(x_thomas, x_ref));
  EXPECT_LE(RelativeError(x, x_ref), kForwardErrorFactor * kEps * cond);
  EXPECT_LE(RelativeError(x, x_thomas), 2.0 * kForwardErrorFactor * kEps * cond);
  EXPECT_LE(BackwardError(dense, x, b), kBackwardErrorFactor * kEps);
}

}  // namespace
}  // namespace fps::engine
