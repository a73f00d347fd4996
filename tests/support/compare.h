#pragma once
// Comparisons the tests share: bit-for-bit equality of doubles (and of hull loads, counted), and the
// RMS difference of two time series relative to the first one's standard deviation.
#include <algorithm>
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

// Two coupled runs' per-step records of one layout: per step 6 values of the hull's pose (CG
// position, Euler angles), then per line its top tension. The largest pose and tension differences,
// and the largest tension of run a.
struct PoseTensionDifference {
  double pose = 0.0, tension = 0.0, tension_max = 0.0;
};
inline PoseTensionDifference MaxPoseTensionDifference(const std::vector<double>& a, const std::vector<double>& b,
                                                      int steps) {
  PoseTensionDifference r;
  const int per_step = static_cast<int>(a.size()) / steps;
  for (std::size_t k = 0; k < a.size() && k < b.size(); ++k) {
    const double d = std::abs(a[k] - b[k]);
    if (static_cast<int>(k) % per_step < 6) {
      r.pose = std::max(r.pose, d);
    } else {
      r.tension = std::max(r.tension, d);
      r.tension_max = std::max(r.tension_max, std::abs(a[k]));
    }
  }
  return r;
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
