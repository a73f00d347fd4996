#include "tasks/ensemble/dispatch.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <numeric>

#include "tasks/ensemble/job_runner.h"
#include "tasks/mpi/mpi_dispatch.h"

namespace fps::tasks {

namespace fs = std::filesystem;

std::vector<std::size_t> LongestFirst(const std::vector<Job>& jobs) {
  std::vector<std::size_t> order(jobs.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return jobs[a].cost > jobs[b].cost; });
  return order;
}

std::vector<JobOutcome> DispatchSerial(const std::vector<Job>& jobs, const DispatchOptions& o) {
  std::vector<JobOutcome> out(jobs.size());
  for (std::size_t i : LongestFirst(jobs)) {
    const Job& j = jobs[i];
    if (JobCompleted(j)) {
      out[i].skipped = true;
      continue;
    }
    // A stale or foreign directory (failed before, other scenario) is cleared so its files never mix.
    std::error_code ec;
    fs::remove_all(j.dir, ec);
    if (o.verbose) std::fprintf(stderr, "fpsflow: %s ...\n", j.label.c_str());
    const auto t0 = std::chrono::steady_clock::now();
    out[i].exit_code = RunJob(o.self_exe, j, j.dir, o.threads);
    out[i].wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (o.verbose)
      std::fprintf(stderr, "fpsflow: %s: %s (%.2f s)\n", j.label.c_str(),
                   out[i].exit_code == 0 ? "completed" : ("exit " + std::to_string(out[i].exit_code)).c_str(),
                   out[i].wall_s);
  }
  return out;
}

std::vector<JobOutcome> DispatchJobs(const std::vector<Job>& jobs, const DispatchOptions& o) {
  if (MpiRanks() > 1) return DispatchMpi(jobs, o);
  return DispatchSerial(jobs, o);
}

bool IsWriterRank() { return MpiRank() == 0; }
int DispatchRanks() { return MpiRanks(); }

}  // namespace fps::tasks
