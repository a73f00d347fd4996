#pragma once
// O(n B^3) direct solvers for block-tridiagonal systems: the Newton matrix of one mooring line, whose
// nodes are numbered along the line so that node i couples only to nodes i-1 and i+1 (B = 3 dofs per
// node for truss elements, B = 6 for frame elements).
//
// Notation: n block rows, A(i,i) = diag[i], A(i+1,i) = lower[i], A(i,i+1) = upper[i].
//
// Block LU without pivoting — the block Thomas algorithm (Golub & Van Loan, Matrix Computations,
// 4th ed., §4.5.1 "Block tridiagonal systems"):
//
//   A = L U,  L = unit block lower bidiagonal with L(i+1,i) = lower[i] D_i^{-1},
//             U = block upper bidiagonal with U(i,i) = D_i, U(i,i+1) = upper[i]
//
//   D_0     = diag[0]
//   W_i     = D_i^{-1} upper[i]
//   D_{i+1} = diag[i+1] - lower[i] W_i                       i = 0 .. n-2
//
// B = 3 (truss lines): the multipliers lower[i] D_i^{-1} are not formed. Instead the factorisation
// stores, next to W_i, M_i = D_i^{-1} lower[i-1] (i = 1 .. n-2; a third B x B x B product per block,
// but off the factorisation's chain D_i -> D_{i+1}, which does not need it), and the forward sweep
// computes z_i = D_i^{-1} y_i directly:
//
//   forward:   z_0 = D_0^{-1} b_0;   z_i = D_i^{-1} b_i - M_i z_{i-1}              i = 1 .. n-2
//              g = y_{n-1} = b_{n-1} - lower[n-2] z_{n-2}
//              (blocks 0..n-2 of b end up holding z_i, the last block holds y_{n-1})
//   backward:  x_{n-1} = D_{n-1}^{-1} y_{n-1},   x_i = z_i - W_i x_{i+1}             i = n-2 .. 0
//
// (y is the solution of L y = b, y_i = b_i - lower[i-1] z_{i-1}, so z_i = D_i^{-1} y_i =
// D_i^{-1} b_i - M_i z_{i-1}; and x_i = D_i^{-1} (y_i - upper[i] x_{i+1}) = z_i - W_i x_{i+1}.)
// Each sweep carries one 3x3 matrix-vector product from block to block: D_i^{-1} b_i does not depend
// on the previous block and runs ahead of the chain (docs/performance.md §15; before, the forward
// chain was z_i = D_i^{-1} y_i followed by y_{i+1} = b_{i+1} - lower[i] z_i, two products).
// Other B (B = 6 frame lines) keep L_i = lower[i] D_i^{-1}, y_{i+1} = b_{i+1} - L_i y_i and
// x_i = D_i^{-1} y_i - W_i x_{i+1}: there the saved 6x6x6 product did not pay against the longer
// dependency chain of the forward sweep (docs/performance.md §11), and frame lines stay bit-identical.
//
// D_i is the Schur complement of the leading i block rows onto block row i, so the last pivot is
//   D_{n-1} = S = A_nn - A_nI A_II^{-1} A_In       (I = all blocks but the last)
// and after the forward sweep the last block of b is the condensed right-hand side
//   y_{n-1} = g = b_n - A_nI A_II^{-1} b_I.
// That is exactly what static condensation of a line onto its top (fairlead) node needs: the coupled
// system solves S x_n = g (plus vessel terms) and BackSubstituteFromLast recovers the line's interior
// from what the forward sweep left in blocks 0..n-2.
//
// Block LDL^T for symmetric A (uses diag and lower only; upper is never read):
//   A = L D L^T with L_i = lower[i] D_i^{-1} and D_{i+1} = diag[i+1] - L_i lower[i]^T,
//   forward:  y_0 = b_0,  y_{i+1} = b_{i+1} - L_i y_i
//   backward: x_i = D_i^{-1} y_i - L_i^T x_{i+1}   (D_i^{-1} lower[i]^T = L_i^T because D_i = D_i^T).
// It forms two B x B products per block, like the LU above. Every pivot (and LastPivot, which
// condensation hands to a symmetric coupled solver) is made exactly symmetric: for B = 3 only the upper
// triangle of the symmetric L_i lower[i]^T is computed and mirrored, otherwise D_{i+1} is replaced by
// (D_{i+1} + D_{i+1}^T)/2.
//
// For B = 3 the pivot inverse, the elimination step and both sweeps are written out
// (block_tridiagonal_detail::LuStep3 / LdltStep3 and the if constexpr branches below): the loops are
// latency-bound, so the step multiplies by adj(D_i) before the division 1/det(D_i) is ready, and the
// sweeps keep the running block in registers with short addition chains (docs/performance.md §11).
//
// Why no pivoting: in dynamics the mass/(beta dt^2) term makes A block diagonally dominant, for which
// block elimination without pivoting is stable (Golub & Van Loan Thm 4.5.2 / Higham §13.1); SPD
// matrices are handled stably by LDL^T. In statics a pivot can become singular or badly conditioned;
// that is detected (see min_pivot_rcond) and reported as a result, never an exception, so the Newton
// driver can regularise or cut the load step.
//
// Pivot blocks are stored inverted so that Solve is only fixed-size matrix-vector products. For B = 3
// the inverse is the adjugate over the determinant (block_tridiagonal_detail::InvertPivot3); for other
// B it is Eigen's inverse() (closed-form cofactors for B <= 4, a fixed-size partial-pivoting LU for
// B = 6). Nothing allocates after Reserve (or after the first Factorize of a given size).
#include <Eigen/Core>
#include <Eigen/Dense>

