#pragma once
// Output files of a run, written so that no data is lost: every file is written under a ".part" name
// and renamed into place when the run ends (finished or failed); the time series is flushed after
// every row, so a run killed at any moment leaves timeseries.csv.part parseable up to its last line.
// Further CSV files can be streamed the same way (OpenCsv / AppendRows: flushed after every call).
#include <cstdio>
#include <string>
#include <vector>

namespace fps::engine {

class RunOutput {
 public:
  RunOutput() = default;
  ~RunOutput();
  RunOutput(const RunOutput&) = delete;
  RunOutput& operator=(const RunOutput&) = delete;

  // Creates dir (and parents) and opens timeseries.csv.part with the header. Throws runtime_error.
  void Open(const std::string& dir, const std::vector<std::string>& columns);
  // Appends one row (values.size() == columns.size()), flushed to the OS.
  void AppendRow(const std::vector<double>& values);
  // Opens another streamed CSV beside the time series (name.part until Commit) with this header;
  // returns its handle for AppendRows. Throws runtime_error.
  int OpenCsv(const std::string& name, const std::vector<std::string>& columns);
  // Appends n_rows rows of that CSV's column count (values row after row), then flushes to the OS.
  // No allocation.
  void AppendRows(int csv, const double* values, int n_rows);
  // Writes a whole file beside the time series (as name.part until Commit).
  void WriteFile(const std::string& name, const std::string& content);
  // Closes the series and renames every .part file into place.
  void Commit();
  const std::string& dir() const { return dir_; }

 private:
  std::string dir_;
  std::FILE* csv_ = nullptr;
  std::vector<std::FILE*> extra_;  // OpenCsv files
  std::vector<int> extra_columns_;
  std::vector<std::string> pending_;  // final names of files written as .part
  std::string line_;                  // row buffer, reserved once
};

}  // namespace fps::engine
