// `fpsflow run` writes the along-the-line outputs of frame lines (tasks/cli/run_report.h,
// LineProfileFiles): profile_<line>.csv (tension, curvature and bending moment per node at every output
// sample) and envelope_<line>.csv (their extremes per node), listed in summary.json, for line-only and
// coupled runs. Checked against each other: the envelope must be exactly the min/max over the samples
// the profile file holds (both print the same doubles with %.10g), the profile must hold every node at
// every output time, and a run killed part-way must leave a profile whose complete lines all parse.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "tests/support/cli_runner.h"

namespace {

namespace fs = std::filesystem;
using fps::test::ReadFile;
using fps::test::RunCli;

const std::string kLineOnly = fps::test::SourcePath("scenarios/verification/frame_riser.yaml");
const std::string kCoupled = fps::test::SourcePath("scenarios/frame_riser_hull.yaml");
const std::string kTrussOnly = fps::test::SourcePath("scenarios/verification/moored_hull_decay.yaml");

fs::path TempDir(const std::string& name) { return fps::test::FreshTempDir("fpsflow_frame_cli", name); }

struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;  // complete lines only
  int bad_lines = 0;                      // complete lines that do not parse as the header's width
};

// Parses a CSV text whose every complete (newline-terminated) line after the header holds
// header.size() numbers; a trailing partial line (a killed writer) is ignored. Empty fields are NaN.
Csv ParseCsv(const std::string& text) {
  Csv c;
  std::size_t pos = 0;
  bool first = true;
  while (true) {
    const std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) break;
    const std::string line = text.substr(pos, end - pos);
    pos = end + 1;
    std::vector<std::string> fields;
    std::stringstream ss(line);
    std::string f;
    while (std::getline(ss, f, ',')) fields.push_back(f);
    if (!line.empty() && line.back() == ',') fields.emplace_back();
    if (first) {
      c.header = fields;
      first = false;
      continue;
    }
    std::vector<double> row;
    bool ok = fields.size() == c.header.size();
    for (const auto& s : fields) {
      if (s.empty()) {
        row.push_back(std::nan(""));
        continue;
      }
      char* e = nullptr;
      row.push_back(std::strtod(s.c_str(), &e));
      ok = ok && e == s.c_str() + s.size();
    }
    if (ok)
      c.rows.push_back(row);
    else
      ++c.bad_lines;
  }
  return c;
}

// The "line_profiles" section of summary.json ("" when absent).
std::string ProfilesSection(const std::string& summary) {
  const auto a = summary.find("\"line_profiles\"");
  if (a == std::string::npos) return "";
  const auto b = summary.find("\"statistics\"", a);
  return summary.substr(a, b - a);
}

// Checks the profile and envelope of one run; returns the number of samples in the profile.
int CheckProfileAndEnvelope(const fs::path& dir, const std::string& line, double output_interval_s,
                            double duration_s) {
  const Csv p = ParseCsv(ReadFile(dir / ("profile_" + line + ".csv")));
  const Csv e = ParseCsv(ReadFile(dir / ("envelope_" + line + ".csv")));
  const std::vector<std::string> ph{"time_s", "node", "s_m", "tension_N", "curvature_1_m", "moment_Nm"};
  const std::vector<std::string> eh{"node",          "s_m",          "tension_min_N", "tension_max_N",
                                    "curvature_max_1_m", "moment_max_Nm"};
  EXPECT_EQ(p.header, ph);
  EXPECT_EQ(e.header, eh);
  EXPECT_EQ(p.bad_lines, 0);
  EXPECT_EQ(e.bad_lines, 0);
  const int nn = static_cast<int>(e.rows.size());
  EXPECT_GT(nn, 2);
  if (nn <= 2 || p.rows.empty()) return 0;
  EXPECT_EQ(p.rows.size() % nn, 0u);
  const int samples = static_cast<int>(p.rows.size()) / nn;
  const int expected = static_cast<int>(std::lround(duration_s / output_interval_s)) + 1;
  EXPECT_EQ(samples, expected);
  std::vector<double> tmin(nn, std::numeric_limits<double>::infinity()), tmax(nn, -tmin[0]), kmax(nn, 0.0),
      mmax(nn, 0.0);
  double moment_seen = 0.0;
  for (int k = 0; k < samples; ++k)
    for (int j = 0; j < nn; ++j) {
      const auto& r = p.rows[k * nn + j];
      EXPECT_DOUBLE_EQ(r[0], k * output_interval_s) << "sample " << k;
      EXPECT_EQ(r[1], j);
      EXPECT_EQ(r[2], e.rows[j][1]) << "arclength of node " << j;
      if (j > 0) {
        EXPECT_GT(r[2], p.rows[k * nn + j - 1][2]);
      }
      tmin[j] = std::min(tmin[j], r[3]);
      tmax[j] = std::max(tmax[j], r[3]);
      kmax[j] = std::max(kmax[j], r[4]);
      mmax[j] = std::max(mmax[j], r[5]);
      moment_seen = std::max(moment_seen, r[5]);
    }
  for (int j = 0; j < nn; ++j) {
    EXPECT_EQ(e.rows[j][0], j);
    EXPECT_EQ(e.rows[j][2], tmin[j]) << "node " << j;
    EXPECT_EQ(e.rows[j][3], tmax[j]) << "node " << j;
    EXPECT_EQ(e.rows[j][4], kmax[j]) << "node " << j;
    EXPECT_EQ(e.rows[j][5], mmax[j]) << "node " << j;
  }
  EXPECT_GT(moment_seen, 0.0) << "a frame line bends";
  const std::string sec = ProfilesSection(ReadFile(dir / "summary.json"));
  EXPECT_NE(sec.find("\"line\": \"" + line + "\""), std::string::npos) << sec;
  EXPECT_NE(sec.find("\"profile_file\": \"profile_" + line + ".csv\""), std::string::npos) << sec;
  EXPECT_NE(sec.find("\"envelope_file\": \"envelope_" + line + ".csv\""), std::string::npos) << sec;
  EXPECT_EQ(fps::test::JsonNumber(sec, "samples"), samples);
  EXPECT_EQ(fps::test::JsonNumber(sec, "nodes"), nn);
  return samples;
}

