#include "tasks/ensemble/run_set_args.h"

#include <cmath>

#include "tasks/report/cli_helpers.h"

namespace fps::tasks {

DispatchOptions RunSetArgs::Dispatch(const std::string& self_exe) const {
  DispatchOptions o;
  o.self_exe = self_exe;
  o.threads = threads;
  o.verbose = !quiet;
  return o;
}

std::string ParseRunSetArgs(const std::vector<std::string>& argv, const std::vector<NumberOption>& own,
                            const PositionalName& positional, RunSetArgs* a) {
  using Kind = NumberOption::Kind;
  // --threads and --level are the shared numeric options; --level is checked on its own below.
  std::vector<NumberOption> numeric = own;
  numeric.push_back({"--threads", Kind::kCount});
  for (std::size_t i = 0; i < argv.size(); ++i) {
    const std::string& s = argv[i];
    if (s == "--help" || s == "-h") {
      a->help = true;
      return "";
    }
    if (s == "--quiet") {
      a->quiet = true;
      continue;
    }
    if (s == "--no-figures") {
      a->figures = false;
      continue;
    }
    const NumberOption* opt = nullptr;
    for (const NumberOption& o : numeric)
      if (o.name == s) opt = &o;
    if (s == "--out" || s == "--level" || opt != nullptr) {
      if (i + 1 >= argv.size()) return s + " needs a value";
      const std::string v = argv[++i];
      if (s == "--out") {
        a->out = v;
        continue;
      }
      double d = 0.0;
      const bool number = ParseNumber(v, &d);
      if (s == "--level") {
        if (!number || !(d > 0.0 && d < 1.0)) return "--level: expected a number in (0, 1), got '" + v + "'";
        a->level = d;
        continue;
      }
      const bool integer = number && d == std::floor(d);
      switch (opt->kind) {
        case Kind::kCount:
          if (!integer || d < 1) return s + ": expected an integer >= 1, got '" + v + "'";
          break;
        case Kind::kIndex:
          if (!integer || d < 0) return s + ": expected an integer >= 0, got '" + v + "'";
          break;
        case Kind::kPositive:
          if (!number || !(d > 0.0)) return s + ": expected a number > 0, got '" + v + "'";
          break;
      }
      if (s == "--threads") a->threads = static_cast<int>(d);
      else a->numbers[s] = d;
      continue;
    }
    if (!s.empty() && s[0] == '-') return "unknown option '" + s + "'";
    if (!a->positional.empty()) return "takes exactly one " + positional.usage_name;
    a->positional.push_back(s);
  }
  if (a->positional.empty()) return "no " + positional.noun + " given";
  return "";
}

}  // namespace fps::tasks
