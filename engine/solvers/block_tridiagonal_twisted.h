#pragma once
// Two-ended ("twisted", burn-at-both-ends) block LU without pivoting for a nonsymmetric
// block-tridiagonal system, B = 3 (truss lines). Notation as in engine/solvers/block_tridiagonal.h:
// n block rows, A(i,i) = diag[i], A(i+1,i) = lower[i], A(i,i+1) = upper[i]; a meeting block m in [0, n).
//
// The elimination runs from block 0 down to m and from block n-1 up to m at the same time. With
//   P_0     = diag[0],     W_i = P_i^{-1} upper[i],   P_{i+1} = diag[i+1] - lower[i] W_i    i = 0 .. m-1
//   Q_{n-1} = diag[n-1],   V_j = Q_j^{-1} lower[j-1], Q_{j-1} = diag[j-1] - upper[j-1] V_j  j = n-1 .. m+1
//   G_m     = diag[m] - lower[m-1] W_{m-1} - upper[m] V_{m+1}      (a term is absent when m = 0 / n-1)
// P_i is the Schur complement of blocks 0..i-1 onto block i (the block Thomas pivot), Q_j that of
// blocks j+1..n-1 onto block j (the Thomas pivot of the block-reversed system), and G_m that of ALL the
// other blocks onto block m: removing block m splits A into the independent parts 0..m-1 and m+1..n-1.
// This is A = L_tw U_tw with L_tw unit lower bidiagonal in rows 0..m and unit upper bidiagonal in rows
// m..n-1 ("twisted" at m), the block analogue of the twisted factorisations of tridiagonal matrices
// (Meurant, "A review on the inverse of symmetric tridiagonal and block tridiagonal matrices", SIAM J.
// Matrix Anal. Appl. 13 (1992) 707-728, §3; van der Vorst, "Large tridiagonal and block tridiagonal
// linear systems on vector and parallel computers", Parallel Computing 5 (1987) 45-54: the
// burn-at-both-ends scheme). Same flop count as the block Thomas algorithm.
//
// Solve, with M_i = P_i^{-1} lower[i-1] (1 <= i <= m-1) and N_j = Q_j^{-1} upper[j] (m+1 <= j <= n-2)
// as in the B = 3 BlockTridiagonalLu (docs/performance.md §15: the pivot solve P_i^{-1} b_i is off the
// chain, one 3x3 matrix-vector product per block on it):
//   forward, top:     z_0 = P_0^{-1} b_0,          z_i = P_i^{-1} b_i - M_i z_{i-1}        i = 1 .. m-1
//   forward, bottom:  u_{n-1} = Q_{n-1}^{-1} b_{n-1}, u_j = Q_j^{-1} b_j - N_j u_{j+1}    j = n-2 .. m+1
//   meeting:          x_m = G_m^{-1} (b_m - lower[m-1] z_{m-1} - upper[m] u_{m+1})
//   back, top:        x_i = z_i - W_i x_{i+1}                                           i = m-1 .. 0
//   back, bottom:     x_j = u_j - V_j x_{j-1}                                           j = m+1 .. n-1
// (rows 0..m-1 after the top elimination read P_i x_i + upper[i] x_{i+1} = y_i with z_i = P_i^{-1} y_i,
// so x_i = z_i - W_i x_{i+1}; likewise from below; substituting x_{m-1} and x_{m+1} into row m gives
// G_m x_m = b_m - lower[m-1] z_{m-1} - upper[m] u_{m+1}.)
//
// Why: each sweep of the Thomas algorithm is one dependency chain of n 3x3 matrix-vector products (so
// is the factorisation, of 3x3 products); here every sweep and the factorisation are two independent
// chains of ~n/2 blocks, which the loops below advance in the same iteration so that the out-of-order
// core overlaps them. With the default meeting block m = (n-1)/2 the chains are mirror images (step k
// treats blocks k and n-1-k), so Solve runs them in the two lanes of one SSE2 register from an
// interleaved copy of the factors (SolvePaired): half the instructions of the scalar sweeps
// (docs/performance.md §21).
//
// Each step is the B = 3 kernel of BlockTridiagonalLu (block_tridiagonal_detail::LuStep3, the same
// operations in the same order, the bottom chain being LuStep3 on the block-reversed system), so with
// m = n-1 the factorisation and the solve are bit-identical to BlockTridiagonalLu<3>, and with m = 0
// to BlockTridiagonalLu<3> on the reversed system (tests/block_tridiagonal_twisted_test.cc). With the
// default m = (n-1)/2 the elimination order differs and so do the last bits.
//
// Pivot quality: every pivot (P_i, Q_j, G_m) passes the acceptance test of BlockTridiagonalLu
// (BlockTridiagonalParams::min_pivot_rcond, non-finite rejected). The pivots are checked step by step,
// the top chain's first at each step, G_m last; Factorize stops at the first rejected one and reports
// it in the caller's (natural) block numbering. A pivot's region differs from the Thomas algorithm's
// below m (Q_j condenses the blocks after j, not before), so a matrix can fail here and not there or
// at another block; for the block diagonally dominant dynamic tangent neither fails.
//
// No LastPivot / ForwardSubstitute / BackSubstituteFromLast: the last pivot is not the top node's
// Schur complement here, so strong coupling's condensation keeps BlockTridiagonalLu.
// Nothing allocates after Reserve (or after the first Factorize of a given size).
#include <Eigen/Core>

