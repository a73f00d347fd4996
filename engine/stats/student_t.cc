#include "engine/stats/student_t.h"

#include <cmath>
#include <limits>

#include "engine/core/error.h"
#include "engine/core/types.h"

namespace fps::engine {
namespace {

// The continued fraction stops when a convergent changes f by less than this (relative): a few ulps
// of a double, so I_x carries the accuracy of lgamma/exp (~1e-14 relative).
constexpr double kBetaFractionTolerance = 1e-15;
// Lentz's guard against a zero denominator: any number far below the fraction's magnitudes.
constexpr double kLentzTiny = 1e-300;
// Enough for every (a, b, x) reached here: the fraction needs O(sqrt(max(a, b))) terms where it is
// used (x below the mean (a+1)/(a+b+2)).
constexpr int kBetaFractionMaxTerms = 10000;

// The continued fraction of I_x(a, b) (Abramowitz & Stegun 26.5.8):
//   I_x(a,b) = x^a (1−x)^b / (a B(a,b)) · 1/(1+ d1/(1+ d2/(1+ ...))),
//   d_{2m+1} = −(a+m)(a+b+m) x / ((a+2m)(a+2m+1)),   d_{2m} = m(b−m) x / ((a+2m−1)(a+2m)),
// evaluated by the modified Lentz method (Thompson & Barnett 1986). Returns the fraction's value
// 1/(1+ d1/(1+ ...)); converges fast for x < (a+1)/(a+b+2).
double BetaFraction(double a, double b, double x) {
  // K = 1/(1 + d1/(1 + d2/(...))): partial numerators 1, d1, d2, ..., partial denominators all 1.
  double f = kLentzTiny, C = f, D = 0.0;
  for (int j = 1; j <= kBetaFractionMaxTerms; ++j) {
    double num;
    if (j == 1) {
      num = 1.0;
    } else {
      const int k = j - 1;  // d_k
      if (k % 2 == 1) {
        const double m = (k - 1) / 2;
        num = -(a + m) * (a + b + m) * x / ((a + 2 * m) * (a + 2 * m + 1));
      } else {
        const double m = k / 2;
        num = m * (b - m) * x / ((a + 2 * m - 1) * (a + 2 * m));
      }
    }
    D = 1.0 + num * D;
    if (std::abs(D) < kLentzTiny) D = kLentzTiny;
    C = 1.0 + num / C;
    if (std::abs(C) < kLentzTiny) C = kLentzTiny;
    D = 1.0 / D;
    const double delta = C * D;
    f *= delta;
    if (std::abs(delta - 1.0) < kBetaFractionTolerance) return f;
  }
  FPS_DEMAND(false, "incomplete beta continued fraction did not converge: a=" << a << " b=" << b << " x=" << x);
  return f;
}

// I_x(a, b) given both x and y = 1 − x (so a caller that knows 1 − x exactly loses nothing to
// cancellation): the fraction where it converges fast, the symmetry I_x(a,b) = 1 − I_y(b,a) elsewhere.
double IncompleteBeta(double a, double b, double x, double y) {
  if (x <= 0.0) return 0.0;
  if (y <= 0.0) return 1.0;
  const double log_front = a * std::log(x) + b * std::log(y) - (std::lgamma(a) + std::lgamma(b) - std::lgamma(a + b));
  if (x < (a + 1.0) / (a + b + 2.0)) return std::exp(log_front) * BetaFraction(a, b, x) / a;
  return 1.0 - std::exp(log_front) * BetaFraction(b, a, y) / b;
}

// Upper tail Q(t) = 1 − F(t) = ½ I_{ν/(ν+t²)}(ν/2, ½) for t >= 0, with 1 − x = t²/(ν+t²) exact.
double UpperTail(double t, double nu) {
  const double t2 = t * t;
  return 0.5 * IncompleteBeta(0.5 * nu, 0.5, nu / (nu + t2), t2 / (nu + t2));
}

}  // namespace

double RegularisedIncompleteBeta(double a, double b, double x) {
  FPS_DEMAND(a > 0.0 && b > 0.0 && x >= 0.0 && x <= 1.0, "I_x(a, b) needs a, b > 0, 0 <= x <= 1: a=" << a
                                                             << " b=" << b << " x=" << x);
  return IncompleteBeta(a, b, x, 1.0 - x);
}

double StudentTCdf(double t, double nu) {
  FPS_DEMAND(nu > 0.0, "Student t needs nu > 0, got " << nu);
  if (std::isinf(t)) return t > 0 ? 1.0 : 0.0;
  const double q = UpperTail(std::abs(t), nu);
  return t >= 0.0 ? 1.0 - q : q;
}

double StudentTPdf(double t, double nu) {
  FPS_DEMAND(nu > 0.0, "Student t needs nu > 0, got " << nu);
  const double log_c = std::lgamma(0.5 * (nu + 1.0)) - std::lgamma(0.5 * nu) - 0.5 * std::log(nu * kPi);
  return std::exp(log_c - 0.5 * (nu + 1.0) * std::log1p(t * t / nu));
}

double StudentTQuantile(double p, double nu) {
  FPS_DEMAND(p > 0.0 && p < 1.0 && nu > 0.0, "Student t quantile needs 0 < p < 1, nu > 0: p=" << p << " nu=" << nu);
  if (p == 0.5) return 0.0;
  // Solve Q(t) = q for t > 0 with q the smaller tail, then restore the sign: F is odd about ½.
  const double q = p < 0.5 ? p : 1.0 - p;
  // Bracket [lo, hi] with Q(lo) >= q > Q(hi) (Q decreases from ½ at t = 0).
  double lo = 0.0, hi = 1.0;
  while (UpperTail(hi, nu) > q) {
    lo = hi;
    hi *= 2.0;
    FPS_DEMAND(hi < 1e150, "Student t quantile out of range: p=" << p << " nu=" << nu);
  }
  // Newton on g(t) = Q(t) − q, g' = −f(t): t ← t + (Q(t) − q)/f(t); bisection when the step leaves
  // the bracket. Stops when the step is below ~1e-14 relative (a few ulps).
  double t = 0.5 * (lo + hi);
  for (int it = 0; it < 200; ++it) {
    const double g = UpperTail(t, nu) - q;
    if (g == 0.0) break;
    if (g > 0.0) lo = t;
    else hi = t;
    const double f = StudentTPdf(t, nu);
    double next = f > 0.0 ? t + g / f : 0.5 * (lo + hi);
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    const double step = std::abs(next - t);
    t = next;
    if (step <= 1e-14 * t || hi - lo <= 1e-15 * hi) break;
  }
  return p < 0.5 ? -t : t;
}

MeanInterval StudentTInterval(double mean, double sample_std, long n, double level) {
  FPS_DEMAND(n >= 2, "a confidence interval needs at least 2 samples, got " << n);
  FPS_DEMAND(level > 0.0 && level < 1.0, "confidence level must be in (0, 1), got " << level);
  MeanInterval r;
  r.mean = mean;
  r.half_width = StudentTQuantile(0.5 * (1.0 + level), static_cast<double>(n - 1)) * sample_std /
                 std::sqrt(static_cast<double>(n));
  r.lo = mean - r.half_width;
  r.hi = mean + r.half_width;
  return r;
}

}  // namespace fps::engine
