// Block-tridiagonal LU / LDL^T checked against Eigen's dense PartialPivLU on the same matrix.
#include "engine/solvers/block_tridiagonal.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <algorithm>
#include <bit>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <new>
#include <random>
#include <string>
#include <vector>

// Counts heap allocations so the "allocation-free after Reserve" promise is tested, not assumed.
// This test is its own executable, so replacing the global operators affects nothing else.
namespace {
std::atomic<long> g_allocations{0};
}  // namespace

// GCC 12 flags free() in a replaced operator delete as mismatched with the replaced operator new
// (-Wmismatched-new-delete false positive: both sides here are malloc/free).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void* operator new(std::size_t size, std::align_val_t align) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  const std::size_t a = static_cast<std::size_t>(align);
  if (void* p = std::aligned_alloc(a, (size + a - 1) / a * a)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop

namespace fps::engine {
namespace {

using Dense = Eigen::MatrixXd;
using DenseVec = Eigen::VectorXd;

constexpr double kEps = std::numeric_limits<double>::epsilon();

// Forward error ||x - x_dense|| / ||x_dense|| <= kForwardErrorFactor * eps * cond(A). Both solvers are
// backward stable on these classes (block diagonally dominant or SPD, Higham §13.1), so each error is
// a modest multiple of eps * cond; the factor also covers the dense reference's own error and Eigen's
// rcond() being an estimate. Measured: <= 0.3 eps cond. A wrong recurrence gives O(1) errors.
// Also used for LastPivot / condensed rhs against the dense Schur complement, with cond(A_II).
constexpr double kForwardErrorFactor = 10.0;
// Normwise backward error ||b - A x||_inf / (||A||_inf ||x||_inf + ||b||_inf) <= kBackwardErrorFactor
// * eps: no element growth for these classes, and each entry accumulates ~3B rounded products
// (typical error sqrt(3B) eps). Measured: <= 0.6 eps.
constexpr double kBackwardErrorFactor = 8.0;

constexpr int kSizes[] = {1, 2, 3, 17, 200};

// Fixed-seed generator with our own [lo, hi) mapping: std::uniform_real_distribution is
// implementation-defined, which would make the matrices (and failures) differ between standard libraries.
class Random {
 public:
  explicit Random(std::uint64_t seed) : engine_(seed) {}
  double Uniform(double lo, double hi) {
    const double u = static_cast<double>(engine_() >> 11) * 0x1.0p-53;  // [0, 1), 53 random bits
    return lo + (hi - lo) * u;
  }
  template <int B>
  Eigen::Matrix<double, B, B> Block(double lo = -1.0, double hi = 1.0) {
    Eigen::Matrix<double, B, B> m;
    for (int c = 0; c < B; ++c)
      for (int r = 0; r < B; ++r) m(r, c) = Uniform(lo, hi);
    return m;
  }
  template <int B>
  Eigen::Matrix<double, B, 1> Vector() {
    Eigen::Matrix<double, B, 1> v;
    for (int r = 0; r < B; ++r) v(r) = Uniform(-1.0, 1.0);
    return v;
  }

 private:
  std::mt19937_64 engine_;
};

// Nonsymmetric and strictly (pointwise) row diagonally dominant: like a dynamic Newton matrix whose
// mass/(beta dt^2) term dominates. Diagonal signs are random so dominance, not definiteness, is tested.
template <int B>
BlockTridiagonalMatrix<B> MakeDominantNonsymmetric(int n, Random& rng) {
  BlockTridiagonalMatrix<B> a;
  a.Resize(n);
  for (int i = 0; i < n; ++i) a.diag[i] = rng.Block<B>();
  for (int i = 0; i + 1 < n; ++i) {
    a.lower[i] = rng.Block<B>();
    a.upper[i] = rng.Block<B>();
  }
  for (int i = 0; i < n; ++i) {
    for (int r = 0; r < B; ++r) {
      double off = a.diag[i].row(r).cwiseAbs().sum() - std::abs(a.diag[i](r, r));
      if (i > 0) off += a.lower[i - 1].row(r).cwiseAbs().sum();
      if (i + 1 < n) off += a.upper[i].row(r).cwiseAbs().sum();
      const double sign = rng.Uniform(0.0, 1.0) < 0.5 ? -1.0 : 1.0;
      a.diag[i](r, r) = sign * (off + rng.Uniform(0.5, 1.5));
    }
  }
  return a;
}

// SPD and NOT diagonally dominant: A = G^T G + shift I with G block upper bidiagonal, so
//   A(i,i) = G_ii^T G_ii + G_{i-1,i}^T G_{i-1,i} + shift I,   A(i+1,i) = G_{i,i+1}^T G_ii.
// Both triangles are filled so the LU and the dense reference see the same matrix.
template <int B>
BlockTridiagonalMatrix<B> MakeSpd(int n, Random& rng) {
  using Block = Eigen::Matrix<double, B, B>;
  constexpr double kShift = 0.1;  // keeps cond(A) moderate (~1e2..1e3) while G^T G dominates
  std::vector<Block> g_diag(n), g_upper(n > 1 ? n - 1 : 0);
  for (int i = 0; i < n; ++i) g_diag[i] = rng.Block<B>() + 1.5 * Block::Identity();
  for (int i = 0; i + 1 < n; ++i) g_upper[i] = rng.Block<B>();
  BlockTridiagonalMatrix<B> a;
  a.Resize(n);
  for (int i = 0; i < n; ++i) {
    a.diag[i] = g_diag[i].transpose() * g_diag[i] + kShift * Block::Identity();
    if (i > 0) a.diag[i] += g_upper[i - 1].transpose() * g_upper[i - 1];
    a.diag[i] = (0.5 * (a.diag[i] + a.diag[i].transpose())).eval();
  }
  for (int i = 0; i + 1 < n; ++i) {
    a.lower[i] = g_upper[i].transpose() * g_diag[i];
    a.upper[i] = a.lower[i].transpose();
  }
  return a;
}

template <int B>
Dense ToDense(const BlockTridiagonalMatrix<B>& a) {
  const int n = a.size();
  Dense d = Dense::Zero(B * n, B * n);
  for (int i = 0; i < n; ++i) d.block<B, B>(B * i, B * i) = a.diag[i];
  for (int i = 0; i + 1 < n; ++i) {
    d.block<B, B>(B * (i + 1), B * i) = a.lower[i];
    d.block<B, B>(B * i, B * (i + 1)) = a.upper[i];
  }
  return d;
}

template <int B>
DenseVec RandomRhs(int n, Random& rng) {
  DenseVec b(B * n);
  for (int i = 0; i < B * n; ++i) b(i) = rng.Uniform(-1.0, 1.0);
  return b;
}

double RelativeError(const DenseVec& x, const DenseVec& ref) { return (x - ref).norm() / ref.norm(); }

double BackwardError(const Dense& a, const DenseVec& x, const DenseVec& b) {
  const double norm_a = a.cwiseAbs().rowwise().sum().maxCoeff();
  return (b - a * x).lpNorm<Eigen::Infinity>() /
         (norm_a * x.lpNorm<Eigen::Infinity>() + b.lpNorm<Eigen::Infinity>());
}

// Dense S = A_nn - A_nI A_II^{-1} A_In and g = b_n - A_nI A_II^{-1} b_I, plus cond(A_II) for the tolerance.
struct DenseCondensation {
  Dense s;
  DenseVec g;
  double cond_interior = 1.0;
};

template <int B>
DenseCondensation Condense(const Dense& a, const DenseVec& b) {
  const int m = static_cast<int>(a.rows()) - B;
  DenseCondensation out;
  out.s = a.bottomRightCorner(B, B);
  out.g = b.tail(B);
  if (m > 0) {
    Eigen::PartialPivLU<Dense> lu(a.topLeftCorner(m, m));
    out.s -= a.bottomLeftCorner(B, m) * lu.solve(Dense(a.topRightCorner(m, B)));
    out.g -= a.bottomLeftCorner(B, m) * lu.solve(DenseVec(b.head(m)));
    out.cond_interior = 1.0 / lu.rcond();
  }
  return out;
}

enum class MatrixKind { kDominantNonsymmetric, kSpd };

template <class Solver>
BlockTridiagonalMatrix<Solver::kBlockSize> MakeMatrix(MatrixKind kind, int n, Random& rng) {
  constexpr int B = Solver::kBlockSize;
  return kind == MatrixKind::kSpd ? MakeSpd<B>(n, rng) : MakeDominantNonsymmetric<B>(n, rng);
}

// Runs every dense comparison for one matrix.
template <class Solver>
void CheckAgainstDense(const BlockTridiagonalMatrix<Solver::kBlockSize>& a, Random& rng) {
  constexpr int B = Solver::kBlockSize;
  const int n = a.size();
  const Dense dense = ToDense(a);
  const DenseVec b = RandomRhs<B>(n, rng);
  const Eigen::PartialPivLU<Dense> dense_lu(dense);
  const DenseVec x_ref = dense_lu.solve(b);
  const double cond = 1.0 / dense_lu.rcond();

  Solver solver;
  solver.Reserve(n);
  ASSERT_TRUE(solver.Factorize(a)) << "failed_block=" << solver.failed_block();
  EXPECT_EQ(solver.failed_block(), -1);

  DenseVec x = b;
  solver.Solve(x.data());
  EXPECT_LE(RelativeError(x, x_ref), kForwardErrorFactor * kEps * cond) << "cond=" << cond;
  EXPECT_LE(BackwardError(dense, x, b), kBackwardErrorFactor * kEps);

  const DenseCondensation ref = Condense<B>(dense, b);
  const double s_tol = kForwardErrorFactor * kEps * ref.cond_interior;
  EXPECT_LE((solver.LastPivot() - ref.s).norm() / ref.s.norm(), s_tol);

  DenseVec y = b;
  solver.ForwardSubstitute(y.data());
  EXPECT_LE((y.tail(B) - ref.g).norm() / ref.g.norm(), s_tol);

  // Forward + back must be exactly Solve (same operations in the same order).
  solver.BackSubstitute(y.data());
  EXPECT_EQ(y, x);

  // Condensation round trip: solve S x_n = g densely, hand x_n back, recover the interior.
  DenseVec z = b;
  solver.ForwardSubstitute(z.data());
  z.tail(B) = solver.LastPivot().partialPivLu().solve(Eigen::Matrix<double, B, 1>(z.tail(B)));
  solver.BackSubstituteFromLast(z.data());
  EXPECT_LE(RelativeError(z, x_ref), kForwardErrorFactor * kEps * cond);
}

template <class Solver>
class BlockTridiagonalSolverTest : public ::testing::Test {};
template <class Solver>
class BlockTridiagonalLuTest : public ::testing::Test {};

using AllSolvers = ::testing::Types<BlockTridiagonalLu<3>, BlockTridiagonalLu<6>,
                                    BlockTridiagonalLdlt<3>, BlockTridiagonalLdlt<6>>;
using LuSolvers = ::testing::Types<BlockTridiagonalLu<3>, BlockTridiagonalLu<6>>;
TYPED_TEST_SUITE(BlockTridiagonalSolverTest, AllSolvers);
TYPED_TEST_SUITE(BlockTridiagonalLuTest, LuSolvers);

TYPED_TEST(BlockTridiagonalSolverTest, SpdMatchesDense) {
  Random rng(0x5eed0001 + TypeParam::kBlockSize);
  for (int n : kSizes) {
    SCOPED_TRACE(::testing::Message() << "n=" << n);
    CheckAgainstDense<TypeParam>(MakeMatrix<TypeParam>(MatrixKind::kSpd, n, rng), rng);
  }
}

TYPED_TEST(BlockTridiagonalLuTest, DominantNonsymmetricMatchesDense) {
  Random rng(0x5eed0002 + TypeParam::kBlockSize);
  for (int n : kSizes) {
    SCOPED_TRACE(::testing::Message() << "n=" << n);
    CheckAgainstDense<TypeParam>(MakeMatrix<TypeParam>(MatrixKind::kDominantNonsymmetric, n, rng),
                                 rng);
  }
}

TYPED_TEST(BlockTridiagonalSolverTest, MultiplyMatchesDense) {
  constexpr int B = TypeParam::kBlockSize;
  // Each entry of y is a sum of 3B products, so it is within 3B eps of the dense result (same terms,
  // possibly another order) relative to sum |a_ij x_j|; measured against the norms for simplicity.
  constexpr double kMultiplyTolFactor = 3.0 * B;
  Random rng(0x5eed0003 + B);
  for (int n : kSizes) {
    SCOPED_TRACE(::testing::Message() << "n=" << n);
    const auto a = MakeDominantNonsymmetric<B>(n, rng);
    const DenseVec x = RandomRhs<B>(n, rng);
    DenseVec y(B * n);
    a.Multiply(x.data(), y.data());
    const Dense dense = ToDense(a);
    const DenseVec y_ref = dense * x;
    const DenseVec bound = dense.cwiseAbs() * x.cwiseAbs();
    for (int i = 0; i < B * n; ++i) EXPECT_LE(std::abs(y(i) - y_ref(i)), kMultiplyTolFactor * kEps * bound(i));
  }
}

// Builds an SPD matrix (valid for both solvers) whose pivot D_k is exactly rank-deficient in exact
// arithmetic: diag[k] = lower[k-1] D_{k-1}^{-1} lower[k-1]^T + R, R symmetric of rank B-1, with D_{k-1}
// from the dense Schur complement. Rounding leaves rcond(D_k) ~ eps * O(10), far below 1e3 eps.
template <int B>
BlockTridiagonalMatrix<B> MakeSingularPivot(int n, int k, Random& rng) {
  using Block = Eigen::Matrix<double, B, B>;
  BlockTridiagonalMatrix<B> a = MakeSpd<B>(n, rng);
  Block r = Block::Zero();
  for (int j = 0; j + 1 < B; ++j) {
    const Eigen::Matrix<double, B, 1> v = rng.Vector<B>();
    r += v * v.transpose();
  }
  if (k == 0) {
    a.diag[0] = r;
    return a;
  }
  const Dense dense = ToDense(a);
  const int m = B * (k - 1);  // D_{k-1} = Schur complement of blocks 0..k-2 onto block k-1
  Dense d_prev = dense.block(m, m, B, B);
  if (m > 0) {
    d_prev -= dense.block(m, 0, B, m) *
              Eigen::PartialPivLU<Dense>(dense.topLeftCorner(m, m)).solve(Dense(dense.block(0, m, m, B)));
  }
  const Block d = Block(d_prev);
  const Block coupling = a.lower[k - 1] * d.inverse() * a.lower[k - 1].transpose();
  a.diag[k] = (0.5 * (coupling + coupling.transpose())).eval() + r;
  return a;
}

TYPED_TEST(BlockTridiagonalSolverTest, SingularPivotIsReportedAtItsBlock) {
  constexpr int B = TypeParam::kBlockSize;
  constexpr int kN = 17;
  Random rng(0x5eed0004 + B);
  for (int k : {0, 1, 9, kN - 1}) {
    SCOPED_TRACE(::testing::Message() << "k=" << k);
    const auto a = MakeSingularPivot<B>(kN, k, rng);
    TypeParam solver;
    solver.Reserve(kN);
    EXPECT_FALSE(solver.Factorize(a));
    EXPECT_EQ(solver.failed_block(), k);
  }
}

TYPED_TEST(BlockTridiagonalSolverTest, NonFiniteEntryIsReported) {
  constexpr int B = TypeParam::kBlockSize;
  constexpr int kN = 17;
  constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
  constexpr double kInf = std::numeric_limits<double>::infinity();
  Random rng(0x5eed0005 + B);
  auto a = MakeSpd<B>(kN, rng);
  TypeParam solver;
  solver.Reserve(kN);
  ASSERT_TRUE(solver.Factorize(a));

  // A bad diagonal entry fails its own pivot.
  auto bad_diag = a;
  bad_diag.diag[5](1, 2) = kNan;
  EXPECT_FALSE(solver.Factorize(bad_diag));
  EXPECT_EQ(solver.failed_block(), 5);

  // A bad coupling block A(6,5) first reaches pivot D_6.
  auto bad_lower = a;
  bad_lower.lower[5](0, B - 1) = kNan;
  bad_lower.upper[5](B - 1, 0) = kNan;
  EXPECT_FALSE(solver.Factorize(bad_lower));
  EXPECT_EQ(solver.failed_block(), 6);

  auto inf_last = a;
  inf_last.diag[kN - 1](0, 0) = kInf;
  EXPECT_FALSE(solver.Factorize(inf_last));
  EXPECT_EQ(solver.failed_block(), kN - 1);

  // The solver recovers: a good matrix factorises again and clears failed_block.
  EXPECT_TRUE(solver.Factorize(a));
  EXPECT_EQ(solver.failed_block(), -1);
}

TYPED_TEST(BlockTridiagonalSolverTest, FactorizeAndSolveDoNotAllocateAfterReserve) {
  constexpr int B = TypeParam::kBlockSize;
  constexpr int kN = 130;
  Random rng(0x5eed0006 + B);
  auto a = MakeSpd<B>(kN, rng);
  std::vector<double> b(B * kN, 1.0);
  std::vector<double> y(B * kN, 0.0);
  TypeParam solver;
  solver.Reserve(kN);
  const long start = g_allocations.load();
  ASSERT_TRUE(solver.Factorize(a));
  solver.Solve(b.data());
  solver.ForwardSubstitute(b.data());
  solver.BackSubstitute(b.data());
  a.Multiply(b.data(), y.data());
  a.SetZero();
  a.diag[0].setIdentity();
  EXPECT_FALSE(solver.Factorize(a));  // refactorising (here: failing at D_1) reuses the storage
  EXPECT_EQ(g_allocations.load() - start, 0);
}


// --- The factorisation of docs/performance.md §11 (no stored L_i, hand-written B = 3 pivots) ---------

// The solution and the condensation contract of engine/coupling/strong_coupling.cc against dense
// references, on block diagonally dominant matrices (the dynamic tangent) at the sizes the brief of §11
// names: n = 1, 2, 3 (edge cases of the sweeps) and 130 (a typical line). Tolerances as in
// CheckAgainstDense (kForwardErrorFactor * eps * cond); the measured worst ratio error / (eps * cond)
// is recorded as a test property (--gtest_output=xml shows it).
template <class Solver>
void CheckSolutionAndContract(const BlockTridiagonalMatrix<Solver::kBlockSize>& a, Random& rng,
                              double& worst_ratio) {
  constexpr int B = Solver::kBlockSize;
  const int n = a.size();
  const Dense dense = ToDense(a);
  const DenseVec b = RandomRhs<B>(n, rng);
  const Eigen::PartialPivLU<Dense> dense_lu(dense);
  const DenseVec x_ref = dense_lu.solve(b);
  const double cond = 1.0 / dense_lu.rcond();

  Solver solver;
  solver.Reserve(n);
  ASSERT_TRUE(solver.Factorize(a)) << "failed_block=" << solver.failed_block();

  DenseVec x = b;
  solver.Solve(x.data());
  const double solve_error = RelativeError(x, x_ref);
  EXPECT_LE(solve_error, kForwardErrorFactor * kEps * cond) << "cond=" << cond;
  worst_ratio = std::max(worst_ratio, solve_error / (kEps * cond));

  // ForwardSubstitute: last block = g = b_n - A_nI A_II^{-1} b_I; LastPivot = S.
  const DenseCondensation ref = Condense<B>(dense, b);
  const double s_tol = kForwardErrorFactor * kEps * ref.cond_interior;
  DenseVec e = b;
  solver.ForwardSubstitute(e.data());
  EXPECT_LE((e.tail(B) - ref.g).norm() / ref.g.norm(), s_tol);
  EXPECT_LE((solver.LastPivot() - ref.s).norm() / ref.s.norm(), s_tol);

  // BackSubstituteFromLast with the DENSE solution's last block (not the solver's own) reproduces
  // the dense solution: the interior blocks depend on x_{n-1} exactly as A prescribes.
  e.tail(B) = x_ref.tail(B);
  const long allocations = g_allocations.load();
  solver.BackSubstituteFromLast(e.data());
  EXPECT_EQ(g_allocations.load() - allocations, 0);
  const double contract_error = RelativeError(e, x_ref);
  EXPECT_LE(contract_error, kForwardErrorFactor * kEps * cond) << "cond=" << cond;
  worst_ratio = std::max(worst_ratio, contract_error / (kEps * cond));
}

TYPED_TEST(BlockTridiagonalLuTest, SolutionAndCondensationContractMatchDense) {
  constexpr int B = TypeParam::kBlockSize;
  Random rng(0x5eed0007 + B);
  double worst_ratio = 0.0;
  for (int n : {1, 2, 3, 130}) {
    for (int repeat = 0; repeat < 3; ++repeat) {
      SCOPED_TRACE(::testing::Message() << "n=" << n << " repeat=" << repeat);
      CheckSolutionAndContract<TypeParam>(MakeDominantNonsymmetric<B>(n, rng), rng, worst_ratio);
    }
  }
  ::testing::Test::RecordProperty("worst_error_over_eps_cond", std::to_string(worst_ratio));
}

TYPED_TEST(BlockTridiagonalSolverTest, SpdSolutionAndCondensationContractMatchDense) {
  constexpr int B = TypeParam::kBlockSize;
  Random rng(0x5eed0008 + B);
  double worst_ratio = 0.0;
  for (int n : {1, 2, 3, 130}) {
    SCOPED_TRACE(::testing::Message() << "n=" << n);
    CheckSolutionAndContract<TypeParam>(MakeSpd<B>(n, rng), rng, worst_ratio);
  }
  ::testing::Test::RecordProperty("worst_error_over_eps_cond", std::to_string(worst_ratio));
}

// The coupled-top case (FrameLineSolver with top_coupled_): only the last pivot is singular, Factorize
// reports failed_block() == n-1, and LastPivot / ForwardSubstitute / BackSubstituteFromLast still give
// the dense condensation (S itself is singular, so the last block comes from the dense solution of a
// regularised system that shares the interior blocks).
TYPED_TEST(BlockTridiagonalSolverTest, CondensationValidWhenOnlyTheLastPivotFails) {
  constexpr int B = TypeParam::kBlockSize;
  constexpr int kN = 17;
  Random rng(0x5eed0009 + B);
  const auto a = MakeSingularPivot<B>(kN, kN - 1, rng);
  TypeParam solver;
  solver.Reserve(kN);
  EXPECT_FALSE(solver.Factorize(a));
  ASSERT_EQ(solver.failed_block(), kN - 1);

  const Dense dense = ToDense(a);
  const DenseVec b = RandomRhs<B>(kN, rng);
  const DenseCondensation ref = Condense<B>(dense, b);
  const double s_tol = kForwardErrorFactor * kEps * ref.cond_interior;
  EXPECT_LE((solver.LastPivot() - ref.s).norm() / ref.s.norm(), s_tol);
  DenseVec e = b;
  solver.ForwardSubstitute(e.data());
  EXPECT_LE((e.tail(B) - ref.g).norm() / ref.g.norm(), s_tol);

  // Adding I to the last diagonal block changes only S (to S + I), not the interior elimination.
  Dense regularised = dense;
  regularised.bottomRightCorner(B, B) += Dense::Identity(B, B);
  const Eigen::PartialPivLU<Dense> dense_lu(regularised);
  const DenseVec x_ref = dense_lu.solve(b);
  e.tail(B) = x_ref.tail(B);
  solver.BackSubstituteFromLast(e.data());
  EXPECT_LE(RelativeError(e, x_ref), kForwardErrorFactor * kEps / dense_lu.rcond());
}

// A badly conditioned (not singular) pivot at block k: R with eigenvalues 1, ..., 1, delta in a random
// orthonormal basis placed as in MakeSingularPivot, so D_k = R + O(eps) and rcond(D_k) ~ delta. With
// min_pivot_rcond = 1e-6 (far above the rounding in D_k): delta = 1e-8 is rejected at k, 1e-4 accepted.
template <int B>
BlockTridiagonalMatrix<B> MakeIllConditionedPivot(int n, int k, double delta, Random& rng) {
  using Block = Eigen::Matrix<double, B, B>;
  BlockTridiagonalMatrix<B> a = MakeSpd<B>(n, rng);
  const Eigen::HouseholderQR<Block> qr(rng.Block<B>());
  const Block q = qr.householderQ();
  Eigen::Matrix<double, B, 1> eig = Eigen::Matrix<double, B, 1>::Ones();
  eig(B - 1) = delta;
  const Block r = q * eig.asDiagonal() * q.transpose();
  Block coupling = Block::Zero();
  if (k > 0) {
    const Dense dense = ToDense(a);
    const int m = B * (k - 1);
    Dense d_prev = dense.block(m, m, B, B);
    if (m > 0) {
      d_prev -= dense.block(m, 0, B, m) *
                Eigen::PartialPivLU<Dense>(dense.topLeftCorner(m, m)).solve(Dense(dense.block(0, m, m, B)));
    }
    coupling = a.lower[k - 1] * Block(d_prev).inverse() * a.lower[k - 1].transpose();
  }
  a.diag[k] = (0.5 * (coupling + coupling.transpose() + r + r.transpose())).eval();
  return a;
}

TYPED_TEST(BlockTridiagonalSolverTest, IllConditionedPivotIsReportedAtItsBlock) {
  constexpr int B = TypeParam::kBlockSize;
  constexpr int kN = 17;
  BlockTridiagonalParams params;
  params.min_pivot_rcond = 1e-6;
  Random rng(0x5eed000a + B);
  for (int k : {0, 1, 9, kN - 1}) {
    SCOPED_TRACE(::testing::Message() << "k=" << k);
    TypeParam solver(params);
    solver.Reserve(kN);
    EXPECT_FALSE(solver.Factorize(MakeIllConditionedPivot<B>(kN, k, 1e-8, rng)));
    EXPECT_EQ(solver.failed_block(), k);
    EXPECT_TRUE(solver.Factorize(MakeIllConditionedPivot<B>(kN, k, 1e-4, rng)));
    EXPECT_EQ(solver.failed_block(), -1);
  }
}

// The hand-written 3x3 inverse and its acceptance test. The inverse is checked against the inverse of
// the same (double) matrix computed in long double (64-bit significand: its own error is ~2^-64 cond,
// negligible); Eigen's double inverse(), the previous implementation, is measured the same way so the
// two accuracies can be compared (both recorded as properties). rcond against Eigen's 1-norms.
TEST(InvertPivot3Test, MatchesLongDoubleInverseAndEigenRcond) {
  // Inverse: adjugate / determinant errs by a modest multiple of eps * cond relative to ||D^{-1}||_F
  // (cond in the 1-norm; each cofactor is a rounded 2x2 determinant, the determinant a rounded dot
  // product of them). Measured over these 200 matrices: 12.6 for InvertPivot3 and 10.4 for Eigen's
  // inverse() (the implementation it replaces), i.e. the same accuracy; 30 leaves room for other seeds,
  // while a wrong cofactor or sign gives errors of order ||D^{-1}||, i.e. 1/(eps cond) times more.
  constexpr double kInverseTolFactor = 30.0;
  // rcond: the acceptance threshold is placed this relative distance below / above the reference
  // rcond. Both rconds come from inverses whose entries agree to c * eps * cond with c modest (<= 100),
  // i.e. <= 2.2e-8 relative for the cond <= 1e6 used below; 1e-6 is 45 times that. (At cond = 1e8 the
  // two rconds already differ by more than 1e-6: a threshold that close to rcond is round-off.)
  constexpr double kThresholdMargin = 1e-6;
  using Mat = Eigen::Matrix3d;
  using MatL = Eigen::Matrix<long double, 3, 3>;
  Random rng(0x5eed000b);
  double worst_new = 0.0, worst_eigen = 0.0;
  for (int trial = 0; trial < 200; ++trial) {
    // Random matrices with singular values 1, sqrt(s_min), s_min, s_min = 10^-(trial % 7): cond <= 1e6.
    const Mat u = Eigen::HouseholderQR<Mat>(rng.Block<3>()).householderQ();
    const Mat v = Eigen::HouseholderQR<Mat>(rng.Block<3>()).householderQ();
    const double s_min = std::pow(10.0, -(trial % 7));
    const Mat d = rng.Uniform(0.1, 1e3) * (u * Eigen::Vector3d(1.0, std::sqrt(s_min), s_min).asDiagonal() * v);
    const MatL exact_l = Eigen::PartialPivLU<MatL>(d.cast<long double>()).inverse();
    const Mat exact = exact_l.cast<double>();
    const Mat eigen_inv = d.inverse();
    const double ref_rcond = 1.0 / (d.cwiseAbs().colwise().sum().maxCoeff() *
                                    eigen_inv.cwiseAbs().colwise().sum().maxCoeff());
    Mat inv;
    ASSERT_TRUE(block_tridiagonal_detail::InvertPivot<3>(d, ref_rcond * (1.0 - kThresholdMargin), inv))
        << "trial=" << trial << " rcond=" << ref_rcond;
    EXPECT_FALSE(block_tridiagonal_detail::InvertPivot<3>(d, ref_rcond * (1.0 + kThresholdMargin), inv))
        << "trial=" << trial;
    const double unit = kEps / ref_rcond * exact.norm();
    const double err = (inv - exact).norm();
    EXPECT_LE(err, kInverseTolFactor * unit) << "trial=" << trial;
    worst_new = std::max(worst_new, err / unit);
    worst_eigen = std::max(worst_eigen, (eigen_inv - exact).norm() / unit);
  }
  ::testing::Test::RecordProperty("worst_inverse_error_over_eps_cond", std::to_string(worst_new));
  ::testing::Test::RecordProperty("eigen_worst_inverse_error_over_eps_cond", std::to_string(worst_eigen));
}

TEST(InvertPivot3Test, RejectsSingularAndNonFiniteEvenWithoutConditioningTest) {
  constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
  constexpr double kInf = std::numeric_limits<double>::infinity();
  Eigen::Matrix3d inv;
  // min_rcond = 0 disables only the conditioning test: exactly singular and non-finite pivots fail.
  EXPECT_FALSE(block_tridiagonal_detail::InvertPivot<3>(Eigen::Matrix3d::Zero(), 0.0, inv));
  Eigen::Matrix3d rank2 = Eigen::Matrix3d::Identity();
  rank2(2, 2) = 0.0;
  EXPECT_FALSE(block_tridiagonal_detail::InvertPivot<3>(rank2, 0.0, inv));
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      for (double bad : {kNan, kInf, -kInf}) {
        Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
        d(r, c) = bad;
        EXPECT_FALSE(block_tridiagonal_detail::InvertPivot<3>(d, 0.0, inv)) << r << "," << c << " " << bad;
      }
    }
  }
  // A NaN threshold fails too (the test is written so that NaN never passes).
  EXPECT_FALSE(block_tridiagonal_detail::InvertPivot<3>(Eigen::Matrix3d::Identity(), kNan, inv));
  EXPECT_TRUE(block_tridiagonal_detail::InvertPivot<3>(Eigen::Matrix3d::Identity(), 1.0, inv));
  EXPECT_EQ(inv, Eigen::Matrix3d::Identity());
}

// FactorizeFrom(a', k) after a kept factorisation of a, where a' differs from a in its diagonal
// blocks from k on (a seabed touchdown's change, symmetric, at one or several nodes) and in
// lower[k-1] (the block of row k): the same bits as a fresh Factorize(a') in the solution, in the
// last pivot and in a second solve; for every k, and repeatedly (each FactorizeFrom keeps its
// pivots for the next). With a change before k it must differ (the check can fail), and without
// kept pivots it refuses.
TEST(BlockTridiagonalLdltFrom, SameBitsAsAFreshFactorisation) {
  Random rng(20261215);
  constexpr int n = 23;
  const BlockTridiagonalMatrix<3> a0 = MakeSpd<3>(n, rng);
  const DenseVec b = RandomRhs<3>(n, rng);
  auto same = [](const DenseVec& x, const DenseVec& y) {
    for (int i = 0; i < x.size(); ++i)
      if (std::bit_cast<std::uint64_t>(x(i)) != std::bit_cast<std::uint64_t>(y(i))) return false;
    return true;
  };
  BlockTridiagonalLdlt<3> kept;
  kept.SetKeepPivots(true);
  BlockTridiagonalMatrix<3> a = a0;
  ASSERT_TRUE(kept.Factorize(a));
  int checked = 0;
  for (int round = 0; round < 3; ++round) {
    for (int k = 0; k < n; ++k) {
      Eigen::Matrix3d dk = Eigen::Matrix3d::Zero();
      dk(2, 2) = rng.Uniform(0.0, 2.0);
      a.diag[k] += dk;
      if (k + 2 < n) a.diag[k + 2](2, 2) += 0.5 * dk(2, 2);  // a second node further on
      if (k >= 1 && round == 2) {
        a.lower[k - 1](0, 1) += 1e-3;
        a.upper[k - 1] = a.lower[k - 1].transpose();
      }
      ASSERT_TRUE(kept.FactorizeFrom(a, k)) << "k " << k;
      BlockTridiagonalLdlt<3> fresh;
      ASSERT_TRUE(fresh.Factorize(a));
      DenseVec x1 = b, x2 = b;
      kept.Solve(x1.data());
      fresh.Solve(x2.data());
      EXPECT_TRUE(same(x1, x2)) << "round " << round << " k " << k;
      EXPECT_EQ(kept.LastPivot(), fresh.LastPivot()) << "k " << k;
      ++checked;
    }
  }
  EXPECT_EQ(checked, 3 * n);
  // A change before k is not seen: the factor is then not that of the matrix given.
  a.diag[3](1, 1) += 0.5;
  ASSERT_TRUE(kept.FactorizeFrom(a, 10));
  BlockTridiagonalLdlt<3> fresh;
  ASSERT_TRUE(fresh.Factorize(a));
  DenseVec x1 = b, x2 = b;
  kept.Solve(x1.data());
  fresh.Solve(x2.data());
  EXPECT_FALSE(same(x1, x2));
  BlockTridiagonalLdlt<3> plain;
  ASSERT_TRUE(plain.Factorize(a));
  EXPECT_THROW(plain.FactorizeFrom(a, 5), std::exception);
}

}  // namespace
}  // namespace fps::engine