#include <algorithm>
#include <vector>

#include "engine/core/error.h"
#include "engine/solvers/block_tridiagonal.h"

namespace fps::engine {

namespace block_tridiagonal_detail {

// One forward step of a chain, B = 3, in place: b_i <- z = D^{-1} b_i - M z_prev, z <- that; D^{-1}
// and M column-major ((r,c) at r + 3c). Associated as in BlockTridiagonalLu::ForwardSubstitute:
// (c - m0 z0) - (m1 z1 + m2 z2), m_k = column k.
inline void TwistedForwardStep3(const double* d, const double* m, double* bi, double& z0, double& z1,
                                double& z2) {
  const double c0 = d[0] * bi[0] + d[3] * bi[1] + d[6] * bi[2];
  const double c1 = d[1] * bi[0] + d[4] * bi[1] + d[7] * bi[2];
  const double c2 = d[2] * bi[0] + d[5] * bi[1] + d[8] * bi[2];
  const double n0 = (c0 - m[0] * z0) - (m[3] * z1 + m[6] * z2);
  const double n1 = (c1 - m[1] * z0) - (m[4] * z1 + m[7] * z2);
  const double n2 = (c2 - m[2] * z0) - (m[5] * z1 + m[8] * z2);
  z0 = bi[0] = n0;
  z1 = bi[1] = n1;
  z2 = bi[2] = n2;
}

// One back-substitution step, B = 3, in place: b_i <- x = b_i - W x_prev, x <- that (as in
// BlockTridiagonalLu::BackSubstituteFromLast).
inline void TwistedBackStep3(const double* w, double* bi, double& x0, double& x1, double& x2) {
  const double n0 = (bi[0] - w[0] * x0) - (w[3] * x1 + w[6] * x2);
  const double n1 = (bi[1] - w[1] * x0) - (w[4] * x1 + w[7] * x2);
  const double n2 = (bi[2] - w[2] * x0) - (w[5] * x1 + w[8] * x2);
  x0 = bi[0] = n0;
  x1 = bi[1] = n1;
  x2 = bi[2] = n2;
}

// The first pivot solve of a chain: b_i <- z = D^{-1} b_i, z <- that.
inline void TwistedFirstStep3(const double* d, double* bi, double& z0, double& z1, double& z2) {
  z0 = d[0] * bi[0] + d[3] * bi[1] + d[6] * bi[2];
  z1 = d[1] * bi[0] + d[4] * bi[1] + d[7] * bi[2];
  z2 = d[2] * bi[0] + d[5] * bi[1] + d[8] * bi[2];
  bi[0] = z0;
  bi[1] = z1;
  bi[2] = z2;
}

// Two lanes of doubles (GCC/Clang vector extension, as in engine/integrators/newmark_family.cc): one
// SSE2 register; each lane operation is one IEEE operation, so a lane computes exactly the bits the
// scalar kernels above compute.
using TwistedPair = double __attribute__((vector_size(2 * sizeof(double))));
// A 3x3 block of each chain, interleaved entry by entry: e[k] = {top(k), bottom(k)}, k column-major.
struct TwistedPairBlock {
  TwistedPair e[9];
};

// The two chains' forward steps at once (lane 0 the top block bt, lane 1 the bottom block bb):
// TwistedForwardStep3 in each lane. The state is passed by reference (a vector passed by value is what
// GCC's -Wpsabi warns about).
[[gnu::always_inline]] inline void TwistedForwardPair3(const TwistedPairBlock& d, const TwistedPairBlock& m,
                                                       double* bt, double* bb, TwistedPair& z0,
                                                       TwistedPair& z1, TwistedPair& z2) {
  const TwistedPair b0 = {bt[0], bb[0]}, b1 = {bt[1], bb[1]}, b2 = {bt[2], bb[2]};
  const TwistedPair c0 = d.e[0] * b0 + d.e[3] * b1 + d.e[6] * b2;
  const TwistedPair c1 = d.e[1] * b0 + d.e[4] * b1 + d.e[7] * b2;
  const TwistedPair c2 = d.e[2] * b0 + d.e[5] * b1 + d.e[8] * b2;
  const TwistedPair n0 = (c0 - m.e[0] * z0) - (m.e[3] * z1 + m.e[6] * z2);
  const TwistedPair n1 = (c1 - m.e[1] * z0) - (m.e[4] * z1 + m.e[7] * z2);
  const TwistedPair n2 = (c2 - m.e[2] * z0) - (m.e[5] * z1 + m.e[8] * z2);
  z0 = n0;
  z1 = n1;
  z2 = n2;
  bt[0] = n0[0], bt[1] = n1[0], bt[2] = n2[0];
  bb[0] = n0[1], bb[1] = n1[1], bb[2] = n2[1];
}

// TwistedFirstStep3 in both lanes.
[[gnu::always_inline]] inline void TwistedFirstPair3(const TwistedPairBlock& d, double* bt, double* bb,
                                                     TwistedPair& z0, TwistedPair& z1, TwistedPair& z2) {
  const TwistedPair b0 = {bt[0], bb[0]}, b1 = {bt[1], bb[1]}, b2 = {bt[2], bb[2]};
  z0 = d.e[0] * b0 + d.e[3] * b1 + d.e[6] * b2;
  z1 = d.e[1] * b0 + d.e[4] * b1 + d.e[7] * b2;
  z2 = d.e[2] * b0 + d.e[5] * b1 + d.e[8] * b2;
  bt[0] = z0[0], bt[1] = z1[0], bt[2] = z2[0];
  bb[0] = z0[1], bb[1] = z1[1], bb[2] = z2[1];
}

// TwistedBackStep3 in both lanes.
[[gnu::always_inline]] inline void TwistedBackPair3(const TwistedPairBlock& w, double* bt, double* bb,
                                                    TwistedPair& x0, TwistedPair& x1, TwistedPair& x2) {
  const TwistedPair y0 = {bt[0], bb[0]}, y1 = {bt[1], bb[1]}, y2 = {bt[2], bb[2]};
  const TwistedPair n0 = (y0 - w.e[0] * x0) - (w.e[3] * x1 + w.e[6] * x2);
  const TwistedPair n1 = (y1 - w.e[1] * x0) - (w.e[4] * x1 + w.e[7] * x2);
  const TwistedPair n2 = (y2 - w.e[2] * x0) - (w.e[5] * x1 + w.e[8] * x2);
  x0 = n0;
  x1 = n1;
  x2 = n2;
  bt[0] = n0[0], bt[1] = n1[0], bt[2] = n2[0];
  bb[0] = n0[1], bb[1] = n1[1], bb[2] = n2[1];
}

// Interleaves block top (lane 0) and block bottom (lane 1).
inline void PackTwistedPair(const Eigen::Matrix<double, 3, 3>& top, const Eigen::Matrix<double, 3, 3>& bottom,
                            TwistedPairBlock& out) {
  for (int k = 0; k < 9; ++k) out.e[k] = TwistedPair{top.data()[k], bottom.data()[k]};
}

}  // namespace block_tridiagonal_detail

template <int B>
class BlockTridiagonalTwistedLu {
  static_assert(B == 3, "the twisted block LU is written out for B = 3 (truss lines) only");

