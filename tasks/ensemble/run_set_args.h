#pragma once
// The command line `fpsflow ensemble` and `fpsflow batch` share: --help, --quiet, --no-figures,
// --out DIR, --threads T, --level L, plus each command's own numeric options (ensemble: --seeds,
// --first-seed, --duration); every other word is positional.
#include <map>
#include <string>
#include <vector>

#include "tasks/ensemble/dispatch.h"

namespace fps::tasks {

// A command's own numeric option and the values it takes.
struct NumberOption {
  enum class Kind {
    kCount,     // an integer >= 1
    kIndex,     // an integer >= 0
    kPositive,  // a number > 0
  };
  std::string name;  // "--seeds"
  Kind kind = Kind::kCount;
};

struct RunSetArgs {
  std::vector<std::string> positional;  // exactly one after a successful parse
  std::string out;  // "" when not given
  int threads = 0;  // 0: all cores
  double level = 0.95;
  bool help = false, quiet = false, figures = true;
  std::map<std::string, double> numbers;  // the NumberOptions given, by name

  // The dispatch of the command's runs (child `self_exe run`s) with these options.
  DispatchOptions Dispatch(const std::string& self_exe) const;
};

// What the one positional argument is, for the messages "takes exactly one <usage_name>" and
// "no <noun> given".
struct PositionalName {
  std::string usage_name, noun;  // "BATCHFILE", "batch file"
};

// Parses argv (everything after the command word) into *a; exactly one positional argument. Returns
// "" or the first problem, e.g. "--threads: expected an integer >= 1, got 'x'"; stops at --help/-h
// (a->help, no further checks).
std::string ParseRunSetArgs(const std::vector<std::string>& argv, const std::vector<NumberOption>& own,
                            const PositionalName& positional, RunSetArgs* a);

}  // namespace fps::tasks
