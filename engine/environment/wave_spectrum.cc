#include "engine/environment/wave_spectrum.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "engine/core/error.h"

namespace fps::engine {

namespace {
constexpr double kTwoPi = 2.0 * std::numbers::pi;
// 2^-53: the spacing of doubles in [0.5, 1), so (x >> 11) * 2^-53 is exact for any 64-bit x.
constexpr double kTwoPowMinus53 = 1.0 / 9007199254740992.0;
}  // namespace

double JonswapDensity(double omega_rad_s, double Hs_m, double Tp_s, double gamma, double sigma_a,
                      double sigma_b) {
  FPS_DEMAND(Hs_m >= 0.0, "Hs_m=" << Hs_m);
  FPS_DEMAND(Tp_s > 0.0, "Tp_s=" << Tp_s);
  FPS_DEMAND(gamma >= 1.0, "gamma=" << gamma);
  FPS_DEMAND(sigma_a > 0.0 && sigma_b > 0.0, "sigma_a=" << sigma_a << " sigma_b=" << sigma_b);
  if (omega_rad_s <= 0.0) return 0.0;  // exp(-5/4 (ω/ωp)^-4) vanishes faster than ω^-5 grows
  const double wp = kTwoPi / Tp_s;
  const double x = omega_rad_s / wp;  // ω / ωp
  const double x4 = x * x * x * x;
  // (5/16) Hs² ωp⁴ ω⁻⁵ = (5/16) Hs² / (ωp x⁵)
  const double pm = (5.0 / 16.0) * Hs_m * Hs_m / (wp * x4 * x) * std::exp(-1.25 / x4);
  if (gamma == 1.0) return pm;
  // DNV's A_γ = 1 - 0.287 ln γ is an empirical fit, not the exact normalisation: m0 of the result is
  // Hs²/16 only to about 1 % (DNV-RP-C205 §3.5.5).
  const double a_gamma = 1.0 - 0.287 * std::log(gamma);
  const double sigma = omega_rad_s <= wp ? sigma_a : sigma_b;
  const double r = std::exp(-(x - 1.0) * (x - 1.0) / (2.0 * sigma * sigma));
  return a_gamma * pm * std::pow(gamma, r);
}

double PiersonMoskowitzDensity(double omega_rad_s, double Hs_m, double Tp_s) {
  return JonswapDensity(omega_rad_s, Hs_m, Tp_s, 1.0);
}

uint64_t SplitMix64::Next() {
  uint64_t z = (state_ += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

double SplitMix64::NextUniform01() { return static_cast<double>(Next() >> 11) * kTwoPowMinus53; }

double OchiHubbleDensity(double omega_rad_s, double Hs1_m, double Tp1_s, double lambda1, double Hs2_m,
                         double Tp2_s, double lambda2) {
  FPS_DEMAND(Hs1_m >= 0.0 && Hs2_m >= 0.0, "Hs1_m=" << Hs1_m << " Hs2_m=" << Hs2_m);
  if (omega_rad_s <= 0.0) return 0.0;
  // One peak: (1/4) c^λ / Γ(λ) Hs² ω^-(4λ+1) exp(-c / ω⁴), c = ((4λ+1)/4) ωp⁴, evaluated in logs
  // (c^λ and ω^-(4λ+1) over- or underflow separately for large λ).
  auto peak = [omega_rad_s](double Hs, double Tp, double lambda) {
    if (Hs == 0.0) return 0.0;
    FPS_DEMAND(Tp > 0.0 && lambda > 0.0, "Tp_s=" << Tp << " lambda=" << lambda);
    const double wp = kTwoPi / Tp;
    const double q = (4.0 * lambda + 1.0) / 4.0;
    const double x = wp / omega_rad_s;  // ωp / ω
    const double x4 = x * x * x * x;
    // c^λ ω^-(4λ+1) = q^λ ωp^{4λ} ω^{-4λ-1} = q^λ x^{4λ} / ω
    const double log_term = lambda * std::log(q * x4) - std::lgamma(lambda) - q * x4;
    return 0.25 * Hs * Hs * std::exp(log_term) / omega_rad_s;
  };
  return peak(Hs1_m, Tp1_s, lambda1) + peak(Hs2_m, Tp2_s, lambda2);
}

TabulatedSpectrum::TabulatedSpectrum(std::vector<double> omega_rad_s, std::vector<double> S_m2_s_rad)
    : omega_(std::move(omega_rad_s)), S_(std::move(S_m2_s_rad)) {
  FPS_DEMAND(omega_.size() == S_.size() && omega_.size() >= 2,
             "omega rows=" << omega_.size() << " S rows=" << S_.size());
  for (std::size_t i = 0; i < omega_.size(); ++i) {
    FPS_DEMAND(std::isfinite(omega_[i]) && omega_[i] >= 0.0, "omega[" << i << "]=" << omega_[i]);
    FPS_DEMAND(std::isfinite(S_[i]) && S_[i] >= 0.0, "S[" << i << "]=" << S_[i]);
    FPS_DEMAND(i == 0 || omega_[i] > omega_[i - 1], "omega[" << i << "]=" << omega_[i] << " not increasing");
  }
}

double TabulatedSpectrum::operator()(double w) const {
  if (!(w >= omega_.front() && w <= omega_.back())) return 0.0;
  // First row strictly above w (w == last row: the last interval).
  std::size_t i1 = static_cast<std::size_t>(std::upper_bound(omega_.begin(), omega_.end(), w) - omega_.begin());
  if (i1 == omega_.size()) i1 = omega_.size() - 1;
  const std::size_t i0 = i1 - 1;
  const double s = (w - omega_[i0]) / (omega_[i1] - omega_[i0]);
  return S_[i0] + s * (S_[i1] - S_[i0]);
}

double TabulatedSpectrum::Integral() const {
  double sum = 0.0;
  for (std::size_t i = 1; i < omega_.size(); ++i) sum += 0.5 * (S_[i] + S_[i - 1]) * (omega_[i] - omega_[i - 1]);
  return sum;
}

double SpreadingNormalisation(double s) {
  FPS_DEMAND(s >= 0.0 && std::isfinite(s), "s=" << s);
  return std::exp(std::lgamma(s + 1.0) - std::lgamma(s + 0.5)) / (2.0 * std::sqrt(std::numbers::pi));
}

double SpreadingDensity(double theta_rad, double s) {
  // Wrap into (-π, π]: cos(θ/2) >= 0 there, so the power of a non-integer s is real.
  double t = std::remainder(theta_rad, kTwoPi);
  if (t <= -std::numbers::pi) t += kTwoPi;
  const double c = std::cos(0.5 * t);
  return SpreadingNormalisation(s) * (s == 0.0 ? 1.0 : std::pow(std::max(c, 0.0), 2.0 * s));
}

DirectionBins SpreadDirections(double s, int n) {
  FPS_DEMAND(n >= 1, "n=" << n);
  FPS_DEMAND(s >= 0.0 && std::isfinite(s), "s=" << s);
  DirectionBins b;
  if (n == 1) {
    b.theta_rad = {0.0};
    b.fraction = {1.0};
    return b;
  }
  const double width = kTwoPi / n;
  const double C = SpreadingNormalisation(s);
  constexpr int m = kSpreadingSimpsonIntervals;
  const double h = width / m;
  // D(θ) = C cos^{2s}(θ/2), evaluated directly: every θ here is inside [-π, π].
  auto D = [&](double theta) {
    const double c = std::max(std::cos(0.5 * theta), 0.0);
    return s == 0.0 ? C : C * std::pow(c, 2.0 * s);
  };
  for (int k = 0; k < n; ++k) {
    const double centre = (k - 0.5 * (n - 1)) * width;
    const double lo = centre - 0.5 * width;
    // Composite Simpson: h/3 [f0 + 4 f1 + 2 f2 + ... + 4 f_{m-1} + f_m].
    double sum = D(lo) + D(lo + width);
    for (int i = 1; i < m; ++i) sum += (i % 2 == 1 ? 4.0 : 2.0) * D(lo + i * h);
    b.theta_rad.push_back(centre);
    b.fraction.push_back(sum * h / 3.0);
  }
  return b;
}

RealisedSea RealiseSpreadSea(const SpectrumFn& S, const SeaRealisationParams& p) {
  const double omega_min = p.omega_min_rad_s, omega_max = p.omega_max_rad_s;
  const int n = p.components;
  FPS_DEMAND(omega_min > 0.0 && omega_max > omega_min,
             "omega_min=" << omega_min << " omega_max=" << omega_max);
  FPS_DEMAND(n >= 1, "n=" << n);
  const DirectionBins dirs = SpreadDirections(p.spreading_s, p.directions);
  SplitMix64 rng(p.seed);
  RealisedSea out;
  out.components.reserve(static_cast<std::size_t>(n) * dirs.fraction.size());
  const double T_min = kTwoPi / omega_max;
  const double T_max = kTwoPi / omega_min;
  const double dT = (T_max - T_min) / n;
  const double dw_equal = (omega_max - omega_min) / n;

  // kEqualEnergy: cumulative trapezoid integral of S on a fine grid, and its inverse.
  std::vector<double> cum;
  double m0_grid = 0.0;
  const double h_grid = (omega_max - omega_min) / kEqualEnergyGrid;
  auto grid_omega = [&](int i) { return i == kEqualEnergyGrid ? omega_max : omega_min + i * h_grid; };
  auto inverse_cum = [&](double e) {
    // First grid point with cum >= e, then linear inside the interval before it.
    const std::size_t i1 = static_cast<std::size_t>(std::lower_bound(cum.begin(), cum.end(), e) - cum.begin());
    if (i1 == 0) return omega_min;
    if (i1 >= cum.size()) return omega_max;
    const std::size_t i0 = i1 - 1;
    const double de = cum[i1] - cum[i0];
    const double w0 = grid_omega(static_cast<int>(i0)), w1 = grid_omega(static_cast<int>(i1));
    return de > 0.0 ? w0 + (w1 - w0) * (e - cum[i0]) / de : w0;
  };
  if (p.discretisation == Discretisation::kEqualEnergy) {
    cum.resize(kEqualEnergyGrid + 1);
    cum[0] = 0.0;
    double s_prev = S(omega_min);
    FPS_DEMAND(s_prev >= 0.0, "S(" << omega_min << ")=" << s_prev);
    for (int i = 1; i <= kEqualEnergyGrid; ++i) {
      const double s_i = S(grid_omega(i));
      FPS_DEMAND(s_i >= 0.0, "S(" << grid_omega(i) << ")=" << s_i);
      cum[i] = cum[i - 1] + 0.5 * h_grid * (s_prev + s_i);
      s_prev = s_i;
    }
    m0_grid = cum.back();
    FPS_DEMAND(m0_grid > 0.0, "equal-energy discretisation of a spectrum with no energy in ["
                                  << omega_min << ", " << omega_max << "]");
  }

  for (int j = 0; j < n; ++j) {
    // Frequency bin j: its representative ω (unless drawn per component) and width Δω.
    double w_bin = 0.0, dw = 0.0, w_lo = 0.0;
    double energy = -1.0;  // kEqualEnergy: a²/2 of the bin (before the direction split)
    switch (p.discretisation) {
      case Discretisation::kEqualPeriod: {
        // Interval j counted from the longest period so that ω increases with j.
        const double T_hi = T_max - j * dT;
        const double T_lo = (j + 1 == n) ? T_min : T_max - (j + 1) * dT;
        w_bin = kTwoPi / (0.5 * (T_lo + T_hi));
        dw = kTwoPi / T_lo - kTwoPi / T_hi;
        break;
      }
      case Discretisation::kRandomisedFrequency:
        w_lo = omega_min + j * dw_equal;
        dw = dw_equal;
        break;
      case Discretisation::kEqualEnergy: {
        const double e_lo = m0_grid * j / n, e_hi = m0_grid * (j + 1) / n;
        const double edge_lo = j == 0 ? omega_min : inverse_cum(e_lo);
        const double edge_hi = j + 1 == n ? omega_max : inverse_cum(e_hi);
        w_bin = inverse_cum(0.5 * (e_lo + e_hi));
        dw = edge_hi - edge_lo;
        energy = m0_grid / n;
        break;
      }
    }
    for (std::size_t k = 0; k < dirs.fraction.size(); ++k) {
      const double f = dirs.fraction[k];
      if (f < kMinDirectionFraction) continue;
      const double w =
          p.discretisation == Discretisation::kRandomisedFrequency ? w_lo + rng.NextUniform01() * dw : w_bin;
      double half_a2 = energy;  // a²/2
      if (energy < 0.0) {
        const double s = S(w);
        FPS_DEMAND(s >= 0.0, "S(" << w << ")=" << s);
        half_a2 = s * dw;
      }
      const double a = std::sqrt(2.0 * half_a2 * f);
      WaveComponentSpec c;
      c.height_m = 2.0 * a;
      c.period_s = kTwoPi / w;
      c.direction_deg = p.direction_deg + dirs.theta_rad[k] / kDegToRad;
      c.phase_deg = 360.0 * rng.NextUniform01();
      out.components.push_back(c);
      out.omega_rad_s.push_back(w);
      out.bin_width_rad_s.push_back(dw);
      out.direction_fraction.push_back(f);
    }
  }
  return out;
}

std::vector<WaveComponentSpec> RealiseSea(const SpectrumFn& S, double omega_min, double omega_max, int n,
                                          Discretisation d, uint64_t seed, double direction_deg) {
  SeaRealisationParams p;
  p.omega_min_rad_s = omega_min;
  p.omega_max_rad_s = omega_max;
  p.components = n;
  p.discretisation = d;
  p.seed = seed;
  p.direction_deg = direction_deg;
  return RealiseSpreadSea(S, p).components;
}

double SpectralMoment(const SpectrumFn& S, int k, double omega_min, double omega_max, int n) {
  FPS_DEMAND(omega_max > omega_min, "omega_min=" << omega_min << " omega_max=" << omega_max);
  FPS_DEMAND(n >= 2 && n % 2 == 0, "n=" << n);
  FPS_DEMAND(k >= 0 || omega_min > 0.0, "k=" << k << " omega_min=" << omega_min);
  // Composite Simpson: h/3 [f0 + 4 f1 + 2 f2 + ... + 4 f_{n-1} + f_n], f = ω^k S(ω).
  const double h = (omega_max - omega_min) / n;
  auto f = [&](int i) {
    const double w = (i == n) ? omega_max : omega_min + i * h;
    return std::pow(w, k) * S(w);
  };
  double sum = f(0) + f(n);
  for (int i = 1; i < n; ++i) sum += (i % 2 == 1 ? 4.0 : 2.0) * f(i);
  return sum * h / 3.0;
}

}  // namespace fps::engine
