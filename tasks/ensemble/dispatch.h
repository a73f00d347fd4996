#pragma once
// Runs a list of jobs, skipping the completed ones: serially in this process (one child run at a
// time, each with all its TBB threads), or, when this process is one of several MPI ranks
// (`mpirun -np K fpsflow ensemble|batch ...`, built with MPI), dynamically over the ranks
// (tasks/mpi/mpi_dispatch.h). Either way the jobs are handed out largest estimated cost first (ties
// in list order) and every job's files end up in its directory, written by rank 0.
#include <string>
#include <vector>

#include "tasks/ensemble/replicate_job.h"

namespace fps::tasks {

struct DispatchOptions {
  std::string self_exe;  // the fpsflow executable the runs are started with
  int threads = 0;       // --threads of every run (0: all cores)
  bool verbose = true;   // a line on stderr per job started / ended
};

struct JobOutcome {
  bool skipped = false;  // already complete before this call
  int exit_code = 0;     // of the run (0 completed, 3 numerical failure, ...)
  double wall_s = 0.0;   // the run, start to exit
  int rank = 0;          // MPI rank that ran it (0 serial)
};

// Job indices in dispatch order: cost descending, stable.
std::vector<std::size_t> LongestFirst(const std::vector<Job>& jobs);

// Runs the jobs. On rank 0 (and serially) returns one outcome per job; on the other ranks of an MPI
// run returns an empty vector once rank 0 has no more work (the caller then writes nothing).
std::vector<JobOutcome> DispatchJobs(const std::vector<Job>& jobs, const DispatchOptions& o);

// The serial schedule (also the MPI schedule's building block on rank 0).
std::vector<JobOutcome> DispatchSerial(const std::vector<Job>& jobs, const DispatchOptions& o);

// True on the rank that writes the outputs (rank 0, or the only process).
bool IsWriterRank();
// Number of processes the jobs are spread over (1 without MPI).
int DispatchRanks();

}  // namespace fps::tasks
