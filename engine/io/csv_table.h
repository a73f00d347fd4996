#pragma once
// Numeric CSV tables referenced from a scenario (spectrum tables, motion tables, coefficient tables).
// One reader for all of them, so every table reports its problems the same way: each problem names
// the scenario key that points at the table, the CSV file and the CSV line; at most kMaxCsvProblems
// are listed, then one line says how many more there were.
//
// Format: comma-separated, cells trimmed of blanks and tabs, a trailing comma is an empty last
// cell; blank lines and lines starting with '#' are skipped; the first other line is the header and
// must equal the expected one exactly (with the columns unknown every row would be a false alarm,
// so a wrong header stops the reading); every later line must have as many cells as the header,
// each a finite number.
#include <functional>
#include <string>
#include <vector>

#include "engine/io/yaml_reader.h"

namespace fps::engine {

inline constexpr int kMaxCsvProblems = 10;

// Reports a problem at the row being read (its CSV line), counted against kMaxCsvProblems.
using CsvRowProblem = std::function<void(const std::string& message)>;

// Called for every data row in file order: its 1-based CSV line, its values (NaN in a cell that is
// not a number; the cell's problem is already reported) and whether every cell was a number.
// Row checks (monotonic columns, ranges) report through `problem`, so all of a table's problems
// come out in line order.
using CsvRowVisitor =
    std::function<void(int line, const std::vector<double>& values, bool all_numbers, const CsvRowProblem& problem)>;

struct CsvReadResult {
  bool opened = false;      // false: the file could not be opened (nothing reported: the caller words it)
  bool have_header = false; // the header line was found (right or wrong)
  int problems = 0;         // every problem found, listed or not
  int last_line = 0;        // the last line read
};

// Reads `file` (the path as shown to the user) and reports its problems to `sink` under `key_path`.
// An empty table (no header) is reported here.
CsvReadResult ReadCsvTable(ProblemSink& sink, const std::string& key_path, const std::string& file,
                           const std::vector<std::string>& header, const CsvRowVisitor& visit);

// Convenience: the rows whose cells are all numbers, with their CSV lines. true when the table had
// no problem at all.
bool ReadCsvRows(ProblemSink& sink, const std::string& key_path, const std::string& file,
                 const std::vector<std::string>& header, std::vector<std::vector<double>>& rows,
                 std::vector<int>& row_lines);

}  // namespace fps::engine
