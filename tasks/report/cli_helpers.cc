#include "tasks/report/cli_helpers.h"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <vector>

extern char** environ;

namespace fps::tasks {

namespace fs = std::filesystem;

bool ParseNumber(const std::string& s, double* v) {
  char* end = nullptr;
  *v = std::strtod(s.c_str(), &end);
  return !s.empty() && end == s.c_str() + s.size() && std::isfinite(*v);
}

void WriteFileAtomically(const fs::path& p, const std::string& text) {
  const fs::path part = p.string() + ".part";
  {
    std::ofstream f(part, std::ios::binary);
    f << text;
    if (!f) throw std::runtime_error("cannot write " + part.string() + ": " + std::strerror(errno));
  }
  fs::rename(part, p);
}

std::string FindOnPath(const std::string& program) {
  const char* path = std::getenv("PATH");
  if (path == nullptr) return "";
  std::string p(path);
  std::size_t start = 0;
  while (start <= p.size()) {
    const std::size_t c = std::min(p.find(':', start), p.size());
    const std::string dir = c > start ? p.substr(start, c - start) : ".";
    const std::string candidate = dir + "/" + program;
    if (::access(candidate.c_str(), X_OK) == 0 && fs::is_regular_file(candidate)) return candidate;
    start = c + 1;
  }
  return "";
}

int SvgToPng(const std::string& exe, const std::string& svg, const std::string& png) {
  std::vector<std::string> argv_s = {exe, "-f", "png", "-o", png, svg};
  std::vector<char*> argv;
  for (auto& s : argv_s) argv.push_back(s.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  if (posix_spawn(&pid, exe.c_str(), nullptr, nullptr, argv.data(), environ) != 0) return -1;
  int status = 0;
  if (waitpid(pid, &status, 0) < 0) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace fps::tasks
