// Cost of one line's Newton solve: block LU vs block LDL^T, B = 3 (truss) and B = 6 (frame), per block
// row. n = 130 is a typical line discretisation; n = 1000 shows the O(n) scaling once data leaves L1.
//
// namespace reference holds a copy (detail namespace renamed old_detail) of the solvers as they were
// before the faster factorisation (docs/performance.md §11): a BENCHMARK BASELINE only, so that old
// and new run side by side in one process on the same matrices. Nothing outside this file uses it.
#include "engine/solvers/block_tridiagonal.h"
#include "engine/solvers/block_tridiagonal_twisted.h"

#include <benchmark/benchmark.h>

#include <cstdint>
#include <random>
#include <vector>

namespace fps::engine {
namespace reference {

// ---- Baseline copy (pre-§11 engine/solvers/block_tridiagonal.h); do not edit. ----
namespace old_detail {

// Inverts pivot D into d_inv and reports whether D is acceptable (finite, rcond >= min_rcond).
// The rcond is exact in the 1-norm because the inverse is formed anyway; written as !(x >= t) so
// that NaN fails.
template <int B>
bool InvertPivot(const Eigen::Matrix<double, B, B>& d, double min_rcond,
                 Eigen::Matrix<double, B, B>& d_inv) {
  d_inv = d.inverse();
  const double norm_d = d.cwiseAbs().colwise().sum().maxCoeff();
  const double norm_d_inv = d_inv.cwiseAbs().colwise().sum().maxCoeff();
  const double rcond = 1.0 / (norm_d * norm_d_inv);
  return std::isfinite(norm_d) && std::isfinite(norm_d_inv) && rcond >= min_rcond;
}

}  // namespace old_detail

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
    l_.reserve(num_blocks);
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
    l_.resize(n - 1);
    w_.resize(n - 1);
    n_ = n;
    failed_block_ = -1;

