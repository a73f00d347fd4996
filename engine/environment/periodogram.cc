#include "engine/environment/periodogram.h"

#include <cmath>
#include <numbers>

#include "engine/core/error.h"

namespace fps::engine {

namespace {
bool IsPowerOfTwo(std::size_t n) { return n >= 1 && (n & (n - 1)) == 0; }
}  // namespace

void Fft(std::span<std::complex<double>> a) {
  const std::size_t n = a.size();
  FPS_DEMAND(IsPowerOfTwo(n), "FFT length " << n << " is not a power of two");
  // Bit-reversal permutation.
  for (std::size_t i = 1, j = 0; i < n; ++i) {
    std::size_t bit = n >> 1;
    for (; j & bit; bit >>= 1) j ^= bit;
    j ^= bit;
    if (i < j) std::swap(a[i], a[j]);
  }
  // Butterflies: blocks of length len, twiddle w_m = e^{-2πi m / len}.
  for (std::size_t len = 2; len <= n; len <<= 1) {
    const std::size_t half = len / 2;
    for (std::size_t m = 0; m < half; ++m) {
      const double ang = -2.0 * std::numbers::pi * static_cast<double>(m) / static_cast<double>(len);
      const std::complex<double> w(std::cos(ang), std::sin(ang));
      for (std::size_t b = 0; b < n; b += len) {
        const std::complex<double> u = a[b + m];
        const std::complex<double> v = a[b + m + half] * w;
        a[b + m] = u + v;
        a[b + m + half] = u - v;
      }
    }
  }
}

int WelchSegmentLength(std::size_t n, int divisor) {
  FPS_DEMAND(divisor >= 1, "divisor=" << divisor);
  std::size_t L = 1;
  while (2 * L <= n / static_cast<std::size_t>(divisor)) L *= 2;
  return static_cast<int>(L);
}

Periodogram WelchPeriodogram(std::span<const double> x, double dt_s, int segment_length) {
  const std::size_t L = static_cast<std::size_t>(segment_length);
  FPS_DEMAND(segment_length >= 2 && IsPowerOfTwo(L) && L <= x.size(),
             "segment_length=" << segment_length << " samples=" << x.size());
  FPS_DEMAND(dt_s > 0.0, "dt_s=" << dt_s);
  std::vector<double> w(L);
  double sum_w2 = 0.0;
  for (std::size_t n = 0; n < L; ++n) {
    const double s = std::sin(std::numbers::pi * static_cast<double>(n) / static_cast<double>(L));
    w[n] = s * s;
    sum_w2 += w[n] * w[n];
  }
  Periodogram out;
  out.segment_length = segment_length;
  out.d_omega_rad_s = 2.0 * std::numbers::pi / (static_cast<double>(L) * dt_s);
  out.omega_rad_s.resize(L / 2 + 1);
  out.S_m2_s_rad.assign(L / 2 + 1, 0.0);
  for (std::size_t k = 0; k <= L / 2; ++k) out.omega_rad_s[k] = out.d_omega_rad_s * static_cast<double>(k);
  std::vector<std::complex<double>> buf(L);
  const std::size_t step = L / 2;
  for (std::size_t start = 0; start + L <= x.size(); start += step) {
    double mean = 0.0;
    for (std::size_t n = 0; n < L; ++n) mean += x[start + n];
    mean /= static_cast<double>(L);
    for (std::size_t n = 0; n < L; ++n) buf[n] = std::complex<double>(w[n] * (x[start + n] - mean), 0.0);
    Fft(buf);
    for (std::size_t k = 0; k <= L / 2; ++k) {
      const double c = (k == 0 || k == L / 2) ? 1.0 : 2.0;
      out.S_m2_s_rad[k] += c * dt_s / sum_w2 * std::norm(buf[k]);
    }
    ++out.segments;
  }
  const double scale = 1.0 / (2.0 * std::numbers::pi * out.segments);
  for (double& s : out.S_m2_s_rad) s *= scale;
  return out;
}

}  // namespace fps::engine
