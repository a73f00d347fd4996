#include "engine/io/csv_table.h"

#include <fstream>
#include <limits>
#include <sstream>

namespace fps::engine {

namespace {

// Splits one line into trimmed cells; a trailing comma gives an empty last cell.
void SplitCells(const std::string& text, std::vector<std::string>& cells) {
  cells.clear();
  std::stringstream ss(text);
  std::string cell;
  while (std::getline(ss, cell, ',')) {
    const auto b = cell.find_first_not_of(" \t");
    const auto e = cell.find_last_not_of(" \t");
    cells.push_back(b == std::string::npos ? "" : cell.substr(b, e - b + 1));
  }
  if (!text.empty() && text.back() == ',') cells.push_back("");
}

std::string JoinHeader(const std::vector<std::string>& header) {
  std::string out;
  for (const auto& h : header) out += (out.empty() ? "" : ",") + h;
  return out;
}

}  // namespace

CsvReadResult ReadCsvTable(ProblemSink& sink, const std::string& key_path, const std::string& file,
                           const std::vector<std::string>& header, const CsvRowVisitor& visit) {
  CsvReadResult r;
  std::ifstream in(file);
  if (!in) return r;
  r.opened = true;
  const std::string head_text = JoinHeader(header);
  int line_no = 0;
  auto problem_at = [&](int line, const std::string& msg) {
    if (r.problems++ < kMaxCsvProblems) sink.Add(InputProblem{key_path, msg, file, line});
  };
  const CsvRowProblem row_problem = [&](const std::string& msg) { problem_at(line_no, msg); };
  std::string text;
  std::vector<std::string> cells;
  std::vector<double> values;
  while (std::getline(in, text)) {
    ++line_no;
    if (!text.empty() && text.back() == '\r') text.pop_back();
    SplitCells(text, cells);
    const bool blank = cells.empty() || (cells.size() == 1 && cells[0].empty());
    if (blank || cells[0].rfind("#", 0) == 0) continue;
    if (!r.have_header) {
      r.have_header = true;
      if (cells != header) {
        problem_at(line_no, "header must be '" + head_text + "', got '" + text + "'");
        break;  // with the columns unknown, every row would be a false alarm
      }
      continue;
    }
    if (cells.size() != header.size()) {
      problem_at(line_no, "expected " + std::to_string(header.size()) + " values (" + head_text + "), got " +
                              std::to_string(cells.size()));
      continue;
    }
    values.assign(cells.size(), std::numeric_limits<double>::quiet_NaN());
    bool all_numbers = true;
    for (std::size_t k = 0; k < cells.size(); ++k)
      if (!TextToDouble(cells[k], values[k])) {
        values[k] = std::numeric_limits<double>::quiet_NaN();
        problem_at(line_no, "column " + std::to_string(k + 1) + ": expected a number, got '" + cells[k] + "'");
        all_numbers = false;
      }
    visit(line_no, values, all_numbers, row_problem);
  }
  r.last_line = line_no;
  if (r.problems > kMaxCsvProblems)
    sink.Add(InputProblem{key_path, std::to_string(r.problems - kMaxCsvProblems) + " further problem(s) not shown",
                          file, 0});
  if (!r.have_header) {
    sink.Add(InputProblem{key_path, "empty table: expected the header " + head_text, file, 0});
    ++r.problems;
  }
  return r;
}

bool ReadCsvRows(ProblemSink& sink, const std::string& key_path, const std::string& file,
                 const std::vector<std::string>& header, std::vector<std::vector<double>>& rows,
                 std::vector<int>& row_lines) {
  const CsvReadResult r =
      ReadCsvTable(sink, key_path, file, header,
                   [&](int line, const std::vector<double>& v, bool all_numbers, const CsvRowProblem&) {
                     if (!all_numbers) return;
                     rows.push_back(v);
                     row_lines.push_back(line);
                   });
  if (!r.opened) sink.Add(InputProblem{key_path, "cannot open the table", file, 0});
  return r.opened && r.problems == 0;
}

}  // namespace fps::engine
