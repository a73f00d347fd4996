#pragma once
// e^x for x <= 0 in plain arithmetic that inlines and vectorises (the Airy depth factors need one per
// component per point: libm's exp is a call a loop cannot vectorise).
//
// Method: x = n ln2 + r with n = round(x / ln 2) and ln 2 split in two (n·L1 exact for |n| < 2^20),
// |r| <= ln2 / 2; e^r by its Taylor series to r^13 (first omitted term (ln2/2)^14 / 14! = 4e-18, far
// below half an ulp); then 2^n built in the exponent bits. Results below the smallest normal double
// (x < -708.39) are flushed to 0 (exp itself would give a subnormal: irrelevant where it is used, the
// decay of a wave component). Accuracy: within 2 ulp of std::exp over [-708, 0]
// (tests/fast_sincos_test.cc). Same results on every IEEE-754 platform without FMA contraction.
#include <bit>
#include <cstdint>

namespace fps::engine {

inline double FastExpNonPositive(double x) {
  constexpr double kLog2e = 0x1.71547652b82fep+0;
  constexpr double kL1 = 0x1.62e42fee00000p-1, kL2 = 0x1.a39ef35793c76p-33;  // ln 2 = L1 + L2
  constexpr double kShift = 0x1.8p52;
  constexpr uint64_t kShiftBits = 0x4338000000000000ull;  // bits of kShift
  // Below this n < -1022: 2^n is not a normal double (and for |x| > 2^51 the shift trick fails).
  constexpr double kMinArgument = -708.0;
  const double shifted = x * kLog2e + kShift;
  const double n = shifted - kShift;
  const double r = (x - n * kL1) - n * kL2;
  const double p =
      1.0 + r * (1.0 + r * (1.0 / 2 + r * (1.0 / 6 + r * (1.0 / 24 + r * (1.0 / 120 + r * (1.0 / 720 +
      r * (1.0 / 5040 + r * (1.0 / 40320 + r * (1.0 / 362880 + r * (1.0 / 3628800 +
      r * (1.0 / 39916800 + r * (1.0 / 479001600 + r * (1.0 / 6227020800.0)))))))))))));
  const int64_t ni = static_cast<int64_t>(std::bit_cast<uint64_t>(shifted) - kShiftBits);
  const uint64_t scale_bits = static_cast<uint64_t>(ni + 1023) << 52;
  const double scaled = p * std::bit_cast<double>(scale_bits);
  return x < kMinArgument ? 0.0 : scaled;
}

}  // namespace fps::engine
