#include "engine/io/scenario_loader.h"

#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "engine/core/error.h"
#include "engine/environment/sea_state.h"

namespace fps::engine {
namespace {

const std::string kData = std::string(FPS_SOURCE_DIR) + "/tests/data/";

// Values written in the fixtures are compared exactly: the loader must not round what it reads.
// Derived values (the buoyancy diameter) are compared to an independent evaluation at round-off.
constexpr double kDerivedTolerance = 1e-12;

std::vector<InputProblem> ProblemsOf(const std::string& text, const std::string& file = "test.yaml") {
  try {
    LoadScenarioText(text, file, "");
  } catch (const InputError& e) {
    return e.problems();
  }
  ADD_FAILURE() << "expected an InputError for:\n" << text;
  return {};
}

std::vector<InputProblem> FileProblems(const std::string& path) {
  try {
    LoadScenarioFile(path);
  } catch (const InputError& e) {
    return e.problems();
  }
  ADD_FAILURE() << "expected an InputError for " << path;
  return {};
}

const InputProblem* Find(const std::vector<InputProblem>& ps, const std::string& path) {
  for (const auto& p : ps)
    if (p.path == path) return &p;
  return nullptr;
}

std::string All(const std::vector<InputProblem>& ps) {
  std::string s;
  for (const auto& p : ps) s += "  " + p.ToString() + "\n";
  return s;
}

// A minimal valid file, with a placeholder the tests replace to inject one mistake.
std::string Minimal(const std::string& extra_line_type_keys = "", const std::string& extra_top = "") {
  return "name: t\n"
         "line_types:\n"
         "  - name: wire\n"
         "    diameter_m: 0.1\n"
         "    mass_per_length_kg_m: 40\n"
         "    EA_N: 8e8\n" +
         extra_line_type_keys +
         "lines:\n"
         "  - name: L1\n"
         "    anchor: [-50, 0, -100]\n"
         "    top: [0, 0, -5]\n"
         "    segments:\n"
         "      - {type: wire, length_m: 120, element_count: 12}\n" +
         extra_top;
}

TEST(ScenarioLoader, CompleteFileLoadsEveryValue) {
  const Scenario s = LoadScenarioFile(kData + "loader_complete.yaml");
  EXPECT_EQ(s.name, "complete");
  EXPECT_EQ(s.description, "every key given");
  EXPECT_EQ(s.file, kData + "loader_complete.yaml");
  const EnvironmentSpec& e = s.environment;
  EXPECT_EQ(e.depth_m, 500.0);
  EXPECT_EQ(e.water_density_kg_m3, 1020.5);
  EXPECT_EQ(e.gravity_m_s2, 9.80665);
  EXPECT_EQ(e.seabed.stiffness_Pa_per_m, 1.0e6);
  EXPECT_EQ(e.seabed.damping_Pa_s_per_m, 2.0e4);
  EXPECT_EQ(e.seabed.friction_coefficient, 0.5);
  EXPECT_EQ(e.seabed.friction_velocity_m_s, 0.02);
  ASSERT_EQ(e.current.size(), 3u);
  EXPECT_EQ(e.current[1].depth_m, 100.0);
  EXPECT_EQ(e.current[1].speed_m_s, 0.5);
  EXPECT_EQ(e.current[1].direction_deg, 30.0);
  EXPECT_EQ(e.current[2].direction_deg, 0.0);
  EXPECT_EQ(e.stretching, Stretching::kExtrapolation);
  ASSERT_EQ(e.waves.size(), 2u);
  EXPECT_EQ(e.waves[0].height_m, 2.0);
  EXPECT_EQ(e.waves[0].period_s, 8.0);
  EXPECT_EQ(e.waves[0].direction_deg, 10.0);
  EXPECT_EQ(e.waves[0].phase_deg, 45.0);
  EXPECT_EQ(e.waves[1].phase_deg, 0.0);

  ASSERT_EQ(s.line_types.size(), 2u);
  const LineTypeSpec& chain = s.line_types[0];
  EXPECT_EQ(chain.name, "chain");
  EXPECT_EQ(chain.diameter_m, 0.15);
  EXPECT_EQ(chain.mass_per_length_kg_m, 120.0);
  EXPECT_EQ(chain.EA_N, 7.0e8);
  EXPECT_EQ(chain.axial_damping_Ns, 1.0e7);
  EXPECT_EQ(chain.Cdn, 2.4);
  EXPECT_EQ(chain.Cdt, 1.15);
  EXPECT_EQ(chain.Can, 1.0);
  EXPECT_EQ(chain.Cat, 0.5);
  EXPECT_FALSE(chain.compression);
  EXPECT_EQ(chain.source.line, 23);
  const LineTypeSpec& rod = s.line_types[1];
  EXPECT_EQ(rod.buoyancy_diameter_m, 0.25);
  EXPECT_TRUE(rod.compression);
  EXPECT_EQ(rod.Cdn, 1.2);  // default

  ASSERT_EQ(s.lines.size(), 1u);
  const LineSpec& l = s.lines[0];
  EXPECT_EQ(l.name, "L1");
  EXPECT_EQ(l.anchor, Vec3(-800, 0, -500));
  EXPECT_EQ(l.top, Vec3(0, 0, -10));
  ASSERT_EQ(l.segments.size(), 2u);
  EXPECT_EQ(l.segments[0].type, "chain");
  EXPECT_EQ(l.segments[0].length_m, 300.0);
  EXPECT_EQ(l.segments[0].element_length_m, 10.0);
  EXPECT_EQ(l.segments[0].element_count, 0);
  EXPECT_EQ(l.segments[1].length_m, 650.5);
  EXPECT_EQ(l.segments[1].element_length_m, 0.0);
  EXPECT_EQ(l.segments[1].element_count, 40);
  EXPECT_EQ(l.segments[1].source.path, "lines[0].segments[1]");
  EXPECT_EQ(l.segments[1].source.line, 46);
  EXPECT_EQ(l.top_refinement.length_m, 50.0);
  EXPECT_EQ(l.top_refinement.element_length_m, 2.0);
  EXPECT_EQ(l.touchdown_refinement.length_m, 30.0);
  EXPECT_EQ(l.touchdown_refinement.element_length_m, 3.0);
  ASSERT_EQ(l.top_motion.sinusoids.size(), 2u);
  EXPECT_EQ(l.top_motion.sinusoids[0].dof, MotionDof::kX);
  EXPECT_EQ(l.top_motion.sinusoids[0].amplitude_m, 2.0);
  EXPECT_EQ(l.top_motion.sinusoids[0].period_s, 60.0);
  EXPECT_EQ(l.top_motion.sinusoids[0].phase_deg, 90.0);
  EXPECT_EQ(l.top_motion.sinusoids[1].dof, MotionDof::kZ);
  EXPECT_FALSE(l.top_motion.ramp);
  EXPECT_EQ(l.top_motion.table_csv, "loader_motion.csv");

  const AnalysisSpec& a = s.analysis;
  EXPECT_EQ(a.integrator.kind, IntegratorKind::kNewmark);
  EXPECT_EQ(a.integrator.alpha, -0.05);
  EXPECT_EQ(a.integrator.beta, 0.3025);
  EXPECT_EQ(a.integrator.gamma, 0.6);
  EXPECT_EQ(a.integrator.rho_inf, 0.5);
  EXPECT_EQ(a.dt_s, 0.02);
  EXPECT_EQ(a.duration_s, 60.0);
  EXPECT_EQ(a.ramp_s, 5.0);
  EXPECT_EQ(a.output_interval_s, 0.2);
  EXPECT_EQ(a.start, StartMode::kCatenary);
  EXPECT_EQ(a.newton.max_iterations, 30);
  EXPECT_EQ(a.newton.displacement_tolerance_m, 1e-7);
  EXPECT_EQ(a.newton.residual_tolerance, 1e-5);
  EXPECT_TRUE(a.newton.modified);
  EXPECT_EQ(a.newton.max_step_cuts, 3);
  EXPECT_EQ(a.statics.max_iterations, 300);
  EXPECT_EQ(a.statics.tolerance, 1e-9);
  EXPECT_EQ(a.statics.load_steps, 4);
}

TEST(ScenarioLoader, MotionTableIsReadRelativeToTheScenarioFile) {
  const Scenario s = LoadScenarioFile(kData + "loader_complete.yaml");
  const TopMotionSpec& m = s.lines[0].top_motion;
  ASSERT_EQ(m.table_t.size(), 3u);
  EXPECT_EQ(m.table_t[2], 2.5);
  EXPECT_EQ(m.table_dx[1], 0.5);
  EXPECT_EQ(m.table_dy[1], -0.1);
  EXPECT_EQ(m.table_dz[1], 0.2);
  EXPECT_TRUE(m.table_csv_resolved.ends_with("/tests/data/loader_motion.csv")) << m.table_csv_resolved;
}

TEST(ScenarioLoader, SubmergedWeightGivesBuoyancyDiameter) {
  const Scenario s = LoadScenarioFile(kData + "loader_complete.yaml");
  // m g - w = rho g pi Db^2 / 4 with the file's own rho and g.
  const double expected = std::sqrt(4.0 * (120.0 * 9.80665 - 1000.0) / (1020.5 * 9.80665 * kPi));
  EXPECT_NEAR(s.line_types[0].buoyancy_diameter_m, expected, kDerivedTolerance);

  // The taut-mooring chain: 288.0 kg/m, 2458 N/m in water, seawater 1025, g 9.81.
  const Scenario t = LoadScenarioFile(std::string(FPS_SOURCE_DIR) + "/scenarios/taut_mooring.yaml");
  const LineTypeSpec* chain = t.FindLineType("chain");
  ASSERT_NE(chain, nullptr);
  EXPECT_NEAR(chain->buoyancy_diameter_m, 0.21565387330699298, kDerivedTolerance);
}

TEST(ScenarioLoader, SubmergedWeightHeavierThanInAirIsRejected) {
  const auto ps = ProblemsOf(Minimal("    submerged_weight_N_m: 500\n"));  // m g = 392.4 N/m
  ASSERT_EQ(ps.size(), 1u) << All(ps);
  EXPECT_EQ(ps[0].path, "line_types[0].submerged_weight_N_m");
  EXPECT_NE(ps[0].message.find("not be real"), std::string::npos) << ps[0].message;
  EXPECT_EQ(ps[0].line, 7);
  const auto both = ProblemsOf(Minimal("    submerged_weight_N_m: 300\n    buoyancy_diameter_m: 0.1\n"));
  ASSERT_EQ(both.size(), 1u) << All(both);
  EXPECT_NE(both[0].message.find("not both"), std::string::npos);
}

TEST(ScenarioLoader, DefaultsAreApplied) {
  const Scenario s = LoadScenarioFile(kData + "loader_minimal.yaml");
  const Scenario d;  // the data model's defaults
  EXPECT_EQ(s.description, "");
  EXPECT_EQ(s.environment.depth_m, d.environment.depth_m);
  EXPECT_EQ(s.environment.water_density_kg_m3, 1025.0);
  EXPECT_EQ(s.environment.gravity_m_s2, 9.81);
  EXPECT_EQ(s.environment.seabed.stiffness_Pa_per_m, d.environment.seabed.stiffness_Pa_per_m);
  EXPECT_EQ(s.environment.stretching, Stretching::kWheeler);
  EXPECT_TRUE(s.environment.current.empty());
  EXPECT_TRUE(s.environment.waves.empty());
  const LineTypeSpec& t = s.line_types[0];
  EXPECT_EQ(t.buoyancy_diameter_m, t.diameter_m);  // default: the hydrodynamic diameter
  EXPECT_EQ(t.Cdn, 1.2);
  EXPECT_EQ(t.Cdt, 0.0);
  EXPECT_EQ(t.Can, 1.0);
  EXPECT_EQ(t.Cat, 0.0);
  EXPECT_EQ(t.axial_damping_Ns, 0.0);
  EXPECT_FALSE(t.compression);
  const LineSpec& l = s.lines[0];
  EXPECT_EQ(l.top_refinement.element_length_m, 0.0);
  EXPECT_EQ(l.touchdown_refinement.element_length_m, 0.0);
  EXPECT_TRUE(l.top_motion.sinusoids.empty());
  EXPECT_TRUE(l.top_motion.table_csv.empty());
  EXPECT_TRUE(l.top_motion.ramp);
  const AnalysisSpec& a = s.analysis;
  EXPECT_EQ(a.integrator.kind, IntegratorKind::kHht);
  EXPECT_EQ(a.integrator.alpha, -0.1);
  EXPECT_EQ(a.dt_s, d.analysis.dt_s);
  EXPECT_EQ(a.duration_s, d.analysis.duration_s);
  EXPECT_EQ(a.ramp_s, d.analysis.ramp_s);
  EXPECT_EQ(a.output_interval_s, d.analysis.output_interval_s);
  EXPECT_EQ(a.start, StartMode::kStatics);
  EXPECT_EQ(a.newton.max_iterations, 25);
  EXPECT_EQ(a.newton.max_step_cuts, 6);
  EXPECT_EQ(a.newton.predictor, NewtonPredictor::kConstantAcceleration);
  EXPECT_EQ(a.statics.load_steps, 10);
}

TEST(ScenarioLoader, NewtonPredictorIsReadAndWrittenBack) {
  for (const auto& [word, value] : std::vector<std::pair<std::string, NewtonPredictor>>{
           {"constant_acceleration", NewtonPredictor::kConstantAcceleration},
           {"linear_acceleration", NewtonPredictor::kLinearAcceleration},
           {"quadratic_acceleration", NewtonPredictor::kQuadraticAcceleration}}) {
    SCOPED_TRACE(word);
    const Scenario s = LoadScenarioText(Minimal("", "analysis: {newton: {predictor: " + word + "}}\n"),
                                        "p.yaml", "");
    EXPECT_EQ(s.analysis.newton.predictor, value);
    const std::string y = ExpandedScenarioYaml(s);
    EXPECT_NE(y.find("    predictor: " + word + "\n"), std::string::npos);
    EXPECT_EQ(LoadScenarioText(y, "e.yaml", "").analysis.newton.predictor, value);
  }
}

// analysis.newton.lines: the keys given replace analysis.newton's for the lines' own steps only; the
// others follow analysis.newton, also when a program changes it after loading; written back as given.
TEST(ScenarioLoader, LineNewtonOverridesOnlyTheKeysGiven) {
  const Scenario s = LoadScenarioText(
      Minimal("", "analysis: {newton: {max_step_cuts: 4, convergence_test: contraction_estimate,\n"
                  "  lines: {keep_tangent: true, predictor: quadratic_acceleration}}}\n"),
      "l.yaml", "");
  EXPECT_FALSE(s.analysis.newton.keep_tangent);
  EXPECT_EQ(s.analysis.newton.predictor, NewtonPredictor::kConstantAcceleration);
  NewtonSpec lines = LineNewton(s.analysis);
  EXPECT_TRUE(lines.keep_tangent);
  EXPECT_EQ(lines.predictor, NewtonPredictor::kQuadraticAcceleration);
  EXPECT_EQ(lines.max_step_cuts, 4);
  EXPECT_EQ(lines.convergence_test, NewtonConvergenceTest::kContractionEstimate);
  Scenario changed = s;
  changed.analysis.newton.max_step_cuts = 2;  // not overridden: the lines follow
  changed.analysis.newton.keep_tangent = false;
  lines = LineNewton(changed.analysis);
  EXPECT_EQ(lines.max_step_cuts, 2);
  EXPECT_TRUE(lines.keep_tangent);
  const std::string y = ExpandedScenarioYaml(s);
  EXPECT_NE(y.find("    lines:\n      keep_tangent: true\n      predictor: quadratic_acceleration\n"),
            std::string::npos)
      << y;
  const Scenario back = LoadScenarioText(y, "e.yaml", "");
  EXPECT_EQ(ExpandedScenarioYaml(back), y);
  // Without the mapping nothing is overridden and nothing is written.
  const Scenario plain = LoadScenarioText(Minimal(), "p.yaml", "");
  EXPECT_EQ(ExpandedScenarioYaml(plain).find("    lines:"), std::string::npos);
  EXPECT_EQ(LineNewton(plain.analysis).keep_tangent, plain.analysis.newton.keep_tangent);
}

TEST(ScenarioLoader, ExpandedYamlRoundTrips) {
  for (const std::string& path : {kData + "loader_complete.yaml", kData + "loader_minimal.yaml",
                                  std::string(FPS_SOURCE_DIR) + "/scenarios/taut_mooring.yaml"}) {
    SCOPED_TRACE(path);
    const Scenario s1 = LoadScenarioFile(path);
    const std::string y1 = ExpandedScenarioYaml(s1);
    // Loaded from another directory on purpose: the expanded file must not depend on where it lies.
    const Scenario s2 = LoadScenarioText(y1, "expanded.yaml", "/nonexistent");
    const std::string y2 = ExpandedScenarioYaml(s2);
    EXPECT_EQ(y1, y2);
    EXPECT_EQ(ScenarioHash(s1), ScenarioHash(s2));
    // Spot checks that the values, not only the text, survive bit for bit.
    EXPECT_EQ(s1.line_types[0].buoyancy_diameter_m, s2.line_types[0].buoyancy_diameter_m);
    EXPECT_EQ(s1.lines[0].top_motion.table_t, s2.lines[0].top_motion.table_t);
    EXPECT_EQ(s1.analysis.dt_s, s2.analysis.dt_s);
  }
}

TEST(ScenarioLoader, HashChangesWithAnyValue) {
  const Scenario a = LoadScenarioText(Minimal(), "a.yaml", "");
  Scenario b = a;
  EXPECT_EQ(ScenarioHash(a), ScenarioHash(b));
  b.analysis.dt_s = std::nextafter(b.analysis.dt_s, 1.0);  // one ulp: max_digits10 shows it
  EXPECT_NE(ScenarioHash(a), ScenarioHash(b));
}

TEST(ScenarioLoader, ReportsAllProblemsWithPathsAndLines) {
  const auto ps = FileProblems(kData + "loader_errors.yaml");
  ASSERT_EQ(ps.size(), 5u) << All(ps);
  struct Expect {
    std::string path;
    int line;
    std::string text;
  };
  const std::vector<Expect> expected = {
      {"environment.gravty_m_s2", 4, "did you mean 'gravity_m_s2'?"},
      {"line_types[0].EA_N", 9, "must be > 0, got -5"},
      {"line_types[1].mass_per_length_kg_m", 12, "expected a number, got 'abc'"},
      {"lines[0].segments[0].type", 19, "unknown line type 'chian'; known: chain, polyester"},
      {"lines[0].segments[1].length_m", 22, "required key missing"},
  };
  for (size_t i = 0; i < expected.size(); ++i) {
    SCOPED_TRACE(expected[i].path);
    EXPECT_EQ(ps[i].path, expected[i].path);  // sorted in reading order
    EXPECT_EQ(ps[i].line, expected[i].line);
    EXPECT_NE(ps[i].message.find(expected[i].text), std::string::npos) << ps[i].message;
    EXPECT_EQ(ps[i].file, kData + "loader_errors.yaml");
  }
}

TEST(ScenarioLoader, UnknownKeySuggestsTheClosestKnownOne) {
  auto ps = ProblemsOf(Minimal("    EAN: 1\n"));
  ASSERT_EQ(ps.size(), 1u) << All(ps);
  EXPECT_EQ(ps[0].path, "line_types[0].EAN");
  EXPECT_EQ(ps[0].message, "unknown key 'EAN'; did you mean 'EA_N'?");
  ps = ProblemsOf(Minimal("", "zzzzzz: 1\n"));
  ASSERT_EQ(ps.size(), 1u) << All(ps);
  EXPECT_NE(ps[0].message.find("known keys: name, description"), std::string::npos) << ps[0].message;
}

TEST(ScenarioLoader, RangeAndCrossChecks) {
  struct Case {
    std::string text;
    std::string path;
    std::string message_part;
  };
  const std::vector<Case> cases = {
      {Minimal("", "environment: {depth_m: 0}\n"), "environment.depth_m", "must be > 0"},
      {Minimal("    Cdn: -1\n"), "line_types[0].Cdn", "must be >= 0, got -1"},
      {Minimal("    compression: yes\n"), "line_types[0].compression", "expected true or false"},
      {Minimal("", "analysis: {integrator: {type: hht, alpha: -0.5}}\n"), "analysis.integrator.alpha",
       "in [-1/3, 0]"},
      {Minimal("", "analysis: {integrator: {type: wbz, alpha: 0.1}}\n"), "analysis.integrator.alpha",
       "in [-1, 0]"},
      {Minimal("", "analysis: {integrator: {type: newmark, gamma: 0.4}}\n"), "analysis.integrator.gamma",
       ">= 0.5"},
      {Minimal("", "analysis: {integrator: {type: generalized-alpha, rho_inf: 1.5}}\n"),
       "analysis.integrator.rho_inf", "in [0, 1]"},
      {Minimal("", "analysis: {integrator: {type: hhtt}}\n"), "analysis.integrator.type", "did you mean 'hht'"},
      {Minimal("", "analysis: {dt_s: 0.1, output_interval_s: 0.05}\n"), "analysis.output_interval_s",
       "must be >= dt_s"},
      {Minimal("", "analysis: {ramp_s: -1}\n"), "analysis.ramp_s", "must be >= 0"},
      {Minimal("", "analysis: {newton: {max_iterations: 2.5}}\n"), "analysis.newton.max_iterations",
       "expected an integer, got '2.5'"},
      {Minimal("", "analysis: {newton: {predictor: linear_acceleraton}}\n"), "analysis.newton.predictor",
       "did you mean 'linear_acceleration'"},
      {Minimal("", "analysis: {newton: {lines: {max_step_cuts: -1}}}\n"), "analysis.newton.lines.max_step_cuts",
       ">= 0"},
      {Minimal("", "analysis: {newton: {lines: {keep_tangnt: true}}}\n"), "analysis.newton.lines.keep_tangnt",
       "keep_tangent"},
      {Minimal("", "analysis: {newton: {reuse_contraction: 0, lines: {keep_tangent: true}}}\n"),
       "analysis.newton.lines.keep_tangent", "needs reuse_contraction > 0"},
      {Minimal("", "environment: {depth_m: 50}\n"), "lines[0].anchor", "below the seabed"},
      {Minimal("", "environment: {current: [{depth_m: 10, speed_m_s: 1}, {depth_m: 5, speed_m_s: 0}]}\n"),
       "environment.current[1].depth_m", "strictly increasing"},
      {Minimal("", "environment: {current: [{depth_m: 150, speed_m_s: 1}]}\n"),
       "environment.current[0].depth_m", "water depth"},
      {Minimal("", "environment: {waves: {stretching: wheeler, components: [{height_m: 1}]}}\n"),
       "environment.waves.components[0].period_s", "required key missing"},
      {Minimal("    EA_N: 1\n"), "line_types[0].EA_N", "duplicate key"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.text);
    const auto ps = ProblemsOf(c.text);
    ASSERT_EQ(ps.size(), 1u) << All(ps);
    EXPECT_EQ(ps[0].path, c.path);
    EXPECT_NE(ps[0].message.find(c.message_part), std::string::npos) << ps[0].message;
    EXPECT_GT(ps[0].line, 0);
  }
}

TEST(ScenarioLoader, LineGeometryAndNamesAreChecked) {
  const std::string text =
      "name: t\n"
      "line_types:\n"
      "  - {name: wire, diameter_m: 0.1, mass_per_length_kg_m: 40, EA_N: 8e8}\n"
      "  - {name: wire, diameter_m: 0.1, mass_per_length_kg_m: 40, EA_N: 8e8}\n"
      "lines:\n"
      "  - name: A\n"
      "    anchor: [0, 0, -10]\n"
      "    top: [0, 0, -10]\n"
      "    segments: []\n"
      "  - name: A\n"
      "    anchor: [0, 0, -10]\n"
      "    top: [0, 0, 3]\n"
      "    segments:\n"
      "      - {type: wire, length_m: 10, element_length_m: 1, element_count: 10}\n"
      "      - {type: wire, length_m: 10}\n";
  const auto ps = ProblemsOf(text);
  EXPECT_EQ(ps.size(), 7u) << All(ps);
  const InputProblem* p = Find(ps, "line_types[1].name");
  ASSERT_NE(p, nullptr) << All(ps);
  EXPECT_NE(p->message.find("duplicate line type name 'wire'"), std::string::npos);
  ASSERT_NE(Find(ps, "lines[0].top"), nullptr) << All(ps);
  EXPECT_NE(Find(ps, "lines[0].top")->message.find("same point"), std::string::npos);
  ASSERT_NE(Find(ps, "lines[0].segments"), nullptr);
  EXPECT_NE(Find(ps, "lines[0].segments")->message.find("at least one segment"), std::string::npos);
  ASSERT_NE(Find(ps, "lines[1].name"), nullptr);
  ASSERT_NE(Find(ps, "lines[1].top"), nullptr);
  EXPECT_NE(Find(ps, "lines[1].top")->message.find("above the mean water surface"), std::string::npos);
  ASSERT_NE(Find(ps, "lines[1].segments[0].element_count"), nullptr);
  ASSERT_NE(Find(ps, "lines[1].segments[1]"), nullptr);
  EXPECT_EQ(Find(ps, "lines[1].segments[1]")->line, 15);
}

TEST(ScenarioLoader, MissingNameAndEmptyFile) {
  auto ps = ProblemsOf("");
  ASSERT_EQ(ps.size(), 1u) << All(ps);
  EXPECT_EQ(ps[0].path, "name");
  EXPECT_EQ(ps[0].message, "required key missing");
  ps = ProblemsOf("- just\n- a list\n");
  ASSERT_GE(ps.size(), 1u);
  EXPECT_NE(ps[0].message.find("expected a mapping"), std::string::npos) << All(ps);
}

TEST(ScenarioLoader, YamlSyntaxErrorReportsFileAndLine) {
  const auto ps = FileProblems(kData + "loader_syntax_error.yaml");
  ASSERT_EQ(ps.size(), 1u) << All(ps);
  EXPECT_EQ(ps[0].file, kData + "loader_syntax_error.yaml");
  EXPECT_NE(ps[0].message.find("YAML syntax error"), std::string::npos);
  // The unclosed flow mapping opens on line 4; yaml-cpp notices it at or after that line.
  EXPECT_GE(ps[0].line, 4);
  EXPECT_LE(ps[0].line, 6);
  EXPECT_NE(ps[0].ToString().find("loader_syntax_error.yaml:"), std::string::npos);
}

TEST(ScenarioLoader, MissingFile) {
  const auto ps = FileProblems(kData + "no_such_file.yaml");
  ASSERT_EQ(ps.size(), 1u);
  EXPECT_EQ(ps[0].file, kData + "no_such_file.yaml");
  EXPECT_NE(ps[0].message.find("not found"), std::string::npos);
}

TEST(ScenarioLoader, BadCsvRowsReportCsvFileAndLine) {
  const auto ps = FileProblems(kData + "loader_bad_csv.yaml");
  ASSERT_EQ(ps.size(), 3u) << All(ps);
  const std::string csv = kData + "loader_motion_bad.csv";
  for (const auto& p : ps) {
    EXPECT_EQ(p.path, "lines[0].top_motion.table_csv");
    EXPECT_EQ(p.file, csv);
  }
  EXPECT_EQ(ps[0].line, 3);
  EXPECT_NE(ps[0].message.find("expected a number, got 'abc'"), std::string::npos);
  EXPECT_EQ(ps[1].line, 4);
  EXPECT_NE(ps[1].message.find("strictly increasing"), std::string::npos);
  EXPECT_EQ(ps[2].line, 5);
  EXPECT_NE(ps[2].message.find("expected 4 values"), std::string::npos);
  EXPECT_NE(ps[0].ToString().find("loader_motion_bad.csv:3"), std::string::npos);
}

TEST(ScenarioLoader, MissingCsvIsReportedAtTheKey) {
  const auto ps = ProblemsOf(Minimal("", "    top_motion: {table_csv: nothere.csv}\n"));
  ASSERT_EQ(ps.size(), 1u) << All(ps);
  EXPECT_EQ(ps[0].path, "lines[0].top_motion.table_csv");
  EXPECT_EQ(ps[0].line, 13);
  EXPECT_NE(ps[0].message.find("cannot open"), std::string::npos);
}

TEST(ScenarioLoader, TautMooringScenarioMatchesTheCase) {
  const Scenario s = LoadScenarioFile(std::string(FPS_SOURCE_DIR) + "/scenarios/taut_mooring.yaml");
  EXPECT_EQ(s.environment.depth_m, 1800.0);
  ASSERT_EQ(s.lines.size(), 1u);
  const LineSpec& l = s.lines[0];
  EXPECT_EQ(l.anchor, Vec3(-2280, 0, -1800));
  EXPECT_EQ(l.top, Vec3(0, 0, -20));
  ASSERT_EQ(l.segments.size(), 3u);
  EXPECT_EQ(l.segments[0].type, "chain");
  EXPECT_EQ(l.segments[1].type, "polyester");
  EXPECT_EQ(l.segments[1].length_m, 2500.0);
  EXPECT_EQ(l.segments[2].type, "chain");
  EXPECT_EQ(s.analysis.integrator.kind, IntegratorKind::kHht);
  EXPECT_EQ(s.analysis.integrator.alpha, -0.1);
  EXPECT_EQ(s.analysis.duration_s, 300.0);
  EXPECT_EQ(l.top_motion.sinusoids.size(), 2u);
}

}  // namespace
}  // namespace fps::engine

