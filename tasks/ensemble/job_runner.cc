#include "tasks/ensemble/job_runner.h"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <vector>

namespace fps::tasks {

pid_t StartJob(const std::string& self_exe, const Job& job, const std::string& run_dir, int threads) {
  PrepareJobDir(job, run_dir);
  std::vector<std::string> args = {self_exe, "run", "scenario.yaml", "--out", ".", "--quiet"};
  if (threads > 0) args.insert(args.end(), {"--threads", std::to_string(threads)});
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const std::string log = run_dir + "/console.log";
  std::fflush(nullptr);
  const pid_t pid = fork();
  if (pid != 0) return pid;  // parent (or -1)
  // Child: only async-signal-safe calls from here to exec.
  // The log is opened before the chdir: run_dir may be relative.
  const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (chdir(run_dir.c_str()) != 0) _exit(126);
  if (fd >= 0) {
    dup2(fd, STDOUT_FILENO);
    dup2(fd, STDERR_FILENO);
    close(fd);
  }
  execv(self_exe.c_str(), argv.data());
  _exit(127);
}

bool WaitJob(pid_t pid, bool block, int* exit_code) {
  int status = 0;
  pid_t r;
  do r = waitpid(pid, &status, block ? 0 : WNOHANG);
  while (r < 0 && errno == EINTR);
  if (r == 0) return false;
  if (r < 0) {
    *exit_code = -1;
    return true;
  }
  *exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
  return true;
}

int RunJob(const std::string& self_exe, const Job& job, const std::string& run_dir, int threads) {
  const pid_t pid = StartJob(self_exe, job, run_dir, threads);
  if (pid < 0) return -1;
  int code = -1;
  WaitJob(pid, true, &code);
  return code;
}

}  // namespace fps::tasks
