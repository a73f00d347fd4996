// Strong coupling's linear algebra alone, on a system sized as the case study's (issue 7's
// micro-benchmarks "CHOLMOD factorisation of the global system" and "condensation"): 63 lines of 97
// free truss nodes each, whose top nodes ride on the hull (x_top = T_i q, T_i = [I, -[r_i]x]), and
// the hull's 6 DOFs: 18 339 unknowns. The same symmetric positive-definite matrix is
//   - factorised and solved whole by CHOLMOD (CholmodSolver: simplicial, AMD; LLᵀ and LDLᵀ), as
//     StC-global does, and
//   - condensed line by line onto the hull (BlockTridiagonalLdlt<3> per line with its top node as the
//     last block: S_i = its last pivot; K_red = K_hull + Σ T_iᵀ S_i T_i, a 6×6 LU; the sweeps with the
//     top block of the right-hand side zero, the reduced solve, the back-substitutions), as
//     StC-condensed does (StrongCoupling::Solve),
// side by side in one run. Each benchmark first checks that both give the same solution (relative
// max-norm difference below kAgreement, else it skips with the error).
//
// The matrix: per element (anchor - node 0 - ... - node 96 - top) the dynamic tangent of a taut truss,
// k_e = EA/L e eᵀ + (T/L)(I - e eᵀ) with e turning from 20° to 70° above the horizontal along the line,
// EA/L = 2.2e8 N/m, T/L = 3e5 N/m (the case study's chain, 5 m elements, 1.5 MN), and on each node's
// diagonal the Newmark mass term m / (β dt²) = 5.8e7 N/m (1 440 kg at dt 0.01 s); the hull's own 6×6
// block diagonal (5e9 N/m, 5e12 N m/rad) plus the lines' top blocks through T_i.
//
// BM_GlobalSeabedUpdate: StC-global's seabed refresh (StcOptions::seabed_tangent_refresh) on the same
// factor: `nodes` touchdowns a call (node 20 of that many lines gains the seabed's vertical stiffness,
// 2.3× the node's mass term, with a lateral friction block; the next call lifts them off again), by
// CholmodSolver::UpdateBlocks, against refactorising (BM_GlobalCholmod/ldlt:1/solve:0).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <tuple>
#include <vector>

#include <Eigen/Dense>

#include "engine/solvers/block_tridiagonal.h"
#include "engine/solvers/cholmod_solver.h"

