#pragma once
// The Gumbel (extreme value type I) distribution of maxima, and its fit to replicate maxima:
//   F(x) = exp(−exp(−(x − μ)/β)),   β > 0,
// mean μ + γ_E β, standard deviation π β/√6, mode μ. For an ensemble of runs of one sea state the
// per-replicate maxima of a response are approximately Gumbel distributed (the maximum of many
// weakly dependent peaks), and μ, the mode, is the "most probable maximum" (MPM) of a run of that
// duration — the design value offshore practice takes from such fits (DNV-RP-C205 §3.5.11;
// DNV-OS-E301 for mooring line tensions).
#include <span>
#include <string>

namespace fps::engine {

struct GumbelParams {
  double location = 0.0;  // μ [unit of the data]; also the mode = the most probable maximum
  double scale = 0.0;     // β > 0 [unit of the data]
};

// F(x) and the quantile x_p = μ − β ln(−ln p) (0 < p < 1).
double GumbelCdf(double x, const GumbelParams& g);
double GumbelQuantile(double p, const GumbelParams& g);

// Euler–Mascheroni constant γ_E: the Gumbel mean is μ + γ_E β.
inline constexpr double kEulerGamma = 0.57721566490153286061;

// Method of moments: β = s √6 / π, μ = x̄ − γ_E β, with s the sample standard deviation (n − 1 form).
// Needs n >= 2 and s > 0.
GumbelParams FitGumbelMoments(std::span<const double> x);

// Maximum likelihood. The score equations reduce to one equation in β (Gumbel 1958; Johnson, Kotz &
// Balakrishnan, Continuous Univariate Distributions vol. 2, §22.7):
//   β = x̄ − Σ x_i e^{−x_i/β} / Σ e^{−x_i/β},   μ = −β ln( (1/n) Σ e^{−x_i/β} ),
// solved by Newton from the moments estimate (data shifted by x̄ and scaled by s so the exponentials
// neither overflow nor underflow). converged is false when Newton did not meet kTolerance in
// kMaxIterations (the moments estimate is then returned).
struct GumbelFit {
  GumbelParams params;
  std::string method;  // "mle" or "moments"
  bool converged = true;
  int iterations = 0;
};
GumbelFit FitGumbelMle(std::span<const double> x);

}  // namespace fps::engine
