// CholmodSolver (engine/solvers/cholmod_solver.h): the strongly coupled system's sparse LLᵀ. The
// matrix is stored permuted by the fill-reducing ordering and factorised in natural order, with the
// caller's numbering kept outside. Checked against a dense Cholesky solve of the same matrix on a
// matrix shaped like the coupled system (several banded "lines" joined by a dense 6-DOF "hull"
// border), for every ordering; the dense view returns the matrix as filled; a matrix that is not
// positive definite is reported at the DOF of the caller's numbering.
#include "engine/solvers/cholmod_solver.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>

namespace fps::engine {
namespace {

// Relative error of the sparse solve against the dense one: both are backward stable, so they agree
// to about cond(A) eps; the matrices below have cond ~ 1e3, so 1e-11 leaves two orders of margin.
constexpr double kSolveTol = 1e-11;

// n_lines bands of `band` DOFs (tridiagonal blocks of 3, like a truss line), each coupled through its
// last 3 DOFs to 6 hull DOFs at the end; diagonally dominant, so SPD with a moderate condition number.
struct Pattern {
  int n = 0;
  std::vector<int> col_ptr, row_index;
  Eigen::MatrixXd dense;
};

Pattern CoupledLikeMatrix(int n_lines, int band, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Pattern p;
  const int hull = n_lines * band;
  p.n = hull + 6;
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(p.n, p.n);
  auto couple = [&](int i, int j) {
    const double v = u(rng);
    a(i, j) += v;
    a(j, i) += v;
  };
  for (int l = 0; l < n_lines; ++l) {
    const int o = l * band;
    for (int i = 0; i < band; ++i)
      for (int j = i + 1; j < std::min(band, (i / 3 + 2) * 3); ++j) couple(o + i, o + j);
    for (int i = band - 3; i < band; ++i)
      for (int h = 0; h < 6; ++h) couple(o + i, hull + h);
  }
  for (int h = 0; h < 6; ++h)
    for (int g = h + 1; g < 6; ++g) couple(hull + h, hull + g);
  for (int i = 0; i < p.n; ++i) a(i, i) = a.row(i).cwiseAbs().sum() + 0.5 + u(rng) * 0.25;
  p.dense = a;
  p.col_ptr.push_back(0);
  for (int j = 0; j < p.n; ++j) {
    for (int i = 0; i <= j; ++i)
      if (a(i, j) != 0.0 || i == j) p.row_index.push_back(i);
    p.col_ptr.push_back(static_cast<int>(p.row_index.size()));
  }
  return p;
}

void Fill(const Pattern& p, CholmodSolver* s) {
  double* x = s->values();
  for (int j = 0; j < p.n; ++j)
    for (int k = p.col_ptr[j]; k < p.col_ptr[j + 1]; ++k) x[k] = p.dense(p.row_index[k], j);
}

TEST(CholmodSolver, SolvesLikeDenseCholeskyForEveryOrdering) {
  std::mt19937 rng(2012);
  const Pattern p = CoupledLikeMatrix(7, 30, rng);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::VectorXd b(p.n);
  for (int i = 0; i < p.n; ++i) b(i) = u(rng);
  const Eigen::VectorXd want = p.dense.llt().solve(b);
  for (SparseOrdering o : {SparseOrdering::kNatural, SparseOrdering::kAmd, SparseOrdering::kMetis}) {
    CholmodSolver s;
    s.Analyze(p.n, p.col_ptr, p.row_index, o);
    Fill(p, &s);
    EXPECT_EQ((s.DenseMatrix() - p.dense).cwiseAbs().maxCoeff(), 0.0) << ToString(o);
    ASSERT_TRUE(s.Factorize()) << ToString(o) << ": " << s.last_error();
    // Twice: the second factorisation reuses the symbolic analysis and gives the same solution bits.
    Eigen::VectorXd x = b;
    s.Solve(x.data());
    EXPECT_LE((x - want).norm(), kSolveTol * want.norm()) << ToString(o);
    ASSERT_TRUE(s.Factorize());
    Eigen::VectorXd x2 = b;
    s.Solve(x2.data());
    EXPECT_EQ((x2 - x).cwiseAbs().maxCoeff(), 0.0) << ToString(o);
    EXPECT_GT(s.rcond(), 0.0);
    // A fill-reducing ordering of this arrow shape has little fill; natural order with the hull
    // last has none beyond the pattern's own band-and-border either.
    EXPECT_GE(s.factor_nnz(), static_cast<double>(p.row_index.size())) << ToString(o);
  }
}

// A negative pivot in the last line's band is reported at that DOF in the caller's numbering (the
// factor's own column numbering is the permuted one).
TEST(CholmodSolver, NotPositiveDefiniteNamesTheCallersDof) {
  std::mt19937 rng(7);
  Pattern p = CoupledLikeMatrix(4, 12, rng);
  const int bad = 3 * 12 + 4;  // line 3, DOF 4
  p.dense(bad, bad) = -50.0;
  for (SparseOrdering o : {SparseOrdering::kNatural, SparseOrdering::kAmd}) {
    CholmodSolver s;
    s.Analyze(p.n, p.col_ptr, p.row_index, o);
    Fill(p, &s);
    ASSERT_FALSE(s.Factorize()) << ToString(o);
    EXPECT_NE(s.last_error().find("not positive definite"), std::string::npos) << s.last_error();
    // The first failing pivot is at or after the bad DOF's elimination; with the diagonal this
    // negative it is that DOF itself.
    EXPECT_NE(s.last_error().find("column " + std::to_string(bad)), std::string::npos)
        << ToString(o) << ": " << s.last_error();
  }
}

}  // namespace
}  // namespace fps::engine