namespace fps::engine {
namespace {

constexpr int kLines = 63, kFree = 97;  // 6 111 free nodes: the case study's 6 107 elements' nodes, rounded
constexpr int kHullDofs = 6;
constexpr double kAgreement = 1e-9;  // |x_global - x_condensed|_max / |x|_max: round-off of two orders

using Mat3 = Eigen::Matrix3d;
using Mat36 = Eigen::Matrix<double, 3, 6>;
using Mat6 = Eigen::Matrix<double, 6, 6>;
using Vec6 = Eigen::Matrix<double, 6, 1>;

struct Line {
  BlockTridiagonalMatrix<3> a;  // kFree + 1 blocks: the free nodes, then the top node
  Mat36 t;                      // x_top = t q
};

struct System {
  std::vector<Line> lines;
  Mat6 k_hull = Mat6::Zero();
  int n = 0;  // unknowns of the global system: the lines' free DOFs, then the hull's
  int Offset(int i) const { return 3 * kFree * i; }
  int Hull() const { return 3 * kFree * kLines; }
};

Mat3 ElementTangent(double angle_rad, double azimuth_rad) {
  const Eigen::Vector3d e(std::cos(angle_rad) * std::cos(azimuth_rad), std::cos(angle_rad) * std::sin(azimuth_rad),
                          std::sin(angle_rad));
  constexpr double kAxial = 2.2e8, kTransverse = 3e5;
  return kAxial * e * e.transpose() + kTransverse * (Mat3::Identity() - e * e.transpose());
}

System BuildSystem() {
  System s;
  constexpr double kMass = 5.8e7;
  s.lines.resize(kLines);
  for (int i = 0; i < kLines; ++i) {
    Line& l = s.lines[static_cast<std::size_t>(i)];
    const double azimuth = 2.0 * M_PI * i / kLines;
    l.a.Resize(kFree + 1);
    for (auto& d : l.a.diag) d = kMass * Mat3::Identity();
    // Element e joins node e - 1 (the anchor for e = 0) and node e (the top for e = kFree).
    for (int e = 0; e <= kFree; ++e) {
      const Mat3 k = ElementTangent((20.0 + 50.0 * e / kFree) * M_PI / 180.0, azimuth);
      if (e >= 1) {
        l.a.diag[static_cast<std::size_t>(e - 1)] += k;
        l.a.lower[static_cast<std::size_t>(e - 1)] = -k;  // A(e, e-1)
        l.a.upper[static_cast<std::size_t>(e - 1)] = -k;  // A(e-1, e)
      }
      l.a.diag[static_cast<std::size_t>(e)] += k;
    }
    const Eigen::Vector3d r(40.0 * std::cos(azimuth), 40.0 * std::sin(azimuth), -20.0);
    Mat3 rx;
    rx << 0.0, -r.z(), r.y(), r.z(), 0.0, -r.x(), -r.y(), r.x(), 0.0;
    l.t << Mat3::Identity(), -rx;
  }
  s.k_hull.diagonal() << 5e9, 5e9, 5e9, 5e12, 5e12, 5e12;
  s.n = s.Hull() + kHullDofs;
  return s;
}

// The global matrix's upper triangle as compressed columns (rows ascending), for CholmodSolver.
void GlobalPattern(const System& s, std::vector<int>* col_ptr, std::vector<int>* row, std::vector<double>* val) {
  std::vector<std::tuple<int, int, double>> t;  // (column, row, value), row <= column
  auto add = [&](int r, int c, double v) {
    if (r <= c) t.emplace_back(c, r, v);
  };
  Mat6 hh = s.k_hull;
  for (int i = 0; i < kLines; ++i) {
    const Line& l = s.lines[static_cast<std::size_t>(i)];
    const int o = s.Offset(i);
    for (int j = 0; j < kFree; ++j)
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) {
          add(o + 3 * j + a, o + 3 * j + b, l.a.diag[static_cast<std::size_t>(j)](a, b));
          if (j + 1 < kFree) add(o + 3 * j + a, o + 3 * (j + 1) + b, l.a.upper[static_cast<std::size_t>(j)](a, b));
        }
    // The last free node's coupling to the top, through x_top = T q: A(last, top) T into the hull's
    // columns; the top's own block T^T D_top T into the hull's.
    const Mat36 c = l.a.upper[kFree - 1] * l.t;
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 6; ++b) add(o + 3 * (kFree - 1) + a, s.Hull() + b, c(a, b));
    hh += l.t.transpose() * l.a.diag[kFree] * l.t;
  }
  for (int a = 0; a < 6; ++a)
    for (int b = 0; b < 6; ++b) add(s.Hull() + a, s.Hull() + b, hh(a, b));
  std::sort(t.begin(), t.end());
  col_ptr->assign(static_cast<std::size_t>(s.n) + 1, 0);
  row->clear();
  val->clear();
  for (const auto& [c, r, v] : t) {
    ++(*col_ptr)[static_cast<std::size_t>(c) + 1];
    row->push_back(r);
    val->push_back(v);
  }
  for (int c = 0; c < s.n; ++c) (*col_ptr)[static_cast<std::size_t>(c) + 1] += (*col_ptr)[static_cast<std::size_t>(c)];
}

struct Global {
  CholmodSolver solver;
  std::vector<double> values;
  Global(const System& s, SparseFactor factor) {
    std::vector<int> col_ptr, row;
    GlobalPattern(s, &col_ptr, &row, &values);
    solver.Analyze(s.n, col_ptr, row, SparseOrdering::kAmd, factor);
  }
  bool Factorize() {
    std::copy(values.begin(), values.end(), solver.values());
    return solver.Factorize();
  }
};