// ---- Environment: sea states, spreading, current reference, wind (issue 3) ----------------------

namespace fps::engine {
namespace {

TEST(ScenarioLoaderEnvironment, ReadsSeaStatesCurrentMapFormAndWind) {
  const Scenario s = LoadScenarioFile(kData + "loader_env_complete.yaml");
  const EnvironmentSpec& e = s.environment;
  EXPECT_EQ(e.current_reference, CurrentReference::kMeanLevel);
  ASSERT_EQ(e.current.size(), 2u);
  EXPECT_EQ(e.current[0].speed_m_s, 1.23);
  EXPECT_EQ(e.stretching, Stretching::kVertical);
  ASSERT_EQ(e.waves.size(), 1u);
  ASSERT_EQ(e.spectra.size(), 5u);
  const SeaStateSpec& j = e.spectra[0];
  EXPECT_EQ(j.type, SpectrumType::kJonswap);
  EXPECT_EQ(j.Hs_m, 7.16);
  EXPECT_EQ(j.Tp_s, 14.78);
  EXPECT_EQ(j.gamma, 2.5);
  EXPECT_EQ(j.sigma_a, 0.06);
  EXPECT_EQ(j.sigma_b, 0.1);
  EXPECT_EQ(j.direction_deg, 10.0);
  EXPECT_EQ(j.directions, 7);
  EXPECT_EQ(j.spreading_s, 12.5);
  EXPECT_EQ(j.components, 150);
  EXPECT_EQ(j.omega_min_rad_s, 0.2);
  EXPECT_EQ(j.omega_max_rad_s, 2.5);
  EXPECT_EQ(j.discretisation, Discretisation::kRandomisedFrequency);
  EXPECT_EQ(j.seed, 18446744073709551615ull);  // the whole uint64 range
  // Defaults: seed = position in the list, automatic range resolved by ResolveOmegaRange.
  const SeaStateSpec& pm = e.spectra[1];
  EXPECT_EQ(pm.type, SpectrumType::kPiersonMoskowitz);
  EXPECT_EQ(pm.seed, 1u);
  EXPECT_EQ(pm.directions, 1);
  EXPECT_EQ(pm.components, SeaStateSpec{}.components);
  EXPECT_EQ(pm.discretisation, Discretisation::kEqualPeriod);
  SeaStateSpec unresolved = pm;
  unresolved.omega_min_rad_s = unresolved.omega_max_rad_s = 0.0;
  EXPECT_EQ(pm.omega_min_rad_s, ResolveOmegaRange(unresolved).first);
  EXPECT_EQ(pm.omega_max_rad_s, ResolveOmegaRange(unresolved).second);
  const SeaStateSpec& oh = e.spectra[2];
  EXPECT_EQ(oh.lambda, 3.0);
  EXPECT_EQ(oh.Hs2_m, 4.0);
  EXPECT_EQ(oh.Tp2_s, 8.0);
  EXPECT_EQ(oh.lambda2, 1.2);
  EXPECT_EQ(oh.discretisation, Discretisation::kEqualEnergy);
  const SeaStateSpec& csv = e.spectra[3];
  EXPECT_EQ(csv.csv, "loader_env_spectrum.csv");
  EXPECT_EQ(csv.table_omega_rad_s, (std::vector<double>{0.2, 0.4, 0.6, 1.0, 1.6}));
  EXPECT_EQ(csv.table_S_m2_s_rad, (std::vector<double>{0.0, 1.5, 3.0, 0.8, 0.0}));
  EXPECT_EQ(csv.omega_min_rad_s, 0.2);
  EXPECT_EQ(csv.omega_max_rad_s, 1.6);
  const SeaStateSpec& inl = e.spectra[4];
  EXPECT_EQ(inl.table_omega_rad_s, (std::vector<double>{0.3, 0.5, 1.0, 2.0}));
  EXPECT_EQ(inl.table_S_m2_s_rad, (std::vector<double>{0.0, 2.0, 0.5, 0.0}));
  const WindSpec& w = e.wind;
  EXPECT_EQ(w.speed_m_s, 30.0);
  EXPECT_EQ(w.direction_deg, 45.0);
  EXPECT_EQ(w.profile, WindProfile::kLogarithmic);
  EXPECT_EQ(w.power_law_exponent, 0.11);
  EXPECT_EQ(w.roughness_length_m, 0.001);
  EXPECT_EQ(w.air_density_kg_m3, 1.2);
  EXPECT_EQ(w.gust, GustSpectrum::kApi);
  EXPECT_EQ(w.api_a, 0.05);
  EXPECT_EQ(w.gust_components, 128);
  EXPECT_EQ(w.gust_f_min_hz, 0.002);
  EXPECT_EQ(w.gust_f_max_hz, 0.5);
  EXPECT_EQ(w.seed, 99u);
  // The list form of environment.current keeps its meaning with the paper's default reference.
  const Scenario m = LoadScenarioFile(kData + "loader_complete.yaml");
  EXPECT_EQ(m.environment.current_reference, CurrentReference::kInstantaneousSurface);
  EXPECT_EQ(m.environment.current.size(), 3u);
  EXPECT_TRUE(m.environment.spectra.empty());
  EXPECT_EQ(m.environment.wind.speed_m_s, 0.0);
}

TEST(ScenarioLoaderEnvironment, ExpandedYamlRoundTripsAndRealisesTheSameSea) {
  const Scenario s1 = LoadScenarioFile(kData + "loader_env_complete.yaml");
  const std::string y1 = ExpandedScenarioYaml(s1);
  const Scenario s2 = LoadScenarioText(y1, "expanded.yaml", "/nonexistent");  // the table is inline
  EXPECT_EQ(y1, ExpandedScenarioYaml(s2));
  EXPECT_EQ(ScenarioHash(s1), ScenarioHash(s2));
  EXPECT_EQ(s1.environment.spectra[3].table_S_m2_s_rad, s2.environment.spectra[3].table_S_m2_s_rad);
  EXPECT_EQ(s2.environment.spectra[3].csv, "");  // written inline: the expanded file stands alone
  EXPECT_EQ(s1.environment.spectra[0].seed, s2.environment.spectra[0].seed);
  const auto c1 = EnvironmentWaveComponents(s1.environment), c2 = EnvironmentWaveComponents(s2.environment);
  ASSERT_EQ(c1.size(), c2.size());
  for (std::size_t i = 0; i < c1.size(); ++i) {
    EXPECT_EQ(c1[i].height_m, c2[i].height_m);
    EXPECT_EQ(c1[i].period_s, c2[i].period_s);
    EXPECT_EQ(c1[i].phase_deg, c2[i].phase_deg);
    EXPECT_EQ(c1[i].direction_deg, c2[i].direction_deg);
  }
}

TEST(ScenarioLoaderEnvironment, HashCoversSeedsTablesAndWind) {
  const Scenario a = LoadScenarioFile(kData + "loader_env_complete.yaml");
  Scenario b = a;
  b.environment.spectra[1].seed = ReplicateSeed(b.environment.spectra[1].seed, 1);
  EXPECT_NE(ScenarioHash(a), ScenarioHash(b));
  b = a;
  b.environment.spectra[3].table_S_m2_s_rad[2] = std::nextafter(3.0, 4.0);
  EXPECT_NE(ScenarioHash(a), ScenarioHash(b));
  b = a;
  b.environment.wind.seed += 1;
  EXPECT_NE(ScenarioHash(a), ScenarioHash(b));
  b = a;
  b.environment.current_reference = CurrentReference::kInstantaneousSurface;
  EXPECT_NE(ScenarioHash(a), ScenarioHash(b));
}

TEST(ScenarioLoaderEnvironment, ReportsEveryProblemWithPathAndLine) {
  const auto ps = FileProblems(kData + "loader_env_errors.yaml");
  struct Expect {
    std::string path;
    int line;
    std::string text;
    std::string file;  // "" = the scenario
  };
  const std::string bad_csv = kData + "loader_env_bad_spectrum.csv";
  const std::vector<Expect> expected = {
      {"environment.current.reference", 4, "did you mean 'instantaneous_surface'?", ""},
      {"environment.waves.spectra[0].type", 8, "did you mean 'jonswap'?", ""},
      {"environment.waves.spectra[1].gamma", 9, "not used by type pierson_moskowitz", ""},
      {"environment.waves.spectra[2].spreading_s", 10, "required key missing", ""},
      {"environment.waves.spectra[3].seed", 11, "expected a whole number in [0, 18446744073709551615], got '-1'", ""},
      {"environment.waves.spectra[5].omega_max_rad_s", 13, "the frequency range is empty", ""},
      {"environment.waves.spectra[6].Tp2_s", 14, "required key missing", ""},
      {"environment.wind.api_a", 15, "must be in [0.01, 0.1], got 0.5", ""},
      {"environment.waves.spectra[4].csv", 3, "column 2: expected a number, got 'abc'", bad_csv},
      {"environment.waves.spectra[4].csv", 4, "strictly increasing: 0.10000000000000001 follows 0.20000000000000001", bad_csv},
      {"environment.waves.spectra[4].csv", 5, "S_m2_s_rad must be >= 0, got -2", bad_csv},
  };
  ASSERT_EQ(ps.size(), expected.size()) << All(ps);
  for (size_t i = 0; i < expected.size(); ++i) {
    SCOPED_TRACE(expected[i].path);
    EXPECT_EQ(ps[i].path, expected[i].path);
    EXPECT_EQ(ps[i].line, expected[i].line);
    EXPECT_NE(ps[i].message.find(expected[i].text), std::string::npos) << ps[i].message;
    EXPECT_EQ(ps[i].file, expected[i].file.empty() ? kData + "loader_env_errors.yaml" : expected[i].file);
  }
}

TEST(ScenarioLoaderEnvironment, TypeSpecificRules) {
  struct Case {
    std::string env;
    std::string path;
    std::string message_part;
  };
  const std::vector<Case> cases = {
      {"{waves: {spectra: [{type: table, Hs_m: 2, table: [[0.1, 1], [0.2, 1]]}]}}",
       "environment.waves.spectra[0].Hs_m", "not used by type table"},
      {"{waves: {spectra: [{type: table}]}}", "environment.waves.spectra[0]", "needs csv or table"},
      {"{waves: {spectra: [{type: table, table: [[0.1, 0], [0.2, 0]]}]}}", "environment.waves.spectra[0]",
       "no energy"},
      {"{waves: {spectra: [{type: table, table: [[0.1, 1]]}]}}", "environment.waves.spectra[0].table",
       "at least 2 rows"},
      {"{waves: {spectra: [{type: table, table: [[0.1, 1], [0.3]]}]}}", "environment.waves.spectra[0].table[1]",
       "expected [omega_rad_s, S_m2_s_rad]"},
      {"{waves: {spectra: [{type: jonswap, Hs_m: 2, Tp_s: 8, spreading_s: 4}]}}",
       "environment.waves.spectra[0].spreading_s", "not used with directions: 1"},
      {"{waves: {spectra: [{type: jonswap, Hs_m: 2, Tp_s: 8, gamma: 0.5}]}}", "environment.waves.spectra[0].gamma",
       "must be >= 1"},
      {"{waves: {spectra: [{type: jonswap, Hs_m: 2, Tp_s: 8, discretisation: equal}]}}",
       "environment.waves.spectra[0].discretisation", "must be one of equal_period, randomised_frequency, equal_energy"},
      {"{waves: {spectra: [{type: jonswap, Hs_m: 2, Tp_s: 8, seed: 18446744073709551616}]}}",
       "environment.waves.spectra[0].seed", "expected a whole number"},
      {"{wind: {gust_f_min_hz: 1.0, gust_f_max_hz: 0.5}}", "environment.wind.gust_f_max_hz", "must be > gust_f_min_hz"},
      {"{wind: {gust: apii}}", "environment.wind.gust", "did you mean 'api'?"},
      {"{current: {reference: mean_level, profile: [{depth_m: 10, speed_m_s: 1}, {depth_m: 5, speed_m_s: 0}]}}",
       "environment.current.profile[1].depth_m", "strictly increasing"},
      {"{current: {profile: [], refrence: mean_level}}", "environment.current.refrence", "did you mean 'reference'?"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.env);
    const auto ps = ProblemsOf(Minimal("", "environment: " + c.env + "\n"));
    ASSERT_EQ(ps.size(), 1u) << All(ps);
    EXPECT_EQ(ps[0].path, c.path);
    EXPECT_NE(ps[0].message.find(c.message_part), std::string::npos) << ps[0].message;
  }
}

}  // namespace
}  // namespace fps::engine