 public:
  using Block = Eigen::Matrix<double, B, B>;
  using Vec = Eigen::Matrix<double, B, 1>;
  static constexpr int kBlockSize = B;
  static constexpr bool kSymmetricOnly = false;

  explicit BlockTridiagonalTwistedLu(BlockTridiagonalParams params = {}) : params_(params) {}

  // Allocates for systems of up to num_blocks block rows.
  void Reserve(int num_blocks) {
    d_inv_.reserve(num_blocks);
    fwd_.reserve(num_blocks);
    back_.reserve(num_blocks);
    pair_d_inv_.reserve(num_blocks / 2);
    pair_fwd_.reserve(num_blocks / 2);
    pair_back_.reserve(num_blocks / 2);
  }

  // The meeting block Factorize(a) uses: the two chains then have m and n-1-m elimination steps.
  static int DefaultMeetingBlock(int n) { return (n - 1) / 2; }

  bool Factorize(const BlockTridiagonalMatrix<B>& a) { return Factorize(a, DefaultMeetingBlock(a.size())); }

  // Factorises A meeting at block m (0 <= m < n). Returns false and sets failed_block() to the first
  // rejected pivot in the order described at the top of this file; Solve is then not valid.
  bool Factorize(const BlockTridiagonalMatrix<B>& a, int m) {
    using block_tridiagonal_detail::LuStep3;
    const int n = a.size();
    FPS_DEMAND(n >= 1, "n=" << n);
    FPS_DEMAND(static_cast<int>(a.lower.size()) == n - 1 && static_cast<int>(a.upper.size()) == n - 1,
               "n=" << n << " lower=" << a.lower.size() << " upper=" << a.upper.size());
    FPS_DEMAND(m >= 0 && m < n, "meeting block " << m << " of n=" << n);
    // resize() within the reserved capacity does not allocate.
    d_inv_.resize(n);
    fwd_.resize(n);
    back_.resize(n);
    n_ = n;
    m_ = m;
    failed_block_ = -1;
    const double rc = params_.min_pivot_rcond;
    // The default meeting block pairs block k with its mirror n-1-k for k < m (SolvePaired): pair k
    // holds both blocks' D^{-1}, M/N and W/V interleaved, packed as soon as step k has made them.
    paired_ = false;
    const bool pair = m == DefaultMeetingBlock(n) && m >= 1;
    if (pair) {
      pair_d_inv_.resize(m);
      pair_fwd_.resize(m);
      pair_back_.resize(m);
    }
    auto pack = [&](int k) {
      using block_tridiagonal_detail::PackTwistedPair;
      PackTwistedPair(d_inv_[k], d_inv_[n - 1 - k], pair_d_inv_[k]);
      if (k > 0) PackTwistedPair(fwd_[k], fwd_[n - 1 - k], pair_fwd_[k]);  // pair 0 has no M, N
      PackTwistedPair(back_[k], back_[n - 1 - k], pair_back_[k]);
    };

    // Top chain: P_i -> P_{i+1} for i = 0 .. m-1 (d_inv_[i] = P_i^{-1}, back_[i] = W_i,
    // fwd_[i] = M_i). Bottom chain: Q_j -> Q_{j-1} for j = n-1 .. m+2 here, the last step (j = m+1)
    // after the loops because it subtracts from P_m, not from diag[m] (d_inv_[j] = Q_j^{-1},
    // back_[j] = V_j, fwd_[j] = N_j). The running pivots are locals so they can stay in registers.
    Block p = a.diag[0], q = a.diag[n - 1];
    const int top_steps = m;
    const int bottom_loop_steps = std::max(n - 2 - m, 0);
    const int common = std::min(top_steps, bottom_loop_steps);
    int s = 0;
    for (; s < common; ++s) {
      const int i = s, j = n - 1 - s;
      const bool ok_top = LuStep3(p, a.lower[i], a.upper[i], a.diag[i + 1], rc, d_inv_[i], back_[i], p);
      const bool ok_bottom =
          LuStep3(q, a.upper[j - 1], a.lower[j - 1], a.diag[j - 1], rc, d_inv_[j], back_[j], q);
      if (!ok_top || !ok_bottom) {
        failed_block_ = ok_top ? j : i;
        return false;
      }
      // M_i = P_i^{-1} lower[i-1], N_j = Q_j^{-1} upper[j]: off the chains.
      if (i > 0) fwd_[i].noalias() = d_inv_[i] * a.lower[i - 1];
      if (j < n - 1) fwd_[j].noalias() = d_inv_[j] * a.upper[j];
      if (pair) pack(s);  // the default m: i = s and j = n-1-s are mirror blocks
    }
    for (int i = s; i < top_steps; ++i) {
      if (!LuStep3(p, a.lower[i], a.upper[i], a.diag[i + 1], rc, d_inv_[i], back_[i], p)) {
        failed_block_ = i;
        return false;
      }
      if (i > 0) fwd_[i].noalias() = d_inv_[i] * a.lower[i - 1];
    }
    for (int t = s; t < bottom_loop_steps; ++t) {
      const int j = n - 1 - t;
      if (!LuStep3(q, a.upper[j - 1], a.lower[j - 1], a.diag[j - 1], rc, d_inv_[j], back_[j], q)) {
        failed_block_ = j;
        return false;
      }
      if (j < n - 1) fwd_[j].noalias() = d_inv_[j] * a.upper[j];
    }
    // p = P_m. G_m = P_m - upper[m] V_{m+1} (the bottom chain's last step), or P_m when m = n-1.
    if (m + 1 < n) {
      const int j = m + 1;
      if (!LuStep3(q, a.upper[m], a.lower[m], p, rc, d_inv_[j], back_[j], p)) {
        failed_block_ = j;
        return false;
      }
      if (j < n - 1) fwd_[j].noalias() = d_inv_[j] * a.upper[j];
      // Odd n with the default m: blocks m-1 and m+1 form the last pair, complete only now.
      if (pair && n - 1 - m == m) pack(m - 1);
    }
    if (!block_tridiagonal_detail::InvertPivot3(p, rc, d_inv_[m])) {
      failed_block_ = m;
      return false;
    }
    // Copies (the factorisation stays valid if A is reassembled) for the meeting row's right-hand side.
    meet_lower_ = m > 0 ? a.lower[m - 1] : Block::Zero();
    meet_upper_ = m + 1 < n ? a.upper[m] : Block::Zero();
    paired_ = pair;
    return true;
  }