struct Condensed {
  std::vector<BlockTridiagonalLdlt<3>> ldlt;
  Mat6 k_red;
  Eigen::PartialPivLU<Mat6> lu;
  Condensed() : ldlt(kLines) {
    for (auto& f : ldlt) f.Reserve(kFree + 1);
  }
  bool Factorize(const System& s) {
    k_red = s.k_hull;
    bool ok = true;
    for (int i = 0; i < kLines; ++i) {
      const Line& l = s.lines[static_cast<std::size_t>(i)];
      ok = ldlt[static_cast<std::size_t>(i)].Factorize(l.a) && ok;
      k_red += l.t.transpose() * ldlt[static_cast<std::size_t>(i)].LastPivot() * l.t;  // in line order
    }
    lu.compute(k_red);
    return ok;
  }
  // b in place, global numbering (as StrongCoupling::Solve, its split sweeps).
  void Solve(const System& s, double* b) const {
    Vec6 h = Eigen::Map<const Vec6>(b + s.Hull());
    for (int i = 0; i < kLines; ++i) {
      Eigen::Vector3d top = Eigen::Vector3d::Zero();
      ldlt[static_cast<std::size_t>(i)].ForwardSubstitute(b + s.Offset(i), top.data());
      h += s.lines[static_cast<std::size_t>(i)].t.transpose() * top;
    }
    const Vec6 q = lu.solve(h);
    Eigen::Map<Vec6>(b + s.Hull()) = q;
    for (int i = 0; i < kLines; ++i) {
      const Eigen::Vector3d top = s.lines[static_cast<std::size_t>(i)].t * q;
      ldlt[static_cast<std::size_t>(i)].BackSubstituteFromLast(b + s.Offset(i), top.data());
    }
  }
};

std::vector<double> RightHandSide(int n) {
  std::vector<double> b(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) b[static_cast<std::size_t>(k)] = 1e3 * std::sin(0.37 * k) + 5e2 * std::cos(1.3 * k);
  return b;
}

// The two solvers' solutions of one right-hand side, against each other; "" when they agree.
std::string CheckAgreement(const System& s, Global& g, Condensed& c) {
  if (!g.Factorize() || !c.Factorize(s)) return "a factorisation failed";
  std::vector<double> x = RightHandSide(s.n), y = x;
  g.solver.Solve(x.data());
  c.Solve(s, y.data());
  double diff = 0.0, scale = 0.0;
  for (int k = 0; k < s.n; ++k) {
    diff = std::max(diff, std::abs(x[static_cast<std::size_t>(k)] - y[static_cast<std::size_t>(k)]));
    scale = std::max(scale, std::abs(x[static_cast<std::size_t>(k)]));
  }
  if (!(diff <= kAgreement * scale))
    return "global and condensed solutions differ by " + std::to_string(diff / scale) + " of max |x|";
  return "";
}

const System& TheSystem() {
  static const System s = BuildSystem();
  return s;
}

