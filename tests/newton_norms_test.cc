// ArrayNorms (the default NewmarkSystem::Norms): the 2-norm against a long-double sum, its documented
// summation order exactly (and, on the baseline SSE2 build, Eigen's norm(), the previous default),
// the max-norm's first index on ties against a plain scan, NaN/Inf propagation and the increment.
#include "engine/integrators/newmark_family.h"

#include <gtest/gtest.h>

#include <Eigen/Core>

#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <string>
#include <vector>

namespace fps::engine {
namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();
constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// Sizes around the group of four and the remaining pair, a line's DOF count (3 x 130) and more.
const int kSizes[] = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 390, 391, 1000, 10007};

// Fixed-seed generator with our own mapping (std distributions are implementation-defined).
class Random {
 public:
  explicit Random(std::uint64_t seed) : engine_(seed) {}
  double Uniform(double lo, double hi) {
    return lo + (hi - lo) * (static_cast<double>(engine_() >> 11) * 0x1.0p-53);
  }
  // Mixed magnitudes 1e-6 .. 1e6 and signs: a residual of forces and moments.
  Eigen::VectorXd Vector(int n) {
    Eigen::VectorXd v(n);
    for (int i = 0; i < n; ++i) v[i] = (Uniform(0, 1) < 0.5 ? -1 : 1) * std::pow(10.0, Uniform(-6, 6));
    return v;
  }
  // Small integers: many exact ties in |x| (within a lane, across lanes, in the tail).
  Eigen::VectorXd Ties(int n) {
    Eigen::VectorXd v(n);
    for (int i = 0; i < n; ++i) v[i] = std::floor(Uniform(-4, 5));
    return v;
  }

 private:
  std::mt19937_64 engine_;
};

// The documented order written as plain scalar code (newmark_family.h, ArrayNorms).
double DocumentedOrderSumOfSquares(const double* r, int n) {
  double s[4] = {0.0, 0.0, 0.0, 0.0};
  const int n4 = n - n % 4;
  for (int j = 0; j < n4; ++j) s[j % 4] += r[j] * r[j];
  double t0 = s[0] + s[2], t1 = s[1] + s[3];
  int k = n4;
  if (n - n4 >= 2) {
    t0 += r[k] * r[k];
    t1 += r[k + 1] * r[k + 1];
    k += 2;
  }
  double sum = t0 + t1;
  if (k < n) sum += r[k] * r[k];
  return sum;
}

// Plain scan: the first index of the largest |x| (strictly larger replaces).
int FirstIndexOfMax(const Eigen::VectorXd& x, double* max) {
  int at = 0;
  double m = -1.0;
  for (int i = 0; i < x.size(); ++i) {
    if (std::abs(x[i]) > m) {
      m = std::abs(x[i]);
      at = i;
    }
  }
  *max = x.size() ? m : 0.0;
  return at;
}

TEST(ArrayNorms, TwoNormMatchesLongDoubleWithinTheSummationBound) {
  // A sum of n non-negative terms, each squared with relative error <= eps/2 and summed in partial
  // sums of at most ceil(n/4) terms combined by 3 more additions, errs by at most
  // (n/4 + 4) eps relative (Higham, Accuracy and Stability, §4.2, gamma_k ~ k u with u = eps/2, plus
  // the squares); the square root halves it and adds eps/2. The reference is the same sum in long
  // double (64-bit significand: its error, ~n 2^-64, is negligible). Measured worst ratio recorded.
  Random rng(0x5eed1001);
  double worst = 0.0;
  for (int n : kSizes) {
    if (n == 0) continue;
    for (int rep = 0; rep < 5; ++rep) {
      const Eigen::VectorXd r = rng.Vector(n);
      long double ref_sq = 0.0L;
      for (int i = 0; i < n; ++i) ref_sq += static_cast<long double>(r[i]) * r[i];
      const double ref = static_cast<double>(std::sqrt(ref_sq));
      const double bound_factor = 0.5 * (n / 4.0 + 4.0) + 0.5;
      const double got = ArrayNorms(r.data(), nullptr, n).residual_l2;
      const double ratio = std::abs(got - ref) / (kEps * ref);
      EXPECT_LE(ratio, bound_factor) << "n=" << n;
      worst = std::max(worst, ratio);
    }
  }
  ::testing::Test::RecordProperty("worst_l2_error_over_eps", std::to_string(worst));
}

