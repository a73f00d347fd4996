#pragma once
// Running one job as a child `fpsflow run` process: the run starts cold, a crash or a numerical
// failure in it cannot take the ensemble down, and its directory is exactly a normal run's.
#include <sys/types.h>

#include <string>

#include "tasks/ensemble/replicate_job.h"

namespace fps::tasks {

// Writes the job's inputs into run_dir (PrepareJobDir) and starts
//   SELF run scenario.yaml --out . --quiet [--threads T]
// with run_dir as working directory (so summary.json names "scenario.yaml" wherever the job ran) and
// stdout and stderr in run_dir/console.log. threads 0: the run's default (all cores). Returns the
// child's pid, or -1 when it could not be started.
pid_t StartJob(const std::string& self_exe, const Job& job, const std::string& run_dir, int threads);

// Waits for the child (block) or checks once (!block). Returns true when it has ended; *exit_code is
// then its exit status (128 + signal when killed by a signal, -1 when waiting failed).
bool WaitJob(pid_t pid, bool block, int* exit_code);

// StartJob + WaitJob: the exit code (-1 when it could not start).
int RunJob(const std::string& self_exe, const Job& job, const std::string& run_dir, int threads);

}  // namespace fps::tasks