#include <cmath>
#include <limits>
#include <vector>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "engine/core/error.h"

namespace fps::engine {

template <int B>
struct BlockTridiagonalMatrix {
  static_assert(B >= 1, "block size must be positive");
  using Block = Eigen::Matrix<double, B, B>;
  static constexpr int kBlockSize = B;

  // Allocates storage for num_blocks block rows (zeroed). The only call that allocates.
  void Resize(int num_blocks) {
    FPS_DEMAND(num_blocks >= 1, "num_blocks=" << num_blocks);
    diag.assign(num_blocks, Block::Zero());
    lower.assign(num_blocks - 1, Block::Zero());
    upper.assign(num_blocks - 1, Block::Zero());
  }

  void SetZero() {
    for (Block& d : diag) d.setZero();
    for (Block& l : lower) l.setZero();
    for (Block& u : upper) u.setZero();
  }

  int size() const { return static_cast<int>(diag.size()); }

  std::vector<Block> diag;   // diag[i]  = A(i, i),   i in [0, n)
  std::vector<Block> lower;  // lower[i] = A(i+1, i), i in [0, n-1)
  std::vector<Block> upper;  // upper[i] = A(i, i+1), i in [0, n-1)

  // y = A x; x and y have length B * size() and must not overlap.
  void Multiply(const double* x, double* y) const {
    using Vec = Eigen::Matrix<double, B, 1>;
    const int n = size();
    for (int i = 0; i < n; ++i) {
      Eigen::Map<Vec> yi(y + B * i);
      yi.noalias() = diag[i] * Eigen::Map<const Vec>(x + B * i);
      if (i > 0) yi.noalias() += lower[i - 1] * Eigen::Map<const Vec>(x + B * (i - 1));
      if (i + 1 < n) yi.noalias() += upper[i] * Eigen::Map<const Vec>(x + B * (i + 1));
    }
  }
};

// Settings shared by both factorisations.
struct BlockTridiagonalParams {
  // A pivot block D is rejected when its 1-norm reciprocal condition number
  //   rcond(D) = 1 / (||D||_1 ||D^{-1}||_1)
  // is below this threshold, or when it is NaN/Inf (a non-finite entry anywhere in A reaches the next
  // pivot). The relative error of the pivot solve is about eps / rcond, so at the default 1e3 * eps
  // (~2.2e-13) a Newton correction still carries ~3 correct digits — enough for an inexact Newton
  // step; below that it is noise and the caller should regularise or cut the step.
  // Range (0, 1); 0 disables the conditioning test (non-finite pivots are still rejected).
  double min_pivot_rcond = 1e3 * std::numeric_limits<double>::epsilon();
};

namespace block_tridiagonal_detail {

// max(a, b) that returns NaN when either argument is NaN (std::max drops a NaN in its second
// argument), so a NaN column sum always makes the norm, and therefore the acceptance test, fail.
inline double MaxPropagatingNan(double a, double b) { return (a < b || std::isnan(b)) ? b : a; }

// B = 3: D^{-1} = adj(D) / det(D), adj(D)(i,j) = C_ji with the cofactors C_ij = (-1)^{i+j} M_ij,
// det(D) = sum_j d_0j C_0j (expansion along row 0). Returns det; adj receives adj(D).
inline double Adjugate3(const Eigen::Matrix<double, 3, 3>& d, Eigen::Matrix<double, 3, 3>& adj) {
  const double a00 = d(0, 0), a01 = d(0, 1), a02 = d(0, 2);
  const double a10 = d(1, 0), a11 = d(1, 1), a12 = d(1, 2);
  const double a20 = d(2, 0), a21 = d(2, 1), a22 = d(2, 2);
  adj(0, 0) = a11 * a22 - a12 * a21;  // C_00
  adj(1, 0) = a12 * a20 - a10 * a22;  // C_01
  adj(2, 0) = a10 * a21 - a11 * a20;  // C_02
  adj(0, 1) = a02 * a21 - a01 * a22;  // C_10
  adj(1, 1) = a00 * a22 - a02 * a20;  // C_11
  adj(2, 1) = a01 * a20 - a00 * a21;  // C_12
  adj(0, 2) = a01 * a12 - a02 * a11;  // C_20
  adj(1, 2) = a02 * a10 - a00 * a12;  // C_21
  adj(2, 2) = a00 * a11 - a01 * a10;  // C_22
  return a00 * adj(0, 0) + a01 * adj(1, 0) + a02 * adj(2, 0);
}

// Acceptance of a B = 3 pivot D from adj(D) and r = 1/det(D), the same test as the generic
// InvertPivot: ||D||_1 = max_j sum_i |d_ij| and ||D^{-1}||_1 = |r| ||adj(D)||_1 both finite and
// rcond = 1 / (||D||_1 ||D^{-1}||_1) >= min_rcond (NaN fails). det = 0 gives r = inf and an infinite
// (or NaN) ||D^{-1}||_1, so a singular pivot is rejected even with min_rcond = 0; a NaN entry anywhere
// in D makes det, r and ||D^{-1}||_1 NaN.
inline bool AcceptPivot3(const Eigen::Matrix<double, 3, 3>& d, const Eigen::Matrix<double, 3, 3>& adj,
                         double r, double min_rcond) {
  auto col_sum = [](const Eigen::Matrix<double, 3, 3>& m, int j) {
    return std::abs(m(0, j)) + std::abs(m(1, j)) + std::abs(m(2, j));
  };
  const double norm_d = MaxPropagatingNan(MaxPropagatingNan(col_sum(d, 0), col_sum(d, 1)), col_sum(d, 2));
  const double norm_adj =
      MaxPropagatingNan(MaxPropagatingNan(col_sum(adj, 0), col_sum(adj, 1)), col_sum(adj, 2));
  const double norm_d_inv = norm_adj * std::abs(r);
  const double rcond = 1.0 / (norm_d * norm_d_inv);
  return std::isfinite(norm_d) && std::isfinite(norm_d_inv) && rcond >= min_rcond;
}

// B = 3 InvertPivot: d_inv = adj(D) r with one division, r = 1/det(D).
inline bool InvertPivot3(const Eigen::Matrix<double, 3, 3>& d, double min_rcond,
                         Eigen::Matrix<double, 3, 3>& d_inv) {
  Eigen::Matrix<double, 3, 3> adj;
  const double r = 1.0 / Adjugate3(d, adj);
  d_inv = adj * r;
  return AcceptPivot3(d, adj, r, min_rcond);
}

// One B = 3 LU elimination step (D_i -> D_i^{-1}, W_i, D_{i+1}; equations at the top of the file),
// arranged so that the dependency chain D_i -> D_{i+1} does not wait for the division:
//   P = adj(D_i) upper[i],  M = lower[i] P          (independent of r = 1/det(D_i))
//   D_i^{-1} = adj(D_i) r,  W_i = P r,  D_{i+1} = diag[i+1] - M r
// (M r = lower[i] D_i^{-1} upper[i]; the same products as lower[i] (D_i^{-1} upper[i]) in another
// association, so the same rounding-error bound. M ~ |entry|^4 is formed unscaled: fine for entries
// below ~1e75, and a tangent's entries are stiffnesses and masses/(beta dt^2) far below that.)
// Returns the acceptance of D_i; d_next is written only when D_i is accepted.
inline bool LuStep3(const Eigen::Matrix<double, 3, 3>& d, const Eigen::Matrix<double, 3, 3>& lower,
                    const Eigen::Matrix<double, 3, 3>& upper, const Eigen::Matrix<double, 3, 3>& diag_next,
                    double min_rcond, Eigen::Matrix<double, 3, 3>& d_inv, Eigen::Matrix<double, 3, 3>& w,
                    Eigen::Matrix<double, 3, 3>& d_next) {
  Eigen::Matrix<double, 3, 3> adj, p, m;
  const double r = 1.0 / Adjugate3(d, adj);
  p.noalias() = adj * upper;
  m.noalias() = lower * p;
  d_inv = adj * r;
  w = p * r;
  const bool ok = AcceptPivot3(d, adj, r, min_rcond);
  if (ok) d_next = diag_next - m * r;
  return ok;
}

// One B = 3 LDL^T elimination step, arranged like LuStep3 (r = 1/det(D_i)):
//   Q = lower[i] adj(D_i),  M = Q lower[i]^T (symmetric: upper triangle computed and mirrored),
//   D_i^{-1} = adj(D_i) r,  L_i = Q r,  D_{i+1} = sym(diag[i+1]) - M r,  sym(G) = (G + G^T)/2.
// Returns the acceptance of D_i; d_next is written only when D_i is accepted.
inline bool LdltStep3(const Eigen::Matrix<double, 3, 3>& d, const Eigen::Matrix<double, 3, 3>& lower,
                      const Eigen::Matrix<double, 3, 3>& diag_next, double min_rcond,
                      Eigen::Matrix<double, 3, 3>& d_inv, Eigen::Matrix<double, 3, 3>& l,
                      Eigen::Matrix<double, 3, 3>& d_next) {
  Eigen::Matrix<double, 3, 3> adj, q;
  const double r = 1.0 / Adjugate3(d, adj);
  q.noalias() = lower * adj;
  double m[3][3];
  for (int c = 0; c < 3; ++c)
    for (int rr = 0; rr <= c; ++rr) m[rr][c] = q(rr, 0) * lower(c, 0) + q(rr, 1) * lower(c, 1) + q(rr, 2) * lower(c, 2);
  d_inv = adj * r;
  l = q * r;
  const bool ok = AcceptPivot3(d, adj, r, min_rcond);
  if (ok) {
    for (int c = 0; c < 3; ++c) {
      for (int rr = 0; rr <= c; ++rr) {
        const double g = rr == c ? diag_next(rr, rr) : 0.5 * (diag_next(rr, c) + diag_next(c, rr));
        d_next(rr, c) = d_next(c, rr) = g - m[rr][c] * r;
      }
    }
  }
  return ok;
}

// Inverts pivot D into d_inv and reports whether D is acceptable (finite, rcond >= min_rcond).
// The rcond is exact in the 1-norm because the inverse is formed anyway; written as !(x >= t) so
// that NaN fails.
template <int B>
bool InvertPivot(const Eigen::Matrix<double, B, B>& d, double min_rcond,
                 Eigen::Matrix<double, B, B>& d_inv) {
  if constexpr (B == 3) {
    return InvertPivot3(d, min_rcond, d_inv);
  } else {
    d_inv = d.inverse();
    const double norm_d = d.cwiseAbs().colwise().sum().maxCoeff();
    const double norm_d_inv = d_inv.cwiseAbs().colwise().sum().maxCoeff();
    const double rcond = 1.0 / (norm_d * norm_d_inv);
    return std::isfinite(norm_d) && std::isfinite(norm_d_inv) && rcond >= min_rcond;
  }
}

}  // namespace block_tridiagonal_detail

// General (nonsymmetric) block LU without pivoting. See the equations at the top of this file.
template <int B>
class BlockTridiagonalLu {
 public:
  using Block = Eigen::Matrix<double, B, B>;
  using Vec = Eigen::Matrix<double, B, 1>;
  static constexpr int kBlockSize = B;
  static constexpr bool kSymmetricOnly = false;