TEST(ArrayNorms, TwoNormHasTheDocumentedOrderIndependentOfAlignment) {
  Random rng(0x5eed1002);
  for (int n : kSizes) {
    SCOPED_TRACE(::testing::Message() << "n=" << n);
    Eigen::VectorXd r = rng.Vector(n + 1);
    // Exactly the documented order, for an aligned start and for one shifted by one entry (the lanes
    // are counted from the start of the array, not from an aligned address).
    EXPECT_EQ(ArrayNorms(r.data(), nullptr, n).residual_l2, std::sqrt(DocumentedOrderSumOfSquares(r.data(), n)));
    EXPECT_EQ(ArrayNorms(r.data() + 1, nullptr, n).residual_l2,
              std::sqrt(DocumentedOrderSumOfSquares(r.data() + 1, n)));
  }
}

// ArraySquaredNorms (StrongCoupling::Norms adds its squares over the lines): the sum of squares in
// the documented order itself, and every other field ArrayNorms', for aligned and shifted segments.
TEST(ArrayNorms, SquaredNormsAreTheDocumentedSumAndArrayNormsFields) {
  Random rng(0x5eed1006);
  for (int n : kSizes) {
    SCOPED_TRACE(::testing::Message() << "n=" << n);
    const Eigen::VectorXd r = rng.Vector(n + 1), dx = rng.Vector(n + 1);
    for (int shift = 0; shift < 2; ++shift) {
      const SquaredNorms s = ArraySquaredNorms(r.data() + shift, dx.data() + shift, n);
      const NewtonNorms a = ArrayNorms(r.data() + shift, dx.data() + shift, n);
      EXPECT_EQ(s.squares, DocumentedOrderSumOfSquares(r.data() + shift, n));
      EXPECT_EQ(s.norms.residual_l2, a.residual_l2);
      EXPECT_EQ(s.norms.residual_max, a.residual_max);
      EXPECT_EQ(s.norms.worst_dof, a.worst_dof);
      EXPECT_EQ(s.norms.increment_max, a.increment_max);
    }
  }
}

TEST(ArrayNorms, TwoNormHasTheBitsOfEigensSse2NormOnAVectorXd) {
  // The previous default was r.norm(); with Eigen's 2-wide SSE2 packets (the baseline x86-64 build)
  // its order is the documented one, so the change of implementation changed no result there.
  if (Eigen::internal::packet_traits<double>::size != 2)
    GTEST_SKIP() << "Eigen packets of " << Eigen::internal::packet_traits<double>::size << " doubles";
  Random rng(0x5eed1003);
  for (int n : kSizes) {
    for (int rep = 0; rep < 3; ++rep) {
      const Eigen::VectorXd r = rng.Vector(n);
      EXPECT_EQ(ArrayNorms(r.data(), nullptr, n).residual_l2, r.norm()) << "n=" << n;
    }
  }
}

TEST(ArrayNorms, MaxNormIsTheFirstLargestEntryAndIncrementItsMax) {
  Random rng(0x5eed1004);
  for (int n : kSizes) {
    for (int rep = 0; rep < 20; ++rep) {
      SCOPED_TRACE(::testing::Message() << "n=" << n << " rep=" << rep);
      const Eigen::VectorXd r = rep % 2 ? rng.Ties(n) : rng.Vector(n);
      const Eigen::VectorXd dx = rep % 2 ? rng.Vector(n) : rng.Ties(n);
      double rmax = 0.0, dmax = 0.0;
      const int at = FirstIndexOfMax(r, &rmax);
      FirstIndexOfMax(dx, &dmax);
      const NewtonNorms got = ArrayNorms(r.data(), dx.data(), n);
      EXPECT_EQ(got.residual_max, rmax);
      EXPECT_EQ(got.worst_dof, at);
      EXPECT_EQ(got.increment_max, dmax);
      const NewtonNorms no_dx = ArrayNorms(r.data(), nullptr, n);
      EXPECT_EQ(no_dx.increment_max, 0.0);
      EXPECT_EQ(no_dx.residual_max, rmax);
      EXPECT_EQ(no_dx.worst_dof, at);
      EXPECT_EQ(no_dx.residual_l2, got.residual_l2);
    }
  }
  // A tie between an early lane and every later position: the earliest wins.
  Eigen::VectorXd r = Eigen::VectorXd::Constant(11, 1.0);
  r[6] = -3.0;
  r[9] = 3.0;
  r[3] = 3.0;
  EXPECT_EQ(ArrayNorms(r.data(), nullptr, 11).worst_dof, 3);
  r[3] = 1.0;
  EXPECT_EQ(ArrayNorms(r.data(), nullptr, 11).worst_dof, 6);
}

