#include "engine/stats/ensemble_stats.h"

#include <cmath>
#include <limits>

#include "engine/core/error.h"

namespace fps::engine {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::optional<GumbelFit> FitIfPossible(const std::vector<double>& v) {
  std::vector<double> finite;
  for (double x : v)
    if (std::isfinite(x)) finite.push_back(x);
  if (static_cast<long>(finite.size()) < kMinGumbelSamples) return std::nullopt;
  bool all_equal = true;
  for (double x : finite) all_equal = all_equal && x == finite[0];
  if (all_equal) return std::nullopt;
  return FitGumbelMle(finite);
}

}  // namespace

AcrossReplicates StatisticAcross(const std::vector<double>& values, double level) {
  AcrossReplicates a;
  a.mean = a.sample_std = kNaN;
  a.interval = {kNaN, kNaN, kNaN, kNaN};
  double sum = 0.0;
  for (double x : values)
    if (std::isfinite(x)) sum += x, ++a.n;
  if (a.n == 0) return a;
  a.mean = sum / static_cast<double>(a.n);
  a.interval.mean = a.mean;
  if (a.n < 2) return a;
  double ss = 0.0;
  for (double x : values)
    if (std::isfinite(x)) ss += (x - a.mean) * (x - a.mean);
  a.sample_std = std::sqrt(ss / static_cast<double>(a.n - 1));
  a.interval = StudentTInterval(a.mean, a.sample_std, a.n, level);
  return a;
}

std::vector<ChannelEnsemble> SummariseEnsemble(const std::vector<std::string>& channels,
                                               const std::vector<std::vector<ReplicateChannelStats>>& replicates,
                                               double level) {
  std::vector<ChannelEnsemble> out(channels.size());
  std::vector<double> mean(replicates.size()), sd(replicates.size()), mn(replicates.size()), mx(replicates.size());
  for (std::size_t c = 0; c < channels.size(); ++c) {
    for (std::size_t r = 0; r < replicates.size(); ++r) {
      FPS_DEMAND(replicates[r].size() == channels.size(),
                 "replicate " << r << " has " << replicates[r].size() << " channels, expected " << channels.size());
      const ReplicateChannelStats& s = replicates[r][c];
      mean[r] = s.mean, sd[r] = s.std, mn[r] = s.min, mx[r] = s.max;
    }
    ChannelEnsemble& e = out[c];
    e.name = channels[c];
    e.mean = StatisticAcross(mean, level);
    e.std = StatisticAcross(sd, level);
    e.min = StatisticAcross(mn, level);
    e.max = StatisticAcross(mx, level);
    e.max_fit = FitIfPossible(mx);
    for (double& x : mn) x = -x;
    e.min_fit = FitIfPossible(mn);
    e.most_probable_max = e.max_fit ? e.max_fit->params.location : kNaN;
    e.most_probable_min = e.min_fit ? -e.min_fit->params.location : kNaN;
  }
  return out;
}

}  // namespace fps::engine