  explicit BlockTridiagonalLu(BlockTridiagonalParams params = {}) : params_(params) {}

  // Allocates for systems of up to num_blocks block rows.
  void Reserve(int num_blocks) {
    d_inv_.reserve(num_blocks);
    lower_.reserve(num_blocks);
    w_.reserve(num_blocks);
  }

  // Factorises A. Returns false and sets failed_block() to the first pivot D_k that is non-finite or
  // has rcond below params.min_pivot_rcond; D_0..D_{k-1} stay valid. If only the last pivot fails
  // (failed_block() == size-1) LastPivot(), ForwardSubstitute() and BackSubstituteFromLast() are still
  // valid: condensation onto the top node does not need D_{n-1} to be invertible on its own.
  bool Factorize(const BlockTridiagonalMatrix<B>& a) {
    const int n = a.size();
    FPS_DEMAND(n >= 1, "n=" << n);
    FPS_DEMAND(static_cast<int>(a.lower.size()) == n - 1 && static_cast<int>(a.upper.size()) == n - 1,
               "n=" << n << " lower=" << a.lower.size() << " upper=" << a.upper.size());
    // resize() within the reserved capacity does not allocate.
    d_inv_.resize(n);
    lower_.resize(n - 1);
    w_.resize(n - 1);
    n_ = n;
    failed_block_ = -1;

    if constexpr (B == 3) {
      // The running pivot is a local so that it can stay in registers from step to step.
      Block pivot = a.diag[0];
      for (int i = 0; i + 1 < n; ++i) {
        if (!block_tridiagonal_detail::LuStep3(pivot, a.lower[i], a.upper[i], a.diag[i + 1],
                                               params_.min_pivot_rcond, d_inv_[i], w_[i], pivot)) {
          last_pivot_ = pivot;
          failed_block_ = i;
          return false;
        }
        // M_i = D_i^{-1} lower[i-1] (stored at lower_[i-1]); not on the chain D_i -> D_{i+1}.
        if (i > 0) lower_[i - 1].noalias() = d_inv_[i] * a.lower[i - 1];
      }
      // A copy (the factorisation stays valid if A is reassembled): ForwardSubstitute's last block
      // is y_{n-1} = b_{n-1} - lower[n-2] z_{n-2}, which needs no D_{n-1}^{-1}.
      if (n > 1) lower_[n - 2] = a.lower[n - 2];
      last_pivot_ = pivot;
    } else {
      last_pivot_ = a.diag[0];
      for (int i = 0; i + 1 < n; ++i) {
        if (!block_tridiagonal_detail::InvertPivot<B>(last_pivot_, params_.min_pivot_rcond, d_inv_[i])) {
          failed_block_ = i;
          return false;
        }
        lower_[i].noalias() = a.lower[i] * d_inv_[i];  // L_i: the B != 3 scheme stores it
        w_[i].noalias() = d_inv_[i] * a.upper[i];
        last_pivot_ = a.diag[i + 1];
        last_pivot_.noalias() -= a.lower[i] * w_[i];
      }
    }
    if (!block_tridiagonal_detail::InvertPivot<B>(last_pivot_, params_.min_pivot_rcond,
                                                  d_inv_[n - 1])) {
      failed_block_ = n - 1;
      return false;
    }
    return true;
  }

