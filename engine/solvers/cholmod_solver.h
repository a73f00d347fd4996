#pragma once
// Sparse symmetric positive-definite solver on SuiteSparse CHOLMOD: the strongly coupled system's
// global factorisation (the paper's method). The pattern is fixed for a run: symbolic analysis (with
// the fill-reducing ordering) once, numeric factorisation every Newton iteration into the same
// factor, solves into preallocated workspaces (cholmod_solve2), so the time loop allocates nothing
// after the first factorisation. The matrix is stored permuted by the fill-reducing ordering, so
// each numeric factorisation works on it directly in natural order (CHOLMOD would otherwise form
// P A Pᵀ from A by two transposes every time: 14 % of a strong-coupling step, docs/performance.md
// §20); the caller sees the matrix and vectors in its own numbering.
//
// Not thread-safe: one CholmodSolver (and its cholmod_common) per thread, as CHOLMOD requires.
#include <string>
#include <vector>

#include <Eigen/Core>

namespace fps::engine {

enum class SparseOrdering { kNatural, kAmd, kMetis };
const char* ToString(SparseOrdering o);
// The numeric factor: LLᵀ (square roots on the diagonal) or LDLᵀ (unit L, D diagonal; no square
// roots). Both simplicial, on the same pattern and elimination tree; CHOLMOD's LDLᵀ accepts any
// nonzero pivot, so Factorize checks D > 0 itself and reports the first pivot that is not.
enum class SparseFactor { kLlt, kLdlt };
const char* ToString(SparseFactor f);

class CholmodSolver {
 public:
  CholmodSolver();
  ~CholmodSolver();
  CholmodSolver(const CholmodSolver&) = delete;
  CholmodSolver& operator=(const CholmodSolver&) = delete;

  // The upper triangle of an n×n symmetric matrix in compressed-column form (row indices ascending
  // within each column, diagonal included). Runs the symbolic analysis with the ordering.
  void Analyze(int n, const std::vector<int>& col_ptr, const std::vector<int>& row_index,
               SparseOrdering ordering, SparseFactor factor = SparseFactor::kLlt);
  // The numerical values of the pattern's entries, in pattern order; fill before Factorize.
  double* values();
  int nnz() const { return nnz_; }
  // Numeric Cholesky factorisation of the current values; false if not positive definite.
  bool Factorize();
  SparseFactor factor() const { return factor_; }
  // Solves A x = b in place.
  void Solve(double* b);

  // Modifies the LDLᵀ factor in place to that of A + Σ_k E_k ΔK_k E_kᵀ (E_k: the three given DOFs
  // first_dof[k] .. first_dof[k] + 2, ΔK_k symmetric, its upper triangle read), where A is the
  // matrix of the current factor, without refactorising: each ΔK_k = Σ_j λ_j u_j u_jᵀ (its
  // eigen-decomposition) becomes rank-one updates √λ_j u_j (λ_j > 0) and downdates √−λ_j u_j
  // (λ_j < 0), all updates first so that every intermediate matrix stays at least as positive as
  // the final one, applied by cholmod_updown along the elimination tree (a cost proportional to
  // the columns of L below the DOFs, not to the whole factor). Each block's three DOFs must be
  // coupled in the pattern (a dense 3×3 diagonal block, as every node of the coupled system has),
  // so the factor's pattern does not change and nothing is allocated once ReserveBlockUpdates has
  // sized the work arrays. LDLᵀ factor only (SparseFactor::kLdlt), after a successful Factorize.
  // values() is not changed: it stays the matrix last factorised. False (the factor is then no
  // longer usable: Factorize again) if a pivot of the modified factor is not > 0 or CHOLMOD fails.
  bool UpdateBlocks(int count, const int* first_dof, const Eigen::Matrix3d* dK);
  // Sizes UpdateBlocks' work arrays for up to `blocks` blocks per call (larger calls allocate).
  void ReserveBlockUpdates(int blocks);
  long block_updates() const { return block_updates_; }  // blocks applied by UpdateBlocks so far

  // Nonzeros of the factor L (fill-in), after Factorize.
  double factor_nnz() const;
  // CHOLMOD's rough reciprocal condition estimate of A after Factorize (cholmod_rcond: the ratio of
  // the smallest to the largest diagonal entry of the factor, squared for LLᵀ, of D for LDLᵀ: the
  // same number, D_kk = L_kk²). An order of magnitude, not a bound; 0 unless the last Factorize
  // succeeded.
  double rcond() const;
  int n() const { return n_; }
  // The full symmetric matrix of the current values, dense (diagnostics and tests: allocates).
  Eigen::MatrixXd DenseMatrix() const;
  std::string last_error() const { return error_; }

 private:
  struct Impl;
  Impl* impl_;
  int n_ = 0;
  int nnz_ = 0;
  SparseFactor factor_ = SparseFactor::kLlt;
  bool factored_ = false;  // the last Factorize succeeded
  std::string error_;
  // The pattern as given and its values (values()); perm_[k]: the given DOF at the factor's
  // column k (CHOLMOD's fill-reducing ordering, found once); map_[k]: where given entry k sits in
  // the stored upper triangle of P A Pᵀ, which CHOLMOD factorises in natural order (Analyze).
  std::vector<int> col_ptr_, row_index_, perm_, map_;
  std::vector<int> inv_perm_;  // inv_perm_[perm_[k]] = k
  std::vector<double> values_;
  // UpdateBlocks' columns, in the factor's numbering: updates then downdates, three rows each.
  std::vector<int> up_rows_, down_rows_;
  std::vector<double> up_values_, down_values_;
  long block_updates_ = 0;
  bool ApplyColumns(bool update, int columns, const int* rows, const double* values);
};

}  // namespace fps::engine
