#include "tasks/mpi/line_exchange.h"

#include <algorithm>
#include <chrono>

#include "engine/core/error.h"
#include "tasks/mpi/mpi_dispatch.h"

namespace fps::tasks {

MpiLineExchange::MpiLineExchange(std::vector<int> owner, int rank, int ranks) : owner_(std::move(owner)) {
  FPS_DEMAND(ranks >= 1 && rank >= 0 && rank < ranks, "rank " << rank << " of " << ranks);
  lines_of_rank_.assign(ranks, 0);
  for (int i = 0; i < num_lines(); ++i) {
    FPS_DEMAND(owner_[i] >= 0 && owner_[i] < ranks, "line " << i << " owned by rank " << owner_[i]);
    ++lines_of_rank_[owner_[i]];
    if (owner_[i] == rank) mine_.push_back(i);
  }
  for (int r = 0; r < ranks; ++r)
    for (int i = 0; i < num_lines(); ++i)
      if (owner_[i] == r) by_rank_.push_back(i);
  counts_.assign(ranks, 0);
  displs_.assign(ranks, 0);
  buffer_.assign(static_cast<std::size_t>(num_lines()) * kMaxWidth, 0.0);
}

void MpiLineExchange::GatherLines(const double* mine, int width, double* all) {
  FPS_DEMAND(width >= 1 && width <= kMaxWidth, "slot width " << width);
  const auto t0 = std::chrono::steady_clock::now();
  int at = 0;
  for (std::size_t r = 0; r < counts_.size(); ++r) {
    counts_[r] = lines_of_rank_[r] * width;
    displs_[r] = at;
    at += counts_[r];
  }
  AllgatherDoubles(mine, static_cast<int>(mine_.size()) * width, buffer_.data(), counts_.data(), displs_.data());
  for (std::size_t p = 0; p < by_rank_.size(); ++p)
    std::copy(buffer_.data() + p * width, buffer_.data() + (p + 1) * width,
              all + static_cast<std::size_t>(by_rank_[p]) * width);
  seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ++calls_;
}

}  // namespace fps::tasks
