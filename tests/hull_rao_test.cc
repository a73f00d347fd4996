// The case-study hull (potential flow + members, scenarios/case_study) alone in a regular wave: the
// time-domain response at the wave frequency against the frequency-domain solution of the same
// panel data, x = [-ω²(M + A(ω)) + iω B(ω) + C]⁻¹ X(ω), solved here with Eigen from the WAMIT files.
// This is the test that catches the incident wave's hydrostatic pressure counted twice (once in the
// members' buoyancy cut at the wave surface, once in the potential-flow excitation): with it the
// pitch at T = 12.57 s was 3.3°/m against the panel data's 0.15°/m.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include "engine/core/rotations.h"
#include "engine/coupling/floating_system.h"
#include "engine/hull/wamit_files.h"
#include "engine/io/scenario_loader.h"
#include "engine/core/parallel_runner.h"

namespace fps::engine {
namespace {

const std::string kCaseDir = std::string(FPS_SOURCE_DIR) + "/scenarios/case_study";
const std::string kWamitDir = std::string(FPS_SOURCE_DIR) + "/tests/data/wamit";

// semisub_8.yaml with no lines, no current, no drag on the members (the frequency-domain model has
// none), no drift, and one regular wave of height 2 m (amplitude 1 m) and period T.
std::string HullAloneInRegularWave(double period_s) {
  std::ifstream in(kCaseDir + "/semisub_8.yaml");
  std::stringstream ss;
  ss << in.rdbuf();
  std::string s = ss.str();
  auto replace = [&](const std::string& from, const std::string& to) {
    const auto i = s.find(from);
    EXPECT_NE(i, std::string::npos) << from;
    if (i != std::string::npos) s.replace(i, from.size(), to);
  };
  const auto l0 = s.find("\nlines:"), l1 = s.find("\nhull:");
  s.replace(l0, l1 - l0, "\nlines: []\n");
  replace("      - {type: jonswap, Hs_m: 7.16, Tp_s: 14.78, gamma: 2.0, direction_deg: 0, components: 200,\n"
          "         discretisation: equal_period, seed: 2012}",
          "      []\n    components: [{height_m: 2.0, period_s: " + std::to_string(period_s) + "}]");
  replace("    spectra:\n      []", "    spectra: []");
  replace("      - {depth_m: 0,    speed_m_s: 1.23, direction_deg: 0}\n"
          "      - {depth_m: 1800, speed_m_s: 0.0,  direction_deg: 0}",
          "      - {depth_m: 0,    speed_m_s: 0.0, direction_deg: 0}");
  for (const std::string cd : {"Cd_normal: 0.926", "Cd_normal: 0.947", "Cd_axial: 1.0"})
    for (std::string::size_type i; (i = s.find(cd)) != std::string::npos;)
      s.replace(i, cd.size(), cd.substr(0, cd.find(':')) + ": 0.0");
  replace("    drift_file: ../../tests/data/wamit/semisub_jacob2012_restrained.9\n", "");
  replace("    drift: newman", "    drift: none  #");
  replace("  ramp_s: 700", "  ramp_s: 100");
  return s;
}

// Amplitude of x(t) at frequency w by least squares over whole periods.
double AmplitudeAt(const std::vector<double>& t, const std::vector<double>& x, double w) {
  double mean = 0.0;
  for (double v : x) mean += v;
  mean /= static_cast<double>(x.size());
  double c = 0.0, s = 0.0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    c += (x[i] - mean) * std::cos(w * t[i]);
    s += (x[i] - mean) * std::sin(w * t[i]);
  }
  return 2.0 * std::hypot(c, s) / static_cast<double>(x.size());
}

TEST(HullRao, TimeDomainMatchesThePanelDataFrequencyDomainSolution) {
  constexpr double kPeriod_s = 12.566370614359172;  // ω = 0.5 rad/s, a row of the tables
  const double w = 2.0 * kPi / kPeriod_s;
  const Scenario sc = LoadScenarioText(HullAloneInRegularWave(kPeriod_s), "hull_rao.yaml", kCaseDir);
  SerialRunner serial;
  FloatingSystem sys(sc, &serial);
  sys.StartDynamics();
  const double dt = sc.analysis.dt_s;
  // A 100 s ramp (a slow start excites little free pitch at its ~22 s period), 60 s more, then 10
  // periods.
  const int n_skip = static_cast<int>(std::lround(160.0 / dt));
  const int n_keep = static_cast<int>(std::lround(10 * kPeriod_s / dt));
  std::vector<double> t, heave, pitch;
  for (int n = 0; n < n_skip + n_keep; ++n) {
    ASSERT_TRUE(sys.Step(dt).ok) << "step " << n;
    if (n >= n_skip) {
      const RigidBodyState s = sys.hull_state();
      t.push_back((n + 1) * dt);
      heave.push_back(s.position.z());
      pitch.push_back(s.euler.y());
    }
  }
  const double heave_td = AmplitudeAt(t, heave, w);
  const double pitch_td = AmplitudeAt(t, pitch, w) / kDegToRad;

  // Frequency domain about O = (0, 0, 0), from the same files, with the scenario's mass properties.
  const WamitScaling sc_bem{1.0, 1025.0, 9.80665};
  const RadiationTable rad = ReadWamit1(kWamitDir + "/semisub_jacob2012.1", sc_bem);
  const ExcitationTable exc = ReadWamit3(kWamitDir + "/semisub_jacob2012_allheadings_by_symmetry.3", sc_bem);
  Mat6 C = ReadWamitHst(kWamitDir + "/semisub_jacob2012.hst", sc_bem);
  std::size_t iw = 0;  // the row at ω = 0.5 rad/s (the file prints T = 12.56637 s: 1e-7 away)
  while (iw < rad.omega_rad_s.size() && std::abs(rad.omega_rad_s[iw] - w) > 1e-5) ++iw;
  ASSERT_LT(iw, rad.omega_rad_s.size());
  const auto X = LookupExcitation(exc, w, 0.0);
  ASSERT_TRUE(X.has_value());
  const double m = sys.hull_mass_kg();
  const Vec3 rg = sc.hull.cg_m;  // G relative to O
  const Vec3 k = sc.hull.radii_of_gyration_m;
  Mat6 M = Mat6::Zero();
  M.block<3, 3>(0, 0) = m * Mat3::Identity();
  M.block<3, 3>(0, 3) = -m * Skew(rg);
  M.block<3, 3>(3, 0) = m * Skew(rg);
  M.block<3, 3>(3, 3) = Vec3(m * k.x() * k.x(), m * k.y() * k.y(), m * k.z() * k.z()).asDiagonal();
  M.block<3, 3>(3, 3) -= m * Skew(rg) * Skew(rg);
  const double g = sc.environment.gravity_m_s2;
  C(3, 3) -= m * g * rg.z();  // the weight's -m g z_G (the .hst is buoyancy only)
  C(4, 4) -= m * g * rg.z();
  using CMat6 = Eigen::Matrix<std::complex<double>, 6, 6>;
  const std::complex<double> iw1(0.0, w);
  const CMat6 Z = (-w * w * (M + rad.added_mass[iw])).cast<std::complex<double>>() +
                  iw1 * rad.damping[iw].cast<std::complex<double>>() + C.cast<std::complex<double>>();
  const CVec6 x = Z.fullPivLu().solve(*X);
  const double heave_fd = std::abs(x(2)), pitch_fd = std::abs(x(4)) / kDegToRad;
  std::printf("T = %.2f s: heave %.4f m/m (frequency domain %.4f), pitch %.4f deg/m (%.4f)\n",
              kPeriod_s, heave_td, heave_fd, pitch_td, pitch_fd);
  // Heave: the members' exact hydrostatics against the linear .hst, the Cummins memory against
  // A(ω), B(ω) at one frequency, and RK4 at 0.01 s: measured 1.1 %; 10 % is the modelling band.
  constexpr double kHeaveRelTol = 0.10;
  EXPECT_NEAR(heave_td, heave_fd, kHeaveRelTol * heave_fd);
  // Pitch sits on a cancellation of the excitation moment at this period (|X5| is a tenth of its
  // value at 10.5 or 14 s), so small terms the frequency-domain model lacks (the CG's horizontal
  // offset in the restoring, the memory's truncation, the free pitch left from the start) show:
  // measured 0.23 vs 0.15 deg/m. The bound separates it from the double-counted incident pressure
  // (3.3 deg/m, 22x): twice the panel data.
  constexpr double kPitchFactor = 2.0;
  EXPECT_LE(pitch_td, kPitchFactor * pitch_fd);
}

}  // namespace
}  // namespace fps::engine
