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

}  // namespace
}  // namespace fps::engine