    last_pivot_ = a.diag[0];
    for (int i = 0; i + 1 < n; ++i) {
      if (!old_detail::InvertPivot<B>(last_pivot_, params_.min_pivot_rcond, d_inv_[i])) {
        failed_block_ = i;
        return false;
      }
      l_[i].noalias() = a.lower[i] * d_inv_[i];
      w_[i].noalias() = d_inv_[i] * a.upper[i];
      last_pivot_ = a.diag[i + 1];
      last_pivot_.noalias() -= a.lower[i] * w_[i];
    }
    if (!old_detail::InvertPivot<B>(last_pivot_, params_.min_pivot_rcond,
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

  // L y = b in place; afterwards the last block holds g = b_n - A_nI A_II^{-1} b_I.
  void ForwardSubstitute(double* b) const {
    for (int i = 0; i + 1 < n_; ++i) {
      Eigen::Map<Vec>(b + B * (i + 1)).noalias() -= l_[i] * Eigen::Map<const Vec>(b + B * i);
    }
  }

  // U x = y in place (y from ForwardSubstitute); solves the last block with D_{n-1}^{-1} first.
  void BackSubstitute(double* b) const {
    Eigen::Map<Vec> last(b + B * (n_ - 1));
    const Vec x_last = d_inv_[n_ - 1] * last;
    last = x_last;
    BackSubstituteFromLast(b);
  }

  // U x = y in place for blocks 0..n-2, when the last block of b already holds x_{n-1} (e.g. the top
  // node's solution from the coupled, condensed system).
  void BackSubstituteFromLast(double* b) const {
    for (int i = n_ - 2; i >= 0; --i) {
      Eigen::Map<Vec> bi(b + B * i);
      const Vec z = d_inv_[i] * bi;
      bi.noalias() = z - w_[i] * Eigen::Map<const Vec>(b + B * (i + 1));
    }
  }

  int size() const { return n_; }
  int failed_block() const { return failed_block_; }

 private:
  BlockTridiagonalParams params_;
  int n_ = 0;
  int failed_block_ = -1;
  std::vector<Block> d_inv_;  // D_i^{-1}, i in [0, n)
  std::vector<Block> l_;      // L_i = lower[i] D_i^{-1}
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
  }

  // Same contract as BlockTridiagonalLu::Factorize.
  bool Factorize(const BlockTridiagonalMatrix<B>& a) {
    const int n = a.size();
    FPS_DEMAND(n >= 1, "n=" << n);
    FPS_DEMAND(static_cast<int>(a.lower.size()) == n - 1, "n=" << n << " lower=" << a.lower.size());
    d_inv_.resize(n);
    l_.resize(n - 1);
    n_ = n;
    failed_block_ = -1;

    last_pivot_ = a.diag[0];
    for (int i = 0; i + 1 < n; ++i) {
      if (!old_detail::InvertPivot<B>(last_pivot_, params_.min_pivot_rcond, d_inv_[i])) {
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
    if (!old_detail::InvertPivot<B>(last_pivot_, params_.min_pivot_rcond,
                                                  d_inv_[n - 1])) {
      failed_block_ = n - 1;
      return false;
    }
    return true;
  }

  void Solve(double* b) const {
    ForwardSubstitute(b);
    BackSubstitute(b);
  }

  const Block& LastPivot() const { return last_pivot_; }

  void ForwardSubstitute(double* b) const {
    for (int i = 0; i + 1 < n_; ++i) {
      Eigen::Map<Vec>(b + B * (i + 1)).noalias() -= l_[i] * Eigen::Map<const Vec>(b + B * i);
    }
  }

  void BackSubstitute(double* b) const {
    Eigen::Map<Vec> last(b + B * (n_ - 1));
    const Vec x_last = d_inv_[n_ - 1] * last;
    last = x_last;
    BackSubstituteFromLast(b);
  }

  void BackSubstituteFromLast(double* b) const {
    for (int i = n_ - 2; i >= 0; --i) {
      Eigen::Map<Vec> bi(b + B * i);
      const Vec z = d_inv_[i] * bi;
      bi.noalias() = z - l_[i].transpose() * Eigen::Map<const Vec>(b + B * (i + 1));
    }
  }

  int size() const { return n_; }
  int failed_block() const { return failed_block_; }

 private:
  BlockTridiagonalParams params_;
  int n_ = 0;
  int failed_block_ = -1;
  std::vector<Block> d_inv_;  // D_i^{-1}, i in [0, n)
  std::vector<Block> l_;      // L_i = lower[i] D_i^{-1}
  Block last_pivot_ = Block::Zero();
};

// ---- End of baseline copy. ----

// ---- Baseline copy of the B = 3 LU as it was before docs/performance.md §15 (the forward sweep
// z_i = D_i^{-1} y_i, y_{i+1} = b_{i+1} - lower[i] z_i: two 3x3 products on the chain per block);
// Factorize uses the engine's block_tridiagonal_detail::LuStep3, which §15 did not change. ----
class BlockTridiagonalLu3Section11 {
 public:
  using Block = Eigen::Matrix3d;
  static constexpr int kBlockSize = 3;

  void Reserve(int num_blocks) {
    d_inv_.reserve(num_blocks);
    lower_.reserve(num_blocks);
    w_.reserve(num_blocks);
  }

  bool Factorize(const BlockTridiagonalMatrix<3>& a) {
    const int n = a.size();
    d_inv_.resize(n);
    lower_.resize(n - 1);
    w_.resize(n - 1);
    n_ = n;
    Block pivot = a.diag[0];
    for (int i = 0; i + 1 < n; ++i) {
      lower_[i] = a.lower[i];
      if (!block_tridiagonal_detail::LuStep3(pivot, a.lower[i], a.upper[i], a.diag[i + 1],
                                             params_.min_pivot_rcond, d_inv_[i], w_[i], pivot))
        return false;
    }
    return block_tridiagonal_detail::InvertPivot<3>(pivot, params_.min_pivot_rcond, d_inv_[n - 1]);
  }

  void Solve(double* b) const {
    double y0 = b[0], y1 = b[1], y2 = b[2];
    for (int i = 0; i + 1 < n_; ++i) {
      const double* d = d_inv_[i].data();
      const double* l = lower_[i].data();
      double* bi = b + 3 * i;
      const double z0 = d[0] * y0 + d[3] * y1 + d[6] * y2;
      const double z1 = d[1] * y0 + d[4] * y1 + d[7] * y2;
      const double z2 = d[2] * y0 + d[5] * y1 + d[8] * y2;
      bi[0] = z0;
      bi[1] = z1;
      bi[2] = z2;
      y0 = (bi[3] - l[0] * z0) - (l[3] * z1 + l[6] * z2);
      y1 = (bi[4] - l[1] * z0) - (l[4] * z1 + l[7] * z2);
      y2 = (bi[5] - l[2] * z0) - (l[5] * z1 + l[8] * z2);
    }
    const double* d = d_inv_[n_ - 1].data();
    double* last = b + 3 * (n_ - 1);
    double x0 = d[0] * y0 + d[3] * y1 + d[6] * y2;
    double x1 = d[1] * y0 + d[4] * y1 + d[7] * y2;
    double x2 = d[2] * y0 + d[5] * y1 + d[8] * y2;
    last[0] = x0;
    last[1] = x1;
    last[2] = x2;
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
  }

 private:
  BlockTridiagonalParams params_;
  int n_ = 0;
  std::vector<Block> d_inv_, lower_, w_;
};
// ---- End of the §11 copy. ----

}  // namespace reference

namespace {

// Symmetric, block diagonally dominant: a dynamic tangent (mass/(beta dt^2) + stiffness). Symmetric so
// that LU and LDL^T factorise the same matrix; LU does not exploit the symmetry.
template <int B>
BlockTridiagonalMatrix<B> MakeDynamicTangent(int n) {
  std::mt19937_64 engine(0xbe7c4);
  auto uniform = [&engine] { return static_cast<double>(engine() >> 11) * 0x1.0p-53 * 2.0 - 1.0; };
  BlockTridiagonalMatrix<B> a;
  a.Resize(n);
  for (int i = 0; i + 1 < n; ++i) {
    for (int c = 0; c < B; ++c)
      for (int r = 0; r < B; ++r) a.lower[i](r, c) = uniform();
    a.upper[i] = a.lower[i].transpose();
  }
  for (int i = 0; i < n; ++i) {
    for (int c = 0; c < B; ++c)
      for (int r = 0; r <= c; ++r) a.diag[i](r, c) = a.diag[i](c, r) = uniform();
    a.diag[i] += (20.0 * B / 3.0) * Eigen::Matrix<double, B, B>::Identity();
  }
  return a;
}

// time_per_block = CPU time / (iterations * n): an inverted rate, printed in seconds with SI prefix.
void SetCounters(benchmark::State& state, int n) {
  state.SetItemsProcessed(state.iterations() * n);
  state.counters["time_per_block"] = benchmark::Counter(
      n, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

template <class Solver>
void BM_FactorizeSolve(benchmark::State& state) {
  constexpr int B = Solver::kBlockSize;
  const int n = static_cast<int>(state.range(0));
  const BlockTridiagonalMatrix<B> a = MakeDynamicTangent<B>(n);
  const std::vector<double> rhs(B * n, 1.0);
  std::vector<double> b = rhs;
  Solver solver;
  solver.Reserve(n);
  for (auto _ : state) {
    b = rhs;  // same-size copy: no allocation, ~1 ns per block
    const bool ok = solver.Factorize(a);
    benchmark::DoNotOptimize(ok);
    solver.Solve(b.data());
    benchmark::DoNotOptimize(b.data());
    benchmark::ClobberMemory();
  }
  SetCounters(state, n);
}

// Solve alone: the cost per Newton iteration when a tangent is reused (modified Newton).
template <class Solver>
void BM_Solve(benchmark::State& state) {
  constexpr int B = Solver::kBlockSize;
  const int n = static_cast<int>(state.range(0));
  const BlockTridiagonalMatrix<B> a = MakeDynamicTangent<B>(n);
  const std::vector<double> rhs(B * n, 1.0);
  std::vector<double> b = rhs;
  Solver solver;
  solver.Reserve(n);
  if (!solver.Factorize(a)) state.SkipWithError("factorisation failed");
  for (auto _ : state) {
    b = rhs;
    solver.Solve(b.data());
    benchmark::DoNotOptimize(b.data());
    benchmark::ClobberMemory();
  }
  SetCounters(state, n);
}

// Factorize alone: what §15 moved from Solve into the factorisation.
template <class Solver>
void BM_Factorize(benchmark::State& state) {
  constexpr int B = Solver::kBlockSize;
  const int n = static_cast<int>(state.range(0));
  const BlockTridiagonalMatrix<B> a = MakeDynamicTangent<B>(n);
  Solver solver;
  solver.Reserve(n);
  for (auto _ : state) {
    const bool ok = solver.Factorize(a);
    benchmark::DoNotOptimize(ok);
    benchmark::ClobberMemory();
  }
  SetCounters(state, n);
}

// B = 3 LU, this code against the §11 copy (docs/performance.md §15), pairs next to each other.
BENCHMARK(BM_Solve<BlockTridiagonalLu<3>>)->Arg(100)->Arg(130)->Arg(1000);
BENCHMARK(BM_Solve<reference::BlockTridiagonalLu3Section11>)->Arg(100)->Arg(130)->Arg(1000);
BENCHMARK(BM_Factorize<BlockTridiagonalLu<3>>)->Arg(100)->Arg(130);
BENCHMARK(BM_Factorize<reference::BlockTridiagonalLu3Section11>)->Arg(100)->Arg(130);

// B = 3: the two-ended (twisted) LU against the Thomas LU above (docs/performance.md §21), at the case
// study's line sizes (~50-200 blocks), pairs next to each other.
BENCHMARK(BM_Solve<BlockTridiagonalLu<3>>)->Arg(50)->Arg(130)->Arg(200);
BENCHMARK(BM_Solve<BlockTridiagonalTwistedLu<3>>)->Arg(50)->Arg(130)->Arg(200);
BENCHMARK(BM_Factorize<BlockTridiagonalLu<3>>)->Arg(50)->Arg(130)->Arg(200);
BENCHMARK(BM_Factorize<BlockTridiagonalTwistedLu<3>>)->Arg(50)->Arg(130)->Arg(200);

// New and reference registered next to each other, so that each pair runs within seconds.
#define FPS_BTD_BENCH(B)                                                                          \
  BENCHMARK(BM_FactorizeSolve<BlockTridiagonalLu<B>>)->Arg(130)->Arg(1000);                       \
  BENCHMARK(BM_FactorizeSolve<reference::BlockTridiagonalLu<B>>)->Arg(130)->Arg(1000);            \
  BENCHMARK(BM_FactorizeSolve<BlockTridiagonalLdlt<B>>)->Arg(130)->Arg(1000);                     \
  BENCHMARK(BM_FactorizeSolve<reference::BlockTridiagonalLdlt<B>>)->Arg(130)->Arg(1000);          \
  BENCHMARK(BM_Solve<BlockTridiagonalLu<B>>)->Arg(130)->Arg(1000);                                \
  BENCHMARK(BM_Solve<reference::BlockTridiagonalLu<B>>)->Arg(130)->Arg(1000);                     \
  BENCHMARK(BM_Solve<BlockTridiagonalLdlt<B>>)->Arg(130)->Arg(1000);                              \
  BENCHMARK(BM_Solve<reference::BlockTridiagonalLdlt<B>>)->Arg(130)->Arg(1000)

FPS_BTD_BENCH(3);
FPS_BTD_BENCH(6);

#undef FPS_BTD_BENCH

}  // namespace
}  // namespace fps::engine
