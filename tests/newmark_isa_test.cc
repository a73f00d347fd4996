// NewmarkIntegrator::Step's vector loops (predictors, residual, correction, backtracking) and
// ArraySquaredNorms are compiled for baseline x86-64, AVX2 and AVX-512F and run on the instruction
// set of airy_kernels.h (ActiveVectorIsa; docs/performance.md §26). Each entry is computed on its
// own, with the same IEEE operations on every width, and the norms keep their four documented lanes,
// so every variant must give the baseline's BITS: the trajectories of a nonlinear chain over many
// steps (d, v, a, the residual history, iteration counts) and the norms' every field, including NaN
// and ties, on lengths that leave every tail (n mod 8) and on shifted (unaligned) arrays.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include "engine/environment/airy_kernels.h"
#include "engine/integrators/newmark_family.h"

namespace fps::engine {
namespace {

bool SameBits(double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }

std::vector<VectorIsa> Isas() {
  std::vector<VectorIsa> v;
  for (VectorIsa isa : {VectorIsa::kBaseline, VectorIsa::kAvx2, VectorIsa::kAvx512})
    if (VectorIsaSupported(isa)) v.push_back(isa);
  return v;
}

struct IsaGuard {
  VectorIsa saved = ActiveVectorIsa();
  ~IsaGuard() { SetVectorIsa(saved); }
};

// A chain of n masses on hardening springs (to ground at node 0), damped, forced at the last mass:
// G_i = s(u_i - u_{i-1}) - s(u_{i+1} - u_i) + c v_i - F_i(t), s(x) = k x + k3 x^3. Its tangent is
// tridiagonal, solved by the scalar Thomas algorithm. With soft_tangent the factorised tangent is
// 0.45 times the true one, so full Newton steps overshoot (error times -1.2) and Step backtracks
// (a half step: error times -0.11).
class Chain final : public NewmarkSystem {
 public:
  Chain(int n, bool soft_tangent) : n_(n), soft_(soft_tangent), sub_(n), dia_(n), sup_(n), cp_(n), t_(0.0) {}
  int num_dofs() const override { return n_; }
  void PrepareStep(double t_new, const double*, const double*) override { t_ = t_new; }
  bool Evaluate(const double* d, const double* v, const double* abar, double* inertia, double* force,
                const TangentWeights* w) override {
    if (w == nullptr && last_was_residual_) ++backtracks_;  // two residuals in a row: a line search
    last_was_residual_ = w == nullptr;
    for (int i = 0; i < n_; ++i) {
      const double left = i == 0 ? d[0] : d[i] - d[i - 1];
      const double right = i + 1 < n_ ? d[i + 1] - d[i] : 0.0;
      const double f_ext = i + 1 == n_ ? 4.0e3 * std::sin(1.3 * t_) : 50.0 * std::cos(0.7 * t_ + i);
      inertia[i] = Mass(i) * abar[i];
      force[i] = S(left) - S(right) + kC * v[i] - f_ext;
    }
    if (w == nullptr) return true;
    const double f = soft_ ? 0.45 : 1.0;
    for (int i = 0; i < n_; ++i) {
      const double left = i == 0 ? d[0] : d[i] - d[i - 1];
      const double right = i + 1 < n_ ? d[i + 1] - d[i] : 0.0;
      const double kl = Ds(left), kr = i + 1 < n_ ? Ds(right) : 0.0;
      dia_[i] = f * (w->mass * Mass(i) + w->force_x * (kl + kr) + w->force_v * kC);
      sub_[i] = i > 0 ? -f * w->force_x * kl : 0.0;
      sup_[i] = i + 1 < n_ ? -f * w->force_x * kr : 0.0;
    }
    return true;
  }
  void Solve(double* rhs) override {
    last_was_residual_ = false;
    cp_[0] = sup_[0] / dia_[0];
    rhs[0] /= dia_[0];
    for (int i = 1; i < n_; ++i) {
      const double m = dia_[i] - sub_[i] * cp_[i - 1];
      cp_[i] = sup_[i] / m;
      rhs[i] = (rhs[i] - sub_[i] * rhs[i - 1]) / m;
    }
    for (int i = n_ - 2; i >= 0; --i) rhs[i] -= cp_[i] * rhs[i + 1];
  }
  double ReferenceForce() const override { return 1.0e3; }
  long long backtracks() const { return backtracks_; }

