#pragma once
// `fpsflow ensemble SCENARIO --seeds N [--first-seed S] [--level L] [--out DIR] [--threads T]
// [--duration D] [--quiet]`: N realisations of the scenario that differ only in their wave and wind
// seeds (tasks/ensemble/replicate_job.h says how the seeds are derived), each a child `fpsflow run`
// in DIR/replicate_XXX/; then DIR/ensemble.json (per channel: across replicates the mean of each
// statistic with its Student-t interval, Gumbel fits of the maxima and minima), a console table and
// figures. A rerun skips the replicates already complete; a replicate that fails is reported and the
// others complete (exit 3 when any failed). Under `mpirun -np K` the replicates are spread over the
// ranks (tasks/mpi/mpi_dispatch.h).
#include <string>
#include <vector>

namespace fps::tasks {

// args: everything after `ensemble`; self_exe: the fpsflow executable the runs are started with.
int EnsembleMain(const std::vector<std::string>& args, const std::string& self_exe);

}  // namespace fps::tasks
