#include "engine/environment/wave_spectrum.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <numbers>
#include <vector>

#include "engine/environment/sea_state.h"

namespace fps::engine {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;
constexpr double kHs = 4.0;   // m
constexpr double kTp = 10.0;  // s
constexpr double kWp = kTwoPi / kTp;

// DNV-RP-C205 §3.5.5 calls A_γ = 1 - 0.287 ln γ an approximation; its m0 error is below 1 % for
// 1 <= γ <= 7 (measured here: +0.23 % at γ = 3.3, -0.01 % at γ = 5, including truncation). Truncating to [0.1 ωp, 10 ωp]
// drops ~1.25e-4 of m0 (the ω⁻⁵ tail above 10 ωp) and Simpson with 4000 intervals is at ~1e-10.
constexpr double kM0NormalisationTol = 0.01;
constexpr int kSimpsonIntervals = 4000;

// a²/2 = (H/2)²/2 reproduces S Δω up to a few roundings (sqrt, ×2, /2, square) per component plus the
// summation: ~10 ulp, far inside 1e-12.
constexpr double kDiscreteM0Tol = 1e-12;
// n = 200 components, JONSWAP γ = 3.3 (A_γ error +0.23 %, see above).
// kEqualPeriod over [0.1 ωp, 10 ωp]: bins near the peak are Δω ≈ 0.05 ωp and the mid-period sum is
// within 0.4 % of Hs²/16 (measured). kRandomisedFrequency puts one uniformly random ω in each equal
// bin, so its sum is a random estimate of m0 whose scatter grows with Δω relative to the peak width
// σ ωp ≈ 0.07 ωp: over [0.1 ωp, 10 ωp] (Δω = 0.05 ωp) seeds 0..199 scatter up to 7.6 %, so that case
// uses [0.5 ωp, 4 ωp] (Δω = 0.0175 ωp; tails beyond are < 0.1 % of m0), where the worst of seeds
// 0..199 is 1.7 %. The generator is fully specified, so these seeds give the same sums everywhere.
constexpr double kRealisedM0Tol = 0.02;
constexpr int kComponents = 200;
constexpr uint64_t kSeedsChecked = 200;

SpectrumFn Jonswap(double gamma) {
  return [gamma](double w) { return JonswapDensity(w, kHs, kTp, gamma); };
}

TEST(JonswapDensity, ZerothMomentIsHsSquaredOverSixteen) {
  for (double gamma : {1.0, 3.3, 5.0}) {
    const double m0 = SpectralMoment(Jonswap(gamma), 0, 0.1 * kWp, 10.0 * kWp, kSimpsonIntervals);
    EXPECT_NEAR(m0 / (kHs * kHs / 16.0), 1.0, kM0NormalisationTol) << "gamma=" << gamma;
  }
}

TEST(JonswapDensity, GammaOneIsPiersonMoskowitz) {
  for (double w : {0.2, 0.5, kWp, 1.0, 2.0}) {
    EXPECT_EQ(JonswapDensity(w, kHs, kTp, 1.0), PiersonMoskowitzDensity(w, kHs, kTp));
  }
  EXPECT_EQ(PiersonMoskowitzDensity(0.0, kHs, kTp), 0.0);
}

TEST(PiersonMoskowitzDensity, PeaksAtOmegaP) {
  // d ln S / dω = -5/ω + 5 ωp⁴/ω⁵ vanishes only at ωp; S(ωp) = (5/16) Hs² e^{-5/4} / ωp.
  const double s_peak = PiersonMoskowitzDensity(kWp, kHs, kTp);
  EXPECT_NEAR(s_peak, 5.0 / 16.0 * kHs * kHs * std::exp(-1.25) / kWp, 1e-14 * s_peak);
  // A dense grid's maximum sits at the grid point nearest ωp.
  const int n = 20001;
  const double lo = 0.5 * kWp, hi = 1.5 * kWp, step = (hi - lo) / (n - 1);
  double best_w = lo, best_s = 0.0;
  for (int i = 0; i < n; ++i) {
    const double w = lo + i * step;
    const double s = PiersonMoskowitzDensity(w, kHs, kTp);
    if (s > best_s) best_s = s, best_w = w;
  }
  EXPECT_LE(std::abs(best_w - kWp), step);
}

// Σ S(ω_j) Δω_j with the bins rebuilt independently of RealiseSea (and its draws replayed).
double DiscreteM0(const SpectrumFn& S, double w_min, double w_max, int n, Discretisation d,
                  uint64_t seed) {
  SplitMix64 rng(seed);
  double sum = 0.0;
  for (int j = 0; j < n; ++j) {
    if (d == Discretisation::kEqualPeriod) {
      const double t_max = kTwoPi / w_min, t_min = kTwoPi / w_max, dt = (t_max - t_min) / n;
      const double t_hi = t_max - j * dt, t_lo = (j + 1 == n) ? t_min : t_max - (j + 1) * dt;
      sum += S(kTwoPi / (0.5 * (t_lo + t_hi))) * (kTwoPi / t_lo - kTwoPi / t_hi);
    } else {
      const double dw = (w_max - w_min) / n;
      const double w = w_min + j * dw + rng.NextUniform01() * dw;
      rng.NextUniform01();  // phase
      sum += S(w) * dw;
    }
  }
  return sum;
}

TEST(RealiseSea, VarianceMatchesDiscreteAndContinuousM0) {
  const SpectrumFn S = Jonswap(3.3);
  struct Case {
    Discretisation d;
    double w_min, w_max;
  };
  for (const Case& cs : {Case{Discretisation::kEqualPeriod, 0.1 * kWp, 10.0 * kWp},
                         Case{Discretisation::kRandomisedFrequency, 0.5 * kWp, 4.0 * kWp}}) {
    for (uint64_t seed = 0; seed < kSeedsChecked; ++seed) {
      const auto comps = RealiseSea(S, cs.w_min, cs.w_max, kComponents, cs.d, seed, 30.0);
      ASSERT_EQ(comps.size(), static_cast<size_t>(kComponents));
      double var = 0.0;
      for (const auto& c : comps) {
        const double a = 0.5 * c.height_m;
        var += 0.5 * a * a;
        ASSERT_EQ(c.direction_deg, 30.0);
        ASSERT_GE(c.phase_deg, 0.0);
        ASSERT_LT(c.phase_deg, 360.0);
        ASSERT_GE(kTwoPi / c.period_s, cs.w_min * (1 - 1e-15));
        ASSERT_LE(kTwoPi / c.period_s, cs.w_max * (1 + 1e-15));
      }
      const double m0_discrete = DiscreteM0(S, cs.w_min, cs.w_max, kComponents, cs.d, seed);
      ASSERT_NEAR(var / m0_discrete, 1.0, kDiscreteM0Tol) << static_cast<int>(cs.d) << " seed " << seed;
      ASSERT_NEAR(var / (kHs * kHs / 16.0), 1.0, kRealisedM0Tol)
          << static_cast<int>(cs.d) << " seed " << seed;
    }
  }
}

TEST(RealiseSea, SameSeedBitIdenticalDifferentSeedDifferentPhases) {
  const SpectrumFn S = Jonswap(3.3);
  for (Discretisation d : {Discretisation::kEqualPeriod, Discretisation::kRandomisedFrequency}) {
    const auto a = RealiseSea(S, 0.2, 3.0, 50, d, 7, 0.0);
    const auto b = RealiseSea(S, 0.2, 3.0, 50, d, 7, 0.0);
    const auto c = RealiseSea(S, 0.2, 3.0, 50, d, 8, 0.0);
    ASSERT_EQ(a.size(), b.size());
    int differing = 0;
    for (size_t j = 0; j < a.size(); ++j) {
      EXPECT_EQ(a[j].height_m, b[j].height_m);  // EXPECT_EQ on doubles: exact, bit for bit
      EXPECT_EQ(a[j].period_s, b[j].period_s);
      EXPECT_EQ(a[j].phase_deg, b[j].phase_deg);
      if (a[j].phase_deg != c[j].phase_deg) ++differing;
    }
    EXPECT_EQ(differing, static_cast<int>(a.size()));
  }
}

TEST(RealiseSea, EqualPeriodFrequenciesAreFixedRandomisedAreNot) {
  const SpectrumFn S = Jonswap(1.0);
  const auto p1 = RealiseSea(S, 0.2, 3.0, 20, Discretisation::kEqualPeriod, 1, 0.0);
  const auto p2 = RealiseSea(S, 0.2, 3.0, 20, Discretisation::kEqualPeriod, 2, 0.0);
  const auto r1 = RealiseSea(S, 0.2, 3.0, 20, Discretisation::kRandomisedFrequency, 1, 0.0);
  const auto r2 = RealiseSea(S, 0.2, 3.0, 20, Discretisation::kRandomisedFrequency, 2, 0.0);
  const double dt = (kTwoPi / 0.2 - kTwoPi / 3.0) / 20;
  for (size_t j = 0; j < p1.size(); ++j) {
    EXPECT_EQ(p1[j].period_s, p2[j].period_s);
    EXPECT_NE(r1[j].period_s, r2[j].period_s);
    if (j > 0) {
      EXPECT_NEAR(p1[j - 1].period_s - p1[j].period_s, dt, 1e-12 * kTwoPi / 0.2);
    }
  }
}

// ---- Ochi–Hubble -------------------------------------------------------------------------------

// The integral is truncated to [0.1 ω_low, 40 ω_high]. With u = q (ωp/ω)⁴ a peak's energy above ω
// is the regularised lower incomplete gamma P(λ, ε), ε = q (ωp/ω)⁴, ≈ ε^λ / (λ Γ(λ)) for small ε:
// 8e-6 of m0 for λ = 0.8, 5e-7 for λ = 1. The test subtracts that leading term (the next is
// O(ε^{λ+1}) < 1e-12); below 0.1 ω_low the tail is e^{-q 10⁴}, nil. Simpson with 40000 intervals
// resolves the narrowest peak used (λ = 6, width ~ 0.07 ωp) to ~1e-10.
constexpr double kOchiHubbleM0Tol = 1e-8;
constexpr int kOchiSimpsonIntervals = 40000;
// Closed-form values against the implementation (which evaluates in logs): a few ulp of rounding
// in lgamma/exp/log.
constexpr double kClosedFormTol = 1e-13;

TEST(OchiHubbleDensity, ZerothMomentIsTheSumOfBothPeaks) {
  struct Case {
    double H1, T1, l1, H2, T2, l2;
  };
  for (const Case& c : {Case{3.0, 16.0, 3.0, 4.0, 8.0, 1.0}, Case{2.0, 12.0, 0.8, 0.0, 0.0, 1.0},
                        Case{1.5, 20.0, 6.0, 5.0, 9.0, 1.7}}) {
    const SpectrumFn S = [c](double w) { return OchiHubbleDensity(w, c.H1, c.T1, c.l1, c.H2, c.T2, c.l2); };
    const double w_lo = 0.1 * kTwoPi / std::max(c.T1, c.T2 > 0 ? c.T2 : c.T1);
    const double w_hi = 40.0 * kTwoPi / std::min(c.T1, c.T2 > 0 ? c.T2 : c.T1);
    const double m0 = SpectralMoment(S, 0, w_lo, w_hi, kOchiSimpsonIntervals);
    auto tail = [w_hi](double H, double T, double l) {  // energy above w_hi, leading term
      if (H == 0.0) return 0.0;
      const double eps = (l + 0.25) * std::pow(kTwoPi / T / w_hi, 4);
      return H * H / 16.0 * std::pow(eps, l) / (l * std::tgamma(l));
    };
    const double expected = (c.H1 * c.H1 + c.H2 * c.H2) / 16.0 - tail(c.H1, c.T1, c.l1) - tail(c.H2, c.T2, c.l2);
    EXPECT_NEAR(m0 / expected, 1.0, kOchiHubbleM0Tol) << c.l1;
  }
}

TEST(OchiHubbleDensity, LambdaOneIsPiersonMoskowitzAndPeaksAtTp) {
  for (double w : {0.2, 0.5, kWp, 1.0, 2.0})
    EXPECT_NEAR(OchiHubbleDensity(w, kHs, kTp, 1.0, 0.0, 0.0, 1.0), PiersonMoskowitzDensity(w, kHs, kTp),
                kClosedFormTol * PiersonMoskowitzDensity(kWp, kHs, kTp));
  // One peak: S(ωp) = (1/4) q^λ e^{-q} Hs² / (Γ(λ) ωp), q = (4λ+1)/4, and ωp is the maximum.
  for (double lambda : {0.7, 2.5, 8.0}) {
    const double q = (4.0 * lambda + 1.0) / 4.0;
    const double peak = 0.25 * std::pow(q, lambda) * std::exp(-q) * kHs * kHs / (std::tgamma(lambda) * kWp);
    const double s = OchiHubbleDensity(kWp, kHs, kTp, lambda, 0.0, 0.0, 1.0);
    EXPECT_NEAR(s, peak, kClosedFormTol * peak) << lambda;
    EXPECT_LT(OchiHubbleDensity(kWp * (1 - 1e-3), kHs, kTp, lambda, 0.0, 0.0, 1.0), s);
    EXPECT_LT(OchiHubbleDensity(kWp * (1 + 1e-3), kHs, kTp, lambda, 0.0, 0.0, 1.0), s);
  }
  EXPECT_EQ(OchiHubbleDensity(0.0, kHs, kTp, 2.0, 1.0, 5.0, 1.0), 0.0);
}

// ---- Tabulated spectrum ------------------------------------------------------------------------

TEST(TabulatedSpectrum, LinearBetweenRowsZeroOutsideTrapezoidIntegral) {
  const TabulatedSpectrum t({0.5, 1.0, 1.5, 3.0}, {0.0, 2.0, 1.0, 0.0});
  EXPECT_EQ(t(0.5), 0.0);
  EXPECT_EQ(t(1.0), 2.0);
  EXPECT_EQ(t(3.0), 0.0);
  EXPECT_DOUBLE_EQ(t(0.75), 1.0);
  EXPECT_DOUBLE_EQ(t(1.25), 1.5);
  EXPECT_DOUBLE_EQ(t(2.25), 0.5);
  EXPECT_EQ(t(0.49), 0.0);
  EXPECT_EQ(t(3.01), 0.0);
  // Areas of the triangles and trapezoids by hand: 0.5·0.5·2 + 0.5·(2+1)·0.5 + 0.5·1.5·1 = 1.0 + 0.75.
  EXPECT_DOUBLE_EQ(t.Integral(), 0.5 + 0.75 + 0.75);
  EXPECT_THROW(TabulatedSpectrum({1.0, 1.0}, {1.0, 1.0}), std::logic_error);
  EXPECT_THROW(TabulatedSpectrum({1.0}, {1.0}), std::logic_error);
}

// ---- Directional spreading ---------------------------------------------------------------------

// Dense trapezoid rule on a periodic integrand: spectral convergence when the periodic extension is
// smooth, i.e. for integer s (then ~1e-13 here). For non-integer s, cos^{2s}(θ/2) has a derivative
// singularity of order 2s at θ = ±π and the error is O(h^{2s+1}): with h = 2π/20000, ~1e-9 for
// s = 0.5 (measured 2.1e-9), below 1e-12 for s >= 1.5.
constexpr double kSpreadingQuadratureTol = 1e-10;
constexpr double kSpreadingQuadratureTolHalf = 1e-8;  // s = 0.5
constexpr int kDenseDirections = 20000;

double DenseCircleIntegral(const std::function<double(double)>& f) {
  const double h = kTwoPi / kDenseDirections;
  double sum = 0.0;
  for (int i = 0; i < kDenseDirections; ++i) sum += f(-std::numbers::pi + i * h);
  return sum * h;
}

TEST(Spreading, NormalisedAndFirstMomentIsSOverSPlusOne) {
  for (double s : {0.0, 0.5, 1.0, 2.0, 7.5, 30.0, 150.0}) {
    const double total = DenseCircleIntegral([s](double t) { return SpreadingDensity(t, s); });
    const double tol = s == 0.5 ? kSpreadingQuadratureTolHalf : kSpreadingQuadratureTol;
    EXPECT_NEAR(total, 1.0, tol) << "s=" << s;
    // ∫ D cos θ = s / (s + 1): a published property of the cos-2s form (Mitsuyasu et al. 1975).
    const double m1 = DenseCircleIntegral([s](double t) { return SpreadingDensity(t, s) * std::cos(t); });
    EXPECT_NEAR(m1, s / (s + 1.0), tol) << "s=" << s;
  }
  // Periodic in β and symmetric about β0.
  EXPECT_DOUBLE_EQ(SpreadingDensity(0.3, 4.0), SpreadingDensity(0.3 + kTwoPi, 4.0));
  EXPECT_DOUBLE_EQ(SpreadingDensity(0.3, 4.0), SpreadingDensity(-0.3, 4.0));
}

// Closed-form bin integrals: s = 1, D = (1 + cos θ)/(2π); s = 2, D = 1/(2π) + (2/(3π)) cos θ +
// (1/(6π)) cos 2θ (from cos⁴(θ/2) = (3 + 4 cos θ + cos 2θ)/8 and C(2) = 4/(3π)). The composite
// Simpson rule's error in a bin of width 2π/n with 512 intervals is ~ width · h⁴ max|D⁗| / 180:
// measured 1.7e-12 for n = 3 (the widest bins), 1e-14 for n >= 8.
constexpr double kBinFractionTol = 1e-11;

TEST(Spreading, DirectionBinFractionsMatchClosedForms) {
  const double pi = std::numbers::pi;
  auto F1 = [&](double t) { return (t + std::sin(t)) / (2 * pi); };
  auto F2 = [&](double t) { return t / (2 * pi) + 2.0 / (3 * pi) * std::sin(t) + std::sin(2 * t) / (12 * pi); };
  for (int n : {3, 5, 8, 15}) {
    const DirectionBins b1 = SpreadDirections(1.0, n), b2 = SpreadDirections(2.0, n);
    ASSERT_EQ(b1.fraction.size(), static_cast<size_t>(n));
    const double w = kTwoPi / n;
    double sum = 0.0;
    for (int k = 0; k < n; ++k) {
      EXPECT_NEAR(b1.theta_rad[k], (k - 0.5 * (n - 1)) * w, 1e-15);
      const double lo = b1.theta_rad[k] - w / 2, hi = b1.theta_rad[k] + w / 2;
      EXPECT_NEAR(b1.fraction[k], F1(hi) - F1(lo), kBinFractionTol) << n << " " << k;
      EXPECT_NEAR(b2.fraction[k], F2(hi) - F2(lo), kBinFractionTol) << n << " " << k;
      sum += b2.fraction[k];
    }
    EXPECT_NEAR(sum, 1.0, kBinFractionTol);
  }
  const DirectionBins one = SpreadDirections(5.0, 1);
  EXPECT_EQ(one.fraction, std::vector<double>{1.0});
  EXPECT_EQ(one.theta_rad, std::vector<double>{0.0});
}

TEST(RealiseSpreadSea, EnergyWeightedDirectionsFollowTheSpreading) {
  const SpectrumFn S = Jonswap(3.3);
  SeaRealisationParams p;
  p.omega_min_rad_s = 0.5 * kWp;
  p.omega_max_rad_s = 4.0 * kWp;
  p.components = 60;
  p.direction_deg = 30.0;
  p.directions = 9;
  p.spreading_s = 2.0;
  for (Discretisation d : {Discretisation::kEqualPeriod, Discretisation::kEqualEnergy,
                           Discretisation::kRandomisedFrequency}) {
    p.discretisation = d;
    const RealisedSea r = RealiseSpreadSea(S, p);
    const DirectionBins bins = SpreadDirections(2.0, 9);  // every bin is above the drop threshold
    ASSERT_EQ(r.components.size(), 60u * 9u);
    std::vector<double> energy(9, 0.0);
    double total = 0.0;
    for (size_t i = 0; i < r.components.size(); ++i) {
      const size_t k = i % 9;  // direction bins inside each frequency bin
      EXPECT_NEAR(r.components[i].direction_deg, 30.0 + bins.theta_rad[k] / kDegToRad, 1e-12);
      const double a = 0.5 * r.components[i].height_m;
      energy[k] += 0.5 * a * a;
      total += 0.5 * a * a;
      EXPECT_EQ(r.direction_fraction[i], bins.fraction[k]);
      // a²/2 = S(ω) Δω f_k reproduced to rounding (equal energy: m0/n f_k, checked below).
      if (d != Discretisation::kEqualEnergy) {
        const double expected = S(r.omega_rad_s[i]) * r.bin_width_rad_s[i] * bins.fraction[k];
        EXPECT_NEAR(0.5 * a * a, expected, kDiscreteM0Tol * expected);
      }
    }
    if (d == Discretisation::kRandomisedFrequency) {
      // Each direction of a bin has its own ω: no two components share a frequency.
      std::vector<double> w = r.omega_rad_s;
      std::sort(w.begin(), w.end());
      EXPECT_EQ(std::adjacent_find(w.begin(), w.end()), w.end());
      continue;  // its directional split is a sampled one (checked statistically in ocean_test)
    }
    // Equal period / equal energy: the directions of a bin share its ω, so the split is exact.
    for (int k = 0; k < 9; ++k) EXPECT_NEAR(energy[k] / total, bins.fraction[k], kDiscreteM0Tol) << k;
  }
}

TEST(RealiseSpreadSea, NegligibleDirectionBinsAreDropped) {
  SeaRealisationParams p;
  p.omega_min_rad_s = 0.5 * kWp;
  p.omega_max_rad_s = 4.0 * kWp;
  p.components = 10;
  p.directions = 15;
  p.spreading_s = 40.0;
  const DirectionBins bins = SpreadDirections(40.0, 15);
  int kept = 0;
  double dropped = 0.0;
  for (double f : bins.fraction) {
    if (f >= kMinDirectionFraction) ++kept;
    else dropped += f;
  }
  EXPECT_LT(kept, 15);
  EXPECT_LE(dropped, 15 * kMinDirectionFraction);
  EXPECT_EQ(RealiseSpreadSea(Jonswap(3.3), p).components.size(), static_cast<size_t>(10 * kept));
}

// ---- Equal-energy discretisation ----------------------------------------------------------------

// Pierson–Moskowitz has a closed-form cumulative: ∫_0^ω S = (Hs²/16) exp(-1.25 (ωp/ω)⁴). The
// trapezoid grid of kEqualEnergyGrid intervals over [0.5, 4] ωp integrates it to a relative 2e-8
// (measured); inverting by linear interpolation adds ~h² S'/S: the component frequencies sit at
// their cumulative fraction to below 1e-6.
constexpr double kEqualEnergyTol = 1e-6;

TEST(RealiseSpreadSea, EqualEnergyBinsHoldEqualEnergyAtTheirMedians) {
  const SpectrumFn S = Jonswap(1.0);
  const double w_lo = 0.5 * kWp, w_hi = 4.0 * kWp;
  auto F = [](double w) { return kHs * kHs / 16.0 * std::exp(-1.25 * std::pow(kWp / w, 4)); };
  const double m0 = F(w_hi) - F(w_lo);
  SeaRealisationParams p;
  p.omega_min_rad_s = w_lo;
  p.omega_max_rad_s = w_hi;
  p.components = 50;
  p.discretisation = Discretisation::kEqualEnergy;
  const RealisedSea r = RealiseSpreadSea(S, p);
  ASSERT_EQ(r.components.size(), 50u);
  double width = 0.0, total = 0.0;
  for (size_t j = 0; j < 50; ++j) {
    const double a = 0.5 * r.components[j].height_m;
    EXPECT_NEAR(0.5 * a * a / (m0 / 50), 1.0, kEqualEnergyTol) << j;
    EXPECT_NEAR((F(r.omega_rad_s[j]) - F(w_lo)) / m0, (j + 0.5) / 50, kEqualEnergyTol) << j;
    if (j > 0) {
      EXPECT_GT(r.omega_rad_s[j], r.omega_rad_s[j - 1]);
    }
    width += r.bin_width_rad_s[j];
    total += 0.5 * a * a;
  }
  EXPECT_NEAR(width, w_hi - w_lo, 1e-12);
  EXPECT_NEAR(total / m0, 1.0, kEqualEnergyTol);
}

TEST(ReplicateSeed, ReplicateZeroIsTheScenarioOthersDiffer) {
  EXPECT_EQ(ReplicateSeed(42, 0), 42u);
  EXPECT_NE(ReplicateSeed(42, 1), ReplicateSeed(42, 2));
  EXPECT_NE(ReplicateSeed(42, 1), ReplicateSeed(43, 1));
  EXPECT_NE(ReplicateSeed(42, 1), 42u);
}

TEST(SplitMix64, MatchesReferenceOutputsForSeedZero) {
  SplitMix64 rng(0);
  EXPECT_EQ(rng.Next(), 0xE220A8397B1DCDAFULL);
  EXPECT_EQ(rng.Next(), 0x6E789E6AA1B965F4ULL);
  EXPECT_EQ(rng.Next(), 0x06C45D188009454FULL);
}

TEST(SplitMix64, UniformInHalfOpenUnitInterval) {
  SplitMix64 rng(12345);
  double sum = 0.0;
  constexpr int kDraws = 100000;
  for (int i = 0; i < kDraws; ++i) {
    const double u = rng.NextUniform01();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    sum += u;
  }
  // Mean of kDraws uniforms has standard deviation 1/sqrt(12 kDraws) ≈ 9e-4; 5 σ.
  EXPECT_NEAR(sum / kDraws, 0.5, 5.0 / std::sqrt(12.0 * kDraws));
  // The definition: (Next() >> 11) * 2^-53 from the same stream.
  SplitMix64 a(99), b(99);
  EXPECT_EQ(a.NextUniform01(), static_cast<double>(b.Next() >> 11) / 9007199254740992.0);
}

}  // namespace
}  // namespace fps::engine