// ---- Sea states given by their mean or zero-crossing period (ISSC) --------------------------------

namespace fps::engine {
namespace {

std::string SeaScenario(const std::string& sea_keys) {
  return "name: periods\nenvironment:\n  depth_m: 200\n  waves:\n    spectra:\n      - {" + sea_keys +
         "}\nline_types:\n  - {name: w, diameter_m: 0.1, mass_per_length_kg_m: 20, EA_N: 1.0e8}\n"
         "lines:\n  - name: l\n    anchor: [-300, 0, -200]\n    top: [0, 0, -10]\n"
         "    segments: [{type: w, length_m: 400, element_count: 20}]\n";
}

TEST(ScenarioLoaderEnvironment, IsscAndJonswapAcceptT1OrTzInsteadOfTp) {
  const Scenario issc = LoadScenarioText(SeaScenario("type: issc, Hs_m: 4, T1_s: 8"), "issc.yaml", ".");
  const SeaStateSpec& a = issc.environment.spectra.at(0);
  EXPECT_EQ(a.type, SpectrumType::kPiersonMoskowitz);
  EXPECT_DOUBLE_EQ(a.Tp_s, 8.0 / PeriodToPeakRatio(a, SeaPeriod::kMean));
  EXPECT_NEAR(a.Tp_s, 8.0 * 1.2957, 1e-3);  // ISSC: Tp = 1.2957 T1
  const Scenario j = LoadScenarioText(SeaScenario("type: jonswap, Hs_m: 4, Tz_s: 8, gamma: 5"), "j.yaml", ".");
  const SeaStateSpec& b = j.environment.spectra.at(0);
  EXPECT_DOUBLE_EQ(b.Tp_s, 8.0 / PeriodToPeakRatio(b, SeaPeriod::kZeroCrossing));
  // The expanded file carries the resolved Tp only and reloads to the same sea.
  const Scenario again = LoadScenarioText(ExpandedScenarioYaml(j), "e.yaml", ".");
  EXPECT_EQ(again.environment.spectra.at(0).Tp_s, b.Tp_s);
}

TEST(ScenarioLoaderEnvironment, PeriodKeysAreExclusiveAndRequired) {
  for (const char* keys : {"type: jonswap, Hs_m: 4, Tp_s: 9, T1_s: 7", "type: pierson_moskowitz, Hs_m: 4",
                           "type: ochi_hubble, Hs_m: 4, Tp_s: 9, Tz_s: 7"}) {
    try {
      LoadScenarioText(SeaScenario(keys), "bad.yaml", ".");
      ADD_FAILURE() << "accepted: " << keys;
    } catch (const InputError& e) {
      ASSERT_FALSE(e.problems().empty()) << keys;
      EXPECT_EQ(e.problems()[0].path, "environment.waves.spectra[0]" + std::string(
                                          std::string(keys).find("ochi") != std::string::npos ? ".Tz_s" : ""))
          << keys << ": " << e.what();
    }
  }
}

}  // namespace
}  // namespace fps::engine