TEST(ArrayNorms, NanReachesTheNormsAndInfIsTheMax) {
  for (int n : {1, 2, 3, 4, 5, 9, 390}) {
    for (int pos : {0, 1, 2, 3, n / 2, n - 2, n - 1}) {
      if (pos < 0 || pos >= n) continue;
      SCOPED_TRACE(::testing::Message() << "n=" << n << " pos=" << pos);
      Eigen::VectorXd r = Eigen::VectorXd::LinSpaced(n, -1.0, 2.0);
      Eigen::VectorXd dx = Eigen::VectorXd::Ones(n);
      r[pos] = kNan;
      const NewtonNorms a = ArrayNorms(r.data(), dx.data(), n);
      EXPECT_TRUE(std::isnan(a.residual_l2));
      EXPECT_TRUE(std::isnan(a.residual_max));
      EXPECT_EQ(a.worst_dof, pos);
      EXPECT_EQ(a.increment_max, 1.0);
      if (pos + 1 < n) {  // a second NaN later: still the first one
        r[n - 1] = kNan;
        EXPECT_EQ(ArrayNorms(r.data(), nullptr, n).worst_dof, pos);
      }
      dx[pos] = -kNan;
      EXPECT_TRUE(std::isnan(ArrayNorms(r.data(), dx.data(), n).increment_max));

      Eigen::VectorXd q = Eigen::VectorXd::LinSpaced(n, -1.0, 2.0);
      q[pos] = -kInf;
      const NewtonNorms b = ArrayNorms(q.data(), nullptr, n);
      EXPECT_EQ(b.residual_l2, kInf);
      EXPECT_EQ(b.residual_max, kInf);
      EXPECT_EQ(b.worst_dof, pos);
    }
  }
}

TEST(ArrayNorms, EmptyAndTheDefaultSystemNormsAgree) {
  const NewtonNorms e = ArrayNorms(nullptr, nullptr, 0);
  EXPECT_EQ(e.residual_l2, 0.0);
  EXPECT_EQ(e.residual_max, 0.0);
  EXPECT_EQ(e.worst_dof, 0);
  EXPECT_EQ(e.increment_max, 0.0);

  // NewmarkSystem::Norms (the default every system but StrongCoupling uses) is ArrayNorms.
  struct Trivial : NewmarkSystem {
    int num_dofs() const override { return 0; }
    void PrepareStep(double, const double*, const double*) override {}
    bool Evaluate(const double*, const double*, const double*, double*, double*, const TangentWeights*) override {
      return true;
    }
    void Solve(double*) override {}
    double ReferenceForce() const override { return 1.0; }
  } sys;
  Random rng(0x5eed1005);
  const Eigen::VectorXd r = rng.Vector(391), dx = rng.Vector(391);
  const NewtonNorms a = sys.Norms(r, &dx), b = ArrayNorms(r.data(), dx.data(), 391);
  EXPECT_EQ(a.residual_l2, b.residual_l2);
  EXPECT_EQ(a.residual_max, b.residual_max);
  EXPECT_EQ(a.worst_dof, b.worst_dof);
  EXPECT_EQ(a.increment_max, b.increment_max);
}

}  // namespace
}  // namespace fps::engine
