// The FFT against the defining sum, and the Welch estimate's normalisation (Parseval, a sinusoid's
// power, white noise level): the periodogram is what `fpsflow waves` and ocean_test compare seas with.
#include "engine/environment/periodogram.h"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <numbers>
#include <vector>

#include "engine/environment/wave_spectrum.h"

namespace fps::engine {
namespace {

constexpr double kPi = std::numbers::pi;

// The naive DFT accumulates N products with error ~ N ε |x|; the FFT log2 N stages of ε each: 1e-12
// of Σ|x| is far above both for N = 256 and far below any wrong twiddle or permutation (O(|x|)).
constexpr double kFftTol = 1e-12;

TEST(Fft, MatchesTheDefiningSum) {
  SplitMix64 rng(3);
  for (std::size_t n : {1u, 2u, 8u, 256u}) {
    std::vector<std::complex<double>> x(n);
    double norm1 = 0.0;
    for (auto& v : x) {
      v = {rng.NextUniform01() - 0.5, rng.NextUniform01() - 0.5};
      norm1 += std::abs(v);
    }
    std::vector<std::complex<double>> X = x;
    Fft(X);
    for (std::size_t k = 0; k < n; ++k) {
      std::complex<double> s = 0.0;
      for (std::size_t m = 0; m < n; ++m) s += x[m] * std::polar(1.0, -2.0 * kPi * double(k * m % n) / double(n));
      EXPECT_LT(std::abs(X[k] - s), kFftTol * norm1) << "n=" << n << " k=" << k;
    }
  }
  std::vector<std::complex<double>> bad(6);
  EXPECT_THROW(Fft(bad), std::logic_error);
}

// Parseval holds to rounding: a sum of L/2 + 1 terms of FFT magnitudes, relative ~1e-14.
constexpr double kParsevalTol = 1e-12;

TEST(WelchPeriodogram, IntegratesToTheWindowWeightedMeanSquare) {
  SplitMix64 rng(11);
  const double dt = 0.2;
  std::vector<double> x(5000);
  for (std::size_t i = 0; i < x.size(); ++i)
    x[i] = 0.7 * std::cos(0.9 * i * dt + 0.3) + (rng.NextUniform01() - 0.5) + 0.25;  // a mean too
  const int L = 512;
  const Periodogram p = WelchPeriodogram(x, dt, L);
  EXPECT_EQ(p.segments, static_cast<int>((x.size() - L) / (L / 2) + 1));
  double integral = 0.0;
  for (double s : p.S_m2_s_rad) integral += s * p.d_omega_rad_s;
  // Independent: Σ (w (x - mean))² / Σ w² per segment, averaged.
  double expected = 0.0;
  for (int seg = 0; seg < p.segments; ++seg) {
    const std::size_t start = static_cast<std::size_t>(seg) * (L / 2);
    double mean = 0.0;
    for (int n = 0; n < L; ++n) mean += x[start + n] / L;
    double num = 0.0, den = 0.0;
    for (int n = 0; n < L; ++n) {
      const double w = std::pow(std::sin(kPi * n / L), 2);
      num += std::pow(w * (x[start + n] - mean), 2);
      den += w * w;
    }
    expected += num / den / p.segments;
  }
  EXPECT_NEAR(integral / expected, 1.0, kParsevalTol);
}

TEST(WelchPeriodogram, SinusoidOnABinSplitsTwoThirdsAndOneSixths) {
  // x = a cos(ω_k0 t): the Hann window's DFT has weights 1/2 at 0 and -1/4 at ±1 bins, so the power
  // lands 4/6 in bin k0 and 1/6 in each neighbour, total a²/2 (exactly, for k0 >= 3).
  const double dt = 0.5, a = 1.7;
  const int L = 256, k0 = 21;
  std::vector<double> x(4 * L);
  const double w0 = 2 * kPi * k0 / (L * dt);
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = a * std::cos(w0 * i * dt + 1.1);
  const Periodogram p = WelchPeriodogram(x, dt, L);
  const double power = a * a / 2;
  EXPECT_NEAR(p.omega_rad_s[k0], w0, 1e-14 * w0);
  EXPECT_NEAR(p.S_m2_s_rad[k0] * p.d_omega_rad_s, power * 4.0 / 6.0, 1e-12 * power);
  EXPECT_NEAR(p.S_m2_s_rad[k0 - 1] * p.d_omega_rad_s, power / 6.0, 1e-12 * power);
  EXPECT_NEAR(p.S_m2_s_rad[k0 + 1] * p.d_omega_rad_s, power / 6.0, 1e-12 * power);
  EXPECT_NEAR(p.S_m2_s_rad[k0 + 3], 0.0, 1e-12 * power);
}

TEST(WelchPeriodogram, WhiteNoiseLevel) {
  // i.i.d. uniform(-1/2, 1/2): σ² = 1/12, one-sided density per rad/s σ² Δt / π. The mean over 127
  // interior bins and 511 segments has relative standard error ≈ 1/sqrt(0.95 · 511 · 127 / 2) ≈ 0.6 %
  // (Hann neighbours are correlated, hence the /2); 4 σ.
  SplitMix64 rng(5);
  const double dt = 0.1;
  std::vector<double> x(1 << 16);
  for (double& v : x) v = rng.NextUniform01() - 0.5;
  const int L = 256;
  const Periodogram p = WelchPeriodogram(x, dt, L);
  double mean = 0.0;
  for (int k = 1; k < L / 2; ++k) mean += p.S_m2_s_rad[k] / (L / 2 - 1);
  const double expected = dt / (12.0 * kPi);
  EXPECT_NEAR(mean / expected, 1.0, 4.0 / std::sqrt(0.95 * p.segments * (L / 2 - 1) / 2.0));
  EXPECT_EQ(WelchSegmentLength(1000, 4), 128);
  EXPECT_EQ(WelchSegmentLength(1024, 4), 256);
}

}  // namespace
}  // namespace fps::engine
