#pragma once
// Comparisons the tests share: bit-for-bit equality of doubles (and of hull loads, counted), and the
// RMS difference of two time series relative to the first one's standard deviation.
#include <bit>
#include <cmath>
#include <cstdint>
#include <vector>

#include "engine/hull/hull_types.h"

namespace fps::test {

inline bool SameBits(double a, double b) {
  return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
}

// How many coefficients of two Eigen objects of one size differ in their bits.
template <class M>
int DifferingDoubles(const M& a, const M& b) {
  int n = 0;
  for (int k = 0; k < a.size(); ++k) n += SameBits(a(k), b(k)) ? 0 : 1;
  return n;
}
// ... of two vectors of one size.
inline int DifferingDoubles(const std::vector<double>& a, const std::vector<double>& b) {
  int n = 0;
  for (std::size_t k = 0; k < a.size(); ++k) n += SameBits(a[k], b[k]) ? 0 : 1;
  return n;
}
inline int DifferingDoubles(const engine::HullLoads& a, const engine::HullLoads& b) {
  return DifferingDoubles(a.force, b.force) + DifferingDoubles(a.moment, b.moment) +
         DifferingDoubles(a.added_mass, b.added_mass);
}

// Population standard deviation.
inline double Std(const std::vector<double>& x) {
  double mean = 0;
  for (double v : x) mean += v;
  mean /= static_cast<double>(x.size());
  double s = 0;
  for (double v : x) s += (v - mean) * (v - mean);
  return std::sqrt(s / static_cast<double>(x.size()));
}

// RMS(a - b) / Std(a), over equal-length series.
inline double RelRms(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0;
  for (std::size_t k = 0; k < a.size(); ++k) s += (a[k] - b[k]) * (a[k] - b[k]);
  return std::sqrt(s / static_cast<double>(a.size())) / Std(a);
}

}  // namespace fps::test
