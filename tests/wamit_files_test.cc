#include "engine/hull/wamit_files.h"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include "engine/core/error.h"

namespace fps::engine {
namespace {

const std::string kData = std::string(FPS_SOURCE_DIR) + "/tests/data/wamit/";

constexpr double kRho = 1025.0;
constexpr double kG981 = 9.81;       // OpenFAST / Nemoh runs
constexpr double kG80665 = 9.80665;  // HAMS runs (hard-coded in HAMS)
constexpr WamitScaling kOc4{1.0, kRho, kG981};
constexpr WamitScaling kHams{1.0, kRho, kG80665};
constexpr WamitScaling kNemoh{1.0, kRho, kG981};

// The data READMEs quote values rounded to a few significant digits; a quoted value q with
// resolution u (one unit of its last digit) brackets the file's value within u/2. A small extra
// slack covers the files' own 7-digit printing.
void ExpectQuoted(double actual, double quoted, double unit, const std::string& what) {
  EXPECT_NEAR(actual, quoted, 0.5 * unit + 1e-6 * std::abs(quoted)) << what;
}

// WAMIT files print 7 significant digits: a re-dimensionalised number reproduces ρ g L^m times the
// printed one to round-off, and a value recomputed from other printed columns (|X| e^{iφ} vs
// Re + i Im) agrees to ~1e-6 of the magnitude.
constexpr double kPrintedDigitsTol = 2e-6;

std::string WriteTemp(const std::string& name, const std::string& text) {
  const std::string path = testing::TempDir() + name;
  std::ofstream(path) << text;
  return path;
}

// Index of ω in a table (nearest), for frequencies the files list.
std::size_t NearestIndex(const std::vector<double>& grid, double x) {
  std::size_t best = 0;
  for (std::size_t i = 1; i < grid.size(); ++i)
    if (std::abs(grid[i] - x) < std::abs(grid[best] - x)) best = i;
  EXPECT_NEAR(grid[best], x, 1e-5 * std::max(1.0, std::abs(x))) << "value not in the grid";
  return best;
}

// ---------------------------------------------------------------------------------------------
// .1 files against the numbers quoted in data/oc4-semi/README.md and data/semisub-jacob2012/README.md

TEST(WamitFiles, Oc4RadiationTableMatchesReadme) {
  const RadiationTable t = ReadWamit1(kData + "marin_semi.1", kOc4);
  ASSERT_EQ(t.omega_rad_s.size(), 498u);  // 0.01 .. 4.98 rad/s in steps of 0.01
  EXPECT_NEAR(t.omega_rad_s.front(), 0.01, 1e-7);
  // Periods are printed with 6 digits: ω = 2π/PER carries a relative error up to 5e-6.
  EXPECT_NEAR(t.omega_rad_s.back(), 4.98, 5e-6 * 4.98);
  for (std::size_t i = 1; i < t.omega_rad_s.size(); ++i)
    ASSERT_GT(t.omega_rad_s[i], t.omega_rad_s[i - 1]);
  ASSERT_TRUE(t.has_zero_frequency);
  ASSERT_TRUE(t.has_infinite_frequency);
  // README "Sanity values": A33(0)/ρ = 14 621.5, A33(∞)/ρ = 14 340, A11(0)/ρ = 8 527, A11(∞)/ρ = 6 329.
  ExpectQuoted(t.added_mass_zero(2, 2) / kRho, 14621.5, 0.1, "A33(0)");
  ExpectQuoted(t.added_mass_infinite(2, 2) / kRho, 14340.0, 1.0, "A33(inf)");
  ExpectQuoted(t.added_mass_zero(0, 0) / kRho, 8527.0, 1.0, "A11(0)");
  ExpectQuoted(t.added_mass_infinite(0, 0) / kRho, 6329.0, 1.0, "A11(inf)");
  // README: "ω = 0.2: 8 672, 14 626" and "ω = 4.9: 6 154, 14 289" (A11/ρ, A33/ρ).
  const std::size_t i02 = NearestIndex(t.omega_rad_s, 0.2), i49 = NearestIndex(t.omega_rad_s, 4.9);
  ExpectQuoted(t.added_mass[i02](0, 0) / kRho, 8672.0, 1.0, "A11(0.2)");
  ExpectQuoted(t.added_mass[i02](2, 2) / kRho, 14626.0, 1.0, "A33(0.2)");
  ExpectQuoted(t.added_mass[i49](0, 0) / kRho, 6154.0, 1.0, "A11(4.9)");
  ExpectQuoted(t.added_mass[i49](2, 2) / kRho, 14289.0, 1.0, "A33(4.9)");
  // The file lists 18 of the 36 pairs (the others vanish by symmetry): absent ones are zero.
  EXPECT_EQ(t.added_mass[i02](0, 1), 0.0);
  EXPECT_EQ(t.damping[i02](3, 0), 0.0);
  EXPECT_NE(t.added_mass[i02](0, 4), 0.0);
}

TEST(WamitFiles, SemisubRadiationTableMatchesReadme) {
  const RadiationTable t = ReadWamit1(kData + "semisub_jacob2012.1", kHams);
  ASSERT_EQ(t.omega_rad_s.size(), 40u);
  // README check 3, table of A/ρ at ω = 0 and ω = ∞ (4-5 significant digits).
  const double a0[6] = {21489, 59948, 34730, 4.927e7, 1.625e7, 6.376e7};
  const double ainf[6] = {13352, 43183, 30232, 4.370e7, 1.604e7, 4.495e7};
  const double unit[6] = {1, 1, 1, 1e4, 1e4, 1e4};
  for (int i = 0; i < 6; ++i) {
    ExpectQuoted(t.added_mass_zero(i, i) / kRho, a0[i], unit[i], "A(0) diag " + std::to_string(i));
    ExpectQuoted(t.added_mass_infinite(i, i) / kRho, ainf[i], unit[i], "A(inf) diag " + std::to_string(i));
  }
  // README: "A22/ρ reaches 88 750 at 0.75 rad/s"; "B11bar = 1213 at 2.0 rad/s"; "B33bar = 225 at
  // 0.05 rad/s" with Bbar = B/(ρ ω): checks the ρ ω factor of the damping.
  ExpectQuoted(t.added_mass[NearestIndex(t.omega_rad_s, 0.75)](1, 1) / kRho, 88750.0, 10.0, "A22(0.75)");
  ExpectQuoted(t.damping[NearestIndex(t.omega_rad_s, 2.0)](0, 0) / (kRho * 2.0), 1213.0, 1.0, "B11(2)");
  ExpectQuoted(t.damping[NearestIndex(t.omega_rad_s, 0.05)](2, 2) / (kRho * 0.05), 225.0, 1.0, "B33(0.05)");
}

// WAMIT v7 manual §4 exponents with ULEN = 2: A = ρ L^k Abar (k = 3, 4, 5), B = ρ ω L^k Bbar,
// X = ρ g L^m Xbar (m = 2, 3), C = ρ g L^k Cbar (k = 2, 3, 4), D = ρ g L^m Dbar (m = 1, 2).
TEST(WamitFiles, LengthScaleExponents) {
  const WamitScaling s{2.0, kRho, kG981};
  const double per = 2.0 * kPi / 1.5;  // ω = 1.5
  std::ostringstream one;
  one.precision(17);
  one << per << " 1 1 1.0 1.0\n" << per << " 1 5 1.0 1.0\n" << per << " 5 5 1.0 1.0\n";
  const RadiationTable r = ReadWamit1(WriteTemp("len.1", one.str()), s);
  ASSERT_EQ(r.omega_rad_s.size(), 1u);
  EXPECT_NEAR(r.omega_rad_s[0], 1.5, 1e-14);
  EXPECT_DOUBLE_EQ(r.added_mass[0](0, 0), kRho * 8.0);
  EXPECT_DOUBLE_EQ(r.added_mass[0](0, 4), kRho * 16.0);
  EXPECT_DOUBLE_EQ(r.added_mass[0](4, 4), kRho * 32.0);
  EXPECT_DOUBLE_EQ(r.damping[0](0, 4), kRho * 1.5 * 16.0);
  std::ostringstream three;
  three.precision(17);
  three << per << " 0 1 1 0 1 0\n" << per << " 0 4 1 90 0 1\n";
  const ExcitationTable x = ReadWamit3(WriteTemp("len.3", three.str()), s);
  EXPECT_DOUBLE_EQ(x.at(0, 0)(0).real(), kRho * kG981 * 4.0);
  EXPECT_DOUBLE_EQ(x.at(0, 0)(3).imag(), kRho * kG981 * 8.0);
  const Mat6 c = ReadWamitHst(WriteTemp("len.hst", "3 3 1\n3 5 1\n5 5 1\n"), s);
  EXPECT_DOUBLE_EQ(c(2, 2), kRho * kG981 * 4.0);
  EXPECT_DOUBLE_EQ(c(2, 4), kRho * kG981 * 8.0);
  EXPECT_DOUBLE_EQ(c(4, 4), kRho * kG981 * 16.0);
  EXPECT_EQ(c(4, 2), 0.0);  // not listed
  std::ostringstream nine;
  nine.precision(17);
  nine << per << " 0 0 1 1 0 1 0\n" << per << " 0 0 4 1 180 -1 0\n";
  const MeanDriftTable d = ReadWamitMeanDrift(WriteTemp("len.9", nine.str()), s);
  EXPECT_DOUBLE_EQ(d.at(0, 0)(0), kRho * kG981 * 2.0);
  EXPECT_DOUBLE_EQ(d.at(0, 0)(3), -kRho * kG981 * 4.0);
}

TEST(WamitFiles, HydrostaticsMatchReadme) {
  // Semisub README: C33bar = A_wp = 1351.349 m², C44bar = C55bar = 767 725 m^4.
  const Mat6 c = ReadWamitHst(kData + "semisub_jacob2012.hst", kHams);
  EXPECT_NEAR(c(2, 2), kRho * kG80665 * 1351.349, kPrintedDigitsTol * c(2, 2));
  ExpectQuoted(c(3, 3) / (kRho * kG80665), 767725.0, 1.0, "C44");
  ExpectQuoted(c(4, 4) / (kRho * kG80665), 767725.0, 1.0, "C55");
  // OC4 README: C33/(ρ g) = 380.06 m², C44 = C55 = -37 875 m^4 (no -m g z_G term).
  const Mat6 o = ReadWamitHst(kData + "marin_semi.hst", kOc4);
  ExpectQuoted(o(2, 2) / (kRho * kG981), 380.06, 0.01, "OC4 C33");
  ExpectQuoted(o(3, 3) / (kRho * kG981), -37875.0, 1.0, "OC4 C44");
  EXPECT_EQ(o(0, 0), 0.0);
}

// ---------------------------------------------------------------------------------------------
// .3 files

// Parses the |X| and phase columns of one row directly (not through the reader).
std::complex<double> RawModulusPhase(const std::string& file, double per, double beta, int mode) {
  std::ifstream in(file);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream is(line);
    double p, b, m, ph, re, im;
    int i;
    if (!(is >> p >> b >> i >> m >> ph >> re >> im)) continue;
    if (std::abs(p - per) < 1e-6 * per && b == beta && i == mode) return std::polar(m, ph * kDegToRad);
  }
  ADD_FAILURE() << "row not found";
  return {};
}

TEST(WamitFiles, ExcitationReadmeValuesAndColumns) {
  const ExcitationTable t = ReadWamit3(kData + "semisub_jacob2012.3", kHams);
  ASSERT_EQ(t.omega_rad_s.size(), 40u);
  ASSERT_EQ(t.heading_deg.size(), 5u);
  EXPECT_EQ(t.heading_deg.front(), 0.0);
  EXPECT_EQ(t.heading_deg.back(), 90.0);
  EXPECT_FALSE(t.has_zero_frequency);
  // README: "For β = 0 at 0.05 rad/s, heave has phase 0.00 deg and |Xbar3| = 1334 m²".
  const std::complex<double> x3 = t.at(0, 0)(2) / (kRho * kG80665);
  EXPECT_NEAR(t.omega_rad_s[0], 0.05, 1e-8);
  ExpectQuoted(std::abs(x3), 1334.0, 1.0, "|X3|(0.05, 0)");
  EXPECT_NEAR(std::arg(x3) / kDegToRad, 0.0, 0.005);
  // README: "Surge leads the crest by +89 deg at 0.5 rad/s".
  const std::size_t i05 = NearestIndex(t.omega_rad_s, 0.5);
  EXPECT_NEAR(std::arg(t.at(i05, 0)(0)) / kDegToRad, 89.0, 0.5);

  // OC4 HAMS README: "Heave excitation at 0.1 rad/s, β = 0: |Xbar3| = 358.7 m² with phase 0.01 deg".
  const ExcitationTable o = ReadWamit3(kData + "marin_semi_hams.3", kHams);
  ASSERT_EQ(o.omega_rad_s.size(), 30u);
  ASSERT_EQ(o.heading_deg.size(), 25u);
  EXPECT_EQ(o.heading_deg.front(), -180.0);
  const std::size_t h0 = NearestIndex(o.heading_deg, 0.0);
  const std::complex<double> o3 = o.at(0, h0)(2) / (kRho * kG80665);
  ExpectQuoted(std::abs(o3), 358.7, 0.1, "OC4 |X3|(0.1, 0)");
  ExpectQuoted(std::arg(o3) / kDegToRad, 0.01, 0.01, "OC4 phase X3(0.1, 0)");

  // Re/Im (used by the reader) against |X| e^{iφ} (the file's other two columns), every mode of a
  // few rows spread over the grid: checks the column mapping and the heading/frequency indexing.
  const std::string file = kData + "semisub_jacob2012.3";
  for (std::size_t iw : {std::size_t{0}, std::size_t{17}, std::size_t{39}})
    for (std::size_t ib = 0; ib < t.heading_deg.size(); ++ib)
      for (int m = 1; m <= 6; ++m) {
        const double per = 2.0 * kPi / t.omega_rad_s[iw];
        const std::complex<double> raw = RawModulusPhase(file, per, t.heading_deg[ib], m);
        const std::complex<double> got = t.at(iw, ib)(m - 1) / (kRho * kG80665);
        EXPECT_NEAR(std::abs(got - raw), 0.0, kPrintedDigitsTol * std::max(1.0, std::abs(raw)))
            << "iw=" << iw << " beta=" << t.heading_deg[ib] << " mode=" << m;
      }
}

// The all-headings file was built with X(-β) = diag(1,-1,1,-1,1,-1) X(β) and
// X(180-β) = diag(-1,1,1,1,-1,-1) X(β) from the computed 0-90 deg data (README): reading both files
// must reproduce those reflections and the computed headings themselves.
TEST(WamitFiles, ExcitationHeadingSymmetries) {
  const ExcitationTable a = ReadWamit3(kData + "semisub_jacob2012_allheadings_by_symmetry.3", kHams);
  const ExcitationTable c = ReadWamit3(kData + "semisub_jacob2012.3", kHams);
  ASSERT_EQ(a.heading_deg.size(), 17u);
  ASSERT_EQ(a.omega_rad_s.size(), c.omega_rad_s.size());
  const Vec6 ry = (Vec6() << 1, -1, 1, -1, 1, -1).finished();
  const Vec6 rx = (Vec6() << -1, 1, 1, 1, -1, -1).finished();
  for (std::size_t iw = 0; iw < a.omega_rad_s.size(); ++iw) {
    double scale = 0.0;
    for (std::size_t ib = 0; ib < c.heading_deg.size(); ++ib) scale = std::max(scale, c.at(iw, ib).cwiseAbs().maxCoeff());
    const double tol = kPrintedDigitsTol * scale;
    for (std::size_t ib = 0; ib < c.heading_deg.size(); ++ib) {
      const double beta = c.heading_deg[ib];
      const CVec6 x = c.at(iw, ib);
      const CVec6 same = a.at(iw, NearestIndex(a.heading_deg, beta));
      const CVec6 neg = a.at(iw, NearestIndex(a.heading_deg, -beta));
      const CVec6 back = a.at(iw, NearestIndex(a.heading_deg, 180.0 - beta));
      EXPECT_LE((same - x).cwiseAbs().maxCoeff(), tol);
      EXPECT_LE((neg - ry.cast<std::complex<double>>().cwiseProduct(x)).cwiseAbs().maxCoeff(), tol);
      // β = 90 maps onto itself; there the file keeps the computed values, whose x-asymmetry (the
      // half mesh is not mirror-symmetric in x) the reflection cannot remove.
      if (beta != 90.0) {
        EXPECT_LE((back - rx.cast<std::complex<double>>().cwiseProduct(x)).cwiseAbs().maxCoeff(), tol)
            << "omega=" << a.omega_rad_s[iw] << " beta=" << beta;
      }
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Mean drift

TEST(WamitFiles, MeanDriftReadmeValuesAndCsvAgree) {
  const MeanDriftTable d = ReadWamitMeanDrift(kData + "semisub_jacob2012_restrained.9", kNemoh);
  // 40 frequencies minus the three irregular-frequency rows (1.45, 1.50, 1.90) left out of the .9.
  ASSERT_EQ(d.omega_rad_s.size(), 37u);
  ASSERT_EQ(d.heading_deg.size(), 5u);
  EXPECT_EQ(d.skipped_cross_heading_rows, 0);
  const double rg = kRho * kG981;  // README: "F = 10 055.25 x Fbar x A²"
  EXPECT_NEAR(rg, 10055.25, 1e-9);
  // README: restrained surge at β = 0: -0.006 at 0.05 rad/s, 32.8 at 0.95, 19.02 at 2.0;
  // restrained yaw moment at β = 45: -31.6 at 0.2 rad/s.
  ExpectQuoted(d.at(NearestIndex(d.omega_rad_s, 0.05), 0)(0) / rg, -0.006, 0.001, "Fx(0.05)");
  ExpectQuoted(d.at(NearestIndex(d.omega_rad_s, 0.95), 0)(0) / rg, 32.8, 0.1, "Fx(0.95)");
  ExpectQuoted(d.at(NearestIndex(d.omega_rad_s, 2.0), 0)(0) / rg, 19.02, 0.01, "Fx(2.0)");
  ExpectQuoted(d.at(NearestIndex(d.omega_rad_s, 0.2), NearestIndex(d.heading_deg, 45.0))(5) / rg,
               -31.6, 0.1, "Mz(0.2, 45)");

  // The CSV holds the same numbers; with the excluded rows dropped it gives the same table.
  const MeanDriftTable c =
      ReadMeanDriftCsv(kData + "semisub_jacob2012_meandrift.csv", "restrained", kNemoh);
  ASSERT_EQ(c.omega_rad_s.size(), d.omega_rad_s.size());
  ASSERT_EQ(c.heading_deg, d.heading_deg);
  for (std::size_t iw = 0; iw < c.omega_rad_s.size(); ++iw) {
    EXPECT_NEAR(c.omega_rad_s[iw], d.omega_rad_s[iw], 1e-6 * d.omega_rad_s[iw]);
    for (std::size_t ib = 0; ib < c.heading_deg.size(); ++ib)
      for (int i = 0; i < 6; ++i)
        EXPECT_NEAR(c.at(iw, ib)(i), d.at(iw, ib)(i), kPrintedDigitsTol * std::abs(d.at(iw, ib)(i)) + 1e-12)
            << iw << " " << ib << " " << i;
  }
  const MeanDriftTable all =
      ReadMeanDriftCsv(kData + "semisub_jacob2012_meandrift.csv", "restrained", kNemoh, false);
  EXPECT_EQ(all.omega_rad_s.size(), 40u);
}

// ---------------------------------------------------------------------------------------------
// Broken files: every problem reported, with file, line and reason, in one InputError.

struct ExpectedProblem {
  int line;
  std::string fragment;
};

void ExpectProblems(const std::function<void()>& read, const std::string& file,
                    const std::vector<ExpectedProblem>& expected) {
  try {
    read();
    ADD_FAILURE() << "no InputError for " << file;
  } catch (const InputError& e) {
    const auto& ps = e.problems();
    EXPECT_EQ(ps.size(), expected.size()) << e.what();
    for (const auto& ex : expected) {
      bool found = false;
      for (const auto& p : ps)
        found = found || (p.line == ex.line && p.file == file &&
                          p.message.find(ex.fragment) != std::string::npos);
      EXPECT_TRUE(found) << "missing problem at line " << ex.line << " containing '" << ex.fragment
                         << "'; got:\n" << e.what();
    }
    for (const auto& p : ps)
      if (p.line > 0) {
        EXPECT_EQ(p.path, "row");
      }
  }
}

TEST(WamitFiles, Broken1IsRejectedWithEveryProblem) {
  const std::string f = WriteTemp("broken.1",
                                  " 6.283185 1 1 100.0 5.0\n"   // 1 ok
                                  " 6.283185 1 3 1.0\n"         // 2 finite period without Bbar
                                  " 6.283185 3 3 abc 1.0\n"     // 3 not a number
                                  " 6.283185 7 3 1.0 1.0\n"     // 4 index out of range
                                  "\n"                          // 5 blank: skipped
                                  " -2.0 1 1 1.0\n"             // 6 negative non-sentinel period
                                  " 6.283185 1 1 101.0 5.0\n"   // 7 duplicate of line 1
                                  " 3.141593 3 3 10.0 2.0\n"    // 8 new period, lacks (1,1)
                                  " 3.141593 1 1 10.0 2.0 9\n"  // 9 six columns
                                  " 6.283185 3 3 1.0 1.0\n"     // 10 ok
                                  " -1 1 1 50.0\n");            // 11 ok (ω = 0), lacks (3,3)
  ExpectProblems([&] { ReadWamit1(f, kOc4); }, f,
                 {{2, "expected 5 columns"},
                  {3, "column 4 (Abar): expected a finite number, got 'abc'"},
                  {4, "column 2 (I): expected a mode index 1..6, got '7'"},
                  {6, "period -2 s is negative"},
                  {7, "duplicated entry (1, 1)"},
                  {9, "expected 4 or 5 columns"},
                  {8, "no entry for (1, 1)"},
                  {11, "no entry for (3, 3)"}});
}

TEST(WamitFiles, Broken3And9AndHstAreRejected) {
  const std::string f3 = WriteTemp("broken.3",
                                   "10.0 0.0 1 1 0 1 0\n"     // 1
                                   "10.0 0.0 3 1 0 1 0\n"     // 2
                                   "10.0 45.0 1 1 0 1 0\n"    // 3: heading 45 lacks mode 3
                                   "5.0 0.0 1 1 0 1 0\n"      // 4: period 5 lacks heading 45
                                   "5.0 0.0 3 1 0 1 0\n"      // 5
                                   "5.0 0.0 3 1 0 1 0\n"      // 6: duplicate
                                   "5.0 0.0 3 1 0 1\n");      // 7: 6 columns
  ExpectProblems([&] { ReadWamit3(f3, kOc4); }, f3,
                 {{3, "heading 45 deg: no entry for mode 3"},
                  {4, "no rows for heading 45"},
                  {6, "duplicated entry"},
                  {7, "expected 7 columns"}});

  const std::string f9 = WriteTemp("broken.9",
                                   "10.0 0 0 1 1 0 1 0\n"     // 1
                                   "10.0 0 30 1 1 0 1 0\n"    // 2: cross heading, skipped
                                   "-1 0 0 1 1 0 1 0\n"       // 3: ω = 0 row not allowed
                                   "10.0 0 0 0 1 0 1 0\n");   // 4: mode 0
  ExpectProblems([&] { ReadWamitMeanDrift(f9, kOc4); }, f9,
                 {{3, "not meaningful for a mean drift"}, {4, "expected a mode index 1..6, got '0'"}});

  const std::string fh = WriteTemp("broken.hst", "3 3 1.0\n3 3 2.0\n3 x 1.0\n");
  ExpectProblems([&] { ReadWamitHst(fh, kOc4); }, fh,
                 {{2, "duplicated entry (3, 3) (first given on line 1)"},
                  {3, "column 2 (J): expected a mode index 1..6, got 'x'"}});

  const std::string missing = testing::TempDir() + "does_not_exist.1";
  ExpectProblems([&] { ReadWamit1(missing, kOc4); }, missing, {{0, "cannot open"}});
}

TEST(WamitFiles, BrokenCsvIsRejected) {
  const std::string hdr = "case,omega_rad_s,beta_deg,Fx_bar,Fy_bar,Fz_bar,Mx_bar,My_bar,Mz_bar\n";
  const std::string f = WriteTemp("broken.csv", "# comment\n" + hdr +
                                                    "r,0.5,0,1,2,3,4,5,6\n"      // 3 ok
                                                    "r,0.5,0,1,2,3,4,5,6\n"      // 4 duplicate
                                                    "r,0.5,0,1,2,3,4,5\n"        // 5 8 columns
                                                    "r,-0.5,0,1,2,3,4,5,6\n"     // 6 ω <= 0
                                                    "r,0.6,0,1,2,zz,4,5,6\n"     // 7 not a number
                                                    "other,0.5,0,1,2,3,4,5,6\n");  // 8 other case
  ExpectProblems([&] { ReadMeanDriftCsv(f, "r", kOc4); }, f,
                 {{4, "duplicated entry"},
                  {5, "expected 9 comma-separated columns"},
                  {6, "expected > 0, got -0.5"},
                  {7, "column 'Fz_bar': expected a finite number, got 'zz'"}});
  ExpectProblems([&] { ReadMeanDriftCsv(f, "nope", kOc4); }, f,
                 {{0, "no rows with case 'nope'"},
                  {5, "expected 9 comma-separated columns"}});
  const std::string g = WriteTemp("nohdr.csv", "case,omega_rad_s,Fx_bar\n");
  EXPECT_THROW(ReadMeanDriftCsv(g, "r", kOc4), InputError);
}

}  // namespace
}  // namespace fps::engine