  // Solves A x = b in place; b has length B * size().
  void Solve(double* b) const {
    ForwardSubstitute(b);
    BackSubstitute(b);
  }

  // D_{n-1} = A_nn - A_nI A_II^{-1} A_In.
  const Block& LastPivot() const { return last_pivot_; }

  // Forward sweep in place: afterwards the last block holds g = y_{n-1} = b_n - A_nI A_II^{-1} b_I,
  // and blocks 0..n-2 hold z_i = D_i^{-1} y_i for B = 3, y_i otherwise (input of
  // BackSubstituteFromLast only).
  void ForwardSubstitute(double* b) const {
    if constexpr (B == 3) {
      // Written out so that z stays in registers between blocks. c = D_i^{-1} b_i does not depend on
      // z_{i-1}, so only M_i z_{i-1} is on the chain from block to block, associated as
      // (c - m0 z0) - (m1 z1 + m2 z2) (m_k = column k): one multiplication and two additions deep.
      if (n_ == 1) return;  // g = b_0
      const double* d = d_inv_[0].data();  // column-major: D^{-1}(r,c) = d[r + 3c]
      double z0 = d[0] * b[0] + d[3] * b[1] + d[6] * b[2];
      double z1 = d[1] * b[0] + d[4] * b[1] + d[7] * b[2];
      double z2 = d[2] * b[0] + d[5] * b[1] + d[8] * b[2];
      b[0] = z0;
      b[1] = z1;
      b[2] = z2;
      for (int i = 1; i + 1 < n_; ++i) {
        d = d_inv_[i].data();
        const double* m = lower_[i - 1].data();  // M_i = D_i^{-1} lower[i-1]
        double* bi = b + 3 * i;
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
      // g = y_{n-1} = b_{n-1} - lower[n-2] z_{n-2}.
      const double* l = lower_[n_ - 2].data();
      double* last = b + 3 * (n_ - 1);
      last[0] = (last[0] - l[0] * z0) - (l[3] * z1 + l[6] * z2);
      last[1] = (last[1] - l[1] * z0) - (l[4] * z1 + l[7] * z2);
      last[2] = (last[2] - l[2] * z0) - (l[5] * z1 + l[8] * z2);
    } else {
      for (int i = 0; i + 1 < n_; ++i) {  // y_{i+1} = b_{i+1} - L_i y_i
        Eigen::Map<Vec>(b + B * (i + 1)).noalias() -= lower_[i] * Eigen::Map<const Vec>(b + B * i);
      }
    }
  }

  // Backward sweep in place (b from ForwardSubstitute); solves the last block with D_{n-1}^{-1} first.
  void BackSubstitute(double* b) const {
    Eigen::Map<Vec> last(b + B * (n_ - 1));
    const Vec x_last = d_inv_[n_ - 1] * last;
    last = x_last;
    BackSubstituteFromLast(b);
  }

  // x_i = z_i - W_i x_{i+1} (B = 3) or D_i^{-1} y_i - W_i x_{i+1} in place for blocks 0..n-2, when the
  // last block of b already holds x_{n-1} (e.g. the top node's solution from the coupled, condensed
  // system) and blocks 0..n-2 hold what ForwardSubstitute left there.
  void BackSubstituteFromLast(double* b) const {
    if constexpr (B == 3) {
      // As in ForwardSubstitute: x in registers, (z - w0 x0) - (w1 x1 + w2 x2).
      const double* last = b + 3 * (n_ - 1);
      double x0 = last[0], x1 = last[1], x2 = last[2];
      for (int i = n_ - 2; i >= 0; --i) {
        const double* w = w_[i].data();
        double* bi = b + 3 * i;
        const double n0 = (bi[0] - w[0] * x0) - (w[3] * x1 + w[6] * x2);
        const double n1 = (bi[1] - w[1] * x0) - (w[4] * x1 + w[7] * x2);
        const double n2 = (bi[2] - w[2] * x0) - (w[5] * x1 + w[8] * x2);
        x0 = bi[0] = n0;
        x1 = bi[1] = n1;
        x2 = bi[2] = n2;
      }
    } else {
      for (int i = n_ - 2; i >= 0; --i) {  // x_i = D_i^{-1} y_i - W_i x_{i+1}
        Eigen::Map<Vec> bi(b + B * i);
        const Vec z = d_inv_[i] * bi;
        bi.noalias() = z - w_[i] * Eigen::Map<const Vec>(b + B * (i + 1));
      }
    }
  }

  int size() const { return n_; }
  int failed_block() const { return failed_block_; }

 private:
  BlockTridiagonalParams params_;
  int n_ = 0;
  int failed_block_ = -1;
  std::vector<Block> d_inv_;  // D_i^{-1}, i in [0, n)
  // B = 3: lower_[i] = M_{i+1} = D_{i+1}^{-1} A(i+1, i) for i in [0, n-2), lower_[n-2] = a copy of
  // A(n-1, n-2); B != 3: L_i = lower[i] D_i^{-1}.
  std::vector<Block> lower_;
  std::vector<Block> w_;      // W_i = D_i^{-1} upper[i]
  Block last_pivot_ = Block::Zero();
};

// Symmetric block LDL^T. Reads only diag (assumed symmetric) and lower; upper is ignored.
template <int B>
class BlockTridiagonalLdlt {
 public:
  using Block = Eigen::Matrix<double, B, B>;
  using Vec = Eigen::Matrix<double, B, 1>;
  static constexpr int kBlockSize = B;
  static constexpr bool kSymmetricOnly = true;

