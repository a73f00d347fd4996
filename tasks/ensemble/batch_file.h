#pragma once
// The batch file of `fpsflow batch`: a list of load cases, each a scenario file and/or variations of
// one scenario, each run once or as an ensemble of seeds. Validated like a scenario: every problem
// (unknown or missing keys, wrong types, out-of-range values, unknown line names, variations the
// scenario cannot take, and the problems of the scenario files it names) is reported at once with
// its path, file and line, before anything runs (InputError, exit 2).
//
//   name: heading_study            # optional; default the file's stem
//   scenario: ../scenarios/ensemble/moored_column_sea.yaml   # default scenario of the cases
//   seeds: 3                       # default: every case an ensemble of 3 (0 or absent: one run)
//   first_seed: 0                  # default 0
//   duration_s: 600                # optional override of analysis.duration_s for every case
//   cases:
//     - name: head_000             # required; a directory name: letters, digits, '_', '-', '.'
//       heading_deg: 0             # wave heading (see below)
//     - {name: hs5, Hs_m: 5, Tp_s: 11, sea_state: 0}
//     - {name: current, current_speed_m_s: 1.2}
//     - {name: intact_two, lines: [chain1, chain3]}
//     - {name: other, scenario: other.yaml, seeds: 0, duration_s: 60}
//
// Variations (applied to the case's scenario in this order; paths relative to the batch file):
//   heading_deg        every wave direction (regular components and sea states) is rotated by the
//                      same angle so that the first sea state (or, without sea states, the first
//                      regular component) travels towards heading_deg; relative directions of a
//                      multi-directional sea are kept. Current and wind are not turned.
//   Hs_m, Tp_s         of the sea state environment.waves.spectra[sea_state] (sea_state default 0).
//   current_speed_m_s  the current profile is scaled so that its first row (the surface) has this
//                      speed; its shape and directions are kept.
//   lines              the lines kept (by name, in the scenario's order); the others are removed.
#include <optional>
#include <string>
#include <vector>

#include "engine/io/scenario.h"

namespace fps::tasks {

struct BatchCase {
  std::string name;
  std::string scenario_file;  // as resolved (relative to the batch file's directory)
  std::optional<double> heading_deg, Hs_m, Tp_s, current_speed_m_s, duration_s;
  int sea_state = 0;
  std::vector<std::string> lines;  // empty: all
  long seeds = 0;                  // 0: one run of the scenario as written (seeds unchanged)
  long first_seed = 0;
  int source_line = 0;             // of the case in the batch file
  engine::Scenario scenario;       // the case's scenario, variations applied
  std::string Variations() const;  // "heading_deg=45, Hs_m=5" ("as written" when none)
};

struct Batch {
  std::string name, file;
  std::vector<BatchCase> cases;
};

// Reads and validates the batch file and every scenario it names. Throws InputError.
Batch LoadBatchFile(const std::string& path);
Batch LoadBatchText(const std::string& yaml_text, const std::string& file_name, const std::string& base_dir);

}  // namespace fps::tasks
