// StC-condensed's line sweeps (docs/performance.md §31): BlockTridiagonalLdlt<3>'s forward and back
// sweeps with SSE2 row pairs, and the split form (the line's interior blocks and its top block in
// separate arrays) that StrongCoupling::Solve runs in place in the system's right-hand side.
//
// Checked against the previous kernel bit for bit: the reference below is the scalar code the class
// ran before §31 (the same LdltStep3 factorisation, then y_{i+1} = (b - l0 y0) - (l1 y1 + l2 y2) and
// x_i = ((d0 y0 + d1 y1) + d2 y2) - ((l0 x0 + l1 x1) + l2 x2) with the same association), so any
// reordering of a sum in the new kernels fails here with differing bits. And against a dense solve
// and the dense Schur complement, with the tolerance of tests/block_tridiagonal_test.cc (10 eps cond).
#include "engine/solvers/block_tridiagonal.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

namespace fps::engine {
namespace {

using Mat3 = Eigen::Matrix3d;
using Dense = Eigen::MatrixXd;
using DenseVec = Eigen::VectorXd;

constexpr double kEps = std::numeric_limits<double>::epsilon();
// Forward error ||x - x_dense|| / ||x_dense|| <= kForwardErrorFactor eps cond(A), as in
// block_tridiagonal_test.cc (LDLᵀ without pivoting on SPD block-dominant matrices is backward stable;
// the factor covers the dense reference's own error and rcond being an estimate). A wrong recurrence
// or a wrong block gives O(1) errors.
constexpr double kForwardErrorFactor = 10.0;

// A random SPD block-tridiagonal matrix like a line's dynamic tangent: symmetric diagonal blocks made
// dominant (mass/(beta dt^2) ~ scale), random couplings, diag exactly symmetric.
BlockTridiagonalMatrix<3> RandomSpd(int n, std::mt19937& rng, double scale) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  BlockTridiagonalMatrix<3> a;
  a.Resize(n);
  for (int i = 0; i + 1 < n; ++i)
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) a.lower[i](r, c) = u(rng);
  for (int i = 0; i < n; ++i) {
    Mat3 g;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) g(r, c) = u(rng);
    Mat3 d = g * g.transpose();
    d = (0.5 * (d + d.transpose())).eval();
    d.diagonal().array() += scale;
    a.diag[i] = d;
  }
  for (int i = 0; i + 1 < n; ++i) a.upper[i] = a.lower[i].transpose();
  return a;
}

Dense ToDense(const BlockTridiagonalMatrix<3>& a) {
  const int n = a.size();
  Dense m = Dense::Zero(3 * n, 3 * n);
  for (int i = 0; i < n; ++i) {
    m.block<3, 3>(3 * i, 3 * i) = a.diag[i];
    if (i + 1 < n) {
      m.block<3, 3>(3 * (i + 1), 3 * i) = a.lower[i];
      m.block<3, 3>(3 * i, 3 * (i + 1)) = a.lower[i].transpose();
    }
  }
  return m;
}

// The pre-§31 kernel: the factorisation loop of BlockTridiagonalLdlt<3>::Factorize (LdltStep3) and the
// scalar sweeps as they were written there.
struct ReferenceLdlt {
  std::vector<Mat3> d_inv, l;
  int n = 0;
  bool Factorize(const BlockTridiagonalMatrix<3>& a) {
    n = a.size();
    d_inv.assign(n, Mat3::Zero());
    l.assign(n > 1 ? n - 1 : 0, Mat3::Zero());
    Mat3 pivot = a.diag[0];
    for (int i = 0; i + 1 < n; ++i)
      if (!block_tridiagonal_detail::LdltStep3(pivot, a.lower[i], a.diag[i + 1], 1e3 * kEps, d_inv[i], l[i], pivot))
        return false;
    return block_tridiagonal_detail::InvertPivot<3>(pivot, 1e3 * kEps, d_inv[n - 1]);
  }
  void Forward(double* b) const {
    double y0 = b[0], y1 = b[1], y2 = b[2];
    for (int i = 0; i + 1 < n; ++i) {
      const double* c = l[i].data();
      double* bn = b + 3 * (i + 1);
      const double n0 = (bn[0] - c[0] * y0) - (c[3] * y1 + c[6] * y2);
      const double n1 = (bn[1] - c[1] * y0) - (c[4] * y1 + c[7] * y2);
      const double n2 = (bn[2] - c[2] * y0) - (c[5] * y1 + c[8] * y2);
      y0 = bn[0] = n0;
      y1 = bn[1] = n1;
      y2 = bn[2] = n2;
    }
  }
  void BackFromLast(double* b) const {
    const double* last = b + 3 * (n - 1);
    double x0 = last[0], x1 = last[1], x2 = last[2];
    for (int i = n - 2; i >= 0; --i) {
      const double* d = d_inv[i].data();
      const double* c = l[i].data();
      double* bi = b + 3 * i;
      const double y0 = bi[0], y1 = bi[1], y2 = bi[2];
      const double z0 = d[0] * y0 + d[3] * y1 + d[6] * y2;
      const double z1 = d[1] * y0 + d[4] * y1 + d[7] * y2;
      const double z2 = d[2] * y0 + d[5] * y1 + d[8] * y2;
      const double n0 = z0 - (c[0] * x0 + c[1] * x1 + c[2] * x2);
      const double n1 = z1 - (c[3] * x0 + c[4] * x1 + c[5] * x2);
      const double n2 = z2 - (c[6] * x0 + c[7] * x1 + c[8] * x2);
      x0 = bi[0] = n0;
      x1 = bi[1] = n1;
      x2 = bi[2] = n2;
    }
  }
};