TEST(FrameCli, LineOnlyRunWritesProfilesAndEnvelopes) {
  const fs::path d = TempDir("line_only");
  const auto r = RunCli("run " + kLineOnly + " --duration 2 --quiet --out " + d.string());
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("profile_riser.csv, envelope_riser.csv"), std::string::npos) << r.out;
  EXPECT_EQ(CheckProfileAndEnvelope(d, "riser", 0.5, 2.0), 5);
  fs::remove_all(d);
}

TEST(FrameCli, CoupledRunsWriteProfilesAndEnvelopes) {
  for (const char* c : {"wkc", "stc-condensed"}) {
    const fs::path d = TempDir(c);
    const auto r = RunCli("run " + kCoupled + " --duration 2 --quiet --coupling " + c + " --out " + d.string());
    ASSERT_EQ(r.exit_code, 0) << r.out;
    EXPECT_EQ(CheckProfileAndEnvelope(d, "riser", 0.5, 2.0), 5) << c;
    fs::remove_all(d);
  }
}

TEST(FrameCli, TrussLinesWriteNoProfiles) {
  const fs::path d = TempDir("truss");
  const auto r = RunCli("run " + kTrussOnly + " --duration 1 --quiet --out " + d.string());
  ASSERT_EQ(r.exit_code, 0) << r.out;
  for (const auto& f : fs::directory_iterator(d))
    EXPECT_EQ(f.path().filename().string().rfind("profile_", 0), std::string::npos) << f.path();
  EXPECT_EQ(ProfilesSection(ReadFile(d / "summary.json")), "");
  fs::remove_all(d);
}

// SIGKILL part-way (after 4 s of a run that would take hours): the profile is left as
// profile_riser.csv.part, flushed after every sample, so it holds at least one whole sample and every
// complete line parses (the last line may be cut).
TEST(FrameCli, KilledRunLeavesAParseableProfile) {
  const fs::path d = TempDir("killed");
  const auto r = fps::test::RunProgram("timeout", std::string("-s KILL 4 ") + FPS_CLI_PATH + " run " + kCoupled +
                                                      " --duration 100000 --quiet --out " + d.string());
  EXPECT_EQ(r.exit_code, 137) << r.out;  // timeout's status for a child killed by SIGKILL
  const fs::path part = d / "profile_riser.csv.part";
  ASSERT_TRUE(fs::exists(part));
  const Csv p = ParseCsv(ReadFile(part));
  EXPECT_EQ(p.header.size(), 6u);
  EXPECT_EQ(p.bad_lines, 0);
  ASSERT_FALSE(p.rows.empty());
  // Every node of the first sample (96 nodes in this scenario: the first sample's rows end at the
  // first row of t > 0 or at the end).
  int first_sample = 0;
  while (first_sample < static_cast<int>(p.rows.size()) && p.rows[first_sample][0] == 0.0) ++first_sample;
  EXPECT_EQ(first_sample < static_cast<int>(p.rows.size()) ? first_sample : -1, 96);
  fs::remove_all(d);
}

}  // namespace
