#include "engine/stats/gumbel.h"

#include <algorithm>
#include <cmath>

#include "engine/core/error.h"
#include "engine/core/types.h"

namespace fps::engine {
namespace {

// Newton on the MLE's β equation stops when the step is below this fraction of β: far below the
// sampling error of any fit (β/√n), a few hundred ulps.
constexpr double kTolerance = 1e-12;
constexpr int kMaxIterations = 100;

struct MeanStd {
  double mean = 0.0, std = 0.0;
};

// Two-pass sample mean and standard deviation (n − 1 form).
MeanStd SampleMeanStd(std::span<const double> x) {
  MeanStd m;
  for (double v : x) m.mean += v;
  m.mean /= static_cast<double>(x.size());
  double ss = 0.0;
  for (double v : x) ss += (v - m.mean) * (v - m.mean);
  m.std = std::sqrt(ss / static_cast<double>(x.size() - 1));
  return m;
}

}  // namespace

double GumbelCdf(double x, const GumbelParams& g) { return std::exp(-std::exp(-(x - g.location) / g.scale)); }

double GumbelQuantile(double p, const GumbelParams& g) {
  FPS_DEMAND(p > 0.0 && p < 1.0, "Gumbel quantile needs 0 < p < 1, got " << p);
  return g.location - g.scale * std::log(-std::log(p));
}

GumbelParams FitGumbelMoments(std::span<const double> x) {
  FPS_DEMAND(x.size() >= 2, "a Gumbel fit needs at least 2 values, got " << x.size());
  const MeanStd m = SampleMeanStd(x);
  FPS_DEMAND(m.std > 0.0, "a Gumbel fit needs values that are not all equal");
  GumbelParams g;
  g.scale = m.std * std::sqrt(6.0) / kPi;
  g.location = m.mean - kEulerGamma * g.scale;
  return g;
}

GumbelFit FitGumbelMle(std::span<const double> x) {
  GumbelFit fit;
  fit.params = FitGumbelMoments(x);
  fit.method = "moments";
  const MeanStd m = SampleMeanStd(x);
  const double n = static_cast<double>(x.size());
  // Standardised data z = (x − x̄)/s (mean 0); the fit in z is mapped back by μ = x̄ + s μ_z, β = s b.
  // Weights are taken relative to the smallest z, w_i = e^{−(z_i − z_min)/b} ∈ (0, 1], so nothing
  // overflows for small b; the ratios below do not depend on the shift.
  double z_min = 0.0;
  for (double v : x) z_min = std::min(z_min, (v - m.mean) / m.std);
  // With A = Σ z w, S = Σ w, C = Σ z² w: the β equation is h(b) = b + A/S = 0 (z̄ = 0), and
  //   h'(b) = 1 + (C S − A²)/(b² S²) >= 1   (Cauchy–Schwarz),
  // so h increases from z_min < 0 (b → 0) to +∞: one root, which bracketed Newton finds.
  auto eval = [&](double b, double* h, double* dh, double* log_S) {
    double S = 0.0, A = 0.0, C = 0.0;
    for (double v : x) {
      const double z = (v - m.mean) / m.std;
      const double w = std::exp(-(z - z_min) / b);
      S += w;
      A += z * w;
      C += z * z * w;
    }
    *h = b + A / S;
    *dh = 1.0 + (C * S - A * A) / (b * b * S * S);
    *log_S = std::log(S) - z_min / b;  // ln Σ e^{−z/b}
  };
  double b = fit.params.scale / m.std;
  double lo = 0.0, hi = 0.0;
  double h, dh, log_S;
  eval(b, &h, &dh, &log_S);
  // Bracket: h(hi) > 0. h(b) >= b + z_min, so b = -z_min + 1 certainly has h > 0.
  if (h > 0.0) hi = b;
  else lo = b, hi = std::max(2.0 * b, 1.0 - z_min);
  bool converged = false;
  int it = 0;
  for (; it < kMaxIterations; ++it) {
    if (h > 0.0) hi = std::min(hi, b);
    else lo = std::max(lo, b);
    double next = b - h / dh;
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    const double step = std::abs(next - b);
    b = next;
    eval(b, &h, &dh, &log_S);
    if (step <= kTolerance * b) {
      converged = true;
      break;
    }
  }
  fit.iterations = it + 1;
  if (!converged) {
    fit.converged = false;
    return fit;
  }
  // μ_z = −b ln((1/n) Σ e^{−z/b}).
  const double mu_z = -b * (log_S - std::log(n));
  fit.params.location = m.mean + m.std * mu_z;
  fit.params.scale = m.std * b;
  fit.method = "mle";
  return fit;
}

}  // namespace fps::engine
