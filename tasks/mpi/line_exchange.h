#pragma once
// The StcReduction of strong coupling over MPI ranks (engine/coupling/stc_reduction.h): each rank
// holds the lines a partition gives it; GatherLines is one MPI_Allgatherv of the ranks' slots
// (rank r's lines in increasing order, one after the other), copied into line order. Nothing is
// added, so every rank receives every line's slot exactly as its owner wrote it.
//
// Volume per gather: width × (number of lines) doubles arrive on every rank, whatever the ranks
// hold — 44 doubles a line for an evaluation with the 6×6 blocks, 8 without, 6 for the reduced
// right-hand sides, 4 for Newton's norms — independent of the lines' mesh sizes.
#include <vector>

#include "engine/coupling/stc_reduction.h"

namespace fps::tasks {

class MpiLineExchange final : public engine::StcReduction {
 public:
  // owner[i]: the rank holding line i (0 <= owner[i] < ranks); rank: this process's. With one rank
  // (or without MPI) GatherLines only copies.
  MpiLineExchange(std::vector<int> owner, int rank, int ranks);

  int num_lines() const override { return static_cast<int>(owner_.size()); }
  const std::vector<int>& local_lines() const override { return mine_; }
  void GatherLines(const double* mine, int width, double* all) override;

  // Wall time in GatherLines [s] (waiting for the slowest rank included) and the number of calls.
  double seconds() const { return seconds_; }
  long calls() const { return calls_; }

 private:
  std::vector<int> owner_, mine_;
  std::vector<int> by_rank_;       // the lines in the Allgatherv layout: by rank, then increasing
  std::vector<int> lines_of_rank_;
  std::vector<int> counts_, displs_;  // per rank, in doubles, for the current width
  std::vector<double> buffer_;        // num_lines × kMaxWidth
  double seconds_ = 0.0;
  long calls_ = 0;
};

}  // namespace fps::tasks