  explicit BlockTridiagonalLdlt(BlockTridiagonalParams params = {}) : params_(params) {}

  void Reserve(int num_blocks) {
    d_inv_.reserve(num_blocks);
    l_.reserve(num_blocks);
    lt_.reserve(num_blocks);
  }

  // Same contract as BlockTridiagonalLu::Factorize.
  bool Factorize(const BlockTridiagonalMatrix<B>& a) {
    const int n = a.size();
    FPS_DEMAND(n >= 1, "n=" << n);
    FPS_DEMAND(static_cast<int>(a.lower.size()) == n - 1, "n=" << n << " lower=" << a.lower.size());
    d_inv_.resize(n);
    l_.resize(n - 1);
    if constexpr (B == 3) lt_.resize(n - 1);
    n_ = n;
    failed_block_ = -1;

    if constexpr (B == 3) {
      if (keep_pivots_) pivot_.resize(n);
      return Eliminate3(a, 0, a.diag[0]);
    } else {
      last_pivot_ = a.diag[0];
      for (int i = 0; i + 1 < n; ++i) {
        if (!block_tridiagonal_detail::InvertPivot<B>(last_pivot_, params_.min_pivot_rcond, d_inv_[i])) {
          failed_block_ = i;
          return false;
        }
        l_[i].noalias() = a.lower[i] * d_inv_[i];
        last_pivot_ = a.diag[i + 1];
        last_pivot_.noalias() -= l_[i] * a.lower[i].transpose();
        // Rounding makes L_i lower[i]^T slightly unsymmetric; re-symmetrise so every pivot (and
        // LastPivot, which condensation hands to a symmetric coupled solver) stays exactly symmetric.
        last_pivot_ = 0.5 * (last_pivot_ + last_pivot_.transpose()).eval();
      }
    }
    if (!block_tridiagonal_detail::InvertPivot<B>(last_pivot_, params_.min_pivot_rcond,
                                                  d_inv_[n - 1])) {
      failed_block_ = n - 1;
      return false;
    }
    return true;
  }

