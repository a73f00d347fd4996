#include "engine/io/scenario_loader.h"

#include "engine/io/hull_loader.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "engine/environment/sea_state.h"
#include "engine/environment/wind.h"
#include "engine/io/csv_table.h"
#include "engine/io/yaml_reader.h"

namespace fps::engine {

bool IsStepMultiple(double interval_s, double dt_s) {
  constexpr double kMultipleTolerance = 1e-9;
  const double ratio = interval_s / dt_s;
  const double n = std::round(ratio);
  return n >= 1.0 && std::abs(ratio - n) <= kMultipleTolerance * ratio;
}

namespace {

namespace fs = std::filesystem;

// Geometric tolerance for "on the seabed" / "at the surface": positions are typed by hand, so a
// fairlead written as z = -1800.0000001 on an 1800 m seabed is meant to be on it.
constexpr double kPositionTolerance_m = 1e-6;
// Above 1 % the depth cut-off would drop kinematics an engineer would see in the loads; a larger
// value is far more likely a typo (a percentage) than an intent.
constexpr double kMaxKinematicsTolerance = 1e-2;
// Reusing a tangent whose iterations contract by only half each time is slower than refreshing it.
constexpr double kMaxReuseContraction = 0.5;
// A bad CSV is usually bad throughout (wrong delimiter, wrong columns): the first few rows say it.

const std::vector<std::pair<std::string, Stretching>> kStretchings = {
    {"vertical", Stretching::kVertical},
    {"wheeler", Stretching::kWheeler},
    {"extrapolation", Stretching::kExtrapolation}};
const std::vector<std::pair<std::string, CurrentReference>> kCurrentReferences = {
    {"instantaneous_surface", CurrentReference::kInstantaneousSurface},
    {"mean_level", CurrentReference::kMeanLevel}};
const std::vector<std::pair<std::string, SpectrumType>> kSpectrumTypes = {
    {"jonswap", SpectrumType::kJonswap},
    {"pierson_moskowitz", SpectrumType::kPiersonMoskowitz},
    {"issc", SpectrumType::kPiersonMoskowitz},           // ISSC/ITTC = PM given Hs and T1
    {"bretschneider", SpectrumType::kPiersonMoskowitz},  // the same two-parameter shape
    {"ochi_hubble", SpectrumType::kOchiHubble},
    {"table", SpectrumType::kTable}};
const std::vector<std::pair<std::string, Discretisation>> kDiscretisations = {
    {"equal_period", Discretisation::kEqualPeriod},
    {"randomised_frequency", Discretisation::kRandomisedFrequency},
    {"equal_energy", Discretisation::kEqualEnergy}};
const std::vector<std::pair<std::string, WindProfile>> kWindProfiles = {
    {"power_law", WindProfile::kPowerLaw}, {"logarithmic", WindProfile::kLogarithmic},
    {"uniform", WindProfile::kUniform}};
const std::vector<std::pair<std::string, GustSpectrum>> kGustSpectra = {
    {"none", GustSpectrum::kNone}, {"api", GustSpectrum::kApi}, {"npd", GustSpectrum::kNpd}};
const std::vector<std::pair<std::string, MotionDof>> kDofs = {
    {"x", MotionDof::kX}, {"y", MotionDof::kY}, {"z", MotionDof::kZ}};
const std::vector<std::pair<std::string, IntegratorKind>> kIntegrators = {
    {"newmark", IntegratorKind::kNewmark},
    {"hht", IntegratorKind::kHht},
    {"wbz", IntegratorKind::kWbz},
    {"generalized-alpha", IntegratorKind::kGeneralizedAlpha}};
const std::vector<std::pair<std::string, LineElementKind>> kLineElements = {
    {"truss", LineElementKind::kTruss}, {"frame", LineElementKind::kFrame}};
const std::vector<std::pair<std::string, LineEndKind>> kLineEnds = {
    {"pinned", LineEndKind::kPinned}, {"clamped", LineEndKind::kClamped}};
const std::vector<std::pair<std::string, StartMode>> kStarts = {
    {"statics", StartMode::kStatics}, {"catenary", StartMode::kCatenary}};
const std::vector<std::pair<std::string, NewtonConvergenceTest>> kConvergenceTests = {
    {"increment", NewtonConvergenceTest::kIncrement},
    {"contraction_estimate", NewtonConvergenceTest::kContractionEstimate}};
const std::vector<std::pair<std::string, NewtonPredictor>> kPredictors = {
    {"constant_acceleration", NewtonPredictor::kConstantAcceleration},
    {"linear_acceleration", NewtonPredictor::kLinearAcceleration},
    {"quadratic_acceleration", NewtonPredictor::kQuadraticAcceleration}};

template <class E>
std::string WordOf(E value, const std::vector<std::pair<std::string, E>>& choices) {
  for (const auto& [word, v] : choices)
    if (v == value) return word;
  FPS_DEMAND(false, "enum value without a YAML word");
  return {};
}

std::string Index(const std::string& path, size_t i) { return path + "[" + std::to_string(i) + "]"; }

std::string Num(double v) {
  // max_digits10 (17) significant digits: the text parses back to the same double, bit for bit.
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// The sink's "valid" flag for a value read with a default: absent is valid (the default is).
bool ValidOrAbsent(MapReader& m, const std::string& key, bool read) { return read || !m.Has(key); }

class Loader {
 public:
  Loader(ProblemSink& sink, std::string base_dir) : sink_(sink), base_dir_(std::move(base_dir)) {}

  Scenario Load(const YAML::Node& root) {
    MapReader r(sink_, root, "");
    r.ReadString("name", s_.name, Need::kRequired);
    r.ReadString("description", s_.description);
    LoadEnvironment(r.Child("environment"));
    // Line types before lines (segments refer to them); environment before line types (density and
    // gravity convert a submerged weight into a buoyancy diameter).
    LoadLineTypes(r.Child("line_types"));
    LoadLines(r.Child("lines"));
    LoadHullSection(sink_, r.Child("hull"), s_.environment, base_dir_, s_.hull);
    LoadAnalysis(r.Child("analysis"));
    CheckKinematicsInterval();
    CheckKinematicsIntervalMax();
    r.Finish();
    CheckHullAndCoupling(sink_, s_);
    return std::move(s_);
  }

 private:
  void LoadEnvironment(const YAML::Node& node) {
    EnvironmentSpec& env = s_.environment;
    MapReader e(sink_, node, "environment");
    depth_ok_ = ValidOrAbsent(e, "depth_m", e.ReadDouble("depth_m", env.depth_m, Need::kOptional, Range::Positive()));
    density_ok_ = ValidOrAbsent(e, "water_density_kg_m3",
                                e.ReadDouble("water_density_kg_m3", env.water_density_kg_m3,
                                             Need::kOptional, Range::Positive()));
    gravity_ok_ = ValidOrAbsent(
        e, "gravity_m_s2", e.ReadDouble("gravity_m_s2", env.gravity_m_s2, Need::kOptional, Range::Positive()));

    {
      MapReader b(sink_, e.Child("seabed"), "environment.seabed");
      SeabedSpec& sb = env.seabed;
      b.ReadDouble("stiffness_Pa_per_m", sb.stiffness_Pa_per_m, Need::kOptional, Range::Positive());
      b.ReadDouble("damping_Pa_s_per_m", sb.damping_Pa_s_per_m, Need::kOptional, Range::NonNegative());
      b.ReadDouble("friction_coefficient", sb.friction_coefficient, Need::kOptional, Range::NonNegative());
      b.ReadDouble("friction_velocity_m_s", sb.friction_velocity_m_s, Need::kOptional, Range::Positive());
      b.ReadDouble("smoothing_fraction", sb.smoothing_fraction, Need::kOptional, Range::NonNegative());
      b.Finish();
    }

    // environment.current is either the list of rows, or {reference:, profile: [rows]}.
    // (YAML::Node's operator= writes into the node it refers to; reset() rebinds.)
    const YAML::Node current_node = e.Child("current");
    YAML::Node current;
    current.reset(current_node);
    std::string rows_path = "environment.current";
    if (current_node.IsMap()) {
      MapReader cm(sink_, current_node, rows_path);
      cm.ReadChoice("reference", env.current_reference, kCurrentReferences);
      current.reset(cm.Child("profile"));
      rows_path = cm.PathOf("profile");
      cm.Finish();
    }
    if (ExpectSequence(sink_, current, rows_path)) {
      double prev_depth = -1.0;
      bool prev_ok = false;
      for (size_t i = 0; i < current.size(); ++i) {
        const std::string path = Index(rows_path, i);
        MapReader c(sink_, current[i], path);
        CurrentRow row;
        const bool d_ok = c.ReadDouble("depth_m", row.depth_m, Need::kRequired, Range::NonNegative());
        c.ReadDouble("speed_m_s", row.speed_m_s, Need::kRequired, Range::NonNegative());
        c.ReadDouble("direction_deg", row.direction_deg);
        c.Finish();
        if (d_ok) {
          if (depth_ok_ && row.depth_m > env.depth_m + kPositionTolerance_m)
            sink_.Add(c.PathOf("depth_m"), c.MarkOf("depth_m"),
                      "must be <= the water depth " + Num(env.depth_m) + ", got " + Num(row.depth_m));
          if (prev_ok && row.depth_m <= prev_depth)
            sink_.Add(c.PathOf("depth_m"), c.MarkOf("depth_m"),
                      "current depths must be strictly increasing: " + Num(row.depth_m) +
                          " follows " + Num(prev_depth));
          prev_depth = row.depth_m;
        }
        prev_ok = d_ok;
        env.current.push_back(row);
      }
    }

    {
      MapReader w(sink_, e.Child("waves"), "environment.waves");
      w.ReadChoice("stretching", env.stretching, kStretchings);
      w.ReadDouble("kinematics_tolerance", env.kinematics_tolerance, Need::kOptional,
                   Range::Closed(0.0, kMaxKinematicsTolerance, "in [0, 0.01]"));
      interval_ok_ = w.ReadDouble("kinematics_interval_s", env.kinematics_interval_s, Need::kOptional,
                                  Range::NonNegative());
      interval_mark_ = w.MarkOf("kinematics_interval_s");
      interval_max_ok_ = w.ReadDouble("kinematics_interval_max_s", env.kinematics_interval_max_s,
                                      Need::kOptional, Range::Positive());
      interval_max_mark_ = w.MarkOf("kinematics_interval_max_s");
      const YAML::Node comps = w.Child("components");
      if (ExpectSequence(sink_, comps, w.PathOf("components"))) {
        for (size_t i = 0; i < comps.size(); ++i) {
          MapReader c(sink_, comps[i], Index(w.PathOf("components"), i));
          WaveComponentSpec wc;
          c.ReadDouble("height_m", wc.height_m, Need::kRequired, Range::Positive());
          c.ReadDouble("period_s", wc.period_s, Need::kRequired, Range::Positive());
          c.ReadDouble("direction_deg", wc.direction_deg);
          c.ReadDouble("phase_deg", wc.phase_deg);
          c.Finish();
          env.waves.push_back(wc);
        }
      }
      const YAML::Node seas = w.Child("spectra");
      if (ExpectSequence(sink_, seas, w.PathOf("spectra")))
        for (size_t i = 0; i < seas.size(); ++i)
          env.spectra.push_back(LoadSeaState(seas[i], Index(w.PathOf("spectra"), i), i));
      w.Finish();
    }
    LoadWind(e.Child("wind"), env.wind);
    e.Finish();
  }

  // A seed: a whole number in [0, 2^64 - 1] (written in decimal). yaml-cpp's own conversion accepts
  // signs and wraps, so the digits are checked here.
  bool ReadSeed(MapReader& m, const std::string& key, uint64_t& out) {
    const YAML::Node n = m.Child(key);
    if (!n.IsDefined()) return false;
    const std::string why = "expected a whole number in [0, 18446744073709551615], got " + Describe(n);
    if (!n.IsScalar() || n.Scalar().empty() || n.Scalar().size() > 20) {
      sink_.Add(m.PathOf(key), n.Mark(), why);
      return false;
    }
    uint64_t v = 0;
    for (char ch : n.Scalar()) {
      const uint64_t d = static_cast<uint64_t>(ch - '0');
      if (ch < '0' || ch > '9' || v > (UINT64_MAX - d) / 10) {
        sink_.Add(m.PathOf(key), n.Mark(), why);
        return false;
      }
      v = v * 10 + d;
    }
    out = v;
    return true;
  }

  // One entry of environment.waves.spectra. Keys that the chosen type does not use are errors (so a
  // JONSWAP gamma left on a Pierson–Moskowitz sea is not silently ignored).
  SeaStateSpec LoadSeaState(const YAML::Node& node, const std::string& path, size_t index) {
    MapReader m(sink_, node, path);
    SeaStateSpec sea;
    sea.source = {path, LineOf(m.mark())};
    sea.seed = index;  // default: the sea state's position in the list (see scenarios/README.md)
    const bool type_ok = m.ReadChoice("type", sea.type, kSpectrumTypes, Need::kRequired);
    const std::string type_word = type_ok ? WordOf(sea.type, kSpectrumTypes) : "";
    auto not_used = [&](std::initializer_list<const char*> keys) {
      for (const char* k : keys)
        if (m.Has(k)) sink_.Add(m.PathOf(k), m.MarkOf(k), "not used by type " + type_word);
    };
    bool params_ok = type_ok;
    if (!type_ok)  // without a type no key can be judged: accept them all rather than cascade errors
      for (const char* k : {"Hs_m", "Tp_s", "T1_s", "Tz_s", "gamma", "sigma_a", "sigma_b", "lambda", "Hs2_m", "Tp2_s", "lambda2",
                            "csv", "table"})
        m.Has(k);
    // JONSWAP and Pierson–Moskowitz take the peak period or, instead, the mean period T1 or the
    // zero-crossing period Tz (converted to Tp with the shape's ratio, PeriodToPeakRatio, once the
    // shape's other parameters are read below).
    const bool one_peak = type_ok && (sea.type == SpectrumType::kJonswap || sea.type == SpectrumType::kPiersonMoskowitz);
    SeaPeriod period_kind = SeaPeriod::kPeak;
    double period_s = 0.0;
    bool period_ok = false;
    if (type_ok && sea.type != SpectrumType::kTable) {
      params_ok &= m.ReadDouble("Hs_m", sea.Hs_m, Need::kRequired, Range::Positive());
      if (one_peak) {
        const std::pair<const char*, SeaPeriod> periods[] = {
            {"Tp_s", SeaPeriod::kPeak}, {"T1_s", SeaPeriod::kMean}, {"Tz_s", SeaPeriod::kZeroCrossing}};
        int given = 0;
        for (const auto& [key, kind] : periods)
          if (m.Has(key)) {
            ++given;
            period_kind = kind;
            period_ok = m.ReadDouble(key, period_s, Need::kRequired, Range::Positive());
          }
        if (given != 1) {
          sink_.Add(path, m.mark(), given == 0 ? "type " + type_word + " needs one of Tp_s, T1_s, Tz_s"
                                               : "give one of Tp_s, T1_s, Tz_s, not several");
          period_ok = false;
        }
        params_ok &= period_ok;
      } else {
        params_ok &= m.ReadDouble("Tp_s", sea.Tp_s, Need::kRequired, Range::Positive());
        not_used({"T1_s", "Tz_s"});
      }
      not_used({"csv", "table"});
    }
    if (type_ok && sea.type == SpectrumType::kJonswap) {
      params_ok &= ValidOrAbsent(m, "gamma", m.ReadDouble("gamma", sea.gamma, Need::kOptional, Range::AtLeast(1.0, ">= 1")));
      params_ok &= ValidOrAbsent(m, "sigma_a", m.ReadDouble("sigma_a", sea.sigma_a, Need::kOptional, Range::Positive()));
      params_ok &= ValidOrAbsent(m, "sigma_b", m.ReadDouble("sigma_b", sea.sigma_b, Need::kOptional, Range::Positive()));
    } else if (type_ok) {
      not_used({"gamma", "sigma_a", "sigma_b"});
    }
    if (one_peak && period_ok && params_ok) sea.Tp_s = period_s / PeriodToPeakRatio(sea, period_kind);
    if (type_ok && sea.type == SpectrumType::kOchiHubble) {
      params_ok &= ValidOrAbsent(m, "lambda", m.ReadDouble("lambda", sea.lambda, Need::kOptional, Range::Positive()));
      const bool h2 = m.ReadDouble("Hs2_m", sea.Hs2_m, Need::kOptional, Range::NonNegative());
      params_ok &= ValidOrAbsent(m, "Hs2_m", h2);
      params_ok &= ValidOrAbsent(m, "lambda2", m.ReadDouble("lambda2", sea.lambda2, Need::kOptional, Range::Positive()));
      if (sea.Hs2_m > 0.0)
        params_ok &= m.ReadDouble("Tp2_s", sea.Tp2_s, Need::kRequired, Range::Positive());
      else if (m.Has("Tp2_s"))
        params_ok &= ValidOrAbsent(m, "Tp2_s", m.ReadDouble("Tp2_s", sea.Tp2_s, Need::kOptional, Range::Positive()));
    } else if (type_ok) {
      not_used({"lambda", "Hs2_m", "Tp2_s", "lambda2"});
    }
    if (type_ok && sea.type == SpectrumType::kTable) {
      not_used({"Hs_m", "Tp_s", "T1_s", "Tz_s"});
      const bool has_csv = m.Has("csv"), has_table = m.Has("table");
      if (has_csv == has_table) {
        sink_.Add(path, m.mark(), has_csv ? "give csv or table, not both" : "type table needs csv or table");
        params_ok = false;
      } else if (has_csv) {
        params_ok &= m.ReadString("csv", sea.csv) && LoadSpectrumCsv(sea, m.PathOf("csv"), m.MarkOf("csv"));
      } else {
        params_ok &= LoadSpectrumRows(m.Child("table"), m.PathOf("table"), sea);
      }
    }
    m.ReadDouble("direction_deg", sea.direction_deg);
    const bool dirs_ok = m.ReadInt("directions", sea.directions, Need::kOptional, Range::AtLeast(1, ">= 1"));
    if (sea.directions > 1)
      m.ReadDouble("spreading_s", sea.spreading_s, Need::kRequired, Range::NonNegative());
    else if (ValidOrAbsent(m, "directions", dirs_ok) && m.Has("spreading_s"))
      sink_.Add(m.PathOf("spreading_s"), m.MarkOf("spreading_s"),
                "not used with directions: 1 (a long-crested sea); give directions > 1 to spread");
    m.ReadInt("components", sea.components, Need::kOptional, Range::AtLeast(1, ">= 1"));
    const bool lo_given = m.Has("omega_min_rad_s"), hi_given = m.Has("omega_max_rad_s");
    const bool lo_ok = m.ReadDouble("omega_min_rad_s", sea.omega_min_rad_s, Need::kOptional, Range::Positive());
    const bool hi_ok = m.ReadDouble("omega_max_rad_s", sea.omega_max_rad_s, Need::kOptional, Range::Positive());
    m.ReadChoice("discretisation", sea.discretisation, kDiscretisations);
    ReadSeed(m, "seed", sea.seed);
    m.Finish();
    // Fill the automatic frequency range so the expanded scenario shows what is realised.
    if (params_ok && ValidOrAbsent(m, "omega_min_rad_s", lo_ok) && ValidOrAbsent(m, "omega_max_rad_s", hi_ok)) {
      const auto [lo, hi] = ResolveOmegaRange(sea);
      if (lo >= hi)
        sink_.Add(m.PathOf(hi_given || !lo_given ? "omega_max_rad_s" : "omega_min_rad_s"),
                  m.MarkOf(hi_given || !lo_given ? "omega_max_rad_s" : "omega_min_rad_s"),
                  "the frequency range is empty: omega_min_rad_s = " + Num(lo) + (lo_given ? "" : " (automatic)") +
                      " >= omega_max_rad_s = " + Num(hi) + (hi_given ? "" : " (automatic)"));
      sea.omega_min_rad_s = lo;
      sea.omega_max_rad_s = hi;
      if (sea.type == SpectrumType::kTable && lo < hi && SeaStateTargetM0(sea) <= 0.0)
        sink_.Add(path, m.mark(), "the spectrum table has no energy (every S is 0)");
    }
    return sea;
  }

  // Inline spectrum rows: a list of [omega_rad_s, S_m2_s_rad] pairs.
  bool LoadSpectrumRows(const YAML::Node& rows, const std::string& path, SeaStateSpec& sea) {
    if (!ExpectSequence(sink_, rows, path)) return false;
    bool ok = true;
    for (size_t i = 0; i < rows.size(); ++i) {
      const YAML::Node r = rows[i];
      double v[2] = {0.0, 0.0};
      std::string why;
      if (!r.IsSequence() || r.size() != 2 || !ScalarToDouble(r[0], v[0], why) || !ScalarToDouble(r[1], v[1], why)) {
        sink_.Add(Index(path, i), r.Mark(), "expected [omega_rad_s, S_m2_s_rad], got " + Describe(r));
        ok = false;
        continue;
      }
      ok &= CheckSpectrumRow(sea, v[0], v[1], [&](const std::string& msg) { sink_.Add(Index(path, i), r.Mark(), msg); });
    }
    // Too few rows is only news when every row was readable.
    return ok && CheckSpectrumRowCount(sea, [&](const std::string& msg) { sink_.Add(path, rows.Mark(), msg); });
  }

  // Appends a row if it is valid: omega >= 0 and strictly increasing, S >= 0.
  template <class Report>
  bool CheckSpectrumRow(SeaStateSpec& sea, double w, double S, Report report) {
    bool ok = true;
    if (w < 0.0) {
      report("omega_rad_s must be >= 0, got " + Num(w));
      ok = false;
    } else if (!sea.table_omega_rad_s.empty() && w <= sea.table_omega_rad_s.back()) {
      report("omega_rad_s must be strictly increasing: " + Num(w) + " follows " + Num(sea.table_omega_rad_s.back()));
      ok = false;
    }
    if (S < 0.0) {
      report("S_m2_s_rad must be >= 0, got " + Num(S));
      ok = false;
    }
    if (ok) {
      sea.table_omega_rad_s.push_back(w);
      sea.table_S_m2_s_rad.push_back(S);
    }
    return ok;
  }

  template <class Report>
  bool CheckSpectrumRowCount(const SeaStateSpec& sea, Report report) {
    if (sea.table_omega_rad_s.size() >= 2) return true;
    report("a spectrum table needs at least 2 rows to interpolate, got " + std::to_string(sea.table_omega_rad_s.size()));
    return false;
  }

  // CSV with header omega_rad_s,S_m2_s_rad; problems name the CSV file and its line.
  bool LoadSpectrumCsv(SeaStateSpec& sea, const std::string& path, const YAML::Mark& mark) {
    fs::path p(sea.csv);
    if (p.is_relative() && !base_dir_.empty()) p = fs::path(base_dir_) / p;
    p = p.lexically_normal();
    const std::string shown = p.string();
    const CsvReadResult r = ReadCsvTable(
        sink_, path, shown, {"omega_rad_s", "S_m2_s_rad"},
        [&](int, const std::vector<double>& v, bool all_numbers, const CsvRowProblem& problem) {
          if (all_numbers) CheckSpectrumRow(sea, v[0], v[1], problem);
        });
    if (!r.opened) {
      sink_.Add(path, mark, "cannot open spectrum table '" + sea.csv + "' (looked for " + shown + ")");
      return false;
    }
    if (r.problems > 0) return false;
    return CheckSpectrumRowCount(sea, [&](const std::string& msg) { sink_.Add(InputProblem{path, msg, shown, r.last_line}); });
  }

  void LoadWind(const YAML::Node& node, WindSpec& wind) {
    MapReader m(sink_, node, "environment.wind");
    m.ReadDouble("speed_m_s", wind.speed_m_s, Need::kOptional, Range::NonNegative());
    m.ReadDouble("direction_deg", wind.direction_deg);
    m.ReadDouble("reference_height_m", wind.reference_height_m, Need::kOptional, Range::AtLeast(kMinWindHeight_m, ">= 1"));
    m.ReadChoice("profile", wind.profile, kWindProfiles);
    m.ReadDouble("power_law_exponent", wind.power_law_exponent, Need::kOptional, Range::Closed(0.0, 1.0, "in [0, 1]"));
    // z0 below the lowest height the profile is evaluated at, so ln(z/z0) > 0 there.
    m.ReadDouble("roughness_length_m", wind.roughness_length_m, Need::kOptional,
                 Range{0.0, kMinWindHeight_m, true, true, "in (0, 1)"});
    m.ReadDouble("air_density_kg_m3", wind.air_density_kg_m3, Need::kOptional, Range::Positive());
    m.ReadChoice("gust", wind.gust, kGustSpectra);
    // API RP 2A's range for a.
    m.ReadDouble("api_a", wind.api_a, Need::kOptional, Range::Closed(0.01, 0.1, "in [0.01, 0.1]"));
    m.ReadInt("gust_components", wind.gust_components, Need::kOptional, Range::AtLeast(1, ">= 1"));
    const bool lo_ok = ValidOrAbsent(m, "gust_f_min_hz", m.ReadDouble("gust_f_min_hz", wind.gust_f_min_hz, Need::kOptional, Range::Positive()));
    const bool hi_ok = ValidOrAbsent(m, "gust_f_max_hz", m.ReadDouble("gust_f_max_hz", wind.gust_f_max_hz, Need::kOptional, Range::Positive()));
    if (lo_ok && hi_ok && wind.gust_f_max_hz <= wind.gust_f_min_hz)
      sink_.Add(m.PathOf("gust_f_max_hz"), m.MarkOf("gust_f_max_hz"),
                "must be > gust_f_min_hz = " + Num(wind.gust_f_min_hz) + ", got " + Num(wind.gust_f_max_hz));
    ReadSeed(m, "seed", wind.seed);
    m.Finish();
  }

  void LoadLineTypes(const YAML::Node& list) {
    if (!ExpectSequence(sink_, list, "line_types")) return;
    std::map<std::string, int> first_line;
    const EnvironmentSpec& env = s_.environment;
    for (size_t i = 0; i < list.size(); ++i) {
      const std::string path = Index("line_types", i);
      MapReader t(sink_, list[i], path);
      LineTypeSpec lt;
      lt.source = {path, LineOf(t.mark())};
      if (t.ReadString("name", lt.name, Need::kRequired)) {
        auto [it, inserted] = first_line.emplace(lt.name, LineOf(t.MarkOf("name")));
        if (!inserted)
          sink_.Add(t.PathOf("name"), t.MarkOf("name"),
                    "duplicate line type name '" + lt.name + "' (first defined on line " +
                        std::to_string(it->second) + ")");
      }
      const bool d_ok = t.ReadDouble("diameter_m", lt.diameter_m, Need::kRequired, Range::Positive());
      const bool has_db = t.Has("buoyancy_diameter_m");
      t.ReadDouble("buoyancy_diameter_m", lt.buoyancy_diameter_m, Need::kOptional, Range::Positive());
      double w_N_m = 0.0;
      const bool has_w = t.Has("submerged_weight_N_m");
      const bool w_ok = t.ReadDouble("submerged_weight_N_m", w_N_m);
      const bool m_ok =
          t.ReadDouble("mass_per_length_kg_m", lt.mass_per_length_kg_m, Need::kRequired, Range::Positive());
      t.ReadDouble("EA_N", lt.EA_N, Need::kRequired, Range::Positive());
      t.ReadDouble("axial_damping_Ns", lt.axial_damping_Ns, Need::kOptional, Range::NonNegative());
      t.ReadDouble("Cdn", lt.Cdn, Need::kOptional, Range::NonNegative());
      t.ReadDouble("Cdt", lt.Cdt, Need::kOptional, Range::NonNegative());
      t.ReadDouble("Can", lt.Can, Need::kOptional, Range::NonNegative());
      t.ReadDouble("Cat", lt.Cat, Need::kOptional, Range::NonNegative());
      t.ReadBool("compression", lt.compression);
      t.ReadChoice("element", lt.element, kLineElements);
      const bool has_ei = t.Has("EI_Nm2"), has_gj = t.Has("GJ_Nm2");
      const bool ei_ok = t.ReadDouble("EI_Nm2", lt.EI_Nm2, Need::kOptional, Range::Positive());
      t.ReadDouble("GJ_Nm2", lt.GJ_Nm2, Need::kOptional, Range::Positive());
      if (lt.element == LineElementKind::kFrame) {
        if (!has_ei)
          sink_.Add(path, t.mark(), "a frame line type needs EI_Nm2 (bending stiffness, > 0)");
        else if (ei_ok && !has_gj)
          lt.GJ_Nm2 = lt.EI_Nm2 / 1.3;
        lt.compression = true;
      } else {
        for (const char* key : {"EI_Nm2", "GJ_Nm2"})
          if (t.Has(key))
            sink_.Add(t.PathOf(key), t.MarkOf(key), "only for element: frame (this type is a truss)");
      }
      t.Finish();

      if (has_db && has_w) {
        sink_.Add(t.PathOf("submerged_weight_N_m"), t.MarkOf("submerged_weight_N_m"),
                  "give buoyancy_diameter_m or submerged_weight_N_m, not both");
      } else if (has_w && w_ok && m_ok && density_ok_ && gravity_ok_) {
        // Weight in water = weight in air - buoyancy: w = m g - rho g pi Db^2 / 4.
        const double g = env.gravity_m_s2;
        const double buoyancy_N_m = lt.mass_per_length_kg_m * g - w_N_m;
        if (buoyancy_N_m > 0.0) {
          lt.buoyancy_diameter_m = std::sqrt(4.0 * buoyancy_N_m / (env.water_density_kg_m3 * g * kPi));
        } else {
          sink_.Add(t.PathOf("submerged_weight_N_m"), t.MarkOf("submerged_weight_N_m"),
                    "must be < the weight in air m g = " + Num(lt.mass_per_length_kg_m * g) +
                        " N/m (the buoyancy diameter would not be real), got " + Num(w_N_m));
        }
      } else if (!has_db && !has_w && d_ok) {
        lt.buoyancy_diameter_m = lt.diameter_m;
      }
      s_.line_types.push_back(lt);
    }
  }

  void LoadLines(const YAML::Node& list) {
    if (!ExpectSequence(sink_, list, "lines")) return;
    std::map<std::string, int> first_line;
    for (size_t i = 0; i < list.size(); ++i) {
      const std::string path = Index("lines", i);
      MapReader l(sink_, list[i], path);
      LineSpec line;
      line.source = {path, LineOf(l.mark())};
      if (l.ReadString("name", line.name, Need::kRequired)) {
        auto [it, inserted] = first_line.emplace(line.name, LineOf(l.MarkOf("name")));
        if (!inserted)
          sink_.Add(l.PathOf("name"), l.MarkOf("name"),
                    "duplicate line name '" + line.name + "' (first defined on line " +
                        std::to_string(it->second) + ")");
      }
      const bool a_ok = l.ReadVec3("anchor", line.anchor, Need::kRequired);
      const bool t_ok = l.ReadVec3("top", line.top, Need::kRequired);
      if (a_ok) CheckInWater(l, "anchor", line.anchor);
      if (t_ok) CheckInWater(l, "top", line.top);
      if (a_ok && t_ok && (line.anchor - line.top).norm() <= kPositionTolerance_m)
        sink_.Add(l.PathOf("top"), l.MarkOf("top"), "top and anchor are the same point");

      const YAML::Node segs = l.Child("segments", Need::kRequired);
      if (ExpectSequence(sink_, segs, l.PathOf("segments")) && segs.size() > 0) {
        for (size_t j = 0; j < segs.size(); ++j) line.segments.push_back(LoadSegment(segs[j], Index(l.PathOf("segments"), j)));
      } else if (segs.IsDefined() && (segs.IsNull() || segs.IsSequence())) {
        sink_.Add(l.PathOf("segments"), segs.Mark(), "a line needs at least one segment");
      }
      line.top_refinement = LoadRefinement(l.Child("top_refinement"), l.PathOf("top_refinement"));
      line.touchdown_refinement =
          LoadRefinement(l.Child("touchdown_refinement"), l.PathOf("touchdown_refinement"));
      LoadTopMotion(l.Child("top_motion"), l.PathOf("top_motion"), line.top_motion);
      l.ReadDouble("dt_s", line.dt_s, Need::kOptional, Range::Positive());
      l.ReadChoice("anchor_end", line.anchor_end, kLineEnds);
      l.ReadChoice("top_end", line.top_end, kLineEnds);
      const bool k_ok = l.ReadDouble("top_rotational_stiffness_Nm_rad", line.top_rotational_stiffness_Nm_rad,
                                     Need::kOptional, Range::NonNegative());
      if (k_ok && line.top_rotational_stiffness_Nm_rad > 0.0 && line.top_end != LineEndKind::kPinned)
        sink_.Add(l.PathOf("top_rotational_stiffness_Nm_rad"), l.MarkOf("top_rotational_stiffness_Nm_rad"),
                  "a rotational spring needs top_end: pinned (a clamped top is rigid)");
      bool frame = false;
      for (const auto& seg : line.segments) {
        const LineTypeSpec* t = s_.FindLineType(seg.type);
        frame = frame || (t != nullptr && t->element == LineElementKind::kFrame);
      }
      line.profile = frame;
      l.ReadBool("profile", line.profile);
      for (const char* key : {"anchor_end", "top_end", "top_rotational_stiffness_Nm_rad"})
        if (!frame && l.Has(key))
          sink_.Add(l.PathOf(key), l.MarkOf(key), "only for lines with a frame segment (element: frame)");
      if (frame && k_ok && line.top_rotational_stiffness_Nm_rad > 0.0 && !line.segments.empty()) {
        const LineTypeSpec* t = s_.FindLineType(line.segments.back().type);
        if (t != nullptr && t->element != LineElementKind::kFrame)
          sink_.Add(l.PathOf("top_rotational_stiffness_Nm_rad"), l.MarkOf("top_rotational_stiffness_Nm_rad"),
                    "the top segment is a truss, which has no rotation to restrain (make it element: frame)");
      }
      l.Finish();
      s_.lines.push_back(std::move(line));
    }
  }

  void CheckInWater(MapReader& l, const std::string& key, const Vec3& p) {
    const double depth = s_.environment.depth_m;
    if (depth_ok_ && p.z() < -depth - kPositionTolerance_m)
      sink_.Add(l.PathOf(key), l.MarkOf(key),
                "z = " + Num(p.z()) + " is below the seabed (z = " + Num(-depth) + ")");
    if (p.z() > kPositionTolerance_m)
      sink_.Add(l.PathOf(key), l.MarkOf(key),
                "z = " + Num(p.z()) + " is above the mean water surface (z = 0)");
  }

  SegmentSpec LoadSegment(const YAML::Node& node, const std::string& path) {
    MapReader g(sink_, node, path);
    SegmentSpec seg;
    seg.source = {path, LineOf(g.mark())};
    if (g.ReadString("type", seg.type, Need::kRequired) && !s_.FindLineType(seg.type)) {
      std::string known;
      for (const auto& t : s_.line_types) known += (known.empty() ? "" : ", ") + t.name;
      sink_.Add(g.PathOf("type"), g.MarkOf("type"),
                "unknown line type '" + seg.type + "'; known: " + (known.empty() ? "(none)" : known));
    }
    g.ReadDouble("length_m", seg.length_m, Need::kRequired, Range::Positive());
    const bool has_len = g.Has("element_length_m");
    const bool has_count = g.Has("element_count");
    g.ReadDouble("element_length_m", seg.element_length_m, Need::kOptional, Range::Positive());
    g.ReadInt("element_count", seg.element_count, Need::kOptional, Range::AtLeast(1, ">= 1"));
    if (has_len && has_count)
      sink_.Add(g.PathOf("element_count"), g.MarkOf("element_count"),
                "give element_length_m or element_count, not both");
    else if (!has_len && !has_count && g.ok())
      sink_.Add(path, g.mark(), "one of element_length_m or element_count is required");
    g.Finish();
    return seg;
  }

  RefinementSpec LoadRefinement(const YAML::Node& node, const std::string& path) {
    MapReader m(sink_, node, path);
    RefinementSpec r;
    const bool l_ok = m.ReadDouble("length_m", r.length_m, Need::kOptional, Range::NonNegative());
    const bool e_ok = m.ReadDouble("element_length_m", r.element_length_m, Need::kOptional, Range::NonNegative());
    if (e_ok && r.element_length_m > 0.0 && ValidOrAbsent(m, "length_m", l_ok) && r.length_m <= 0.0)
      sink_.Add(m.PathOf("length_m"), m.MarkOf("length_m"),
                "must be > 0 when element_length_m is given (the length refined)");
    m.Finish();
    return r;
  }

  void LoadTopMotion(const YAML::Node& node, const std::string& path, TopMotionSpec& tm) {
    MapReader m(sink_, node, path);
    const YAML::Node sins = m.Child("sinusoids");
    if (ExpectSequence(sink_, sins, m.PathOf("sinusoids"))) {
      for (size_t i = 0; i < sins.size(); ++i) {
        MapReader c(sink_, sins[i], Index(m.PathOf("sinusoids"), i));
        SinusoidSpec sn;
        c.ReadChoice("dof", sn.dof, kDofs, Need::kRequired);
        c.ReadDouble("amplitude_m", sn.amplitude_m, Need::kRequired);
        c.ReadDouble("period_s", sn.period_s, Need::kRequired, Range::Positive());
        c.ReadDouble("phase_deg", sn.phase_deg);
        c.Finish();
        tm.sinusoids.push_back(sn);
      }
    }
    if (m.ReadString("table_csv", tm.table_csv) && !tm.table_csv.empty())
      LoadMotionTable(tm, m.PathOf("table_csv"), m.MarkOf("table_csv"));
    m.ReadBool("ramp", tm.ramp);
    m.Finish();
  }

  // CSV with header t_s,dx_m,dy_m,dz_m and strictly increasing t. Problems name the CSV file and
  // its line, since that is where the user has to look.
  void LoadMotionTable(TopMotionSpec& tm, const std::string& path, const YAML::Mark& mark) {
    fs::path p(tm.table_csv);
    if (p.is_relative() && !base_dir_.empty()) p = fs::path(base_dir_) / p;
    p = p.lexically_normal();
    const std::string shown = p.string();
    std::error_code ec;
    const fs::path abs = fs::absolute(p, ec);
    tm.table_csv_resolved = ec ? shown : abs.lexically_normal().string();
    bool have_prev = false;
    double prev_t = 0.0;
    const CsvReadResult r = ReadCsvTable(
        sink_, path, shown, {"t_s", "dx_m", "dy_m", "dz_m"},
        [&](int, const std::vector<double>& v, bool all_numbers, const CsvRowProblem& problem) {
          // Monotonicity is judged on every readable time, also in rows with other bad cells, so a
          // row out of order is reported even when its neighbour has a typo.
          bool good = all_numbers;
          if (!std::isnan(v[0])) {
            if (have_prev && v[0] <= prev_t) {
              problem("t_s must be strictly increasing: " + Num(v[0]) + " follows " + Num(prev_t));
              good = false;
            } else {
              have_prev = true;
              prev_t = v[0];
            }
          }
          if (!good) return;
          tm.table_t.push_back(v[0]);
          tm.table_dx.push_back(v[1]);
          tm.table_dy.push_back(v[2]);
          tm.table_dz.push_back(v[3]);
        });
    if (!r.opened) {
      sink_.Add(path, mark, "cannot open top-motion table '" + tm.table_csv + "' (looked for " +
                                tm.table_csv_resolved + ")");
      return;
    }
    if (r.have_header && r.problems == 0 && tm.table_t.size() < 2)
      sink_.Add(InputProblem{path, "a motion table needs at least 2 rows to interpolate, got " +
                                       std::to_string(tm.table_t.size()),
                             shown, r.last_line});
  }

  void LoadAnalysis(const YAML::Node& node) {
    AnalysisSpec& an = s_.analysis;
    MapReader a(sink_, node, "analysis");
    {
      MapReader it(sink_, a.Child("integrator"), "analysis.integrator");
      IntegratorSpec& in = an.integrator;
      it.ReadChoice("type", in.kind, kIntegrators);
      const bool alpha_ok = it.ReadDouble("alpha", in.alpha);
      const bool beta_ok = it.ReadDouble("beta", in.beta);
      const bool gamma_ok = it.ReadDouble("gamma", in.gamma);
      const bool rho_ok = it.ReadDouble("rho_inf", in.rho_inf);
      // Only the parameters the chosen scheme uses are range-checked; the others are carried along.
      auto check = [&](bool read_ok, const std::string& key, double v, bool in_range, const std::string& rule) {
        if (ValidOrAbsent(it, key, read_ok) && !in_range)
          sink_.Add(it.PathOf(key), it.MarkOf(key),
                    "must be " + rule + " for integrator type " + WordOf(in.kind, kIntegrators) +
                        ", got " + Num(v));
      };
      switch (in.kind) {
        case IntegratorKind::kHht:
          // Hilber, Hughes & Taylor (1977): unconditionally stable, second order for alpha in [-1/3, 0].
          check(alpha_ok, "alpha", in.alpha, in.alpha >= -1.0 / 3.0 && in.alpha <= 0.0, "in [-1/3, 0]");
          break;
        case IntegratorKind::kWbz:
          // Wood, Bossak & Zienkiewicz (1980): alpha_B = (rho_inf - 1)/(rho_inf + 1) spans [-1, 0]
          // for rho_inf in [0, 1] (Chung & Hulbert 1993); outside it the scheme loses stability.
          check(alpha_ok, "alpha", in.alpha, in.alpha >= -1.0 && in.alpha <= 0.0, "in [-1, 0]");
          break;
        case IntegratorKind::kNewmark:
          // gamma < 1/2 amplifies; beta = 0 is the explicit scheme, which an implicit driver that
          // divides by beta dt^2 cannot run.
          check(gamma_ok, "gamma", in.gamma, in.gamma >= 0.5, ">= 0.5");
          check(beta_ok, "beta", in.beta, in.beta > 0.0, "> 0");
          break;
        case IntegratorKind::kGeneralizedAlpha:
          check(rho_ok, "rho_inf", in.rho_inf, in.rho_inf >= 0.0 && in.rho_inf <= 1.0, "in [0, 1]");
          break;
      }
      it.Finish();
    }
    const bool dt_ok = ValidOrAbsent(a, "dt_s", a.ReadDouble("dt_s", an.dt_s, Need::kOptional, Range::Positive()));
    a.ReadDouble("duration_s", an.duration_s, Need::kOptional, Range::Positive());
    a.ReadDouble("ramp_s", an.ramp_s, Need::kOptional, Range::NonNegative());
    const bool out_ok = ValidOrAbsent(
        a, "output_interval_s",
        a.ReadDouble("output_interval_s", an.output_interval_s, Need::kOptional, Range::Positive()));
    if (dt_ok && out_ok && an.output_interval_s < an.dt_s)
      sink_.Add(a.PathOf("output_interval_s"), a.MarkOf("output_interval_s"),
                "must be >= dt_s = " + Num(an.dt_s) + ", got " + Num(an.output_interval_s));
    a.ReadChoice("start", an.start, kStarts);
    {
      // analysis.newton, then analysis.newton.lines over it (AnalysisSpec::line_newton).
      auto read_newton = [&](MapReader& n, NewtonSpec& nw) {
        n.ReadInt("max_iterations", nw.max_iterations, Need::kOptional, Range::AtLeast(1, ">= 1"));
        n.ReadDouble("displacement_tolerance_m", nw.displacement_tolerance_m, Need::kOptional, Range::Positive());
        n.ReadDouble("residual_tolerance", nw.residual_tolerance, Need::kOptional, Range::Positive());
        n.ReadBool("modified", nw.modified);
        n.ReadDouble("reuse_contraction", nw.reuse_contraction, Need::kOptional,
                     Range::Closed(0.0, kMaxReuseContraction, "in [0, 0.5]"));
        // 0 is allowed: "never cut the step, fail at once" is a legitimate choice for a convergence study.
        n.ReadInt("max_step_cuts", nw.max_step_cuts, Need::kOptional, Range::AtLeast(0, ">= 0"));
        n.ReadBool("keep_tangent", nw.keep_tangent);
        n.ReadChoice("convergence_test", nw.convergence_test, kConvergenceTests);
        n.ReadChoice("predictor", nw.predictor, kPredictors);
        // A kept factorisation is judged by its contraction: without that test it would never be renewed.
        if (nw.keep_tangent && nw.reuse_contraction == 0.0)
          sink_.Add(n.PathOf("keep_tangent"), n.MarkOf("keep_tangent"),
                    "keep_tangent: true needs reuse_contraction > 0 (it decides when the kept factorisation "
                    "is renewed), got reuse_contraction = 0");
      };
      MapReader n(sink_, a.Child("newton"), "analysis.newton");
      read_newton(n, an.newton);
      // The lines' keys are read over a copy (so that the keep_tangent check sees the combination);
      // those given become the overrides.
      MapReader nl(sink_, n.Child("lines"), "analysis.newton.lines");
      NewtonSpec lines = an.newton;
      read_newton(nl, lines);
      NewtonOverrides& o = an.line_newton;
      if (nl.Has("max_iterations")) o.max_iterations = lines.max_iterations;
      if (nl.Has("displacement_tolerance_m")) o.displacement_tolerance_m = lines.displacement_tolerance_m;
      if (nl.Has("residual_tolerance")) o.residual_tolerance = lines.residual_tolerance;
      if (nl.Has("modified")) o.modified = lines.modified;
      if (nl.Has("reuse_contraction")) o.reuse_contraction = lines.reuse_contraction;
      if (nl.Has("max_step_cuts")) o.max_step_cuts = lines.max_step_cuts;
      if (nl.Has("keep_tangent")) o.keep_tangent = lines.keep_tangent;
      if (nl.Has("convergence_test")) o.convergence_test = lines.convergence_test;
      if (nl.Has("predictor")) o.predictor = lines.predictor;
      nl.Finish();
      n.Finish();
    }
    {
      MapReader st(sink_, a.Child("statics"), "analysis.statics");
      StaticsSpec& sp = an.statics;
      st.ReadInt("max_iterations", sp.max_iterations, Need::kOptional, Range::AtLeast(1, ">= 1"));
      st.ReadDouble("tolerance", sp.tolerance, Need::kOptional, Range::Positive());
      st.ReadInt("load_steps", sp.load_steps, Need::kOptional, Range::AtLeast(1, ">= 1"));
      st.Finish();
    }
    LoadCouplingSection(sink_, a.Child("coupling"), an.coupling);
    a.Finish();
  }

  // environment.waves.kinematics_interval_s: 0, or a positive multiple n >= 1 of analysis.dt_s within
  // a relative 1e-9 (the grid times must be step times; 1e-9 is far above the rounding of a decimal
  // such as 0.1 / 0.01 and far below any real mismatch).
  void CheckKinematicsInterval() {
    const double iv = s_.environment.kinematics_interval_s, dt = s_.analysis.dt_s;
    if (!interval_ok_ || iv == 0.0 || !(dt > 0.0)) return;
    if (IsStepMultiple(iv, dt)) return;
    sink_.Add("environment.waves.kinematics_interval_s", interval_mark_,
              "must be 0 or a positive multiple of analysis.dt_s = " + Num(dt) +
                  " (within 1e-9 relative), got " + Num(iv));
  }

  // environment.waves.kinematics_interval_max_s: a power-of-two multiple 2^j >= 1 of a positive
  // kinematics_interval_s, within the same relative 1e-9 as above.
  void CheckKinematicsIntervalMax() {
    const double mx = s_.environment.kinematics_interval_max_s, iv = s_.environment.kinematics_interval_s;
    if (!interval_max_ok_) return;  // absent, or already reported
    const std::string path = "environment.waves.kinematics_interval_max_s";
    if (!(iv > 0.0)) {
      sink_.Add(path, interval_max_mark_,
                "needs environment.waves.kinematics_interval_s > 0 (the grid it lengthens), got " + Num(mx) +
                    " with kinematics_interval_s " + Num(iv));
      return;
    }
    constexpr double kMultipleTolerance = 1e-9;
    const double ratio = mx / iv, n = std::round(ratio);
    const bool power_of_two = n >= 1.0 && n <= 1073741824.0 &&
                              std::has_single_bit(static_cast<unsigned long long>(n));
    if (power_of_two && std::abs(ratio - n) <= kMultipleTolerance * ratio) return;
    sink_.Add(path, interval_max_mark_,
              "must be a power-of-two multiple (1, 2, 4, 8, ...) of environment.waves.kinematics_interval_s = " +
                  Num(iv) + " (within 1e-9 relative), got " + Num(mx));
  }

  ProblemSink& sink_;
  std::string base_dir_;
  Scenario s_;
  bool interval_ok_ = false;
  YAML::Mark interval_mark_;
  bool interval_max_ok_ = false;
  YAML::Mark interval_max_mark_;
  bool depth_ok_ = true;
  bool density_ok_ = true;
  bool gravity_ok_ = true;
};

[[noreturn]] void ThrowSorted(ProblemSink& sink) {
  // The file's own problems in reading order; those in other files (CSV tables) after them.
  auto& ps = sink.problems();
  auto split = std::stable_partition(ps.begin(), ps.end(),
                                     [&](const InputProblem& p) { return p.file == sink.file(); });
  std::stable_sort(ps.begin(), split,
                   [](const InputProblem& a, const InputProblem& b) { return a.line < b.line; });
  throw InputError(std::move(ps));
}

// YAML double-quoted string: always quoted, so names like "yes", "1e3" or "a: b" stay strings.
std::string Quote(const std::string& s) {
  std::string out = "\"";
  for (unsigned char c : s) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      case '\r': out += "\\r"; break;
      default:
        if (c < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\x%02x", c);
          out += buf;
        } else {
          out += static_cast<char>(c);
        }
    }
  }
  return out + "\"";
}

std::string Bool(bool b) { return b ? "true" : "false"; }
std::string Vec(const Vec3& v) {
  // Appended piece by piece: GCC 12 warns (-Wrestrict, a false positive) on the chained operator+.
  std::string out = "[";
  out += Num(v.x());
  out += ", ";
  out += Num(v.y());
  out += ", ";
  out += Num(v.z());
  out += "]";
  return out;
}

}  // namespace