// Number of entries whose bits differ (so -0.0 against 0.0 and NaN payloads count too).
int DifferingBits(const double* a, const double* b, int count) {
  int k = 0;
  for (int j = 0; j < count; ++j) {
    std::uint64_t x, y;
    std::memcpy(&x, a + j, 8);
    std::memcpy(&y, b + j, 8);
    k += x != y ? 1 : 0;
  }
  return k;
}

DenseVec RandomVec(int size, std::mt19937& rng, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  DenseVec v(size);
  for (int j = 0; j < size; ++j) v[j] = u(rng);
  return v;
}

// The sweeps, contiguous and split, give the reference kernel's bits; the split form leaves the
// interior as the contiguous one does and the condensed rhs in the separate top block.
TEST(StcCondensedSolveTest, SweepsMatchThePreviousKernelBitForBit) {
  std::mt19937 rng(20261214);
  int systems = 0;
  for (int n : {1, 2, 3, 4, 5, 17, 94, 130}) {
    for (double scale : {1e-2, 1.0, 1e4, 1e8}) {
      for (int rep = 0; rep < 3; ++rep) {
        const BlockTridiagonalMatrix<3> a = RandomSpd(n, rng, scale);
        ReferenceLdlt ref;
        BlockTridiagonalLdlt<3> ldlt;
        const bool ok_ref = ref.Factorize(a), ok = ldlt.Factorize(a);
        ASSERT_EQ(ok, ok_ref) << "n=" << n << " scale=" << scale;
        if (!ok) continue;
        ++systems;
        const int m = 3 * n;
        const DenseVec b = RandomVec(m, rng, scale);
        // Forward: contiguous, split (interior in one array, the top block in another), reference.
        DenseVec f_ref = b, f_new = b;
        ref.Forward(f_ref.data());
        ldlt.ForwardSubstitute(f_new.data());
        EXPECT_EQ(DifferingBits(f_ref.data(), f_new.data(), m), 0) << "n=" << n << " scale=" << scale;
        std::vector<double> interior(b.data(), b.data() + 3 * (n - 1));
        double top[3] = {b[m - 3], b[m - 2], b[m - 1]};
        ldlt.ForwardSubstitute(interior.data(), top);
        EXPECT_EQ(DifferingBits(f_ref.data(), interior.data(), 3 * (n - 1)), 0) << "n=" << n;
        EXPECT_EQ(DifferingBits(f_ref.data() + m - 3, top, 3), 0) << "n=" << n;
        // Back from a given top block x_{n-1}: contiguous, split (top read only), reference.
        const DenseVec x_top_any = RandomVec(3 * n, rng, 1.0);  // sized as b (see below)
        const Eigen::Vector3d x_top = x_top_any.tail<3>();
        DenseVec k_ref = f_ref, k_new = f_ref;
        k_ref.tail<3>() = x_top;
        k_new.tail<3>() = x_top;
        ref.BackFromLast(k_ref.data());
        ldlt.BackSubstituteFromLast(k_new.data());
        EXPECT_EQ(DifferingBits(k_ref.data(), k_new.data(), m), 0) << "n=" << n << " scale=" << scale;
        const double top_in[3] = {x_top[0], x_top[1], x_top[2]};
        ldlt.BackSubstituteFromLast(interior.data(), top_in);
        EXPECT_EQ(DifferingBits(k_ref.data(), interior.data(), 3 * (n - 1)), 0) << "n=" << n;
        EXPECT_EQ(DifferingBits(top_in, x_top.data(), 3), 0) << "the top block is read, not written";
        // The whole Solve, as before.
        DenseVec s_ref = b, s_new = b;
        ref.Forward(s_ref.data());
        s_ref.tail<3>() = (ref.d_inv[n - 1] * s_ref.tail<3>()).eval();
        ref.BackFromLast(s_ref.data());
        ldlt.Solve(s_new.data());
        EXPECT_EQ(DifferingBits(s_ref.data(), s_new.data(), m), 0) << "n=" << n << " scale=" << scale;
      }
    }
  }
  EXPECT_EQ(systems, 8 * 4 * 3);  // every system factorised (block dominant): none skipped
}

