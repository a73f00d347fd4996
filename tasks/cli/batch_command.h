#pragma once
// `fpsflow batch BATCHFILE [--out DIR] [--threads T] [--level L] [--quiet]`: every load case of a
// batch file (tasks/ensemble/batch_file.h) — a scenario, or a variation of one (heading, Hs, Tp,
// current speed, line subset), run once or as an ensemble of seeds — as one job list (all runs of all
// cases, largest first; over MPI ranks under mpirun), results in one folder:
//   DIR/<case>/                 a case run once: a normal run directory
//   DIR/<case>/replicate_XXX/   a case with seeds: its replicates, and DIR/<case>/ensemble.json + figures
//   DIR/index.json, index.md    every case: its variations, runs completed/failed, and key results
// Default DIR out/<batch name>. Reruns skip completed runs. Exit 2 for an invalid batch file (every
// problem listed), 3 when any run failed (the others complete), else 0.
#include <string>
#include <vector>

namespace fps::tasks {

int BatchMain(const std::vector<std::string>& args, const std::string& self_exe);

}  // namespace fps::tasks