  // Solves A x = b in place; b has length 3 * size(). Needs a successful Factorize. With the default
  // meeting block the two chains run in the two lanes of one SSE2 register (SolvePaired), otherwise
  // one after the other in each step (SolveScalar); both give the same bits.
  void Solve(double* b) const {
    if (paired_)
      SolvePaired(b);
    else
      SolveScalar(b);
  }

  // The default meeting block m = (n-1)/2 makes the chains mirror images: the forward sweep's step k
  // (k = 0 .. m-1) treats blocks k and n-1-k, the back substitution's step k (k = m-1 .. 0) too, and
  // for even n block m+1 is one step more of the bottom chain (forward: last, back: first). Each lane
  // runs the scalar kernels' operations, so SolvePaired gives SolveScalar's bits.
  void SolvePaired(double* b) const {
    using block_tridiagonal_detail::TwistedBackPair3;
    using block_tridiagonal_detail::TwistedBackStep3;
    using block_tridiagonal_detail::TwistedFirstPair3;
    using block_tridiagonal_detail::TwistedForwardStep3;
    using block_tridiagonal_detail::TwistedForwardPair3;
    using block_tridiagonal_detail::TwistedPair;
    FPS_DEMAND(paired_, "SolvePaired needs the default meeting block");
    const int n = n_, m = m_;
    const bool extra = n - 1 - m > m;  // even n: block m+1 is not paired
    TwistedPair z0, z1, z2;
    TwistedFirstPair3(pair_d_inv_[0], b, b + 3 * (n - 1), z0, z1, z2);
    for (int k = 1; k < m; ++k)
      TwistedForwardPair3(pair_d_inv_[k], pair_fwd_[k], b + 3 * k, b + 3 * (n - 1 - k), z0, z1, z2);
    double u0 = z0[1], u1 = z1[1], u2 = z2[1];
    if (extra) TwistedForwardStep3(d_inv_[m + 1].data(), fwd_[m + 1].data(), b + 3 * (m + 1), u0, u1, u2);
    // Meeting row, as in SolveScalar (m >= 1 and m + 1 < n here).
    double* bm = b + 3 * m;
    Vec y(bm[0], bm[1], bm[2]);
    {
      const double* l = meet_lower_.data();
      const double t0 = z0[0], t1 = z1[0], t2 = z2[0];
      y(0) = (y(0) - l[0] * t0) - (l[3] * t1 + l[6] * t2);
      y(1) = (y(1) - l[1] * t0) - (l[4] * t1 + l[7] * t2);
      y(2) = (y(2) - l[2] * t0) - (l[5] * t1 + l[8] * t2);
      const double* up = meet_upper_.data();
      y(0) = (y(0) - up[0] * u0) - (up[3] * u1 + up[6] * u2);
      y(1) = (y(1) - up[1] * u0) - (up[4] * u1 + up[7] * u2);
      y(2) = (y(2) - up[2] * u0) - (up[5] * u1 + up[8] * u2);
    }
    const Vec xm = d_inv_[m] * y;
    bm[0] = xm(0);
    bm[1] = xm(1);
    bm[2] = xm(2);
    u0 = xm(0), u1 = xm(1), u2 = xm(2);
    if (extra) TwistedBackStep3(back_[m + 1].data(), b + 3 * (m + 1), u0, u1, u2);
    z0 = TwistedPair{xm(0), u0};
    z1 = TwistedPair{xm(1), u1};
    z2 = TwistedPair{xm(2), u2};
    for (int k = m - 1; k >= 0; --k)
      TwistedBackPair3(pair_back_[k], b + 3 * k, b + 3 * (n - 1 - k), z0, z1, z2);
  }