Scenario LoadScenarioText(const std::string& yaml_text, const std::string& file_name,
                          const std::string& base_dir) {
  ProblemSink sink(file_name);
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    sink.Add("", e.mark, "YAML syntax error: " + e.msg);
    throw InputError(sink.problems());
  }
  Scenario s = Loader(sink, base_dir).Load(root);
  if (!sink.empty()) ThrowSorted(sink);
  s.file = file_name;
  return s;
}

Scenario LoadScenarioFile(const std::string& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec))
    throw InputError({InputProblem{"", fs::exists(path, ec) ? "not a regular file" : "file not found", path, 0}});
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError({InputProblem{"", "cannot open the file for reading", path, 0}});
  std::ostringstream text;
  text << in.rdbuf();
  return LoadScenarioText(text.str(), path, fs::path(path).parent_path().string());
}

std::string ExpandedScenarioYaml(const Scenario& s) {
  std::ostringstream o;
  const EnvironmentSpec& env = s.environment;
  o << "# fpsflow expanded scenario: every key with its value, defaults filled in.\n";
  o << "name: " << Quote(s.name) << "\n";
  o << "description: " << Quote(s.description) << "\n";
  o << "environment:\n";
  o << "  depth_m: " << Num(env.depth_m) << "\n";
  o << "  water_density_kg_m3: " << Num(env.water_density_kg_m3) << "\n";
  o << "  gravity_m_s2: " << Num(env.gravity_m_s2) << "\n";
  o << "  seabed:\n";
  o << "    stiffness_Pa_per_m: " << Num(env.seabed.stiffness_Pa_per_m) << "\n";
  o << "    damping_Pa_s_per_m: " << Num(env.seabed.damping_Pa_s_per_m) << "\n";
  o << "    friction_coefficient: " << Num(env.seabed.friction_coefficient) << "\n";
  o << "    friction_velocity_m_s: " << Num(env.seabed.friction_velocity_m_s) << "\n";
  o << "    smoothing_fraction: " << Num(env.seabed.smoothing_fraction) << "\n";
  o << "  current:\n";
  o << "    reference: " << WordOf(env.current_reference, kCurrentReferences) << "\n";
  o << "    profile:" << (env.current.empty() ? " []" : "") << "\n";
  for (const auto& c : env.current)
    o << "      - {depth_m: " << Num(c.depth_m) << ", speed_m_s: " << Num(c.speed_m_s)
      << ", direction_deg: " << Num(c.direction_deg) << "}\n";
  o << "  waves:\n";
  o << "    stretching: " << WordOf(env.stretching, kStretchings) << "\n";
  o << "    kinematics_tolerance: " << Num(env.kinematics_tolerance) << "\n";
  // Written only when set, so that the expanded file (and the hash) of every scenario without the
  // key stays what it was.
  if (env.kinematics_interval_s > 0.0)
    o << "    kinematics_interval_s: " << Num(env.kinematics_interval_s) << "\n";
  if (env.kinematics_interval_max_s > 0.0)
    o << "    kinematics_interval_max_s: " << Num(env.kinematics_interval_max_s) << "\n";
  o << "    components:" << (env.waves.empty() ? " []" : "") << "\n";
  for (const auto& w : env.waves)
    o << "      - {height_m: " << Num(w.height_m) << ", period_s: " << Num(w.period_s)
      << ", direction_deg: " << Num(w.direction_deg) << ", phase_deg: " << Num(w.phase_deg) << "}\n";
  // Sea states with only the keys their type uses, the automatic frequency range resolved, and a
  // table inline (whether it came from a CSV file or not): the expanded file needs no other file,
  // and its hash covers the table's values.
  o << "    spectra:" << (env.spectra.empty() ? " []" : "") << "\n";
  for (const auto& sea : env.spectra) {
    o << "      - type: " << WordOf(sea.type, kSpectrumTypes) << "\n";
    if (sea.type != SpectrumType::kTable)
      o << "        Hs_m: " << Num(sea.Hs_m) << "\n        Tp_s: " << Num(sea.Tp_s) << "\n";
    if (sea.type == SpectrumType::kJonswap)
      o << "        gamma: " << Num(sea.gamma) << "\n        sigma_a: " << Num(sea.sigma_a)
        << "\n        sigma_b: " << Num(sea.sigma_b) << "\n";
    if (sea.type == SpectrumType::kOchiHubble) {
      o << "        lambda: " << Num(sea.lambda) << "\n        Hs2_m: " << Num(sea.Hs2_m) << "\n";
      if (sea.Hs2_m > 0.0 || sea.Tp2_s > 0.0) o << "        Tp2_s: " << Num(sea.Tp2_s) << "\n";
      o << "        lambda2: " << Num(sea.lambda2) << "\n";
    }
    if (sea.type == SpectrumType::kTable) {
      o << "        table:\n";
      for (std::size_t i = 0; i < sea.table_omega_rad_s.size(); ++i)
        o << "          - [" << Num(sea.table_omega_rad_s[i]) << ", " << Num(sea.table_S_m2_s_rad[i]) << "]\n";
    }
    o << "        direction_deg: " << Num(sea.direction_deg) << "\n";
    o << "        directions: " << sea.directions << "\n";
    if (sea.directions > 1) o << "        spreading_s: " << Num(sea.spreading_s) << "\n";
    o << "        components: " << sea.components << "\n";
    o << "        omega_min_rad_s: " << Num(sea.omega_min_rad_s) << "\n";
    o << "        omega_max_rad_s: " << Num(sea.omega_max_rad_s) << "\n";
    o << "        discretisation: " << WordOf(sea.discretisation, kDiscretisations) << "\n";
    o << "        seed: " << sea.seed << "\n";
  }
  const WindSpec& wd = env.wind;
  o << "  wind:\n";
  o << "    speed_m_s: " << Num(wd.speed_m_s) << "\n";
  o << "    direction_deg: " << Num(wd.direction_deg) << "\n";
  o << "    reference_height_m: " << Num(wd.reference_height_m) << "\n";
  o << "    profile: " << WordOf(wd.profile, kWindProfiles) << "\n";
  o << "    power_law_exponent: " << Num(wd.power_law_exponent) << "\n";
  o << "    roughness_length_m: " << Num(wd.roughness_length_m) << "\n";
  o << "    air_density_kg_m3: " << Num(wd.air_density_kg_m3) << "\n";
  o << "    gust: " << WordOf(wd.gust, kGustSpectra) << "\n";
  o << "    api_a: " << Num(wd.api_a) << "\n";
  o << "    gust_components: " << wd.gust_components << "\n";
  o << "    gust_f_min_hz: " << Num(wd.gust_f_min_hz) << "\n";
  o << "    gust_f_max_hz: " << Num(wd.gust_f_max_hz) << "\n";
  o << "    seed: " << wd.seed << "\n";

  o << "line_types:" << (s.line_types.empty() ? " []" : "") << "\n";
  for (const auto& t : s.line_types) {
    o << "  - name: " << Quote(t.name) << "\n";
    o << "    diameter_m: " << Num(t.diameter_m) << "\n";
    o << "    buoyancy_diameter_m: " << Num(t.buoyancy_diameter_m) << "\n";
    o << "    mass_per_length_kg_m: " << Num(t.mass_per_length_kg_m) << "\n";
    o << "    EA_N: " << Num(t.EA_N) << "\n";
    o << "    axial_damping_Ns: " << Num(t.axial_damping_Ns) << "\n";
    o << "    Cdn: " << Num(t.Cdn) << "\n";
    o << "    Cdt: " << Num(t.Cdt) << "\n";
    o << "    Can: " << Num(t.Can) << "\n";
    o << "    Cat: " << Num(t.Cat) << "\n";
    o << "    compression: " << Bool(t.compression) << "\n";
    if (t.element == LineElementKind::kFrame) {
      o << "    element: frame\n";
      o << "    EI_Nm2: " << Num(t.EI_Nm2) << "\n";
      o << "    GJ_Nm2: " << Num(t.GJ_Nm2) << "\n";
    }
  }

  o << "lines:" << (s.lines.empty() ? " []" : "") << "\n";
  for (const auto& l : s.lines) {
    o << "  - name: " << Quote(l.name) << "\n";
    o << "    anchor: " << Vec(l.anchor) << "\n";
    o << "    top: " << Vec(l.top) << "\n";
    o << "    segments:" << (l.segments.empty() ? " []" : "") << "\n";
    for (const auto& g : l.segments) {
      o << "      - type: " << Quote(g.type) << "\n";
      o << "        length_m: " << Num(g.length_m) << "\n";
      // Exactly one of the two is given; writing both would not load back.
      if (g.element_count > 0)
        o << "        element_count: " << g.element_count << "\n";
      else
        o << "        element_length_m: " << Num(g.element_length_m) << "\n";
    }
    o << "    top_refinement: {length_m: " << Num(l.top_refinement.length_m)
      << ", element_length_m: " << Num(l.top_refinement.element_length_m) << "}\n";
    o << "    touchdown_refinement: {length_m: " << Num(l.touchdown_refinement.length_m)
      << ", element_length_m: " << Num(l.touchdown_refinement.element_length_m) << "}\n";
    if (l.dt_s > 0.0) o << "    dt_s: " << Num(l.dt_s) << "\n";
    o << "    profile: " << (l.profile ? "true" : "false") << "\n";
    bool frame = false;
    for (const auto& g : l.segments) {
      const LineTypeSpec* t = s.FindLineType(g.type);
      frame = frame || (t != nullptr && t->element == LineElementKind::kFrame);
    }
    if (frame) {
      o << "    anchor_end: " << WordOf(l.anchor_end, kLineEnds) << "\n";
      o << "    top_end: " << WordOf(l.top_end, kLineEnds) << "\n";
      o << "    top_rotational_stiffness_Nm_rad: " << Num(l.top_rotational_stiffness_Nm_rad) << "\n";
    }
    const TopMotionSpec& m = l.top_motion;
    o << "    top_motion:\n";
    o << "      sinusoids:" << (m.sinusoids.empty() ? " []" : "") << "\n";
    for (const auto& sn : m.sinusoids)
      o << "        - {dof: " << WordOf(sn.dof, kDofs) << ", amplitude_m: " << Num(sn.amplitude_m)
        << ", period_s: " << Num(sn.period_s) << ", phase_deg: " << Num(sn.phase_deg) << "}\n";
    // The resolved absolute path: the expanded file is written beside a run's outputs, where the
    // user's relative path no longer points at the table.
    o << "      table_csv: " << Quote(m.table_csv.empty() ? "" : m.table_csv_resolved) << "\n";
    o << "      ramp: " << Bool(m.ramp) << "\n";
  }

  WriteHullYaml(o, s.hull);
  const AnalysisSpec& a = s.analysis;
  o << "analysis:\n";
  o << "  integrator:\n";
  o << "    type: " << WordOf(a.integrator.kind, kIntegrators) << "\n";
  o << "    alpha: " << Num(a.integrator.alpha) << "\n";
  o << "    beta: " << Num(a.integrator.beta) << "\n";
  o << "    gamma: " << Num(a.integrator.gamma) << "\n";
  o << "    rho_inf: " << Num(a.integrator.rho_inf) << "\n";
  o << "  dt_s: " << Num(a.dt_s) << "\n";
  o << "  duration_s: " << Num(a.duration_s) << "\n";
  o << "  ramp_s: " << Num(a.ramp_s) << "\n";
  o << "  output_interval_s: " << Num(a.output_interval_s) << "\n";
  o << "  start: " << WordOf(a.start, kStarts) << "\n";
  o << "  newton:\n";
  o << "    max_iterations: " << a.newton.max_iterations << "\n";
  o << "    displacement_tolerance_m: " << Num(a.newton.displacement_tolerance_m) << "\n";
  o << "    residual_tolerance: " << Num(a.newton.residual_tolerance) << "\n";
  o << "    modified: " << Bool(a.newton.modified) << "\n";
  o << "    reuse_contraction: " << Num(a.newton.reuse_contraction) << "\n";
  o << "    max_step_cuts: " << a.newton.max_step_cuts << "\n";
  o << "    keep_tangent: " << Bool(a.newton.keep_tangent) << "\n";
  o << "    convergence_test: " << WordOf(a.newton.convergence_test, kConvergenceTests) << "\n";
  o << "    predictor: " << WordOf(a.newton.predictor, kPredictors) << "\n";
  // Only the keys given (none: no `lines` mapping), so that the expanded file reads back the same.
  const NewtonOverrides& lo = a.line_newton;
  std::ostringstream ln;
  if (lo.max_iterations) ln << "      max_iterations: " << *lo.max_iterations << "\n";
  if (lo.displacement_tolerance_m) ln << "      displacement_tolerance_m: " << Num(*lo.displacement_tolerance_m) << "\n";
  if (lo.residual_tolerance) ln << "      residual_tolerance: " << Num(*lo.residual_tolerance) << "\n";
  if (lo.modified) ln << "      modified: " << Bool(*lo.modified) << "\n";
  if (lo.reuse_contraction) ln << "      reuse_contraction: " << Num(*lo.reuse_contraction) << "\n";
  if (lo.max_step_cuts) ln << "      max_step_cuts: " << *lo.max_step_cuts << "\n";
  if (lo.keep_tangent) ln << "      keep_tangent: " << Bool(*lo.keep_tangent) << "\n";
  if (lo.convergence_test) ln << "      convergence_test: " << WordOf(*lo.convergence_test, kConvergenceTests) << "\n";
  if (lo.predictor) ln << "      predictor: " << WordOf(*lo.predictor, kPredictors) << "\n";
  if (!ln.str().empty()) o << "    lines:\n" << ln.str();
  o << "  statics:\n";
  o << "    max_iterations: " << a.statics.max_iterations << "\n";
  o << "    tolerance: " << Num(a.statics.tolerance) << "\n";
  o << "    load_steps: " << a.statics.load_steps << "\n";
  WriteCouplingYaml(o, a.coupling);
  return o.str();
}

std::uint64_t ScenarioHash(const Scenario& s) {
  std::uint64_t h = 14695981039346656037ull;  // FNV-1a 64 offset basis
  for (unsigned char c : ExpandedScenarioYaml(s)) {
    h ^= c;
    h *= 1099511628211ull;  // FNV 64 prime
  }
  return h;
}

}  // namespace fps::engine