  // B = 3. Keeps each step's pivot D_i (the Schur-complemented diagonal block i) from the next
  // Factorize on, for FactorizeFrom: 9 stores a block (off by default).
  void SetKeepPivots(bool keep) { keep_pivots_ = keep; }
  // B = 3. The factorisation of `a`, given that the last Factorize or FactorizeFrom succeeded, with
  // SetKeepPivots(true), for a matrix of the same size that differs from that one only in rows
  // k .. n-1 (diag[k..], lower[k-1..], upper ignored): the steps before k - 1 are kept (their operands
  // are unchanged) and elimination restarts at step k - 1 from its kept pivot. The same bits
  // as Factorize(a), for a fraction (n - k + 1) / n of its work. A seabed touchdown changes the
  // diagonal blocks of its nodes (StrongCoupling's node-block seabed refresh, docs/performance.md §43).
  bool FactorizeFrom(const BlockTridiagonalMatrix<B>& a, int k) {
    static_assert(B == 3, "FactorizeFrom is written for B = 3");
    FPS_DEMAND(keep_pivots_ && a.size() == n_ && static_cast<int>(pivot_.size()) == n_ && failed_block_ < 0,
               "FactorizeFrom needs a kept factorisation of the same size (n=" << a.size() << ", had " << n_ << ")");
    FPS_DEMAND(k >= 0 && k < n_, "k=" << k << " n=" << n_);
    if (k <= 1) return Eliminate3(a, 0, a.diag[0]);
    const Block pivot = pivot_[k - 1];
    return Eliminate3(a, k - 1, pivot);
  }

  void Solve(double* b) const {
    ForwardSubstitute(b);
    BackSubstitute(b);
  }

  const Block& LastPivot() const { return last_pivot_; }

  // L y = b in place; afterwards the last block holds g = b_n - A_nI A_II^{-1} b_I.
  void ForwardSubstitute(double* b) const {
    if constexpr (B == 3) {
      ForwardSubstitute(b, b + 3 * (n_ - 1));
    } else {
      for (int i = 0; i + 1 < n_; ++i) {
        Eigen::Map<Vec>(b + B * (i + 1)).noalias() -= l_[i] * Eigen::Map<const Vec>(b + B * i);
      }
    }
  }

  // B = 3: the same sweep with the last block apart from the others: interior = blocks 0..n-2
  // (3 (n-1) doubles), last = block n-1 (3 doubles), so that strong coupling sweeps a line's rows in
  // the system's right-hand side in place, its top block in a local (StrongCoupling::Solve; the copy
  // in and out of a work vector was 258 M instructions of 15 s of the case study, docs §31).
  //
  // y in registers, (b - l0 y0) - (l1 y1 + l2 y2) with l_k = column k of L_i. With SSE2, rows 0 and 1
  // run in the two lanes of one register (l_k's rows 0 and 1 are adjacent, column-major) and row 2 as
  // a scalar: each lane performs row r's operations in the scalar code's order (products, then the
  // same two subtractions and one addition), and -ffp-contract=off keeps them unfused, so the bits
  // are those of the scalar loop (the #else branch; tests/stc_condensed_solve_test.cc compares both).
  void ForwardSubstitute(double* interior, double* last) const {
    static_assert(B == 3, "the split sweep is written for B = 3");
    if (n_ == 1) return;  // g = b_0
#if defined(__SSE2__)
    // The factors' pointer and n_ in locals (ForwardLane), the last block peeled: the stores through
    // __m128d (a may_alias type) otherwise make the compiler reload both every block (30
    // instructions a block; 38 with the reloads, against the scalar loop's 37, docs §31).
    ForwardLane a{l_.data(), _mm_loadu_pd(interior), interior[2]};
    const int n = n_;
    for (int i = 0; i + 2 < n; ++i) a.Step(i, interior + 3 * (i + 1));
    a.Step(n - 2, last);
#else
    double y0 = interior[0], y1 = interior[1], y2 = interior[2];
    for (int i = 0; i + 1 < n_; ++i) {
      const double* l = l_[i].data();  // column-major: L_i(r,c) = l[r + 3c]
      double* bn = i + 2 < n_ ? interior + 3 * (i + 1) : last;
      const double n0 = (bn[0] - l[0] * y0) - (l[3] * y1 + l[6] * y2);
      const double n1 = (bn[1] - l[1] * y0) - (l[4] * y1 + l[7] * y2);
      const double n2 = (bn[2] - l[2] * y0) - (l[5] * y1 + l[8] * y2);
      y0 = bn[0] = n0;
      y1 = bn[1] = n1;
      y2 = bn[2] = n2;
    }
#endif
  }

  void BackSubstitute(double* b) const {
    Eigen::Map<Vec> last(b + B * (n_ - 1));
    const Vec x_last = d_inv_[n_ - 1] * last;
    last = x_last;
    BackSubstituteFromLast(b);
  }

  // D x = y - L^T x_{next} in place for blocks 0..n-2, the last block already holding x_{n-1}.
  void BackSubstituteFromLast(double* b) const {
    if constexpr (B == 3) {
      BackSubstituteFromLast(b, b + 3 * (n_ - 1));
    } else {
      for (int i = n_ - 2; i >= 0; --i) {
        Eigen::Map<Vec> bi(b + B * i);
        const Vec z = d_inv_[i] * bi;
        bi.noalias() = z - l_[i].transpose() * Eigen::Map<const Vec>(b + B * (i + 1));
      }
    }
  }

