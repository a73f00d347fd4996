#pragma once
// `mpirun -np K fpsflow run-distributed SCENARIO [--coupling wkc|stc-condensed] [--out DIR]
// [--duration D] [--threads T] [--quiet]`: one coupled run with its lines spread over K ranks and
// the hull replicated — weak coupling (tasks/mpi/distributed_wkc.h: one Allreduce of the per-line
// fairlead loads per hull step) or condensed strong coupling (tasks/mpi/distributed_stc.h: the
// lines' condensed contributions and Newton's norms gathered in every Newton iteration). Rank 0
// writes the run directory exactly as `fpsflow run --coupling C` does (timeseries.csv identical byte
// for byte; summary.json adds the ranks, the exchange times and the rank of every line). Without
// mpirun (or without MPI) it is a single-process run of the same kind.
#include <string>
#include <vector>

namespace fps::tasks {

int DistributedRunMain(const std::vector<std::string>& args);

}  // namespace fps::tasks
