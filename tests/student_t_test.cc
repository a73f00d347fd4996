// Student's t distribution (engine/stats/student_t.h): the incomplete beta against its closed forms,
// the CDF and quantile against closed forms (ν = 1, 2, 4) and published tables, the large-ν expansion,
// the confidence interval against a hand computation, and the 95 % interval's coverage by simulation.
#include "engine/stats/student_t.h"

#include <gtest/gtest.h>

#include <cmath>

#include "engine/core/types.h"
#include "engine/environment/wave_spectrum.h"

namespace fps::engine {
namespace {

// Closed forms are evaluated in double precision as well: agreement to a few hundred ulps.
constexpr double kClosedFormTolerance = 1e-12;
// Printed tables give three decimals: half a unit in the last place, plus round-off.
constexpr double kTableTolerance = 5e-4 + 1e-9;

TEST(IncompleteBeta, MatchesClosedForms) {
  for (double x : {0.0, 1e-6, 0.1, 0.3, 0.5, 0.77, 0.95, 1.0}) {
    // I_x(a, 1) = x^a;  I_x(1, b) = 1 − (1−x)^b;  I_x(2, 2) = 3x² − 2x³ (integrate 6t(1−t)).
    for (double a : {0.5, 1.0, 2.5, 7.0}) EXPECT_NEAR(RegularisedIncompleteBeta(a, 1.0, x), std::pow(x, a), kClosedFormTolerance);
    for (double b : {0.5, 3.0, 12.0})
      EXPECT_NEAR(RegularisedIncompleteBeta(1.0, b, x), 1.0 - std::pow(1.0 - x, b), kClosedFormTolerance);
    EXPECT_NEAR(RegularisedIncompleteBeta(2.0, 2.0, x), 3 * x * x - 2 * x * x * x, kClosedFormTolerance);
  }
  // Symmetry I_x(a, b) = 1 − I_{1−x}(b, a) on both sides of the switch point of the fraction.
  for (double x : {0.2, 0.45, 0.6, 0.9})
    EXPECT_NEAR(RegularisedIncompleteBeta(30.0, 4.5, x), 1.0 - RegularisedIncompleteBeta(4.5, 30.0, 1.0 - x),
                kClosedFormTolerance);
}

TEST(StudentT, CdfMatchesClosedForms) {
  for (double t : {-40.0, -3.0, -0.5, 0.0, 0.2, 1.0, 2.5, 100.0}) {
    // ν = 1 (Cauchy): F = ½ + atan(t)/π;  ν = 2: F = ½ + t / (2 √(2 + t²)).
    EXPECT_NEAR(StudentTCdf(t, 1.0), 0.5 + std::atan(t) / kPi, kClosedFormTolerance) << t;
    EXPECT_NEAR(StudentTCdf(t, 2.0), 0.5 + t / (2.0 * std::sqrt(2.0 + t * t)), kClosedFormTolerance) << t;
    // Density of the Cauchy distribution.
    EXPECT_NEAR(StudentTPdf(t, 1.0), 1.0 / (kPi * (1.0 + t * t)), kClosedFormTolerance) << t;
  }
}

TEST(StudentT, QuantileMatchesClosedForms) {
  for (double p : {1e-6, 0.01, 0.1, 0.3, 0.5, 0.6, 0.9, 0.975, 0.995, 0.999999}) {
    // ν = 1: t = tan(π(p − ½)) = −1/tan(πp), written with the smaller tail so that the closed form itself
    // does not lose digits near the poles.
    const double t1 = (p < 0.5 ? -1.0 : 1.0) / std::tan(kPi * std::min(p, 1.0 - p));
    const double t2 = (2 * p - 1) / std::sqrt(2 * p * (1 - p));
    // ν = 4: α = 4p(1−p), q = cos(acos(√α)/3)/√α, t = sign(p − ½) 2 √(q − 1).
    const double al = 4 * p * (1 - p), q = std::cos(std::acos(std::sqrt(al)) / 3) / std::sqrt(al);
    const double t4 = (p < 0.5 ? -2.0 : 2.0) * std::sqrt(q - 1);
    EXPECT_NEAR(StudentTQuantile(p, 1.0), t1, kClosedFormTolerance * std::max(1.0, std::abs(t1))) << p;
    EXPECT_NEAR(StudentTQuantile(p, 2.0), t2, kClosedFormTolerance * std::max(1.0, std::abs(t2))) << p;
    EXPECT_NEAR(StudentTQuantile(p, 4.0), t4, kClosedFormTolerance * std::max(1.0, std::abs(t4))) << p;
  }
}

TEST(StudentT, QuantileMatchesPublishedTable) {
  // Upper critical values t_{p, ν}: NIST/SEMATECH e-Handbook of Statistical Methods, §1.3.6.7.2
  // (the same numbers as Abramowitz & Stegun Table 26.10 and every statistics textbook's table).
  struct Row {
    double nu, p90, p95, p975, p99, p995;
  };
  const Row rows[] = {{1, 3.078, 6.314, 12.706, 31.821, 63.657}, {2, 1.886, 2.920, 4.303, 6.965, 9.925},
                      {3, 1.638, 2.353, 3.182, 4.541, 5.841},    {4, 1.533, 2.132, 2.776, 3.747, 4.604},
                      {5, 1.476, 2.015, 2.571, 3.365, 4.032},    {10, 1.372, 1.812, 2.228, 2.764, 3.169},
                      {20, 1.325, 1.725, 2.086, 2.528, 2.845},   {30, 1.310, 1.697, 2.042, 2.457, 2.750},
                      {100, 1.290, 1.660, 1.984, 2.364, 2.626}};
  for (const Row& r : rows) {
    EXPECT_NEAR(StudentTQuantile(0.90, r.nu), r.p90, kTableTolerance) << r.nu;
    EXPECT_NEAR(StudentTQuantile(0.95, r.nu), r.p95, kTableTolerance) << r.nu;
    EXPECT_NEAR(StudentTQuantile(0.975, r.nu), r.p975, kTableTolerance) << r.nu;
    EXPECT_NEAR(StudentTQuantile(0.99, r.nu), r.p99, kTableTolerance) << r.nu;
    EXPECT_NEAR(StudentTQuantile(0.995, r.nu), r.p995, kTableTolerance) << r.nu;
    EXPECT_NEAR(StudentTQuantile(0.025, r.nu), -r.p975, kTableTolerance) << r.nu;
  }
}

TEST(StudentT, LargeNuFollowsTheCornishFisherExpansion) {
  // t_p = z + (z³ + z)/(4ν) + (5z⁵ + 16z³ + 3z)/(96ν²) + O(ν⁻³) (Abramowitz & Stegun 26.7.5), with
  // z_{0.975} = 1.959963984540054. At ν = 1000 the next term is ~ z⁷/ν³ ≈ 1e-7, so 1e-6 is a bound.
  constexpr double kZ975 = 1.959963984540054;
  constexpr double kExpansionTolerance = 1e-6;
  for (double nu : {1000.0, 1e4, 1e6}) {
    const double z = kZ975;
    const double cf = z + (z * z * z + z) / (4 * nu) + (5 * std::pow(z, 5) + 16 * z * z * z + 3 * z) / (96 * nu * nu);
    EXPECT_NEAR(StudentTQuantile(0.975, nu), cf, kExpansionTolerance) << nu;
  }
}

TEST(StudentT, QuantileInvertsTheCdf) {
  for (double nu : {0.7, 1.0, 2.5, 7.0, 50.0, 1000.0})
    for (double p : {1e-8, 0.001, 0.2, 0.49, 0.51, 0.8, 0.999, 1 - 1e-8})
      EXPECT_NEAR(StudentTCdf(StudentTQuantile(p, nu), nu), p, 1e-13 + 1e-10 * std::min(p, 1 - p)) << nu << " " << p;
}

TEST(StudentTInterval, MatchesAHandComputation) {
  // x = {1, 2, 3, 4, 5}: x̄ = 3, s² = (4+1+0+1+4)/4 = 2.5, s/√5 = √0.5 = 0.70710678;
  // t_{0.975, 4} = 2.776445 (table: 2.776) ⇒ half-width 1.963243, interval [1.036757, 4.963243].
  // At 90 %: t_{0.95, 4} = 2.131847 ⇒ half-width 1.507443.
  constexpr double kHandTolerance = 1e-6;  // the hand values carry 7 significant digits
  const MeanInterval ci = StudentTInterval(3.0, std::sqrt(2.5), 5, 0.95);
  EXPECT_NEAR(ci.half_width, 1.963243, kHandTolerance);
  EXPECT_NEAR(ci.lo, 1.036757, kHandTolerance);
  EXPECT_NEAR(ci.hi, 4.963243, kHandTolerance);
  EXPECT_NEAR(StudentTInterval(3.0, std::sqrt(2.5), 5, 0.90).half_width, 1.507443, kHandTolerance);
}

// Standard normal draws by Box–Muller from SplitMix64 (independent of the code under test).
class Normal {
 public:
  explicit Normal(uint64_t seed) : g_(seed) {}
  double Next() {
    const double u1 = 1.0 - g_.NextUniform01(), u2 = g_.NextUniform01();  // u1 in (0, 1]
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * kPi * u2);
  }