  // B = 3, the last block apart (see the split ForwardSubstitute): x_{n-1} read from last (not
  // written), blocks 0..n-2 of interior solved in place.
  //
  // x in registers; D_i^{-1} y_i does not depend on x_{i+1}, so only L_i^T x_{i+1} is on the chain
  // from block to block: x_i = z - (l0 x0 + l1 x1 + l2 x2), z = (d0 y0 + d1 y1) + d2 y2, with l_k =
  // column k of L_i^T (row k of L_i) and d_k = column k of D_i^{-1}. With SSE2 rows 0 and 1 in two
  // lanes, row 2 scalar (50 instructions a block against the scalar loop's 59), as in the forward
  // sweep: each lane is row r's scalar expression, so the same bits. L_i^T is stored (lt_) so that
  // its columns' rows 0 and 1 are adjacent; the scalar loop
  // (#else) reads the rows of L_i instead, the same numbers.
  void BackSubstituteFromLast(double* interior, const double* last) const {
    static_assert(B == 3, "the split sweep is written for B = 3");
#if defined(__SSE2__)
    BackLane a{d_inv_.data(), lt_.data(), interior, _mm_loadu_pd(last), last[2]};  // in locals, as forward
    for (int i = n_ - 2; i >= 0; --i) a.Step(i);
#else
    double x0 = last[0], x1 = last[1], x2 = last[2];
    for (int i = n_ - 2; i >= 0; --i) {
      const double* d = d_inv_[i].data();
      const double* l = l_[i].data();  // L_i^T(r,c) = L_i(c,r) = l[c + 3r]
      double* bi = interior + 3 * i;
      const double y0 = bi[0], y1 = bi[1], y2 = bi[2];
      const double z0 = d[0] * y0 + d[3] * y1 + d[6] * y2;
      const double z1 = d[1] * y0 + d[4] * y1 + d[7] * y2;
      const double z2 = d[2] * y0 + d[5] * y1 + d[8] * y2;
      const double n0 = z0 - (l[0] * x0 + l[1] * x1 + l[2] * x2);
      const double n1 = z1 - (l[3] * x0 + l[4] * x1 + l[5] * x2);
      const double n2 = z2 - (l[6] * x0 + l[7] * x1 + l[8] * x2);
      x0 = bi[0] = n0;
      x1 = bi[1] = n1;
      x2 = bi[2] = n2;
    }
#endif
  }

  // Two factorisations' split sweeps at once, block by block in one loop (B = 3): a sweep is one
  // chain of dependent 3×3 products, latency-bound (≈ 11 cycles a block here), and two independent
  // chains interleaved run in nearly the time of one. Each factorisation's own operations are those
  // of ForwardSubstitute(interior, last) / BackSubstituteFromLast(interior, last) in their order, so
  // the same bits (tests/stc_condensed_solve_test.cc); the sweeps may have different lengths.
  static void ForwardSubstitutePair(const BlockTridiagonalLdlt& p, double* p_interior, double* p_last,
                                    const BlockTridiagonalLdlt& q, double* q_interior, double* q_last) {
    static_assert(B == 3, "the paired sweeps are written for B = 3");
#if defined(__SSE2__)
    if (p.n_ == 1 || q.n_ == 1) {
      p.ForwardSubstitute(p_interior, p_last);
      q.ForwardSubstitute(q_interior, q_last);
      return;
    }
    ForwardLane a{p.l_.data(), _mm_loadu_pd(p_interior), p_interior[2]};
    ForwardLane b{q.l_.data(), _mm_loadu_pd(q_interior), q_interior[2]};
    const int na = p.n_ - 2, nb = q.n_ - 2;  // interior steps of each
    const int both = na < nb ? na : nb;
    int i = 0;
    for (; i < both; ++i) {
      a.Step(i, p_interior + 3 * (i + 1));
      b.Step(i, q_interior + 3 * (i + 1));
    }
    for (int k = i; k < na; ++k) a.Step(k, p_interior + 3 * (k + 1));
    for (int k = i; k < nb; ++k) b.Step(k, q_interior + 3 * (k + 1));
    a.Step(na, p_last);
    b.Step(nb, q_last);
#else
    p.ForwardSubstitute(p_interior, p_last);
    q.ForwardSubstitute(q_interior, q_last);
#endif
  }

  static void BackSubstituteFromLastPair(const BlockTridiagonalLdlt& p, double* p_interior, const double* p_last,
                                         const BlockTridiagonalLdlt& q, double* q_interior, const double* q_last) {
    static_assert(B == 3, "the paired sweeps are written for B = 3");
#if defined(__SSE2__)
    BackLane a{p.d_inv_.data(), p.lt_.data(), p_interior, _mm_loadu_pd(p_last), p_last[2]};
    BackLane b{q.d_inv_.data(), q.lt_.data(), q_interior, _mm_loadu_pd(q_last), q_last[2]};
    int ia = p.n_ - 2, ib = q.n_ - 2;  // each from its last interior block down
    for (; ia >= 0 && ib >= 0; --ia, --ib) {
      a.Step(ia);
      b.Step(ib);
    }
    for (; ia >= 0; --ia) a.Step(ia);
    for (; ib >= 0; --ib) b.Step(ib);
#else
    p.BackSubstituteFromLast(p_interior, p_last);
    q.BackSubstituteFromLast(q_interior, q_last);
#endif
  }

