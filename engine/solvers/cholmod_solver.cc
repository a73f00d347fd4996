#include "engine/solvers/cholmod_solver.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <utility>

#include <cholmod.h>

#include <Eigen/Eigenvalues>

#include "engine/core/error.h"

namespace fps::engine {

const char* ToString(SparseOrdering o) {
  switch (o) {
    case SparseOrdering::kNatural: return "natural";
    case SparseOrdering::kAmd: return "amd";
    case SparseOrdering::kMetis: return "metis";
  }
  return "?";
}

const char* ToString(SparseFactor f) { return f == SparseFactor::kLdlt ? "ldlt" : "llt"; }

struct CholmodSolver::Impl {
  cholmod_common c{};
  cholmod_sparse* A = nullptr;
  cholmod_factor* L = nullptr;
  cholmod_dense* B = nullptr;
  cholmod_dense* X = nullptr;
  cholmod_dense* Y = nullptr;
  cholmod_dense* E = nullptr;
  cholmod_sparse* C = nullptr;  // UpdateBlocks' columns, at most kMaxRank at a time
};

namespace {
// CHOLMOD's largest rank of one update pass (Common->maxrank: 2, 4 or 8).
constexpr int kMaxRank = 8;
}  // namespace

CholmodSolver::CholmodSolver() : impl_(new Impl) { cholmod_start(&impl_->c); }

CholmodSolver::~CholmodSolver() {
  cholmod_common* c = &impl_->c;
  if (impl_->A) cholmod_free_sparse(&impl_->A, c);
  if (impl_->L) cholmod_free_factor(&impl_->L, c);
  if (impl_->C) cholmod_free_sparse(&impl_->C, c);
  for (cholmod_dense** d : {&impl_->B, &impl_->X, &impl_->Y, &impl_->E})
    if (*d) cholmod_free_dense(d, c);
  cholmod_finish(c);
  delete impl_;
}

void CholmodSolver::Analyze(int n, const std::vector<int>& col_ptr, const std::vector<int>& row_index,
                            SparseOrdering ordering, SparseFactor factor) {
  FPS_DEMAND(static_cast<int>(col_ptr.size()) == n + 1 && col_ptr[n] == static_cast<int>(row_index.size()),
             "CSC pattern: n=" << n << " col_ptr " << col_ptr.size() << " nnz " << row_index.size());
  cholmod_common* c = &impl_->c;
  n_ = n;
  nnz_ = static_cast<int>(row_index.size());
  factor_ = factor;
  factored_ = false;
  col_ptr_ = col_ptr;
  row_index_ = row_index;
  values_.assign(nnz_, 0.0);
  // Exactly one ordering, as asked (CHOLMOD would otherwise try several and keep the best).
  c->nmethods = 1;
  c->method[0].ordering =
      ordering == SparseOrdering::kNatural ? CHOLMOD_NATURAL
      : ordering == SparseOrdering::kAmd   ? CHOLMOD_AMD
                                           : CHOLMOD_METIS;
  c->postorder = ordering != SparseOrdering::kNatural;
  // Simplicial: the matrix is a set of bands (lines) joined by one dense 6-column border (the hull);
  // supernodes gain nothing at these sizes and simplicial refactorisation reuses L. final_ll
  // selects LLᵀ (1) or LDLᵀ (0) for the numeric factor (SparseFactor).
  c->supernodal = CHOLMOD_SIMPLICIAL;
  c->final_ll = factor == SparseFactor::kLlt ? 1 : 0;
  // (1) The fill-reducing permutation P of the pattern as given (with its postorder).
  cholmod_sparse* a0 = cholmod_allocate_sparse(n, n, nnz_, /*sorted=*/1, /*packed=*/1, /*stype=*/1, CHOLMOD_REAL, c);
  FPS_DEMAND(a0 != nullptr, "cholmod_allocate_sparse failed for n=" << n << " nnz=" << nnz_);
  std::memcpy(a0->p, col_ptr.data(), sizeof(int) * (n + 1));
  std::memcpy(a0->i, row_index.data(), sizeof(int) * nnz_);
  std::memset(a0->x, 0, sizeof(double) * nnz_);
  cholmod_factor* l0 = cholmod_analyze(a0, c);
  FPS_DEMAND(l0 != nullptr && c->status == CHOLMOD_OK,
             "cholmod_analyze failed (status " << c->status << ", ordering " << ToString(ordering) << ")");
  perm_.assign(static_cast<const int*>(l0->Perm), static_cast<const int*>(l0->Perm) + n);
  cholmod_free_factor(&l0, c);
  cholmod_free_sparse(&a0, c);
  // (2) The upper triangle of P A Pᵀ, (P A Pᵀ)(k, l) = A(perm[k], perm[l]), rows ascending in each
  // column, and where each given entry lands in it (map_). Factorised in natural order it is the
  // matrix CHOLMOD would form itself from A and P at every factorisation (two transposes of the
  // whole matrix for an upper triangle, cholmod_factorize): so the same factor, without them.
  inv_perm_.assign(n, 0);
  for (int k = 0; k < n; ++k) inv_perm_[perm_[k]] = k;
  const std::vector<int>& inv = inv_perm_;
  std::vector<int> count(n + 1, 0);
  for (int j = 0; j < n; ++j)
    for (int k = col_ptr[j]; k < col_ptr[j + 1]; ++k) ++count[std::max(inv[row_index[k]], inv[j]) + 1];
  std::vector<int> pp(n + 1, 0);
  for (int j = 0; j < n; ++j) pp[j + 1] = pp[j] + count[j + 1];
  std::vector<std::pair<int, int>> entries(nnz_);  // (row, given index), bucketed by column
  std::vector<int> next(pp.begin(), pp.end() - 1);
  for (int j = 0; j < n; ++j)
    for (int k = col_ptr[j]; k < col_ptr[j + 1]; ++k) {
      const int r = std::min(inv[row_index[k]], inv[j]), col = std::max(inv[row_index[k]], inv[j]);
      entries[next[col]++] = {r, k};
    }
  map_.assign(nnz_, 0);
  impl_->A = cholmod_allocate_sparse(n, n, nnz_, /*sorted=*/1, /*packed=*/1, /*stype=*/1, CHOLMOD_REAL, c);
  FPS_DEMAND(impl_->A != nullptr, "cholmod_allocate_sparse failed for n=" << n << " nnz=" << nnz_);
  int* ap = static_cast<int*>(impl_->A->p);
  int* ai = static_cast<int*>(impl_->A->i);
  for (int j = 0; j <= n; ++j) ap[j] = pp[j];
  for (int j = 0; j < n; ++j) {
    std::sort(entries.begin() + pp[j], entries.begin() + pp[j + 1]);
    for (int q = pp[j]; q < pp[j + 1]; ++q) {
      ai[q] = entries[q].first;
      map_[entries[q].second] = q;
    }
  }
  std::memset(impl_->A->x, 0, sizeof(double) * nnz_);
  c->method[0].ordering = CHOLMOD_NATURAL;
  c->postorder = 0;
  impl_->L = cholmod_analyze(impl_->A, c);
  FPS_DEMAND(impl_->L != nullptr && c->status == CHOLMOD_OK,
             "cholmod_analyze failed on the permuted pattern (status " << c->status << ")");
  impl_->B = cholmod_zeros(n, 1, CHOLMOD_REAL, c);
  c->maxrank = kMaxRank;
  if (impl_->C) cholmod_free_sparse(&impl_->C, c);
  impl_->C = cholmod_allocate_sparse(n, kMaxRank, 3 * kMaxRank, /*sorted=*/1, /*packed=*/1, /*stype=*/0,
                                     CHOLMOD_REAL, c);
  FPS_DEMAND(impl_->C != nullptr, "cholmod_allocate_sparse failed for the update columns");
  block_updates_ = 0;
}

void CholmodSolver::ReserveBlockUpdates(int blocks) {
  const std::size_t m = 9 * static_cast<std::size_t>(std::max(blocks, 0));  // ≤ 3 columns × 3 rows each
  up_rows_.reserve(m);
  down_rows_.reserve(m);
  up_values_.reserve(m);
  down_values_.reserve(m);
}

bool CholmodSolver::ApplyColumns(bool update, int columns, const int* rows, const double* values) {
  cholmod_common* c = &impl_->c;
  cholmod_sparse* C = impl_->C;
  int* cp = static_cast<int*>(C->p);
  int* ci = static_cast<int*>(C->i);
  double* cx = static_cast<double*>(C->x);
  for (int first = 0; first < columns; first += kMaxRank) {
    const int m = std::min(kMaxRank, columns - first);
    C->ncol = static_cast<std::size_t>(m);
    for (int j = 0; j <= m; ++j) cp[j] = 3 * j;
    std::memcpy(ci, rows + 3 * first, sizeof(int) * 3 * m);
    std::memcpy(cx, values + 3 * first, sizeof(double) * 3 * m);
    if (!cholmod_updown(update ? 1 : 0, C, impl_->L, c) || c->status != CHOLMOD_OK) {
      error_ = "cholmod_updown failed, status " + std::to_string(c->status);
      return false;
    }
  }
  return true;
}

bool CholmodSolver::UpdateBlocks(int count, const int* first_dof, const Eigen::Matrix3d* dK) {
  FPS_DEMAND(factor_ == SparseFactor::kLdlt, "UpdateBlocks needs the LDLT factor");
  if (!factored_) return false;
  up_rows_.clear();
  down_rows_.clear();
  up_values_.clear();
  down_values_.clear();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
  for (int b = 0; b < count; ++b) {
    // The factor's rows of the block's DOFs, ascending (CHOLMOD needs sorted columns), and the
    // block in that order.
    int r[3], o[3] = {0, 1, 2};
    for (int k = 0; k < 3; ++k) r[k] = inv_perm_[first_dof[b] + k];
    std::sort(o, o + 3, [&](int x, int y) { return r[x] < r[y]; });
    Eigen::Matrix3d K;
    for (int a = 0; a < 3; ++a)
      for (int q = 0; q < 3; ++q) K(a, q) = dK[b](std::min(o[a], o[q]), std::max(o[a], o[q]));  // upper triangle
    eig.compute(K);
    const Eigen::Vector3d& lambda = eig.eigenvalues();
    // Eigenvalues below 1e-14 of the block's largest are the decomposition's round-off: skipped.
    const double floor = 1e-14 * lambda.cwiseAbs().maxCoeff();
    for (int j = 0; j < 3; ++j) {
      const double l = lambda(j);
      if (!(std::abs(l) > floor)) continue;
      const Eigen::Vector3d u = std::sqrt(std::abs(l)) * eig.eigenvectors().col(j);
      std::vector<int>& rows = l > 0.0 ? up_rows_ : down_rows_;
      std::vector<double>& vals = l > 0.0 ? up_values_ : down_values_;
      for (int k = 0; k < 3; ++k) {
        rows.push_back(r[o[k]]);
        vals.push_back(u(k));
      }
    }
  }
  factored_ = false;
  if (!ApplyColumns(true, static_cast<int>(up_rows_.size() / 3), up_rows_.data(), up_values_.data())) return false;
  if (!ApplyColumns(false, static_cast<int>(down_rows_.size() / 3), down_rows_.data(), down_values_.data()))
    return false;
  // Every pivot D_kk > 0 (a downdate can leave an indefinite matrix, which LDLᵀ does not refuse).
  const int* lp = static_cast<const int*>(impl_->L->p);
  const double* lx = static_cast<const double*>(impl_->L->x);
  for (int k = 0; k < n_; ++k)
    if (!(lx[lp[k]] > 0.0)) {
      error_ = "matrix not positive definite at column " + std::to_string(perm_[k]) + " after a block update";
      return false;
    }
  block_updates_ += count;
  factored_ = true;
  return true;
}

double* CholmodSolver::values() { return values_.data(); }

bool CholmodSolver::Factorize() {
  cholmod_common* c = &impl_->c;
  double* ax = static_cast<double*>(impl_->A->x);
  for (int k = 0; k < nnz_; ++k) ax[map_[k]] = values_[k];
  factored_ = false;
  const int ok = cholmod_factorize(impl_->A, impl_->L, c);
  std::size_t minor = impl_->L->minor;
  bool not_posdef = c->status == CHOLMOD_NOT_POSDEF;
  if (ok && c->status == CHOLMOD_OK && minor >= static_cast<std::size_t>(n_) && factor_ == SparseFactor::kLdlt) {
    // CHOLMOD's LDLᵀ fails only on a zero pivot (it factorises indefinite matrices): the first
    // D_kk that is not > 0 (or is NaN) is where LLᵀ would have stopped. D_kk is the first entry of
    // the simplicial factor's column k. n reads: 0.13 M instructions against the LDLᵀ's 10.4 M for
    // the case study's 18 300 DOF (docs/performance.md §25).
    const int* lp = static_cast<const int*>(impl_->L->p);
    const double* lx = static_cast<const double*>(impl_->L->x);
    for (int k = 0; k < n_; ++k)
      if (!(lx[lp[k]] > 0.0)) {
        minor = static_cast<std::size_t>(k);
        not_posdef = true;
        break;
      }
  }
  if (!ok || c->status != CHOLMOD_OK || minor < static_cast<std::size_t>(n_)) {
    // The column in the given numbering (the factor's column k is the given DOF perm[k]).
    const std::string where = minor < static_cast<std::size_t>(n_) ? std::to_string(perm_[minor]) : std::to_string(minor);
    error_ = not_posdef ? "matrix not positive definite at column " + where
                        : "cholmod_factorize failed, status " + std::to_string(c->status);
    return false;
  }
  factored_ = true;
  return true;
}

void CholmodSolver::Solve(double* b) {
  cholmod_common* c = &impl_->c;
  // P A Pᵀ (P x) = P b: (P b)_k = b[perm[k]], x[perm[k]] = (P x)_k.
  double* bx = static_cast<double*>(impl_->B->x);
  for (int k = 0; k < n_; ++k) bx[k] = b[perm_[k]];
  // cholmod_solve2's simplicial path asks for a workspace Y of 4 × n (leading dimension 4) and then
  // reshapes it to 1 × n for our single right-hand side, so that the next call finds the "wrong
  // size" and frees and allocates it again: 4 n doubles (587 kB for the case study's 18 339 DOFs)
  // per solve. Giving Y back the shape it was allocated with keeps the same memory.
  if (cholmod_dense* Y = impl_->Y; Y != nullptr && Y->nzmax >= 4 * static_cast<std::size_t>(n_)) {
    Y->nrow = 4;
    Y->ncol = static_cast<std::size_t>(n_);
    Y->d = 4;
  }
  const int ok = cholmod_solve2(CHOLMOD_A, impl_->L, impl_->B, nullptr, &impl_->X, nullptr, &impl_->Y,
                                &impl_->E, c);
  FPS_DEMAND(ok, "cholmod_solve2 failed, status " << c->status);
  const double* xx = static_cast<const double*>(impl_->X->x);
  for (int k = 0; k < n_; ++k) b[perm_[k]] = xx[k];
}

Eigen::MatrixXd CholmodSolver::DenseMatrix() const {
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(n_, n_);
  for (int j = 0; j < n_; ++j)
    for (int k = col_ptr_[j]; k < col_ptr_[j + 1]; ++k)
      a(row_index_[k], j) = a(j, row_index_[k]) = values_[k];  // upper triangle stored
  return a;
}

double CholmodSolver::rcond() const {
  if (!impl_->L || !factored_) return 0.0;
  return cholmod_rcond(impl_->L, &impl_->c);
}

double CholmodSolver::factor_nnz() const {
  const cholmod_factor* L = impl_->L;
  if (!L || !factored_ || L->is_super) return L ? static_cast<double>(L->nzmax) : 0.0;
  double s = 0.0;
  const int* nz = static_cast<const int*>(L->nz);
  for (size_t j = 0; j < L->n; ++j) s += nz[j];
  return s;
}

}  // namespace fps::engine