// ---- Characteristic periods (T1, Tz) of the parametric shapes ------------------------------------

namespace fps::engine {
namespace {

// Pierson–Moskowitz: closed forms T1/Tp = 1/(1.25^{1/4} Γ(3/4)), Tz/Tp = 1/sqrt(1.25^{1/2} Γ(1/2)).
// The quadrature (Simpson on 20 000 panels plus the closed-form tail) should be far better than the
// 1e-9 asked here; the tail approximation S ≈ c ω⁻⁵ beyond 60 ωp errs by ~1.25·60⁻⁴ of the tail.
TEST(PeriodToPeakRatio, PiersonMoskowitzMatchesGammaFunctionClosedForms) {
  constexpr double kQuadratureTol = 1e-9;
  SeaStateSpec pm;
  pm.type = SpectrumType::kPiersonMoskowitz;
  pm.Hs_m = 3.0;
  pm.Tp_s = 9.0;
  const double t1 = 1.0 / (std::pow(1.25, 0.25) * std::tgamma(0.75));
  const double tz = 1.0 / std::sqrt(std::sqrt(1.25) * std::tgamma(0.5));
  EXPECT_NEAR(PeriodToPeakRatio(pm, SeaPeriod::kMean), t1, kQuadratureTol);
  EXPECT_NEAR(PeriodToPeakRatio(pm, SeaPeriod::kZeroCrossing), tz, kQuadratureTol);
  EXPECT_NEAR(t1, 0.77178, 1e-5);  // the ISSC relation Tp = 1.2957 T1
  EXPECT_EQ(PeriodToPeakRatio(pm, SeaPeriod::kPeak), 1.0);
}

// JONSWAP: DNV-RP-C205 (2010) §3.5.5.4 gives cubic fits in γ, "for 1 <= γ < 7":
//   Tz/Tp = 0.6673 + 0.05037 γ - 0.006230 γ² + 0.0003341 γ³,
//   T1/Tp = 0.7303 + 0.04936 γ - 0.006556 γ² + 0.0003610 γ³.
// The fits are quoted to 4 digits and approximate the integrals, so the comparison is to 0.5 %
// (the fits' own scatter; at γ = 1 they reproduce the PM closed forms to 0.3 % and 0.5 %).
TEST(PeriodToPeakRatio, JonswapMatchesTheDnvFits) {
  constexpr double kFitTol = 0.005;
  for (double g : {1.0, 2.0, 3.3, 5.0}) {
    SeaStateSpec j;
    j.type = SpectrumType::kJonswap;
    j.Hs_m = 7.16;
    j.Tp_s = 14.78;
    j.gamma = g;
    const double tz_fit = 0.6673 + 0.05037 * g - 0.006230 * g * g + 0.0003341 * g * g * g;
    const double t1_fit = 0.7303 + 0.04936 * g - 0.006556 * g * g + 0.0003610 * g * g * g;
    EXPECT_NEAR(PeriodToPeakRatio(j, SeaPeriod::kZeroCrossing) / tz_fit, 1.0, kFitTol) << "gamma " << g;
    EXPECT_NEAR(PeriodToPeakRatio(j, SeaPeriod::kMean) / t1_fit, 1.0, kFitTol) << "gamma " << g;
  }
}

}  // namespace
}  // namespace fps::engine