  int size() const { return n_; }
  int failed_block() const { return failed_block_; }

#if defined(__SSE2__)
  // One factorisation's split sweep, its state in registers (B = 3; ForwardSubstitute and
  // BackSubstituteFromLast say the form and why the bits are the scalar loop's). The single and the
  // paired sweeps run these steps.
  struct ForwardLane {
    const Block* lf;  // L_i, column-major: L_i(r,c) = l[r + 3c]
    __m128d y01;
    double y2;
    [[gnu::always_inline]] void Step(int i, double* bn) {
      const double* l = lf[i].data();
      const __m128d y0v = _mm_unpacklo_pd(y01, y01), y1v = _mm_unpackhi_pd(y01, y01), y2v = _mm_set1_pd(y2);
      const __m128d p0 = _mm_mul_pd(_mm_loadu_pd(l), y0v);
      const __m128d p12 = _mm_add_pd(_mm_mul_pd(_mm_loadu_pd(l + 3), y1v), _mm_mul_pd(_mm_loadu_pd(l + 6), y2v));
      const double q2 = l[5] * _mm_cvtsd_f64(y1v) + l[8] * y2;
      const double n2 = (bn[2] - l[2] * _mm_cvtsd_f64(y0v)) - q2;
      y01 = _mm_sub_pd(_mm_sub_pd(_mm_loadu_pd(bn), p0), p12);
      _mm_storeu_pd(bn, y01);
      y2 = bn[2] = n2;
    }
  };
  struct BackLane {
    const Block* df;  // D_i^{-1}, column-major: D^{-1}(r,c) = d[r + 3c]
    const Block* tf;  // L_i^T, column-major: L_i^T(r,c) = t[r + 3c] = L_i(c,r)
    double* interior;
    __m128d x01;
    double x2;
    [[gnu::always_inline]] void Step(int i) {
      const double* d = df[i].data();
      const double* t = tf[i].data();
      double* bi = interior + 3 * i;
      const __m128d ya = _mm_loadu_pd(bi);
      const double y2 = bi[2];
      const __m128d y0v = _mm_unpacklo_pd(ya, ya), y1v = _mm_unpackhi_pd(ya, ya), y2v = _mm_set1_pd(y2);
      const __m128d z01 = _mm_add_pd(_mm_add_pd(_mm_mul_pd(_mm_loadu_pd(d), y0v), _mm_mul_pd(_mm_loadu_pd(d + 3), y1v)),
                                     _mm_mul_pd(_mm_loadu_pd(d + 6), y2v));
      const double z2 = d[2] * _mm_cvtsd_f64(y0v) + d[5] * _mm_cvtsd_f64(y1v) + d[8] * y2;
      const __m128d x0v = _mm_unpacklo_pd(x01, x01), x1v = _mm_unpackhi_pd(x01, x01), x2v = _mm_set1_pd(x2);
      const __m128d s01 = _mm_add_pd(_mm_add_pd(_mm_mul_pd(_mm_loadu_pd(t), x0v), _mm_mul_pd(_mm_loadu_pd(t + 3), x1v)),
                                     _mm_mul_pd(_mm_loadu_pd(t + 6), x2v));
      const double n2 = z2 - (t[2] * _mm_cvtsd_f64(x0v) + t[5] * _mm_cvtsd_f64(x1v) + t[8] * x2);
      x01 = _mm_sub_pd(z01, s01);
      _mm_storeu_pd(bi, x01);
      x2 = bi[2] = n2;
    }
  };
#endif

 private:
  BlockTridiagonalParams params_;
  int n_ = 0;
  int failed_block_ = -1;
  std::vector<Block> d_inv_;  // D_i^{-1}, i in [0, n)
  std::vector<Block> l_;      // L_i = lower[i] D_i^{-1}
  std::vector<Block> lt_;     // B = 3: L_i^T (the back sweep's operand, see BackSubstituteFromLast)
  bool keep_pivots_ = false;
  std::vector<Block> pivot_;  // B = 3 with keep_pivots_: D_i, the pivot entering step i
  Block last_pivot_ = Block::Zero();

  // B = 3: the elimination steps start .. n-2 from `pivot` (D_start), then the last pivot's inverse.
  bool Eliminate3(const BlockTridiagonalMatrix<B>& a, int start, Block pivot) {
    const int n = n_;
    failed_block_ = -1;
    for (int i = start; i + 1 < n; ++i) {
      if (keep_pivots_) pivot_[i] = pivot;
      if (!block_tridiagonal_detail::LdltStep3(pivot, a.lower[i], a.diag[i + 1], params_.min_pivot_rcond, d_inv_[i],
                                               l_[i], pivot)) {
        last_pivot_ = pivot;
        failed_block_ = i;
        return false;
      }
      // L_i^T, for the back sweep's row pairs (BackSubstituteFromLast): 9 copies per block here
      // against ~3 loads saved per block in each of the ~8.5 back sweeps per factorisation of the
      // case study (150 444 sweeps, 17 791 factorisations in 15 s, docs/performance.md §31).
      lt_[i] = l_[i].transpose();
    }
    last_pivot_ = pivot;
    if (keep_pivots_) pivot_[n - 1] = pivot;
    if (!block_tridiagonal_detail::InvertPivot<B>(last_pivot_, params_.min_pivot_rcond, d_inv_[n - 1])) {
      failed_block_ = n - 1;
      return false;
    }
    return true;
  }
};

}  // namespace fps::engine