// The paired sweeps (two factorisations interleaved, StrongCoupling::Solve) give each one's single
// split sweep's bits, for every pair of lengths (equal, either longer, one block).
TEST(StcCondensedSolveTest, PairedSweepsGiveEachSweepsBits) {
  std::mt19937 rng(20261215);
  const std::vector<int> lengths = {1, 2, 3, 5, 17, 98};
  int pairs = 0;
  for (int n : lengths)
    for (int m : lengths) {
      const BlockTridiagonalMatrix<3> a = RandomSpd(n, rng, 1e3), c = RandomSpd(m, rng, 1.0);
      BlockTridiagonalLdlt<3> fa, fc;
      ASSERT_TRUE(fa.Factorize(a) && fc.Factorize(c)) << n << " " << m;
      const DenseVec ba = RandomVec(3 * n, rng, 1e3), bc = RandomVec(3 * m, rng, 1.0);
      // Singles.
      std::vector<double> ia(ba.data(), ba.data() + 3 * (n - 1)), ic(bc.data(), bc.data() + 3 * (m - 1));
      double ta[3] = {ba[3 * n - 3], ba[3 * n - 2], ba[3 * n - 1]}, tc[3] = {bc[3 * m - 3], bc[3 * m - 2], bc[3 * m - 1]};
      fa.ForwardSubstitute(ia.data(), ta);
      fc.ForwardSubstitute(ic.data(), tc);
      // Paired.
      std::vector<double> pa(ba.data(), ba.data() + 3 * (n - 1)), pc(bc.data(), bc.data() + 3 * (m - 1));
      double qa[3] = {ba[3 * n - 3], ba[3 * n - 2], ba[3 * n - 1]}, qc[3] = {bc[3 * m - 3], bc[3 * m - 2], bc[3 * m - 1]};
      BlockTridiagonalLdlt<3>::ForwardSubstitutePair(fa, pa.data(), qa, fc, pc.data(), qc);
      EXPECT_EQ(DifferingBits(ia.data(), pa.data(), 3 * (n - 1)), 0) << n << " " << m;
      EXPECT_EQ(DifferingBits(ic.data(), pc.data(), 3 * (m - 1)), 0) << n << " " << m;
      EXPECT_EQ(DifferingBits(ta, qa, 3), 0) << n << " " << m;
      EXPECT_EQ(DifferingBits(tc, qc, 3), 0) << n << " " << m;
      // Back from given tops.
      const double xa[3] = {0.3, -1.2, 2.5}, xc[3] = {-4.0, 0.7, 1.1};
      fa.BackSubstituteFromLast(ia.data(), xa);
      fc.BackSubstituteFromLast(ic.data(), xc);
      BlockTridiagonalLdlt<3>::BackSubstituteFromLastPair(fa, pa.data(), xa, fc, pc.data(), xc);
      EXPECT_EQ(DifferingBits(ia.data(), pa.data(), 3 * (n - 1)), 0) << n << " " << m;
      EXPECT_EQ(DifferingBits(ic.data(), pc.data(), 3 * (m - 1)), 0) << n << " " << m;
      ++pairs;
    }
  EXPECT_EQ(pairs, 36);
}

// (3-vectors are drawn as the head or tail of a longer one: GCC 12 flags Eigen's packet loads on a
// heap vector of 3 doubles with a false -Warray-bounds.)