  // The solve with scalar kernels, the two chains advanced in the same loop iteration (any meeting
  // block).
  void SolveScalar(double* b) const {
    using block_tridiagonal_detail::TwistedBackStep3;
    using block_tridiagonal_detail::TwistedFirstStep3;
    using block_tridiagonal_detail::TwistedForwardStep3;
    const int n = n_, m = m_;
    // Forward: top z_0 .. z_{m-1} (running z), bottom u_{n-1} .. u_{m+1} (running u), into b.
    double z0 = 0.0, z1 = 0.0, z2 = 0.0, u0 = 0.0, u1 = 0.0, u2 = 0.0;
    if (m > 0) TwistedFirstStep3(d_inv_[0].data(), b, z0, z1, z2);
    if (m + 1 < n) TwistedFirstStep3(d_inv_[n - 1].data(), b + 3 * (n - 1), u0, u1, u2);
    {
      const int top_steps = std::max(m - 1, 0);         // i = 1 .. m-1
      const int bottom_steps = std::max(n - 2 - m, 0);  // j = n-2 .. m+1
      const int common = std::min(top_steps, bottom_steps);
      int s = 0;
      for (; s < common; ++s) {
        const int i = 1 + s, j = n - 2 - s;
        TwistedForwardStep3(d_inv_[i].data(), fwd_[i].data(), b + 3 * i, z0, z1, z2);
        TwistedForwardStep3(d_inv_[j].data(), fwd_[j].data(), b + 3 * j, u0, u1, u2);
      }
      for (int t = s; t < top_steps; ++t) {
        const int i = 1 + t;
        TwistedForwardStep3(d_inv_[i].data(), fwd_[i].data(), b + 3 * i, z0, z1, z2);
      }
      for (int t = s; t < bottom_steps; ++t) {
        const int j = n - 2 - t;
        TwistedForwardStep3(d_inv_[j].data(), fwd_[j].data(), b + 3 * j, u0, u1, u2);
      }
    }
    // Meeting row: y = (b_m - lower[m-1] z_{m-1}) - upper[m] u_{m+1}, x_m = G_m^{-1} y.
    double* bm = b + 3 * m;
    Vec y(bm[0], bm[1], bm[2]);
    if (m > 0) {
      const double* l = meet_lower_.data();
      y(0) = (y(0) - l[0] * z0) - (l[3] * z1 + l[6] * z2);
      y(1) = (y(1) - l[1] * z0) - (l[4] * z1 + l[7] * z2);
      y(2) = (y(2) - l[2] * z0) - (l[5] * z1 + l[8] * z2);
    }
    if (m + 1 < n) {
      const double* up = meet_upper_.data();
      y(0) = (y(0) - up[0] * u0) - (up[3] * u1 + up[6] * u2);
      y(1) = (y(1) - up[1] * u0) - (up[4] * u1 + up[7] * u2);
      y(2) = (y(2) - up[2] * u0) - (up[5] * u1 + up[8] * u2);
    }
    const Vec xm = d_inv_[m] * y;  // the product BlockTridiagonalLu::BackSubstitute forms
    bm[0] = xm(0);
    bm[1] = xm(1);
    bm[2] = xm(2);
    // Back substitution outwards from m: top x_{m-1} .. x_0, bottom x_{m+1} .. x_{n-1}.
    z0 = u0 = xm(0);
    z1 = u1 = xm(1);
    z2 = u2 = xm(2);
    const int top_steps = m, bottom_steps = n - 1 - m;
    const int common = std::min(top_steps, bottom_steps);
    int s = 0;
    for (; s < common; ++s) {
      const int i = m - 1 - s, j = m + 1 + s;
      TwistedBackStep3(back_[i].data(), b + 3 * i, z0, z1, z2);
      TwistedBackStep3(back_[j].data(), b + 3 * j, u0, u1, u2);
    }
    for (int t = s; t < top_steps; ++t) {
      const int i = m - 1 - t;
      TwistedBackStep3(back_[i].data(), b + 3 * i, z0, z1, z2);
    }
    for (int t = s; t < bottom_steps; ++t) {
      const int j = m + 1 + t;
      TwistedBackStep3(back_[j].data(), b + 3 * j, u0, u1, u2);
    }
  }

  int size() const { return n_; }
  int meeting_block() const { return m_; }
  int failed_block() const { return failed_block_; }

 private:
  BlockTridiagonalParams params_;
  int n_ = 0;
  int m_ = 0;
  int failed_block_ = -1;
  std::vector<Block> d_inv_;  // P_i^{-1} (i < m), G_m^{-1} (i = m), Q_i^{-1} (i > m)
  std::vector<Block> fwd_;    // M_i (1 <= i <= m-1), N_i (m+1 <= i <= n-2); other entries unused
  std::vector<Block> back_;   // W_i (i < m), V_i (i > m); back_[m] unused
  Block meet_lower_ = Block::Zero();  // lower[m-1] (zero when m = 0)
  Block meet_upper_ = Block::Zero();  // upper[m] (zero when m = n-1)
  // Default meeting block (paired_): d_inv_, fwd_, back_ of blocks k and n-1-k interleaved, k < m.
  bool paired_ = false;
  std::vector<block_tridiagonal_detail::TwistedPairBlock> pair_d_inv_, pair_fwd_, pair_back_;
};

}  // namespace fps::engine
