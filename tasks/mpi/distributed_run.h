#pragma once
// `mpirun -np K fpsflow run-distributed SCENARIO [--out DIR] [--duration D] [--threads T] [--quiet]`:
// one coupled run (weak coupling) with its lines spread over K ranks and the hull replicated
// (tasks/mpi/distributed_wkc.h): one Allreduce of the per-line fairlead loads per hull step. Rank 0
// writes the run directory exactly as `fpsflow run --coupling wkc` does (timeseries.csv identical
// byte for byte; summary.json adds the ranks and lines per rank). Without mpirun (or without MPI) it
// is a single-process weak-coupling run.
#include <string>
#include <vector>

namespace fps::tasks {

int DistributedRunMain(const std::vector<std::string>& args);

}  // namespace fps::tasks
