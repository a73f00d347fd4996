#pragma once
// The results of an ensemble: every replicate's window statistics read back from its summary.json,
// the across-replicate statistics (engine/stats/ensemble_stats.h), and what is made of them:
// ensemble.json, the console table and the figures.
//
// ensemble.json depends only on the replicates' inputs and results (no wall times, ranks or host
// names), so a serial and an MPI ensemble write the same bytes.
#include <cstdio>
#include <string>
#include <vector>

#include "engine/stats/ensemble_stats.h"
#include "tasks/ensemble/replicate_job.h"

namespace fps::tasks {

struct ReplicateResult {
  long replicate = 0;
  std::string dir;          // as the job's
  std::string hash;
  std::vector<std::uint64_t> sea_seeds;
  std::uint64_t wind_seed = 0;
  std::string status;       // "completed", "failed" (numerical failure, see failure), "error" (no usable summary)
  int exit_code = 0;
  std::string failure;      // the failure's description ("" when completed)
  std::vector<engine::ReplicateChannelStats> stats;  // window statistics per channel (completed only)
};

struct EnsembleResult {
  std::string scenario_name, scenario_file, base_hash;
  double level = 0.95;
  long first_seed = 0, seeds = 0;
  double window_from_s = 0.0, window_to_s = 0.0;
  std::vector<std::string> channels;
  std::vector<ReplicateResult> replicates;  // in replicate order
  std::vector<engine::ChannelEnsemble> summary;  // per channel, over the completed replicates
  long completed() const;
  long failed() const;
};

// Reads the replicates' summaries (jobs in replicate order, exit codes from the dispatch) and
// computes the statistics. Replicates whose channels differ from the first completed one are errors.
EnsembleResult CollectEnsemble(const std::vector<Job>& jobs, const std::vector<int>& exit_codes, double level);

std::string EnsembleJson(const EnsembleResult& r);
// Per key channel (hull motions, line top tensions) in display units: the ensemble mean of the
// replicates' mean, std, max and min with the half-width of their intervals, and the most probable
// extremes from the Gumbel fits.
void PrintEnsembleTable(std::FILE* f, const EnsembleResult& r);
// Figures into dir: maxima_<channel>.svg (replicate maxima on Gumbel probability paper with the MLE
// and moments fits) for the hull's surge, heave and pitch and the most loaded line, and
// intervals_<unit>.svg (per key channel the ensemble means with their intervals), plus PNGs when
// rsvg-convert is on PATH. Returns the file stems written.
std::vector<std::string> WriteEnsembleFigures(const std::string& dir, const EnsembleResult& r);

}  // namespace fps::tasks