void PerDof(benchmark::State& state, int n) {
  state.counters["ns_per_dof"] = benchmark::Counter(
      static_cast<double>(n), benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  state.counters["dofs"] = n;
}

// The system, both solvers, and their agreement checked; timed: `global` (CholmodSolver with `factor`)
// or the condensation, factorising (solve = false) or solving one right-hand side.
void RunSolver(benchmark::State& state, bool global, SparseFactor factor, bool solve) {
  const System& s = TheSystem();
  Global g(s, factor);
  Condensed c;
  const std::string err = CheckAgreement(s, g, c);
  if (!err.empty()) {
    state.SkipWithError(err.c_str());
    return;
  }
  std::vector<double> b = RightHandSide(s.n), x(b.size());
  for (auto _ : state) {
    if (solve) {
      x = b;
      if (global) {
        g.solver.Solve(x.data());
      } else {
        c.Solve(s, x.data());
      }
      benchmark::DoNotOptimize(x.data());
    } else {
      benchmark::DoNotOptimize(global ? g.Factorize() : c.Factorize(s));
    }
  }
  if (global) state.counters["factor_nnz"] = g.solver.factor_nnz();
  PerDof(state, s.n);
}

// ldlt: 0 LLᵀ, 1 LDLᵀ; solve: 0 factorise, 1 solve.
void BM_GlobalCholmod(benchmark::State& state) {
  RunSolver(state, true, state.range(0) == 0 ? SparseFactor::kLlt : SparseFactor::kLdlt, state.range(1) == 1);
}
BENCHMARK(BM_GlobalCholmod)->ArgsProduct({{0, 1}, {0, 1}})->ArgNames({"ldlt", "solve"})->Unit(benchmark::kMicrosecond);

// nodes: touchdowns a call (see the header); the first call's result is checked against a fresh
// factorisation of the modified matrix (within kAgreement, else skipped).
void BM_GlobalSeabedUpdate(benchmark::State& state) {
  const System& s = TheSystem();
  const int nodes = static_cast<int>(state.range(0));
  Global g(s, SparseFactor::kLdlt);
  if (!g.Factorize()) {
    state.SkipWithError("factorisation failed");
    return;
  }
  constexpr double kMassTerm = 5.8e7;  // the nodes' Newmark mass term (see the header)
  Mat3 touch = Mat3::Zero();
  touch(2, 2) = 2.3 * kMassTerm;
  touch(0, 0) = touch(1, 1) = 0.2 * kMassTerm;
  touch(0, 2) = touch(2, 0) = 0.05 * kMassTerm;
  const Mat3 lift = -touch;
  std::vector<int> first;
  for (int k = 0; k < nodes; ++k) first.push_back(s.Offset(k % kLines) + 3 * 20);
  std::vector<Mat3> on(first.size(), touch), off(first.size(), lift);
  {  // the check: the updated factor against a new one of the modified matrix
    Global fresh(s, SparseFactor::kLdlt);
    std::vector<int> col_ptr, row;
    std::vector<double> values;
    GlobalPattern(s, &col_ptr, &row, &values);
    for (int f : first)
      for (int c = 0; c < 3; ++c)
        for (int k = col_ptr[static_cast<std::size_t>(f + c)]; k < col_ptr[static_cast<std::size_t>(f + c) + 1]; ++k) {
          const int r = row[static_cast<std::size_t>(k)];
          if (r >= f && r <= f + c) fresh.values[static_cast<std::size_t>(k)] += touch(r - f, c);
        }
    std::vector<double> x = RightHandSide(s.n), y = x;
    if (!fresh.Factorize() || !g.solver.UpdateBlocks(nodes, first.data(), on.data())) {
      state.SkipWithError("factorisation or update failed");
      return;
    }
    fresh.solver.Solve(x.data());
    g.solver.Solve(y.data());
    double diff = 0.0, scale = 0.0;
    for (int k = 0; k < s.n; ++k) {
      diff = std::max(diff, std::abs(x[static_cast<std::size_t>(k)] - y[static_cast<std::size_t>(k)]));
      scale = std::max(scale, std::abs(x[static_cast<std::size_t>(k)]));
    }
    if (!(diff <= kAgreement * scale)) {
      state.SkipWithError(("updated and fresh factors differ by " + std::to_string(diff / scale)).c_str());
      return;
    }
    if (!g.solver.UpdateBlocks(nodes, first.data(), off.data())) {
      state.SkipWithError("update failed");
      return;
    }
  }
  bool down = false;
  for (auto _ : state) {
    benchmark::DoNotOptimize(g.solver.UpdateBlocks(nodes, first.data(), down ? off.data() : on.data()));
    down = !down;
  }
  state.counters["blocks"] = nodes;
}
BENCHMARK(BM_GlobalSeabedUpdate)->Arg(1)->Arg(10)->Arg(30)->ArgName("nodes")->Unit(benchmark::kMicrosecond);

// solve: 0 the 63 line factorisations and the reduction, 1 the sweeps and the reduced solve.
void BM_Condensation(benchmark::State& state) { RunSolver(state, false, SparseFactor::kLlt, state.range(0) == 1); }
BENCHMARK(BM_Condensation)->Arg(0)->Arg(1)->ArgName("solve")->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace fps::engine
