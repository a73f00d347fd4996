#pragma once
// Student's t distribution (Student 1908): the distribution of (x̄ − μ)/(s/√n) for n independent
// normal samples, ν = n − 1 degrees of freedom. Used for the confidence interval of an ensemble mean
// (the reference paper's §5.4.1: design values from statistics over several realisations, with their
// error estimated by Student's t).
//
// Everything here is computed from the regularised incomplete beta function
//   I_x(a, b) = B(x; a, b) / B(a, b),   B(x; a, b) = ∫_0^x t^(a−1) (1−t)^(b−1) dt,
// evaluated by its continued fraction (modified Lentz), the standard route (Abramowitz & Stegun
// 26.5.8; DiDonato & Morris 1992 discuss the alternatives). No tables, no external library.
namespace fps::engine {

// I_x(a, b) for a, b > 0 and 0 <= x <= 1. Relative accuracy ~1e-14 (continued fraction converged to
// kBetaFractionTolerance, see the .cc).
double RegularisedIncompleteBeta(double a, double b, double x);

// Cumulative distribution of Student's t with nu > 0 degrees of freedom:
//   F(t) = 1 − ½ I_{ν/(ν+t²)}(ν/2, ½) for t >= 0, F(−t) = 1 − F(t).
double StudentTCdf(double t, double nu);

// Density f(t) = Γ((ν+1)/2) / (√(νπ) Γ(ν/2)) · (1 + t²/ν)^(−(ν+1)/2).
double StudentTPdf(double t, double nu);

// The quantile t_p with F(t_p) = p, for 0 < p < 1 and nu > 0: safeguarded Newton on F (bracketed,
// bisection when a Newton step leaves the bracket), converged to ~1e-13 relative in t.
double StudentTQuantile(double p, double nu);

// Two-sided confidence interval of a mean from n >= 2 samples with sample mean `mean` and sample
// standard deviation s (the n − 1 form): mean ± t_{(1+level)/2, n−1} · s / √n. level in (0, 1).
struct MeanInterval {
  double mean = 0.0;
  double half_width = 0.0;  // t · s / √n
  double lo = 0.0, hi = 0.0;
};
MeanInterval StudentTInterval(double mean, double sample_std, long n, double level);

}  // namespace fps::engine
