#pragma once
// sin and cos of one argument together, in a few lines of plain arithmetic the compiler can inline
// and pipeline across a loop (the Airy kernels evaluate hundreds per point per step; libm's sincos
// is a call that cannot be inlined, and was half of a case-study run's time: docs/case-study.md).
//
// Method: Cody–Waite reduction x = n π/2 + r, |r| <= π/4, with π/2 split in three parts so n·P1 and
// n·P2 are exact for |n| < 2^20 (|x| < ~1.6e6: far beyond any wave phase here, k x + ω t < 1e5);
// then the Taylor series of sin r to r^17 and cos r to r^18 (the first omitted terms are below
// (π/4)^19/19! = 8e-20 and (π/4)^20/20! = 3e-21), and the quadrant n mod 4 picks and signs them.
// Accuracy: |error| <= 2.2e-16 against the correctly rounded values over |x| < 1e5 (tested in
// tests/fast_sincos_test.cc); results are the same on every IEEE-754 platform that does not contract
// a*b+c into fused multiply-adds (the project's build does not enable FMA code generation).
#include <bit>
#include <cstdint>

namespace fps::engine {

inline void FastSinCos(double x, double* s, double* c) {
  constexpr double kTwoOverPi = 0x1.45f306dc9c883p-1;  // 2/π rounded
  // π/2 = P1 + P2 + P3: P1, P2 with 33 significant bits (exact products with n), P3 the rest.
  constexpr double kP1 = 0x1.921fb54400000p+0, kP2 = 0x1.0b4611a600000p-34, kP3 = 0x1.3198a2e037073p-69;
  constexpr double kShift = 0x1.8p52;  // adding it rounds to an integer (round-to-nearest), |x| < 2^51
  const double shifted = x * kTwoOverPi + kShift;
  const double n = shifted - kShift;
  const double r = ((x - n * kP1) - n * kP2) - n * kP3;
  const double r2 = r * r;
  // Horner on the Taylor coefficients (-1)^k / (2k+1)! and (-1)^k / (2k)!.
  const double sin_r =
      r + r * r2 *
              (-1.0 / 6 +
               r2 * (1.0 / 120 +
                     r2 * (-1.0 / 5040 +
                           r2 * (1.0 / 362880 +
                                 r2 * (-1.0 / 39916800 +
                                       r2 * (1.0 / 6227020800 +
                                             r2 * (-1.0 / 1307674368000 + r2 * (1.0 / 355687428096000))))))));
  const double cos_r =
      1.0 + r2 * (-0.5 +
                  r2 * (1.0 / 24 +
                        r2 * (-1.0 / 720 +
                              r2 * (1.0 / 40320 +
                                    r2 * (-1.0 / 3628800 +
                                          r2 * (1.0 / 479001600 +
                                                r2 * (-1.0 / 87178291200 + r2 * (1.0 / 20922789888000))))))));
  // Quadrant n mod 4 from the low mantissa bits of `shifted` = 1.5·2^52 + n (the same bits as
  // (int64_t)n & 3, read without a float-to-int conversion so that loops over this vectorise).
  const auto q = static_cast<int64_t>(std::bit_cast<uint64_t>(shifted) & 3u);
  const double a = (q & 1) ? cos_r : sin_r;
  const double b = (q & 1) ? sin_r : cos_r;
  *s = (q & 2) ? -a : a;             // q = 0: sin r, 1: cos r, 2: -sin r, 3: -cos r
  *c = ((q + 1) & 2) ? -b : b;       // q = 0: cos r, 1: -sin r, 2: -cos r, 3: sin r
}

}  // namespace fps::engine