// Condensation as StrongCoupling::Solve uses it, split: the forward sweep with a zero top block gives
// g = -A_nI A_II^{-1} b_I in the top array, and the back sweep from a top value x_f gives
// x_I = A_II^{-1} (b_I - A_If x_f), both against dense solves.
TEST(StcCondensedSolveTest, SplitCondensationMatchesDenseSchurComplement) {
  std::mt19937 rng(7);
  double worst_g = 0.0, worst_x = 0.0;
  for (int n : {2, 3, 5, 40, 94}) {
    for (int rep = 0; rep < 4; ++rep) {
      const BlockTridiagonalMatrix<3> a = RandomSpd(n, rng, rep % 2 == 0 ? 1.0 : 1e3);
      BlockTridiagonalLdlt<3> ldlt;
      ASSERT_TRUE(ldlt.Factorize(a));
      const Dense A = ToDense(a);
      const int ni = 3 * (n - 1);
      const Dense Aii = A.topLeftCorner(ni, ni);
      const Dense Afi = A.bottomLeftCorner(3, ni);
      const Dense Aif = A.topRightCorner(ni, 3);
      const Eigen::PartialPivLU<Dense> lu(Aii);
      const double cond = Aii.lpNorm<1>() * lu.inverse().lpNorm<1>();
      const DenseVec bI = RandomVec(ni, rng, 1.0);
      DenseVec interior = bI;
      double top[3] = {0.0, 0.0, 0.0};
      ldlt.ForwardSubstitute(interior.data(), top);
      const Eigen::Vector3d g_dense = -Afi * lu.solve(bI);
      const Eigen::Vector3d g_new(top[0], top[1], top[2]);
      const double g_err = (g_new - g_dense).norm() / g_dense.norm();
      EXPECT_LE(g_err, kForwardErrorFactor * kEps * cond) << "n=" << n;
      // The Schur complement itself is LastPivot (unchanged code; compared for completeness).
      const Dense S = A.bottomRightCorner(3, 3) - Afi * lu.solve(Aif);
      EXPECT_LE((ldlt.LastPivot() - S).norm() / S.norm(), kForwardErrorFactor * kEps * cond) << "n=" << n;
      const Eigen::Vector3d xf = RandomVec(3 * n, rng, 1.0).head<3>();
      const double xf_arr[3] = {xf[0], xf[1], xf[2]};
      ldlt.BackSubstituteFromLast(interior.data(), xf_arr);
      const DenseVec x_dense = lu.solve(bI - Aif * xf);
      const double x_err = (interior - x_dense).norm() / x_dense.norm();
      EXPECT_LE(x_err, kForwardErrorFactor * kEps * cond) << "n=" << n;
      worst_g = std::max(worst_g, g_err / (kEps * cond));
      worst_x = std::max(worst_x, x_err / (kEps * cond));
    }
  }
  RecordProperty("worst_g_error_eps_cond", std::to_string(worst_g));
  RecordProperty("worst_x_error_eps_cond", std::to_string(worst_x));
}

// The sweeps carry non-finite values as the scalar code did (a NaN in b reaches every later block of
// the forward sweep and every earlier one of the back sweep), so Newton's test still sees it.
TEST(StcCondensedSolveTest, NanPropagatesLikeTheScalarKernel) {
  std::mt19937 rng(3);
  const int n = 9;
  const BlockTridiagonalMatrix<3> a = RandomSpd(n, rng, 1.0);
  ReferenceLdlt ref;
  BlockTridiagonalLdlt<3> ldlt;
  ASSERT_TRUE(ref.Factorize(a));
  ASSERT_TRUE(ldlt.Factorize(a));
  for (int pos = 0; pos < 3 * n; ++pos) {
    DenseVec b = RandomVec(3 * n, rng, 1.0);
    b[pos] = std::numeric_limits<double>::quiet_NaN();
    DenseVec r = b, s = b;
    ref.Forward(r.data());
    r.tail<3>() = (ref.d_inv[n - 1] * r.tail<3>()).eval();
    ref.BackFromLast(r.data());
    ldlt.Solve(s.data());
    for (int j = 0; j < 3 * n; ++j) EXPECT_EQ(std::isnan(r[j]), std::isnan(s[j])) << "pos=" << pos << " j=" << j;
    EXPECT_TRUE(s.array().isNaN().any());
  }
}

}  // namespace
}  // namespace fps::engine