 private:
  SplitMix64 g_;
};

TEST(StudentTInterval, CoversTheTrueMeanAtItsLevel) {
  // Trials of n = 5 normal samples with known mean μ = 3.7, σ = 2: the 95 % Student-t interval must
  // contain μ in 95 % of the trials. With M trials the observed coverage has binomial standard
  // deviation √(0.95·0.05/M) = 0.00345 for M = 4000; accept ±4 of them (a false alarm 6e-5 of the
  // time for a random seed; the seed here is fixed, so the test is deterministic).
  constexpr int kTrials = 4000, kN = 5;
  constexpr double kMu = 3.7, kSigma = 2.0;
  const double binomial_std = std::sqrt(0.95 * 0.05 / kTrials);
  const double kCoverageTolerance = 4.0 * binomial_std;
  Normal rng(2026);
  int covered = 0, covered_z = 0;
  for (int trial = 0; trial < kTrials; ++trial) {
    double x[kN], mean = 0.0;
    for (double& v : x) mean += (v = kMu + kSigma * rng.Next());
    mean /= kN;
    double ss = 0.0;
    for (double v : x) ss += (v - mean) * (v - mean);
    const double s = std::sqrt(ss / (kN - 1));
    const MeanInterval ci = StudentTInterval(mean, s, kN, 0.95);
    covered += ci.lo <= kMu && kMu <= ci.hi;
    // The normal quantile 1.96 in place of t_{0.975,4} = 2.776 under-covers (exact: 87.8 %): the test
    // can tell the right interval from the naive one.
    covered_z += std::abs(mean - kMu) <= 1.959963985 * s / std::sqrt(kN);
  }
  const double coverage = static_cast<double>(covered) / kTrials;
  const double coverage_z = static_cast<double>(covered_z) / kTrials;
  EXPECT_NEAR(coverage, 0.95, kCoverageTolerance) << "coverage " << coverage;
  EXPECT_LT(coverage_z, 0.95 - kCoverageTolerance) << "naive normal interval coverage " << coverage_z;
  std::printf("95%% Student-t coverage %.4f (binomial std %.4f); naive z interval %.4f\n", coverage, binomial_std,
              coverage_z);
}

}  // namespace
}  // namespace fps::engine
