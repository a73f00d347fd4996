#pragma once
// The `hull:` section of a scenario and `analysis.coupling:` (see scenarios/README.md), read with the
// same checked readers as the rest of the file, and written back for scenario.expanded.yaml.
//
// Files the hull section names (WAMIT .1/.3/.hst/.8/.9, the mean-drift CSV, the wind-coefficient and
// prescribed-motion CSVs) are resolved against base_dir, opened and checked here: a missing file and
// every problem a reader finds (with that file's name and line) join the scenario's own problems, so
// the whole input is judged before any work starts.
#include <ostream>
#include <string>

#include <yaml-cpp/yaml.h>

#include "engine/io/scenario.h"
#include "engine/io/yaml_reader.h"

namespace fps::engine {

void LoadHullSection(ProblemSink& sink, const YAML::Node& node, const EnvironmentSpec& env,
                     const std::string& base_dir, HullSpec& hull);
// As above with base_dir = the directory of sink.file() (the scenario file; "" = the current directory).
void LoadHullSection(ProblemSink& sink, const YAML::Node& node, const EnvironmentSpec& env, HullSpec& hull);
void LoadCouplingSection(ProblemSink& sink, const YAML::Node& node, CouplingSpec& coupling);
// Cross-checks once everything is loaded (coupling needs a hull, lines attach to it...).
void CheckHullAndCoupling(ProblemSink& sink, const Scenario& s);

void WriteHullYaml(std::ostream& o, const HullSpec& hull);
void WriteCouplingYaml(std::ostream& o, const CouplingSpec& c);  // indented for analysis:

const char* CouplingName(CouplingKind k);

}  // namespace fps::engine
