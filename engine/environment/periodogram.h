#pragma once
// Spectral estimate of a sampled record (an elevation time series), to compare a realised sea with
// its target spectrum. Own radix-2 FFT: no dependency.
#include <complex>
#include <span>
#include <vector>

namespace fps::engine {

// In-place forward DFT X_k = Σ_n x_n e^{-2πi kn/N}, iterative radix-2 Cooley–Tukey (bit-reversal
// permutation, then log2 N butterfly passes; twiddles by direct cos/sin per stage and index, not by
// recurrence, so the error stays ~ε log N). Demands N a power of two (N >= 1).
void Fft(std::span<std::complex<double>> a);

struct Periodogram {
  std::vector<double> omega_rad_s;   // ω_k = 2π k / (L Δt), k = 0 .. L/2
  std::vector<double> S_m2_s_rad;    // one-sided density per rad/s
  int segments = 0;                  // segments averaged
  int segment_length = 0;            // L samples
  double d_omega_rad_s = 0.0;        // resolution 2π / (L Δt)
};

// Welch (1967) estimate: segments of L samples overlapping by L/2, each with its mean removed and a
// Hann window w_n = sin²(π n / L) (periodic form), averaged:
//   P(f_k) = c_k Δt / (Σ w²) · |DFT(w x)_k|²,  c_k = 2 for 0 < k < L/2, 1 for k = 0 and L/2,
//   S(ω_k) = P(f_k) / (2π)      (one-sided: S df over f becomes S dω over ω).
// With this normalisation Σ_k S(ω_k) Δω equals the mean over segments of Σ (w x)² / Σ w², the
// window-weighted mean square (Parseval), so the estimate integrates to the record's variance. The
// relative standard error of each ordinate is about 1/sqrt(0.95 K) for K ≥ 2 half-overlapping Hann
// segments (Welch's variance reduction for 50 % overlap), bias aside.
// Demands L a power of two, 2 <= L <= x.size(), dt > 0.
Periodogram WelchPeriodogram(std::span<const double> x, double dt_s, int segment_length);

// Largest power of two L <= n / divisor (>= 2 when n >= 2 divisor): a segment length giving at least
// 2 divisor - 1 half-overlapping segments.
int WelchSegmentLength(std::size_t n, int divisor);

}  // namespace fps::engine