 private:
  static constexpr double kK = 2.0e5, kK3 = 4.0e7, kC = 300.0;
  static double S(double x) { return kK * x + kK3 * x * x * x; }
  static double Ds(double x) { return kK + 3.0 * kK3 * x * x; }
  double Mass(int i) const { return 80.0 + 3.0 * i; }
  int n_;
  bool soft_;
  std::vector<double> sub_, dia_, sup_, cp_;
  double t_;
  bool last_was_residual_ = false;
  long long backtracks_ = 0;
};

struct Trajectory {
  std::vector<double> values;  // d, v, a after every step, the residual histories, iteration counts
  long long backtracks = 0;
  int failures = 0;
};

Trajectory RunChain(int n, const NewmarkParams& params, NewtonSettings::Predictor predictor, bool soft) {
  Chain chain(n, soft);
  NewtonSettings newton;
  newton.predictor = predictor;
  newton.residual_tolerance = soft ? 1e-7 : 1e-9;
  newton.displacement_tolerance = soft ? 1e-10 : 1e-12;
  newton.max_iterations = 60;
  newton.reuse_contraction = soft ? 0.0 : 0.1;
  newton.modified = soft;  // the soft tangent factorised once a step
  newton.keep_tangent = !soft;
  newton.convergence_test = NewtonSettings::ConvergenceTest::kContractionEstimate;
  NewmarkIntegrator integrator;
  Eigen::VectorXd d0(n), v0 = Eigen::VectorXd::Zero(n);
  for (int i = 0; i < n; ++i) d0(i) = 1e-3 * std::sin(0.3 * i);
  EXPECT_TRUE(integrator.Initialize(&chain, params, newton, d0, v0, 0.0));
  Trajectory out;
  for (int step = 0; step < 150; ++step) {
    const StepResult r = integrator.Advance(step < 100 ? 0.01 : 0.013);
    if (!r.ok()) ++out.failures;
    out.values.push_back(r.iterations);
    for (double h : integrator.residual_history()) out.values.push_back(h);
    for (int i = 0; i < n; ++i) {
      out.values.push_back(integrator.d()(i));
      out.values.push_back(integrator.v()(i));
      out.values.push_back(integrator.a()(i));
    }
  }
  out.backtracks = chain.backtracks();
  return out;
}

TEST(NewmarkIsa, EveryVariantGivesTheBaselineTrajectoryBits) {
  IsaGuard guard;
  const std::vector<VectorIsa> isas = Isas();
  int compared = 0;
  long long backtracks = 0;
  for (int n : {1, 5, 37, 291})
    for (const NewmarkParams& params : {NewmarkParams::Hht(-0.1), NewmarkParams::GeneralizedAlpha(0.6)})
      for (auto predictor : {NewtonSettings::Predictor::kConstantAcceleration,
                             NewtonSettings::Predictor::kLinearAcceleration,
                             NewtonSettings::Predictor::kQuadraticAcceleration})
        for (bool soft : {false, true}) {
          ASSERT_TRUE(SetVectorIsa(VectorIsa::kBaseline));
          const Trajectory ref = RunChain(n, params, predictor, soft);
          EXPECT_EQ(ref.failures, 0) << "n=" << n << " soft=" << soft;
          if (soft) backtracks += ref.backtracks;
          for (VectorIsa isa : isas) {
            if (isa == VectorIsa::kBaseline) continue;
            ASSERT_TRUE(SetVectorIsa(isa));
            const Trajectory got = RunChain(n, params, predictor, soft);
            ASSERT_EQ(got.values.size(), ref.values.size()) << VectorIsaName(isa) << " n=" << n;
            int differing = 0;
            for (std::size_t k = 0; k < ref.values.size(); ++k) differing += SameBits(got.values[k], ref.values[k]) ? 0 : 1;
            EXPECT_EQ(differing, 0) << VectorIsaName(isa) << " n=" << n << " " << params.name << " soft=" << soft;
            EXPECT_EQ(got.backtracks, ref.backtracks);
            ++compared;
          }
        }
  EXPECT_GT(backtracks, 100) << "the soft tangent should make Step backtrack";
  if (isas.size() == 1) GTEST_SKIP() << "only the baseline instruction set on this machine";
  EXPECT_GT(compared, 0);
}

bool SameNorms(const SquaredNorms& a, const SquaredNorms& b) {
  return SameBits(a.squares, b.squares) && SameBits(a.norms.residual_l2, b.norms.residual_l2) &&
         SameBits(a.norms.residual_max, b.norms.residual_max) &&
         SameBits(a.norms.increment_max, b.norms.increment_max) && a.norms.worst_dof == b.norms.worst_dof;
}

TEST(NewmarkIsa, SquaredNormsOfEveryVariantAreTheBaselinesBits) {
  IsaGuard guard;
  std::mt19937 rng(5);
  std::normal_distribution<double> g(0.0, 1.0);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  int compared = 0, nan_cases = 0;
  for (int n = 0; n <= 300; n += (n < 40 ? 1 : 37)) {
    for (int shift = 0; shift < 4; ++shift)
      for (int kind = 0; kind < 4; ++kind) {
        // kind 0: random; 1: ties of the largest magnitude (±) in several lanes; 2: a NaN in r; 3: NaN in dx.
        std::vector<double> r(n + 4), dx(n + 4);
        for (auto& x : r) x = g(rng) * std::exp(3.0 * g(rng));
        for (auto& x : dx) x = 1e-6 * g(rng);
        double* rp = r.data() + shift;
        double* dp = dx.data() + shift;
        if (kind == 1 && n > 0)
          for (int j = n / 3; j < n; j += 5) rp[j] = (j % 2 ? -1.0 : 1.0) * 1e6;
        if (kind == 2 && n > 0) rp[(7 * n) / 11] = nan, ++nan_cases;
        if (kind == 3 && n > 0) dp[(5 * n) / 9] = nan;
        for (const double* dptr : {static_cast<const double*>(dp), static_cast<const double*>(nullptr)}) {
          ASSERT_TRUE(SetVectorIsa(VectorIsa::kBaseline));
          const SquaredNorms ref = ArraySquaredNorms(rp, dptr, n);
          for (VectorIsa isa : Isas()) {
            ASSERT_TRUE(SetVectorIsa(isa));
            EXPECT_TRUE(SameNorms(ArraySquaredNorms(rp, dptr, n), ref))
                << VectorIsaName(isa) << " n=" << n << " shift=" << shift << " kind=" << kind;
            ++compared;
          }
        }
      }
  }
  EXPECT_GT(compared, 0);
  EXPECT_GT(nan_cases, 0);
}

}  // namespace
}  // namespace fps::engine
