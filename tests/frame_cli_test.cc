// `fpsflow run` writes the along-the-line outputs of frame lines, and of truss lines with
// `profile: true` (tasks/cli/run_report.h, LineProfileFiles): profile_<line>.csv (position, tension,
// curvature and bending moment per node at every output sample) and envelope_<line>.csv (their extremes per node), listed in summary.json, for line-only and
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

// Profile columns (the header checked below).
constexpr int kT = 0, kNode = 1, kS = 2, kX = 3, kZ = 5, kTension = 6, kCurvature = 7, kMoment = 8;

// Checks the profile and envelope of one run; returns the number of samples in the profile. A frame
// line must bend somewhere; a truss line has no curvature or moment anywhere.
int CheckProfileAndEnvelope(const fs::path& dir, const std::string& line, double output_interval_s,
                            double duration_s, bool frame = true) {
  const Csv p = ParseCsv(ReadFile(dir / ("profile_" + line + ".csv")));
  const Csv e = ParseCsv(ReadFile(dir / ("envelope_" + line + ".csv")));
  const std::vector<std::string> ph{"time_s", "node", "s_m", "x_m", "y_m", "z_m", "tension_N", "curvature_1_m", "moment_Nm"};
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
      EXPECT_DOUBLE_EQ(r[kT], k * output_interval_s) << "sample " << k;
      EXPECT_EQ(r[kNode], j);
      EXPECT_EQ(r[kS], e.rows[j][1]) << "arclength of node " << j;
      if (j > 0) {
        EXPECT_GT(r[kS], p.rows[k * nn + j - 1][kS]);
      }
      tmin[j] = std::min(tmin[j], r[kTension]);
      tmax[j] = std::max(tmax[j], r[kTension]);
      kmax[j] = std::max(kmax[j], r[kCurvature]);
      mmax[j] = std::max(mmax[j], r[kMoment]);
      moment_seen = std::max(moment_seen, r[kMoment]);
    }
  for (int j = 0; j < nn; ++j) {
    EXPECT_EQ(e.rows[j][0], j);
    EXPECT_EQ(e.rows[j][2], tmin[j]) << "node " << j;
    EXPECT_EQ(e.rows[j][3], tmax[j]) << "node " << j;
    EXPECT_EQ(e.rows[j][4], kmax[j]) << "node " << j;
    EXPECT_EQ(e.rows[j][5], mmax[j]) << "node " << j;
  }
  if (frame) {
    EXPECT_GT(moment_seen, 0.0) << "a frame line bends";
  } else {
    EXPECT_EQ(moment_seen, 0.0) << "a truss line carries no moment";
    for (int j = 0; j < nn; ++j) EXPECT_EQ(kmax[j], 0.0) << "node " << j;
  }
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

TEST(FrameCli, TrussLinesWriteNoProfilesByDefault) {
  const fs::path d = TempDir("truss");
  const auto r = RunCli("run " + kTrussOnly + " --duration 1 --quiet --out " + d.string());
  ASSERT_EQ(r.exit_code, 0) << r.out;
  for (const auto& f : fs::directory_iterator(d))
    EXPECT_EQ(f.path().filename().string().rfind("profile_", 0), std::string::npos) << f.path();
  EXPECT_EQ(ProfilesSection(ReadFile(d / "summary.json")), "");
  fs::remove_all(d);
}

// The submerged weight of moored_hull_decay.yaml's chain [N/m] (its line_types entry).
constexpr double kChainWeight_N_m = 1300.0;
// A suspended, current-free static cable has dT/dz = w along it (effective tension T = H + w z above
// the touchdown, per unit unstretched length; the chain stretches 0.1 %). Between two nodes of the
// lumped FE model the node tensions (means of adjacent elements) follow this up to the change of
// slope over one 25 m element, a few per cent where the catenary bends most; 5 % bounds it with room
// while a profile with a wrong tension or z column (or rows out of node order) misses it by far.
constexpr double kCatenaryGradientTolerance = 0.05;
// Seabed penetration of a resting chain node: w L / (k D L) = 1300 / (3e6 * 0.15) = 2.9 mm.
constexpr double kSeabedPenetration_m = 0.01;

// `profile: true` on a truss line: the same files, with the nodes' positions; checked against the
// timeseries' top position, the anchor, the seabed and the static catenary's tension gradient.
TEST(FrameCli, TrussLineWithProfileTrueWritesItsProfile) {
  const fs::path d = TempDir("truss_profile");
  std::string text = ReadFile(kTrussOnly);
  const std::string seg = "segments: [{type: chain, length_m: 800, element_length_m: 25}]}";
  const auto at = text.find(seg);  // chain1's, the first line
  ASSERT_NE(at, std::string::npos);
  text.replace(at, seg.size(), "segments: [{type: chain, length_m: 800, element_length_m: 25}], profile: true}");
  const fs::path scenario = d / "decay_profile.yaml";
  fps::test::WriteFile(scenario, text);
  const fs::path out = d / "out";
  const auto r = RunCli("run " + scenario.string() + " --duration 1 --quiet --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("profile_chain1.csv, envelope_chain1.csv"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(out / "profile_chain2.csv"));
  const double interval = 0.5;  // moored_hull_decay's output interval
  ASSERT_EQ(CheckProfileAndEnvelope(out, "chain1", interval, 1.0, /*frame=*/false), 3);

  const Csv p = ParseCsv(ReadFile(out / "profile_chain1.csv"));
  const Csv ts = ParseCsv(ReadFile(out / "timeseries.csv"));
  const int nn = static_cast<int>(p.rows.size()) / 3;
  const auto col = [&](const std::string& name) {
    return static_cast<int>(std::find(ts.header.begin(), ts.header.end(), name) - ts.header.begin());
  };
  const int tx = col("chain1.top_x_m");
  ASSERT_LT(tx + 2, static_cast<int>(ts.header.size()));
  ASSERT_EQ(ts.rows.size(), 3u);
  for (int k = 0; k < 3; ++k) {
    const auto& anchor = p.rows[k * nn];
    const auto& top = p.rows[k * nn + nn - 1];
    EXPECT_EQ(anchor[kX], 800.0);
    EXPECT_EQ(anchor[kZ], -100.0);
    for (int c = 0; c < 3; ++c)  // both files print %.10g of the same double
      EXPECT_NEAR(top[kX + c], ts.rows[k][tx + c], 1e-9 * std::max(1.0, std::abs(top[kX + c]))) << c;
    for (int j = 0; j < nn; ++j) EXPECT_GE(p.rows[k * nn + j][kZ], -100.0 - kSeabedPenetration_m) << j;
  }
  // t = 0 is the static equilibrium: dT/dz = w between suspended interior nodes (both above the seabed;
  // the end nodes carry their one element's tension, not a mean of two).
  int checked = 0;
  for (int j = 1; j + 2 < nn; ++j) {
    const auto& a = p.rows[j];
    const auto& b = p.rows[j + 1];
    if (a[kZ] < -100.0 + 0.5 || b[kZ] - a[kZ] < 1.0) continue;
    const double grad = (b[kTension] - a[kTension]) / (b[kZ] - a[kZ]);
    EXPECT_NEAR(grad, kChainWeight_N_m, kCatenaryGradientTolerance * kChainWeight_N_m) << "nodes " << j << "-" << j + 1;
    ++checked;
  }
  EXPECT_GE(checked, 4);  // the suspended span: about 6 of the 32 elements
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
  EXPECT_EQ(p.header.size(), 9u);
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
