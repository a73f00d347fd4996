// CholmodSolver's LDLᵀ factor (SparseFactor::kLdlt, docs/performance.md §25) against a dense solve of
// its own DenseMatrix() and against its LLᵀ factor, for the natural and AMD orderings, on a matrix
// shaped like the strongly coupled system (banded "lines" of 3×3 blocks joined through their last
// block to a dense 6-DOF "hull" border); rcond() is the LLᵀ's; a pivot that is not positive (which
// CHOLMOD's LDLᵀ itself accepts) is reported as not positive definite at the caller's DOF.
#include "engine/solvers/cholmod_solver.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/LU>
#include <Eigen/QR>

#include "tests/support/cholmod_allocation_counter.h"

namespace fps::engine {
namespace {

// `lines` bands of `band` DOFs (3×3 blocks, tridiagonal in blocks), the last block of each coupled
// to 6 border DOFs; diagonal = the row's absolute sum + [0.25, 0.75): SPD, cond ~ 1e2–1e3.
struct Arrow {
  int n = 0;
  std::vector<int> col_ptr, row_index;  // upper triangle, CSC
  Eigen::MatrixXd a;
};

Arrow MakeArrow(int lines, int band, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Arrow m;
  const int border = lines * band;
  m.n = border + 6;
  m.a = Eigen::MatrixXd::Zero(m.n, m.n);
  auto sym = [&](int i, int j) {
    const double x = u(rng);
    m.a(i, j) = m.a(j, i) = x;
  };
  for (int l = 0; l < lines; ++l) {
    const int o = l * band;
    for (int i = 0; i < band; ++i) {
      const int block_end = std::min(band, 3 * (i / 3 + 2));  // own block and the next one
      for (int j = i + 1; j < block_end; ++j) sym(o + i, o + j);
    }
    for (int i = band - 3; i < band; ++i)
      for (int h = 0; h < 6; ++h) sym(o + i, border + h);
  }
  for (int h = 0; h < 6; ++h)
    for (int g = h + 1; g < 6; ++g) sym(border + h, border + g);
  for (int i = 0; i < m.n; ++i) m.a(i, i) = m.a.row(i).cwiseAbs().sum() + 0.5 + 0.25 * u(rng);
  m.col_ptr.push_back(0);
  for (int j = 0; j < m.n; ++j) {
    for (int i = 0; i <= j; ++i)
      if (i == j || m.a(i, j) != 0.0) m.row_index.push_back(i);
    m.col_ptr.push_back(static_cast<int>(m.row_index.size()));
  }
  return m;
}

void Load(const Arrow& m, CholmodSolver* s) {
  double* x = s->values();
  for (int j = 0; j < m.n; ++j)
    for (int k = m.col_ptr[j]; k < m.col_ptr[j + 1]; ++k) x[k] = m.a(m.row_index[k], j);
}

// Forward error of a backward-stable solve: ≤ c · cond₁(A) · eps with c modest; c = 100 leaves room
// for the dense reference's own error and for cond₁ from Eigen's estimate. A wrong factor (a
// dropped update, a wrong permutation) gives O(1).
constexpr double kForwardErrorFactor = 100.0;
constexpr double kEps = 2.220446049250313e-16;

TEST(CholmodLdlt, SolvesLikeTheDenseMatrixAndTheLltFactor) {
  const Arrow m = MakeArrow(6, 27, 25);
  const Eigen::PartialPivLU<Eigen::MatrixXd> dense_lu(m.a);
  const double cond = 1.0 / dense_lu.rcond();
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::VectorXd b(m.n);
  for (int i = 0; i < m.n; ++i) b(i) = u(rng);
  for (SparseOrdering o : {SparseOrdering::kNatural, SparseOrdering::kAmd}) {
    CholmodSolver ldlt, llt;
    ldlt.Analyze(m.n, m.col_ptr, m.row_index, o, SparseFactor::kLdlt);
    llt.Analyze(m.n, m.col_ptr, m.row_index, o, SparseFactor::kLlt);
    EXPECT_EQ(ldlt.factor(), SparseFactor::kLdlt);
    Load(m, &ldlt);
    Load(m, &llt);
    EXPECT_EQ(ldlt.rcond(), 0.0) << "before a factorisation";
    ASSERT_TRUE(ldlt.Factorize()) << ToString(o) << ": " << ldlt.last_error();
    ASSERT_TRUE(llt.Factorize()) << ToString(o) << ": " << llt.last_error();
    // The reference: a dense LLᵀ of the matrix the solver holds.
    const Eigen::MatrixXd dense = ldlt.DenseMatrix();
    EXPECT_EQ((dense - m.a).cwiseAbs().maxCoeff(), 0.0);
    const Eigen::VectorXd want = dense.llt().solve(b);
    Eigen::VectorXd x = b, y = b;
    ldlt.Solve(x.data());
    llt.Solve(y.data());
    const double err = (x - want).lpNorm<Eigen::Infinity>() / want.lpNorm<Eigen::Infinity>();
    const double err_llt = (y - want).lpNorm<Eigen::Infinity>() / want.lpNorm<Eigen::Infinity>();
    std::printf("%s: cond1 %.3e, LDLᵀ forward error %.3e, LLᵀ %.3e (bound %.3e); factor nnz %.0f / %.0f\n",
                ToString(o), cond, err, err_llt, kForwardErrorFactor * kEps * cond, ldlt.factor_nnz(),
                llt.factor_nnz());
    EXPECT_LE(err, kForwardErrorFactor * kEps * cond) << ToString(o);
    EXPECT_LE((x - y).lpNorm<Eigen::Infinity>() / want.lpNorm<Eigen::Infinity>(), kForwardErrorFactor * kEps * cond);
    // Same pattern and elimination tree: the same factor nonzeros (diagonal included).
    EXPECT_EQ(ldlt.factor_nnz(), llt.factor_nnz()) << ToString(o);
    // rcond: min/max of D against (min/max of diag L)², D_kk = L_kk² up to round-off in the two
    // groupings of the same pivot (relative ~ n eps for these well-conditioned pivots): 1e-10 is far
    // above that and far below any real difference.
    EXPECT_GT(ldlt.rcond(), 0.0);
    EXPECT_NEAR(ldlt.rcond(), llt.rcond(), 1e-10 * llt.rcond()) << ToString(o);
    // Refactorising reuses the analysis and gives the same bits.
    ASSERT_TRUE(ldlt.Factorize());
    Eigen::VectorXd x2 = b;
    ldlt.Solve(x2.data());
    EXPECT_EQ((x2 - x).cwiseAbs().maxCoeff(), 0.0) << ToString(o);
  }
}

// The natural order (lines, then the border) eliminates each band from its first DOF: no fill beyond
// the pattern, so the factor has exactly the pattern's nonzeros.
TEST(CholmodLdlt, NaturalOrderOfTheArrowHasNoFill) {
  const Arrow m = MakeArrow(5, 21, 11);
  CholmodSolver s;
  s.Analyze(m.n, m.col_ptr, m.row_index, SparseOrdering::kNatural, SparseFactor::kLdlt);
  Load(m, &s);
  ASSERT_TRUE(s.Factorize()) << s.last_error();
  EXPECT_EQ(s.factor_nnz(), static_cast<double>(m.row_index.size()));
}

// An indefinite but nonsingular matrix: CHOLMOD's LDLᵀ would factorise it (it stops only at a zero
// pivot); Factorize must report it as LLᵀ does, at the same DOF in the caller's numbering, and the
// next good matrix must factorise again.
TEST(CholmodLdlt, NonPositivePivotIsNotPositiveDefinite) {
  Arrow m = MakeArrow(4, 12, 7);
  const int bad = 2 * 12 + 5;  // line 2, DOF 5
  const Eigen::MatrixXd good = m.a;
  m.a(bad, bad) = -50.0;
  ASSERT_GT(std::abs(Eigen::PartialPivLU<Eigen::MatrixXd>(m.a).determinant()), 0.0);
  for (SparseOrdering o : {SparseOrdering::kNatural, SparseOrdering::kAmd}) {
    for (SparseFactor f : {SparseFactor::kLdlt, SparseFactor::kLlt}) {
      CholmodSolver s;
      s.Analyze(m.n, m.col_ptr, m.row_index, o, f);
      Load(m, &s);
      ASSERT_FALSE(s.Factorize()) << ToString(o) << " " << ToString(f);
      EXPECT_EQ(s.rcond(), 0.0);
      EXPECT_NE(s.last_error().find("not positive definite at column " + std::to_string(bad)), std::string::npos)
          << ToString(o) << " " << ToString(f) << ": " << s.last_error();
      Arrow ok = m;
      ok.a = good;
      Load(ok, &s);
      EXPECT_TRUE(s.Factorize()) << ToString(o) << " " << ToString(f) << ": " << s.last_error();
      EXPECT_GT(s.rcond(), 0.0);
    }
  }
}

// UpdateBlocks (the global solver's seabed refresh, StcOptions::seabed_tangent_refresh): the factor
// of A modified by symmetric 3×3 blocks at nodes' DOFs must solve with A + Σ E ΔK Eᵀ as a fresh
// factorisation of that matrix does. The blocks are indefinite (each has an eigenvalue of each
// sign, so both CHOLMOD's update and its downdate run), at nodes of every line and at the last
// node of a line (the one coupled to the border), scaled to 0.4 of the smallest diagonal entry so
// that A + ΔK stays positive definite. A dropped downdate or update, a block at the wrong rows or
// the wrong permutation gives an error of O(|ΔK| / |A|) ~ 1e-2, nine orders over the bound.
struct BlockSet {
  std::vector<int> first;
  std::vector<Eigen::Matrix3d> dK;
};

BlockSet IndefiniteBlocks(const Arrow& m, int lines, int band, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double scale = 0.4 * m.a.diagonal().minCoeff();
  BlockSet s;
  for (int l = 0; l < lines; ++l)
    for (int node : {1, band / 3 - 1}) {  // an inner node and the border-coupled last one
      Eigen::Matrix3d q = Eigen::Matrix3d::NullaryExpr([&](Eigen::Index, Eigen::Index) { return u(rng); });
      q = Eigen::HouseholderQR<Eigen::Matrix3d>(q).householderQ();  // orthonormal columns
      const Eigen::Vector3d lambda(scale * (0.5 + 0.5 * std::abs(u(rng))), -scale * (0.5 + 0.5 * std::abs(u(rng))),
                                   scale * u(rng));
      s.first.push_back(l * band + 3 * node);
      s.dK.push_back(q * lambda.asDiagonal() * q.transpose());
    }
  return s;
}

Eigen::MatrixXd WithBlocks(const Eigen::MatrixXd& a, const BlockSet& s) {
  Eigen::MatrixXd b = a;
  for (std::size_t k = 0; k < s.first.size(); ++k) b.block<3, 3>(s.first[k], s.first[k]) += s.dK[k];
  return b;
}

TEST(CholmodLdlt, BlockUpdatesSolveLikeAFreshFactorisation) {
  constexpr int kLines = 5, kBand = 24;
  const Arrow m = MakeArrow(kLines, kBand, 41);
  BlockSet blocks = IndefiniteBlocks(m, kLines, kBand, 5);
  // Give the blocks as an upper triangle only (what the caller must provide): UpdateBlocks reads no
  // more, so the lower one is garbage here.
  BlockSet upper = blocks;
  for (Eigen::Matrix3d& k : upper.dK) k.triangularView<Eigen::StrictlyLower>().setConstant(1e300);
  const Eigen::MatrixXd target = WithBlocks(m.a, blocks);
  const double cond = 1.0 / Eigen::PartialPivLU<Eigen::MatrixXd>(target).rcond();
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::VectorXd b(m.n);
  for (int i = 0; i < m.n; ++i) b(i) = u(rng);
  const Eigen::VectorXd want = target.llt().solve(b);
  const Eigen::VectorXd want_a = m.a.llt().solve(b);
  for (SparseOrdering o : {SparseOrdering::kNatural, SparseOrdering::kAmd}) {
    CholmodSolver s;
    s.Analyze(m.n, m.col_ptr, m.row_index, o, SparseFactor::kLdlt);
    Load(m, &s);
    ASSERT_TRUE(s.Factorize()) << s.last_error();
    const double nnz = s.factor_nnz();
    // In two calls (the second on the first's result), then solved.
    const int half = static_cast<int>(blocks.first.size()) / 2;
    ASSERT_TRUE(s.UpdateBlocks(half, upper.first.data(), upper.dK.data())) << s.last_error();
    ASSERT_TRUE(s.UpdateBlocks(static_cast<int>(blocks.first.size()) - half, upper.first.data() + half,
                               upper.dK.data() + half))
        << s.last_error();
    EXPECT_EQ(s.block_updates(), static_cast<long>(blocks.first.size()));
    EXPECT_EQ(s.factor_nnz(), nnz) << "the pattern must not change";
    Eigen::VectorXd x = b;
    s.Solve(x.data());
    const double err = (x - want).lpNorm<Eigen::Infinity>() / want.lpNorm<Eigen::Infinity>();
    const double moved = (want - want_a).lpNorm<Eigen::Infinity>() / want.lpNorm<Eigen::Infinity>();
    std::printf("%s: %zu blocks, cond1 %.3e, forward error %.3e (bound %.3e); the blocks move the solution by %.3e\n",
                ToString(o), blocks.first.size(), cond, err, kForwardErrorFactor * kEps * cond, moved);
    EXPECT_LE(err, kForwardErrorFactor * kEps * cond) << ToString(o);
    EXPECT_GT(moved, 1e6 * kForwardErrorFactor * kEps * cond) << "the blocks must matter";
    EXPECT_EQ((s.DenseMatrix() - m.a).cwiseAbs().maxCoeff(), 0.0) << "values() stay the factorised matrix";
    // Factorised again, the factor is A's.
    ASSERT_TRUE(s.Factorize()) << s.last_error();
    Eigen::VectorXd y = b;
    s.Solve(y.data());
    EXPECT_LE((y - want_a).lpNorm<Eigen::Infinity>() / want_a.lpNorm<Eigen::Infinity>(),
              kForwardErrorFactor * kEps / Eigen::PartialPivLU<Eigen::MatrixXd>(m.a).rcond());
  }
}

// A downdate that leaves the matrix indefinite is refused, the factor then needs Factorize, and
// after it blocks apply again.
TEST(CholmodLdlt, BlockUpdateToAnIndefiniteMatrixIsRefused) {
  const Arrow m = MakeArrow(3, 12, 13);
  CholmodSolver s;
  s.Analyze(m.n, m.col_ptr, m.row_index, SparseOrdering::kAmd, SparseFactor::kLdlt);
  Load(m, &s);
  ASSERT_TRUE(s.Factorize());
  const int first = 12 + 3;  // line 1, node 1
  const Eigen::Matrix3d minus = -2.0 * m.a.block<3, 3>(first, first);
  EXPECT_FALSE(s.UpdateBlocks(1, &first, &minus));
  EXPECT_NE(s.last_error().find("not positive definite"), std::string::npos) << s.last_error();
  EXPECT_FALSE(s.UpdateBlocks(1, &first, &minus)) << "an unusable factor is not modified";
  ASSERT_TRUE(s.Factorize());
  const Eigen::Matrix3d plus = Eigen::Matrix3d::Identity();
  EXPECT_TRUE(s.UpdateBlocks(1, &first, &plus)) << s.last_error();
}

// Once ReserveBlockUpdates has sized the work arrays and a first call has sized CHOLMOD's
// workspace, block updates allocate nothing, nor do the factorisations and solves after them
// (CHOLMOD's malloc counted through SuiteSparse_config; C++'s containers are sized beforehand).
TEST(CholmodLdlt, BlockUpdatesDoNotAllocate) {
  constexpr int kLines = 4, kBand = 18;
  const Arrow m = MakeArrow(kLines, kBand, 17);
  const BlockSet blocks = IndefiniteBlocks(m, kLines, kBand, 3);
  CholmodSolver s;
  s.Analyze(m.n, m.col_ptr, m.row_index, SparseOrdering::kAmd, SparseFactor::kLdlt);
  s.ReserveBlockUpdates(static_cast<int>(blocks.first.size()));
  Load(m, &s);
  ASSERT_TRUE(s.Factorize());
  ASSERT_TRUE(s.UpdateBlocks(static_cast<int>(blocks.first.size()), blocks.first.data(), blocks.dK.data()));
  ASSERT_TRUE(s.Factorize());
  Eigen::VectorXd x = Eigen::VectorXd::Ones(m.n);
  s.Solve(x.data());  // the first solve sizes cholmod_solve2's workspace
  test::CholmodAllocationCounter count;
  const bool ok = s.UpdateBlocks(static_cast<int>(blocks.first.size()), blocks.first.data(), blocks.dK.data());
  const bool refactored = s.Factorize();
  s.Solve(x.data());  // twice: cholmod_solve2's workspace kept (CholmodSolver::Solve)
  s.Solve(x.data());
  const long allocations = count.allocations();
  EXPECT_TRUE(ok);
  EXPECT_TRUE(refactored);
  EXPECT_EQ(allocations, 0);
}

}  // namespace
}  // namespace fps::engine
