#pragma once
// MPI scale-out of ensembles and batches (built when CMake finds MPI: FPS_HAVE_MPI).
//
// `mpirun -np K fpsflow ensemble|batch ...` starts K identical processes. Each builds the same job
// list from the same input; rank 0 decides what is already complete and hands the rest out one job
// at a time, largest estimated cost first, to whichever rank asks (dynamic assignment: a rank that
// finishes early takes the next job, so uneven jobs balance). Rank 0 also runs jobs itself: its own
// child run is polled (waitpid WNOHANG) between the requests it answers. Every run is a child
// `fpsflow run` with --threads T (all the node's cores by default), so "one rank per node, all cores
// as TBB threads" is the natural layout.
//
// Other ranks run their jobs in a scratch directory ($TMPDIR or /tmp, fpsflow_rank<r>_<pid>/) and
// send every file of it back to rank 0 in one message; rank 0 writes them into the job's directory
// (each as .part, renamed; summary.json last, so a killed gather never looks complete). Only rank 0
// touches the output directory, so it need not be shared between nodes; the scenario and the files
// it references must be readable at the same path on every node.
//
// The runs are the same child processes with the same inputs as in the serial schedule, and the
// ensemble statistics are computed by rank 0 from the files in replicate order, so timeseries.csv and
// ensemble.json are byte-identical to a single-process ensemble (summary.json differs only in its
// wall times).
#include <cstdio>
#include <exception>
#include <vector>

#include "tasks/ensemble/dispatch.h"

namespace fps::tasks {

// Initialises MPI for this scope when the process was started by mpirun/mpiexec (OpenMPI's or a
// PMI launcher's environment variables) and fpsflow was built with MPI; finalises it at the end.
// Without MPI support, a process started by mpirun as rank r > 0 is told so and should do nothing
// (should_exit()), and rank 0 runs everything serially.
class MpiScope {
 public:
  MpiScope();
  ~MpiScope();
  MpiScope(const MpiScope&) = delete;
  MpiScope& operator=(const MpiScope&) = delete;
  bool should_exit() const { return should_exit_; }

 private:
  bool initialised_ = false;
  bool should_exit_ = false;
};

// This process's rank and the number of ranks (0 and 1 when MPI is not in use).
int MpiRank();
int MpiRanks();

// Ends every rank (MPI_Abort) when this process is one of several ranks; otherwise returns. For an
// error on one rank that the others cannot know about (they would wait for it forever).
void AbortOtherRanks(int code);

// A command's body run under an MpiScope: a rank told to do nothing returns 0 at once; an exception
// (output directory not writable, disk full, ...) is printed and ends every rank, since the others
// would wait for this one forever. Returns the body's exit code, or 1.
template <class Body>
int RunOnEveryRank(Body&& body) {
  MpiScope mpi;
  if (mpi.should_exit()) return 0;
  try {
    return body();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fpsflow: error: %s\n", e.what());
    AbortOtherRanks(1);
    return 1;
  }
}

// Element-wise sum over all ranks, in place (MPI_Allreduce, MPI_SUM, MPI_DOUBLE); nothing with one
// process.
void AllreduceSum(std::vector<double>* values);

// Gathers doubles from every rank onto every rank (MPI_Allgatherv): rank r's `count` values land at
// recv[displs[r] .. displs[r] + counts[r]) on every rank (counts[r] is rank r's count). With one
// process: copies send to recv + displs[0].
void AllgatherDoubles(const double* send, int count, double* recv, const int* counts, const int* displs);

// The dynamic schedule over MPI ranks (see above). Rank 0 returns an outcome per job, the others an
// empty vector. Requires MpiRanks() > 1.
std::vector<JobOutcome> DispatchMpi(const std::vector<Job>& jobs, const DispatchOptions& o);

}  // namespace fps::tasks
