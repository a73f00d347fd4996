// Ensemble statistics (engine/stats/ensemble_stats.h): per-channel across-replicate means, sample
// standard deviations and Student-t intervals against a hand computation; Gumbel fits of replicate
// maxima and minima; non-finite replicate values skipped.
#include "engine/stats/ensemble_stats.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace fps::engine {
namespace {

constexpr double kHandTolerance = 1e-6;  // hand values carry 7 significant digits

TEST(EnsembleStats, AcrossReplicateMeanStdAndInterval) {
  // Channel "a": replicate maxima 1..5 (x̄ = 3, s = √2.5, 95 % half-width 1.963243, see
  // student_t_test); means 10, 10, 10, 10, 10 (s = 0, zero-width interval).
  std::vector<std::vector<ReplicateChannelStats>> reps;
  for (int r = 1; r <= 5; ++r) reps.push_back({{10.0, 0.5 * r, -double(r), double(r)}});
  const auto e = SummariseEnsemble({"a"}, reps, 0.95);
  ASSERT_EQ(e.size(), 1u);
  EXPECT_EQ(e[0].name, "a");
  EXPECT_EQ(e[0].max.n, 5);
  EXPECT_DOUBLE_EQ(e[0].max.mean, 3.0);
  EXPECT_NEAR(e[0].max.sample_std, std::sqrt(2.5), 1e-15);
  EXPECT_NEAR(e[0].max.interval.half_width, 1.963243, kHandTolerance);
  EXPECT_NEAR(e[0].min.interval.lo, -3.0 - 1.963243, kHandTolerance);
  EXPECT_DOUBLE_EQ(e[0].mean.mean, 10.0);
  EXPECT_DOUBLE_EQ(e[0].mean.interval.half_width, 0.0);
  EXPECT_DOUBLE_EQ(e[0].std.mean, 1.5);
  // Gumbel fits: maxima 1..5 and minima −1..−5 mirror each other, so MPM(min) = −MPM(max).
  ASSERT_TRUE(e[0].max_fit && e[0].min_fit);
  EXPECT_NEAR(e[0].most_probable_min, -e[0].most_probable_max, 1e-12);
  EXPECT_DOUBLE_EQ(e[0].most_probable_max, e[0].max_fit->params.location);
  // The mode of a right-skewed fit lies below the sample mean of the maxima.
  EXPECT_LT(e[0].most_probable_max, 3.0);
}

TEST(EnsembleStats, FewReplicatesGiveNoIntervalOrFit) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<std::vector<ReplicateChannelStats>> reps = {{{1.0, 0.1, 0.0, 2.0}}, {{nan, nan, nan, nan}}};
  const auto e = SummariseEnsemble({"a"}, reps, 0.95);
  EXPECT_EQ(e[0].mean.n, 1);
  EXPECT_DOUBLE_EQ(e[0].mean.mean, 1.0);
  EXPECT_TRUE(std::isnan(e[0].mean.interval.half_width));
  EXPECT_FALSE(e[0].max_fit.has_value());
  EXPECT_TRUE(std::isnan(e[0].most_probable_max));
}

TEST(EnsembleStats, LevelWidensTheInterval) {
  std::vector<std::vector<ReplicateChannelStats>> reps;
  for (int r = 0; r < 8; ++r) reps.push_back({{std::sin(r + 1.0), 1.0, -1.0, 1.0 + 0.1 * r}});
  const auto e90 = SummariseEnsemble({"a"}, reps, 0.90), e99 = SummariseEnsemble({"a"}, reps, 0.99);
  // t_{0.995,7} / t_{0.95,7} = 3.499 / 1.895 (tables) = 1.8467.
  EXPECT_NEAR(e99[0].mean.interval.half_width / e90[0].mean.interval.half_width, 3.499483 / 1.894579, 1e-5);
}

}  // namespace
}  // namespace fps::engine
