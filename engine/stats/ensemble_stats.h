#pragma once
// Statistics over the replicates of an ensemble (N realisations of one sea state that differ only in
// their random seeds). Per channel, each replicate contributes its (window) mean, std, min and max;
// across the replicates each of these statistics gets
//   its ensemble mean x̄ = (1/N) Σ x_r, its sample standard deviation s (the N − 1 form), and the
//   Student-t confidence interval x̄ ± t_{(1+level)/2, N−1} s/√N of the expected value
// (the reference paper's §5.4.1), and the replicate maxima (and minima) get a Gumbel fit whose mode is
// the most probable maximum (minimum) of one run of that duration. Replicates are taken in the order
// given, with two-pass sums, so the result depends only on the replicate values and their order.
#include <optional>
#include <string>
#include <vector>

#include "engine/stats/gumbel.h"
#include "engine/stats/student_t.h"

namespace fps::engine {

// One replicate's statistics of one channel (over the statistics window).
struct ReplicateChannelStats {
  double mean = 0.0, std = 0.0, min = 0.0, max = 0.0;
};

// One statistic across replicates. n = number of replicates with a finite value.
struct AcrossReplicates {
  long n = 0;
  double mean = 0.0;         // ensemble mean (NaN when n = 0)
  double sample_std = 0.0;   // N − 1 form (NaN when n < 2)
  MeanInterval interval;     // Student-t at the ensemble's level (NaN bounds when n < 2)
};

struct ChannelEnsemble {
  std::string name;
  AcrossReplicates mean, std, min, max;
  // Gumbel MLE fit of the replicate maxima (present with >= kMinGumbelSamples distinct values); its
  // location is the most probable maximum. The minima are fitted as maxima of −x: min_fit holds the
  // parameters of −min, and most_probable_min = −min_fit.location.
  std::optional<GumbelFit> max_fit, min_fit;
  double most_probable_max = 0.0, most_probable_min = 0.0;  // NaN without a fit
};

// Fewer than 3 maxima cannot tell a distribution's scale from its location with any confidence.
inline constexpr long kMinGumbelSamples = 3;

// replicates[r][c]: replicate r, channel c (every replicate has every channel). level in (0, 1).
// Non-finite values (a channel that never entered the window) are skipped per statistic.
std::vector<ChannelEnsemble> SummariseEnsemble(const std::vector<std::string>& channels,
                                               const std::vector<std::vector<ReplicateChannelStats>>& replicates,
                                               double level);

// The statistic over values: mean, sample std, Student-t interval at level (exposed for tests).
AcrossReplicates StatisticAcross(const std::vector<double>& values, double level);

}  // namespace fps::engine
