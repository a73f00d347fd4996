#include "engine/io/run_output.h"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <stdexcept>

namespace fps::engine {

namespace fs = std::filesystem;

RunOutput::~RunOutput() {
  if (csv_ != nullptr) std::fclose(csv_);
  for (std::FILE* f : extra_)
    if (f != nullptr) std::fclose(f);
}

namespace {
// %.10g: 10 significant digits, enough for plots and statistics, far below the model's accuracy.
void AppendValues(std::string* line, const double* values, std::size_t n) {
  char buf[32];
  for (std::size_t i = 0; i < n; ++i) {
    const int k = std::snprintf(buf, sizeof buf, i ? ",%.10g" : "%.10g", values[i]);
    line->append(buf, static_cast<std::size_t>(k));
  }
  *line += '\n';
}
}  // namespace

int RunOutput::OpenCsv(const std::string& name, const std::vector<std::string>& columns) {
  const std::string path = dir_ + "/" + name + ".part";
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) throw std::runtime_error("cannot write " + path + ": " + std::strerror(errno));
  pending_.push_back(name);
  std::string header;
  for (std::size_t i = 0; i < columns.size(); ++i) header += (i ? "," : "") + columns[i];
  header += '\n';
  std::fputs(header.c_str(), f);
  std::fflush(f);
  extra_.push_back(f);
  extra_columns_.push_back(static_cast<int>(columns.size()));
  if (line_.capacity() < 24 * columns.size() + 16) line_.reserve(24 * columns.size() + 16);
  return static_cast<int>(extra_.size()) - 1;
}

void RunOutput::AppendRows(int csv, const double* values, int n_rows) {
  std::FILE* f = extra_[csv];
  const std::size_t nc = static_cast<std::size_t>(extra_columns_[csv]);
  for (int r = 0; r < n_rows; ++r) {
    line_.clear();
    AppendValues(&line_, values + r * nc, nc);
    std::fwrite(line_.data(), 1, line_.size(), f);
  }
  std::fflush(f);
}

void RunOutput::Open(const std::string& dir, const std::vector<std::string>& columns) {
  dir_ = dir;
  fs::create_directories(dir_);
  const std::string path = dir_ + "/timeseries.csv.part";
  csv_ = std::fopen(path.c_str(), "w");
  if (csv_ == nullptr)
    throw std::runtime_error("cannot write " + path + ": " + std::strerror(errno));
  pending_.push_back("timeseries.csv");
  std::string header;
  for (std::size_t i = 0; i < columns.size(); ++i) header += (i ? "," : "") + columns[i];
  header += '\n';
  std::fputs(header.c_str(), csv_);
  std::fflush(csv_);
  line_.reserve(24 * columns.size() + 16);
}

void RunOutput::AppendRow(const std::vector<double>& values) {
  line_.clear();
  AppendValues(&line_, values.data(), values.size());
  std::fwrite(line_.data(), 1, line_.size(), csv_);
  std::fflush(csv_);
}

void RunOutput::WriteFile(const std::string& name, const std::string& content) {
  const std::string path = dir_ + "/" + name + ".part";
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) throw std::runtime_error("cannot write " + path + ": " + std::strerror(errno));
  std::fwrite(content.data(), 1, content.size(), f);
  std::fclose(f);
  pending_.push_back(name);
}

void RunOutput::Commit() {
  if (csv_ != nullptr) {
    std::fclose(csv_);
    csv_ = nullptr;
  }
  for (std::FILE*& f : extra_) {
    if (f != nullptr) std::fclose(f);
    f = nullptr;
  }
  for (const auto& name : pending_) fs::rename(dir_ + "/" + name + ".part", dir_ + "/" + name);
  pending_.clear();
}

}  // namespace fps::engine
