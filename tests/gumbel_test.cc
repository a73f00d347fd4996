// Gumbel fits of maxima (engine/stats/gumbel.h): recovery of known parameters from synthetic samples
// (by moments and by maximum likelihood, tolerances from the estimators' asymptotic variances), the
// MLE's score equations, equivariance under a change of units, and the maxima of exponential samples,
// whose limit distribution is Gumbel(ln m, 1).
#include "engine/stats/gumbel.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "engine/environment/wave_spectrum.h"

namespace fps::engine {
namespace {

std::vector<double> GumbelSample(int n, const GumbelParams& g, uint64_t seed) {
  // Inverse CDF: x = μ − β ln(−ln u), u uniform in (0, 1).
  SplitMix64 rng(seed);
  std::vector<double> x(n);
  for (double& v : x) {
    double u;
    do u = rng.NextUniform01();
    while (u == 0.0);
    v = GumbelQuantile(u, g);
  }
  return x;
}

TEST(Gumbel, CdfQuantileAndMode) {
  const GumbelParams g{10.0, 2.0};
  EXPECT_NEAR(GumbelCdf(10.0, g), std::exp(-1.0), 1e-15);  // F(μ) = e^{-1}: the mode is the 36.8 % quantile
  for (double p : {1e-6, 0.1, 0.5, 0.9, 0.999999}) EXPECT_NEAR(GumbelCdf(GumbelQuantile(p, g), g), p, 1e-13);
  EXPECT_NEAR(GumbelQuantile(0.5, g), 10.0 - 2.0 * std::log(std::log(2.0)), 1e-13);
}

TEST(Gumbel, FitsRecoverKnownParameters) {
  // n = 4000 draws of Gumbel(μ = 10, β = 2). Asymptotic standard deviations (Fisher information of the
  // Gumbel; Johnson, Kotz & Balakrishnan §22.7): MLE σ(β̂) = β √(0.6079/n) = 0.0247,
  // σ(μ̂) = β √(1.1087/n) = 0.0333. Moments: σ(β̂) = β √(1.1/n) = 0.0332 (kurtosis 5.4),
  // σ(μ̂) <= σ(x̄) + γ_E σ(β̂) = 0.0406 + 0.0192. Accept 4 of each.
  constexpr int kN = 4000;
  const GumbelParams truth{10.0, 2.0};
  const double n = kN;
  const double tol_mle_scale = 4.0 * truth.scale * std::sqrt(0.6079 / n);
  const double tol_mle_loc = 4.0 * truth.scale * std::sqrt(1.1087 / n);
  const double tol_mom_scale = 4.0 * truth.scale * std::sqrt(1.1 / n);
  const double tol_mom_loc = 4.0 * (truth.scale * 3.14159265 / std::sqrt(6.0 * n) + kEulerGamma * truth.scale * std::sqrt(1.1 / n));
  for (uint64_t seed : {1u, 2u, 3u}) {
    const std::vector<double> x = GumbelSample(kN, truth, seed);
    const GumbelParams mom = FitGumbelMoments(x);
    const GumbelFit mle = FitGumbelMle(x);
    ASSERT_TRUE(mle.converged);
    EXPECT_EQ(mle.method, "mle");
    EXPECT_NEAR(mle.params.scale, truth.scale, tol_mle_scale) << seed;
    EXPECT_NEAR(mle.params.location, truth.location, tol_mle_loc) << seed;
    EXPECT_NEAR(mom.scale, truth.scale, tol_mom_scale) << seed;
    EXPECT_NEAR(mom.location, truth.location, tol_mom_loc) << seed;
    std::printf("seed %llu: MLE mu %.4f beta %.4f (%d Newton it.), moments mu %.4f beta %.4f\n",
                static_cast<unsigned long long>(seed), mle.params.location, mle.params.scale, mle.iterations,
                mom.location, mom.scale);
  }
}

TEST(Gumbel, MleSolvesTheScoreEquations) {
  // ∂ℓ/∂μ = (1/β)(n − Σ e^{−(x−μ)/β}) = 0 and
  // ∂ℓ/∂β = (1/β)(−n + Σ y_i − Σ y_i e^{−y_i}) = 0 with y = (x − μ)/β; and ℓ is largest there.
  const std::vector<double> x = GumbelSample(15, {3.0, 0.5}, 99);  // small n: a fit an ensemble makes
  const GumbelFit f = FitGumbelMle(x);
  ASSERT_TRUE(f.converged);
  const double mu = f.params.location, beta = f.params.scale;
  double s_exp = 0.0, s_y = 0.0, s_yexp = 0.0;
  for (double v : x) {
    const double y = (v - mu) / beta;
    s_exp += std::exp(-y), s_y += y, s_yexp += y * std::exp(-y);
  }
  constexpr double kScoreTolerance = 1e-10;  // relative to n; Newton stops at 1e-12 in β
  EXPECT_NEAR(s_exp / x.size(), 1.0, kScoreTolerance);
  EXPECT_NEAR((-double(x.size()) + s_y - s_yexp) / x.size(), 0.0, kScoreTolerance);
  auto loglik = [&](double m, double b) {
    double l = 0.0;
    for (double v : x) l += -std::log(b) - (v - m) / b - std::exp(-(v - m) / b);
    return l;
  };
  const double l0 = loglik(mu, beta);
  for (double dm : {-1e-3, 1e-3}) EXPECT_LT(loglik(mu + dm, beta), l0);
  for (double db : {-1e-3, 1e-3}) EXPECT_LT(loglik(mu, beta + db), l0);
}

TEST(Gumbel, FitIsEquivariantUnderAChangeOfUnits) {
  // Tensions in N or kN, offset or not: μ(a x + b) = a μ(x) + b, β(a x + b) = a β(x).
  const std::vector<double> x = GumbelSample(40, {5.0e6, 3.0e5}, 7);
  std::vector<double> y(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) y[i] = 1e-3 * x[i] - 250.0;
  const GumbelFit fx = FitGumbelMle(x), fy = FitGumbelMle(y);
  EXPECT_NEAR(fy.params.location, 1e-3 * fx.params.location - 250.0, 1e-9 * 5e3);
  EXPECT_NEAR(fy.params.scale, 1e-3 * fx.params.scale, 1e-9 * 3e2);
}

TEST(Gumbel, MaximaOfExponentialSamplesAreGumbelLnM1) {
  // The maximum of m unit exponentials has F(x) = (1 − e^{−x})^m → exp(−m e^{−x}) = Gumbel(ln m, 1)
  // (error O(1/m) in F): a process whose maxima distribution is known. 1500 replicates of m = 1000:
  // MLE 4σ tolerances 4 √(1.1087/1500) = 0.109 (μ), 4 √(0.6079/1500) = 0.081 (β).
  constexpr int kReplicates = 1500, kM = 1000;
  SplitMix64 rng(11);
  std::vector<double> maxima(kReplicates);
  for (double& mx : maxima) {
    mx = 0.0;
    for (int i = 0; i < kM; ++i) mx = std::max(mx, -std::log(1.0 - rng.NextUniform01()));
  }
  const GumbelFit f = FitGumbelMle(maxima);
  EXPECT_NEAR(f.params.location, std::log(double(kM)), 4.0 * std::sqrt(1.1087 / kReplicates));
  EXPECT_NEAR(f.params.scale, 1.0, 4.0 * std::sqrt(0.6079 / kReplicates));
  std::printf("maxima of %d exponentials: mu %.4f (ln m = %.4f), beta %.4f\n", kM, f.params.location,
              std::log(double(kM)), f.params.scale);
}

}  // namespace
}  // namespace fps::engine
