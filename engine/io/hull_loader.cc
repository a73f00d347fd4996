#include "engine/io/hull_loader.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "engine/core/rotations.h"
#include "engine/coupling/weak_coupling.h"
#include "engine/environment/sea_state.h"
#include "engine/hull/morison_hull.h"
#include "engine/io/csv_table.h"

namespace fps::engine {

namespace {

namespace fs = std::filesystem;

const std::vector<std::pair<std::string, CouplingKind>> kCouplings = {
    {"none", CouplingKind::kNone},
    {"wkc", CouplingKind::kWkc},
    {"stc-global", CouplingKind::kStcGlobal},
    {"stc-condensed", CouplingKind::kStcCondensed}};
const std::vector<std::pair<std::string, OrderingKind>> kOrderings = {
    {"natural", OrderingKind::kNatural}, {"amd", OrderingKind::kAmd}, {"metis", OrderingKind::kMetis}};
const std::vector<std::pair<std::string, FactorKind>> kFactors = {{"llt", FactorKind::kLlt},
                                                                 {"ldlt", FactorKind::kLdlt}};
const std::vector<std::pair<std::string, ConnectionKind>> kConnections = {
    {"constraint", ConnectionKind::kConstraint}, {"stiff_element", ConnectionKind::kStiffElement}};
const std::vector<std::pair<std::string, bool>> kHullJacobian = {{"per_step", true}, {"per_iteration", false}};
const std::vector<std::pair<std::string, bool>> kSeabedRefreshScopes = {{"nodes", true}, {"line", false}};
const std::vector<std::string> kDofNames = {"surge", "sway", "heave", "roll", "pitch", "yaw"};
const std::vector<std::pair<std::string, HydrostaticsModel>> kHydrostaticsModels = {
    {"linear", HydrostaticsModel::kLinear},
    {"members", HydrostaticsModel::kMembers},
    {"none", HydrostaticsModel::kNone}};
const std::vector<std::pair<std::string, RadiationModel>> kRadiationModels = {
    {"memory", RadiationModel::kMemory}, {"constant", RadiationModel::kConstant}, {"none", RadiationModel::kNone}};
const std::vector<std::pair<std::string, DriftModel>> kDriftModels = {
    {"none", DriftModel::kNone}, {"mean", DriftModel::kMean}, {"newman", DriftModel::kNewman}};

// "Same point" for a reference point typed twice (hydrostatics vs the WAMIT origin) [m].
constexpr double kPointTolerance_m = 1e-9;
// Pitch limit of every pose the hull is put in (the Euler-angle singularity is at ±90°) [deg].
constexpr double kMaxPitch_deg = 89.0;

template <class E>
std::string WordOf(E value, const std::vector<std::pair<std::string, E>>& choices) {
  for (const auto& [word, v] : choices)
    if (v == value) return word;
  return "?";
}

std::string Num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

std::string Index(const std::string& path, std::size_t i) { return path + "[" + std::to_string(i) + "]"; }

// YAML double-quoted string (file names may hold ':' or '#').
std::string Quote(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

// A list of n numbers.
bool ReadNumbers(ProblemSink& sink, const YAML::Node& n, const std::string& path, int count, double* out) {
  if (!n.IsSequence() || static_cast<int>(n.size()) != count) {
    sink.Add(path, n.Mark(), "expected a list of " + std::to_string(count) + " numbers, got " + Describe(n));
    return false;
  }
  bool good = true;
  for (int i = 0; i < count; ++i) {
    std::string why;
    if (!ScalarToDouble(n[i], out[i], why)) {
      sink.Add(path + "[" + std::to_string(i) + "]", n[i].Mark(), why);
      good = false;
    }
  }
  return good;
}

// A 6×6 matrix given as `<key>_diagonal: [6]` or `<key>_matrix: [[6] x 6]` (rows).
void ReadMatrix6(MapReader& m, const std::string& key, Mat6& out, bool symmetric_required) {
  const std::string dk = key + "_diagonal", mk = key + "_matrix";
  const bool has_d = m.Has(dk), has_m = m.Has(mk);
  if (has_d && has_m) {
    m.sink().Add(m.PathOf(mk), m.MarkOf(mk), "give " + dk + " or " + mk + ", not both");
    return;
  }
  if (has_d) {
    double v[6];
    if (ReadNumbers(m.sink(), m.Child(dk), m.PathOf(dk), 6, v)) {
      out.setZero();
      for (int i = 0; i < 6; ++i) out(i, i) = v[i];
    }
  } else if (has_m) {
    const YAML::Node n = m.Child(mk);
    if (!n.IsSequence() || n.size() != 6) {
      m.sink().Add(m.PathOf(mk), n.Mark(), "expected 6 rows of 6 numbers, got " + Describe(n));
      return;
    }
    Mat6 a;
    bool good = true;
    for (int r = 0; r < 6; ++r) {
      double v[6];
      if (ReadNumbers(m.sink(), n[r], m.PathOf(mk) + "[" + std::to_string(r) + "]", 6, v))
        for (int c = 0; c < 6; ++c) a(r, c) = v[c];
      else
        good = false;
    }
    if (!good) return;
    if (symmetric_required) {
      const double tol = 1e-9 * a.cwiseAbs().maxCoeff();
      if ((a - a.transpose()).cwiseAbs().maxCoeff() > tol) {
        m.sink().Add(m.PathOf(mk), n.Mark(), "must be symmetric (a mass matrix), max |A - A^T| = " +
                                                 Num((a - a.transpose()).cwiseAbs().maxCoeff()));
        return;
      }
    }
    out = a;
  }
}

void WriteMatrix(std::ostream& o, const std::string& indent, const std::string& key, const Mat6& a) {
  bool diagonal = true;
  for (int r = 0; r < 6; ++r)
    for (int c = 0; c < 6; ++c) diagonal = diagonal && (r == c || a(r, c) == 0.0);
  if (diagonal) {
    o << indent << key << "_diagonal: [";
    for (int i = 0; i < 6; ++i) o << (i ? ", " : "") << Num(a(i, i));
    o << "]\n";
    return;
  }
  o << indent << key << "_matrix:\n";
  for (int r = 0; r < 6; ++r) {
    o << indent << "  - [";
    for (int c = 0; c < 6; ++c) o << (c ? ", " : "") << Num(a(r, c));
    o << "]\n";
  }
}

std::string Vec(const Vec3& v) { return "[" + Num(v.x()) + ", " + Num(v.y()) + ", " + Num(v.z()) + "]"; }

// A file named in the scenario: as written, resolved against the scenario's directory.
struct ResolvedFile {
  std::string shown;     // lexically normal, relative if the user's path was relative
  std::string absolute;  // for the expanded scenario (written beside the outputs)
};

ResolvedFile Resolve(const std::string& base_dir, const std::string& file) {
  fs::path p(file);
  if (p.is_relative() && !base_dir.empty()) p = fs::path(base_dir) / p;
  p = p.lexically_normal();
  ResolvedFile r;
  r.shown = p.string();
  std::error_code ec;
  const fs::path abs = fs::absolute(p, ec);
  r.absolute = ec ? r.shown : abs.lexically_normal().string();
  return r;
}

// Reads the string key `key` as a file name and checks that the file can be opened. Returns false
// (with a problem recorded) when absent, invalid or unreadable; fills written and resolved.
bool ReadFileKey(MapReader& m, const std::string& key, const std::string& what, const std::string& base_dir,
                 std::string& written, std::string& resolved) {
  if (!m.ReadString(key, written) || written.empty()) {
    if (m.Has(key) && written.empty()) m.sink().Add(m.PathOf(key), m.MarkOf(key), "must name a file, got ''");
    return false;
  }
  const ResolvedFile f = Resolve(base_dir, written);
  resolved = f.absolute;
  std::error_code ec;
  std::ifstream probe(f.shown);
  if (!fs::is_regular_file(f.shown, ec) || !probe) {
    m.sink().Add(m.PathOf(key), m.MarkOf(key),
                 "cannot open " + what + " '" + written + "' (looked for " + f.absolute + ")");
    return false;
  }
  return true;
}

// Runs a file reader that throws InputError{file, line} and moves its problems into the sink, each
// under the scenario key that named the file. Returns false when the reader found problems.
template <class Fn>
bool CollectReader(ProblemSink& sink, const std::string& key_path, Fn&& read) {
  try {
    read();
    return true;
  } catch (const InputError& e) {
    for (InputProblem p : e.problems()) {
      p.path = p.path.empty() || p.path == "row" ? key_path : key_path + "." + p.path;
      sink.Add(std::move(p));
    }
    return false;
  }
}

// Every wave component's (ω, heading) the potential-flow tables must cover: the regular components
// and the realised sea states (EnvironmentWaveComponents, as the Ocean will see them).
struct ComponentHeading {
  double omega_rad_s;
  double heading_deg;
  std::string where;  // environment.waves.components[i] or .spectra[i]
};

std::vector<ComponentHeading> WaveHeadings(const EnvironmentSpec& env) {
  std::vector<ComponentHeading> out;
  for (std::size_t i = 0; i < env.waves.size(); ++i)
    out.push_back({2.0 * kPi / env.waves[i].period_s, env.waves[i].direction_deg,
                   Index("environment.waves.components", i)});
  for (std::size_t s = 0; s < env.spectra.size(); ++s)
    for (const WaveComponentSpec& c : RealiseSeaState(env.spectra[s]).components)
      out.push_back({2.0 * kPi / c.period_s, c.direction_deg, Index("environment.waves.spectra", s)});
  return out;
}

bool EnvironmentHasProblems(const ProblemSink& sink) {
  for (const auto& p : sink.problems())
    if (p.path.rfind("environment", 0) == 0) return true;
  return false;
}

// Headings (degrees) outside a table: reported once per environment entry.
template <class Lookup>
void CheckHeadings(ProblemSink& sink, const std::string& key_path, const YAML::Mark& mark, const std::string& what,
                   const std::vector<double>& headings, const std::vector<ComponentHeading>& comps, Lookup&& has) {
  std::string last;
  for (const auto& c : comps) {
    if (has(c.omega_rad_s, c.heading_deg) || c.where == last) continue;
    last = c.where;
    sink.Add(key_path, mark,
             "the " + what + " table's headings [" + Num(headings.front()) + ", " + Num(headings.back()) +
                 "] deg (not spanning 360 deg) do not cover the heading " + Num(c.heading_deg) + " deg of " +
                 c.where);
  }
}

void LoadMembers(ProblemSink& sink, MapReader& m, const HullSpec& h, bool pose_ok, HullSpec& out) {
  const YAML::Node list = m.Child("members");
  const std::string path = m.PathOf("members");
  if (!ExpectSequence(sink, list, path)) return;
  const Mat3 A0 = GlobalToBody(h.euler_deg * kDegToRad);
  std::map<std::string, int> first_line;
  for (std::size_t i = 0; i < list.size(); ++i) {
    MapReader r(sink, list[i], Index(path, i));
    HullMemberInput mi;
    mi.line = LineOf(r.mark());
    mi.name = "member" + std::to_string(i);
    if (r.ReadString("name", mi.name)) {
      auto [it, inserted] = first_line.emplace(mi.name, LineOf(r.MarkOf("name")));
      if (!inserted)
        sink.Add(r.PathOf("name"), r.MarkOf("name"),
                 "duplicate member name '" + mi.name + "' (first defined on line " + std::to_string(it->second) + ")");
    }
    r.ReadVec3("end_a_m", mi.end_a_m, Need::kRequired);
    r.ReadVec3("end_b_m", mi.end_b_m, Need::kRequired);
    // Values CheckHullMembers judges (diameter, coefficients, strips) are read without a range here,
    // so each problem is reported once, by the engine's own check below.
    r.ReadDouble("diameter_m", mi.diameter_m, Need::kRequired);
    r.ReadDouble("Cd_normal", mi.Cd_normal);
    r.ReadDouble("Ca_normal", mi.Ca_normal);
    r.ReadDouble("Cd_axial", mi.Cd_axial);
    r.ReadDouble("Ca_axial", mi.Ca_axial);
    r.ReadBool("cap_a", mi.cap_a);
    r.ReadBool("cap_b", mi.cap_b);
    r.ReadBool("buoyancy", mi.buoyancy);
    const bool has_n = r.Has("strips"), has_l = r.Has("strip_length_m");
    double strip_length = 0.0;
    if (has_n && has_l) {
      sink.Add(r.PathOf("strip_length_m"), r.MarkOf("strip_length_m"), "give strips or strip_length_m, not both");
    } else if (has_l) {
      const double L = (mi.end_b_m - mi.end_a_m).norm();
      if (r.ReadDouble("strip_length_m", strip_length, Need::kOptional, Range::Positive()) && L > 0.0)
        // The whole number of equal strips no longer than strip_length_m.
        mi.strips = std::max(1, static_cast<int>(std::ceil(L / strip_length - 1e-9)));
    } else {
      r.ReadInt("strips", mi.strips);
    }
    r.Finish();
    // The engine's member check (MorisonHull demands the same), on the member in body axes.
    HullMemberSpec spec;
    spec.end_a_body_m = pose_ok ? Vec3(A0 * (mi.end_a_m - h.cg_m)) : mi.end_a_m;
    spec.end_b_body_m = pose_ok ? Vec3(A0 * (mi.end_b_m - h.cg_m)) : mi.end_b_m;
    spec.diameter_m = mi.diameter_m;
    spec.Cd_normal = mi.Cd_normal;
    spec.Ca_normal = mi.Ca_normal;
    spec.Cd_axial = mi.Cd_axial;
    spec.Ca_axial = mi.Ca_axial;
    spec.strips = mi.strips;
    for (const InputProblem& p : CheckHullMembers(std::span<const HullMemberSpec>(&spec, 1), "m")) {
      std::string field = p.path.substr(std::string("m[0].").size());
      if (field == "end_a_body_m") field = "end_a_m";
      if (field == "end_b_body_m") field = "end_b_m";
      if (field == "strips" && has_l) field = "strip_length_m";
      const std::string full = r.PathOf(field);
      bool known = false;  // already reported (missing key, wrong type)
      for (const auto& q : sink.problems()) known = known || q.path == full || q.path.rfind(full + "[", 0) == 0;
      std::string msg = p.message;
      using Rename = std::pair<std::string, std::string>;
      for (const auto& [from, to] : {Rename{"end_a_body_m", "end_a_m"}, Rename{"end_b_body_m", "end_b_m"}})
        for (auto at = msg.find(from); at != std::string::npos; at = msg.find(from)) msg.replace(at, from.size(), to);
      if (!known) sink.Add(full, r.MarkOf(field), msg);
    }
    out.members.push_back(mi);
  }
}

void LoadPotentialFlow(ProblemSink& sink, MapReader& m, const EnvironmentSpec& env, const std::string& base_dir,
                       bool env_ok, PotentialFlowSpec& pf) {
  const YAML::Node node = m.Child("potential_flow");
  if (!node.IsDefined() || node.IsNull()) return;
  pf.present = true;
  MapReader r(sink, node, "hull.potential_flow");
  bool scaling_ok = true;
  scaling_ok &= !r.Has("ulen_m") || r.ReadDouble("ulen_m", pf.ulen_m, Need::kOptional, Range::Positive());
  pf.bem_water_density_kg_m3 = env.water_density_kg_m3;
  pf.bem_gravity_m_s2 = env.gravity_m_s2;
  scaling_ok &= !r.Has("bem_water_density_kg_m3") ||
                r.ReadDouble("bem_water_density_kg_m3", pf.bem_water_density_kg_m3, Need::kOptional, Range::Positive());
  scaling_ok &= !r.Has("bem_gravity_m_s2") ||
                r.ReadDouble("bem_gravity_m_s2", pf.bem_gravity_m_s2, Need::kOptional, Range::Positive());
  scaling_ok &= pf.bem_water_density_kg_m3 > 0.0 && pf.bem_gravity_m_s2 > 0.0;  // env may be invalid
  r.ReadVec3("origin_m", pf.origin_m, Need::kRequired);
  const WamitScaling scaling{pf.ulen_m, pf.bem_water_density_kg_m3, pf.bem_gravity_m_s2};
  const std::vector<ComponentHeading> comps = env_ok ? WaveHeadings(env) : std::vector<ComponentHeading>{};

  // Radiation (.1) and its use.
  const bool has_rad =
      ReadFileKey(r, "radiation_file", "radiation file", base_dir, pf.radiation_file, pf.radiation_path);
  if (has_rad && scaling_ok) {
    CollectReader(sink, r.PathOf("radiation_file"), [&] {
      const std::string p = Resolve(base_dir, pf.radiation_file).shown;
      pf.radiation_table = std::make_shared<RadiationTable>(ReadWamit1(p, scaling));
    });
  }
  {
    MapReader rr(sink, r.Child("radiation"), "hull.potential_flow.radiation");
    pf.radiation = pf.radiation_file.empty() ? RadiationModel::kNone : RadiationModel::kMemory;
    const bool model_given = rr.ReadChoice("model", pf.radiation, kRadiationModels);
    const bool t_given = rr.Has("truncation_s"), w_given = rr.Has("frequency_rad_s");
    rr.ReadDouble("truncation_s", pf.truncation_s, Need::kOptional, Range::Positive());
    if (pf.radiation == RadiationModel::kConstant)
      rr.ReadDouble("frequency_rad_s", pf.frequency_rad_s, Need::kRequired, Range::Positive());
    else if (w_given)
      sink.Add(rr.PathOf("frequency_rad_s"), rr.MarkOf("frequency_rad_s"), "used only with model: constant");
    if (t_given && pf.radiation != RadiationModel::kMemory)
      sink.Add(rr.PathOf("truncation_s"), rr.MarkOf("truncation_s"), "used only with model: memory");
    rr.Finish();
    if (pf.radiation != RadiationModel::kNone && pf.radiation_file.empty() && !r.Has("radiation_file"))
      sink.Add(rr.PathOf("model"), rr.MarkOf("model"),
               "model " + WordOf(pf.radiation, kRadiationModels) +
                   " needs hull.potential_flow.radiation_file (a WAMIT .1)");
    if (model_given && pf.radiation == RadiationModel::kNone && !pf.radiation_file.empty())
      sink.Add(r.PathOf("radiation_file"), r.MarkOf("radiation_file"),
               "not used with radiation.model: none (remove one of them)");
    if (const RadiationTable* t = pf.radiation_table.get()) {
      if (pf.radiation == RadiationModel::kMemory && !t->has_infinite_frequency)
        sink.Add(r.PathOf("radiation_file"), r.MarkOf("radiation_file"),
                 "radiation.model memory needs the infinite-frequency added mass A(inf) (a PER = 0 row), which '" +
                     pf.radiation_file + "' does not have");
      if (pf.radiation == RadiationModel::kMemory && t->omega_rad_s.size() >= 2) {
        // The tabulated B(ω) makes the kernel echo near 2π/Δω (radiation.h): the truncation must end
        // before the first echo of the coarsest spacing.
        double dw = 0.0;
        for (std::size_t i = 1; i < t->omega_rad_s.size(); ++i)
          dw = std::max(dw, t->omega_rad_s[i] - t->omega_rad_s[i - 1]);
        const double echo_s = 2.0 * kPi / dw;
        if (pf.truncation_s >= echo_s)
          sink.Add(rr.PathOf("truncation_s"), rr.MarkOf("truncation_s"),
                   "must be < 2 pi / (largest frequency step of the table) = " + Num(echo_s) +
                       " s, where the tabulated kernel echoes, got " + Num(pf.truncation_s));
      }
      if (pf.radiation == RadiationModel::kConstant && !t->omega_rad_s.empty() && pf.frequency_rad_s > 0.0 &&
          (pf.frequency_rad_s < t->omega_rad_s.front() || pf.frequency_rad_s > t->omega_rad_s.back()))
        sink.Add(rr.PathOf("frequency_rad_s"), rr.MarkOf("frequency_rad_s"),
                 "must be within the table's frequencies [" + Num(t->omega_rad_s.front()) + ", " +
                     Num(t->omega_rad_s.back()) + "] rad/s, got " + Num(pf.frequency_rad_s));
    }
  }

  // Excitation (.3).
  if (ReadFileKey(r, "excitation_file", "excitation file", base_dir, pf.excitation_file, pf.excitation_path) &&
      scaling_ok) {
    const bool read_ok = CollectReader(sink, r.PathOf("excitation_file"), [&] {
      const std::string p = Resolve(base_dir, pf.excitation_file).shown;
      pf.excitation_table = std::make_shared<ExcitationTable>(ReadWamit3(p, scaling));
    });
    if (read_ok)
      CheckHeadings(sink, r.PathOf("excitation_file"), r.MarkOf("excitation_file"), "excitation",
                    pf.excitation_table->heading_deg, comps, [&](double w, double b) {
                      return LookupExcitation(*pf.excitation_table, w, b).has_value();
                    });
  }

  // Hydrostatic stiffness (.hst), used by hydrostatics_model linear (checked by the caller).
  if (ReadFileKey(r, "hydrostatics_file", "hydrostatics file", base_dir, pf.hydrostatics_file, pf.hydrostatics_path) &&
      scaling_ok)
    CollectReader(sink, r.PathOf("hydrostatics_file"), [&] {
      pf.hydrostatics_stiffness = ReadWamitHst(Resolve(base_dir, pf.hydrostatics_file).shown, scaling);
    });

  // Mean drift (.8/.9 or CSV) and its use.
  const bool drift_ok = ReadFileKey(r, "drift_file", "drift file", base_dir, pf.drift_file, pf.drift_path);
  const bool csv = pf.drift_file.size() >= 4 && pf.drift_file.compare(pf.drift_file.size() - 4, 4, ".csv") == 0;
  const bool wamit = pf.drift_file.size() >= 2 && (pf.drift_file.compare(pf.drift_file.size() - 2, 2, ".8") == 0 ||
                                                  pf.drift_file.compare(pf.drift_file.size() - 2, 2, ".9") == 0);
  const bool case_given = r.ReadString("drift_csv_case", pf.drift_csv_case);
  if (!pf.drift_file.empty() && !csv && !wamit)
    sink.Add(r.PathOf("drift_file"), r.MarkOf("drift_file"),
             "must end in .8 or .9 (WAMIT mean drift) or .csv (the mean-drift CSV), got '" + pf.drift_file + "'");
  if (csv && !case_given)
    sink.Add(r.PathOf("drift_csv_case"), r.MarkOf("drift_file"),
             "required with a CSV drift_file: the value of its `case` column to use (e.g. restrained)");
  if (case_given && !csv)
    sink.Add(r.PathOf("drift_csv_case"), r.MarkOf("drift_csv_case"), "used only with a CSV drift_file");
  if (drift_ok && scaling_ok && (wamit || (csv && case_given))) {
    const bool read_ok = CollectReader(sink, r.PathOf("drift_file"), [&] {
      const std::string p = Resolve(base_dir, pf.drift_file).shown;
      pf.drift_table = std::make_shared<MeanDriftTable>(csv ? ReadMeanDriftCsv(p, pf.drift_csv_case, scaling)
                                                            : ReadWamitMeanDrift(p, scaling));
    });
    if (read_ok)
      CheckHeadings(sink, r.PathOf("drift_file"), r.MarkOf("drift_file"), "mean-drift", pf.drift_table->heading_deg,
                    comps, [&](double w, double b) { return LookupMeanDrift(*pf.drift_table, w, b).has_value(); });
  }
  pf.drift = pf.drift_file.empty() ? DriftModel::kNone : DriftModel::kMean;
  const bool drift_given = r.ReadChoice("drift", pf.drift, kDriftModels);
  if (pf.drift != DriftModel::kNone && pf.drift_file.empty() && !r.Has("drift_file"))
    sink.Add(r.PathOf("drift"), r.MarkOf("drift"),
             "drift " + WordOf(pf.drift, kDriftModels) + " needs hull.potential_flow.drift_file");
  if (drift_given && pf.drift == DriftModel::kNone && !pf.drift_file.empty())
    sink.Add(r.PathOf("drift_file"), r.MarkOf("drift_file"), "not used with drift: none (remove one of them)");
  r.Finish();
}

void LoadLinearHydrostatics(ProblemSink& sink, MapReader& m, HullSpec& h) {
  const YAML::Node hn = m.Child("hydrostatics");
  if (!hn.IsDefined() || hn.IsNull()) return;
  LinearHydrostaticsSpec& hs = h.hydrostatics;
  const PotentialFlowSpec& pf = h.potential_flow;
  hs.present = true;
  MapReader r(sink, hn, "hull.hydrostatics");
  const bool from_file = !pf.hydrostatics_file.empty();
  if (from_file) {
    // C is about the WAMIT origin: the reference point is that origin.
    hs.stiffness_from_file = true;
    hs.stiffness = pf.hydrostatics_stiffness;
    hs.reference_point_m = pf.origin_m;
    Vec3 given = Vec3::Zero();
    if (r.ReadVec3("reference_point_m", given) && (given - pf.origin_m).norm() > kPointTolerance_m)
      sink.Add(r.PathOf("reference_point_m"), r.MarkOf("reference_point_m"),
               "must be the WAMIT origin hull.potential_flow.origin_m = " + Vec(pf.origin_m) +
                   " (the stiffness comes from hydrostatics_file), got " + Vec(given));
    for (const char* k : {"stiffness_diagonal", "stiffness_matrix"})
      if (r.Has(k))
        sink.Add(r.PathOf(k), r.MarkOf(k),
                 "give the stiffness here or as hull.potential_flow.hydrostatics_file, not both");
  } else {
    r.ReadVec3("reference_point_m", hs.reference_point_m, Need::kRequired);
    ReadMatrix6(r, "stiffness", hs.stiffness, /*symmetric_required=*/false);
    if (!r.Has("stiffness_diagonal") && !r.Has("stiffness_matrix"))
      sink.Add(r.PathOf("stiffness_diagonal"), r.mark(),
               "required: stiffness_diagonal or stiffness_matrix (or hull.potential_flow.hydrostatics_file)");
  }
  r.ReadDouble("displaced_volume_m3", hs.displaced_volume_m3, Need::kRequired, Range::Positive());
  r.ReadVec3("buoyancy_centre_m", hs.buoyancy_centre_m, Need::kRequired);
  r.Finish();
  if (hs.buoyancy_centre_m.z() > 0.0)
    sink.Add("hull.hydrostatics.buoyancy_centre_m[2]", r.MarkOf("buoyancy_centre_m"),
             "the centre of buoyancy must be below the mean water level (z <= 0), got " +
                 Num(hs.buoyancy_centre_m.z()));
}

void LoadHullWind(ProblemSink& sink, MapReader& m, const std::string& base_dir, HullWindSpec& w) {
  const YAML::Node node = m.Child("wind");
  if (!node.IsDefined() || node.IsNull()) return;
  w.present = true;
  MapReader r(sink, node, "hull.wind");
  r.ReadDouble("frontal_area_m2", w.frontal_area_m2, Need::kRequired, Range::NonNegative());
  r.ReadDouble("lateral_area_m2", w.lateral_area_m2, Need::kRequired, Range::NonNegative());
  r.ReadDouble("reference_length_m", w.reference_length_m, Need::kOptional, Range::NonNegative());
  r.ReadVec3("centre_of_pressure_m", w.centre_of_pressure_m, Need::kRequired);
  r.ReadBool("relative_velocity", w.relative_velocity);
  const bool has_rows = r.Has("coefficients"), has_csv = r.Has("coefficients_csv");
  std::vector<std::vector<double>> rows;
  std::vector<int> lines;
  std::string where = r.PathOf("coefficients");
  std::string file = sink.file();
  bool rows_ok = false;
  if (has_rows == has_csv) {
    sink.Add(has_csv ? r.PathOf("coefficients_csv") : r.PathOf("coefficients"), r.mark(),
             has_csv ? "give coefficients or coefficients_csv, not both"
                     : "required: coefficients ([angle_deg, cx, cy, cmz] rows) or coefficients_csv");
  } else if (has_rows) {
    const YAML::Node list = r.Child("coefficients");
    if (ExpectSequence(sink, list, where)) {
      rows_ok = true;
      for (std::size_t i = 0; i < list.size(); ++i) {
        double v[4];
        if (ReadNumbers(sink, list[i], Index(where, i), 4, v)) {
          rows.push_back({v[0], v[1], v[2], v[3]});
          lines.push_back(LineOf(list[i].Mark()));
        } else {
          rows_ok = false;
        }
      }
    }
  } else {
    std::string resolved;
    if (ReadFileKey(r, "coefficients_csv", "wind-coefficient table", base_dir, w.coefficients_csv, resolved)) {
      where = r.PathOf("coefficients_csv");
      file = Resolve(base_dir, w.coefficients_csv).shown;
      rows_ok = ReadCsvRows(sink, where, file, {"angle_deg", "cx", "cy", "cmz"}, rows, lines);
    }
  }
  r.Finish();
  if (!rows_ok) return;
  // Rows: angles strictly increasing, spanning less than 360° (WindCoefficientTable).
  bool good = true;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    if (i > 0 && rows[i][0] <= rows[i - 1][0]) {
      sink.Add(InputProblem{where, "angle_deg must be strictly increasing: " + Num(rows[i][0]) + " follows " +
                                       Num(rows[i - 1][0]), file, lines[i]});
      good = false;
    }
    w.coefficients.push_back({rows[i][0], rows[i][1], rows[i][2], rows[i][3]});
  }
  if (rows.empty()) {
    sink.Add(InputProblem{where, "needs at least one row", file, LineOf(r.mark())});
  } else if (good && rows.back()[0] - rows.front()[0] >= 360.0) {
    sink.Add(InputProblem{where, "the angles must span less than 360 deg (the table is periodic), got " +
                                     Num(rows.front()[0]) + " .. " + Num(rows.back()[0]), file, lines.back()});
  }
}

void LoadPrescribedMotion(ProblemSink& sink, MapReader& m, const HullSpec& h, const std::string& base_dir,
                          PrescribedMotionInput& pm) {
  const YAML::Node node = m.Child("prescribed_motion");
  if (!node.IsDefined() || node.IsNull()) return;
  pm.present = true;
  MapReader r(sink, node, "hull.prescribed_motion");
  pm.mean_position_m = h.cg_m + h.initial_offset_m;
  pm.mean_euler_deg = h.euler_deg;
  r.ReadVec3("mean_position_m", pm.mean_position_m);
  r.ReadVec3("mean_euler_deg", pm.mean_euler_deg);
  double max_pitch = std::abs(pm.mean_euler_deg.y());
  const YAML::Node list = r.Child("sinusoids");
  const std::string spath = r.PathOf("sinusoids");
  const std::vector<std::pair<std::string, int>> dofs = {{"surge", 0}, {"sway", 1}, {"heave", 2},
                                                         {"roll", 3},  {"pitch", 4}, {"yaw", 5}};
  if (ExpectSequence(sink, list, spath)) {
    for (std::size_t i = 0; i < list.size(); ++i) {
      MapReader c(sink, list[i], Index(spath, i));
      HullSinusoidInput s;
      const bool dof_ok = c.ReadChoice("dof", s.dof, dofs, Need::kRequired);
      // The amplitude's unit follows the DOF: metres for translations, degrees for rotations.
      const bool rot = s.dof >= 3;
      const std::string key = rot ? "amplitude_deg" : "amplitude_m", other = rot ? "amplitude_m" : "amplitude_deg";
      if (dof_ok) {
        c.ReadDouble(key, s.amplitude, Need::kRequired);
        if (c.Has(other))
          sink.Add(c.PathOf(other), c.MarkOf(other),
                   std::string("dof ") + dofs[s.dof].first + " takes " + key + (rot ? " (degrees)" : " (metres)"));
      } else {
        c.Has("amplitude_m");
        c.Has("amplitude_deg");
      }
      c.ReadDouble("period_s", s.period_s, Need::kRequired, Range::Positive());
      c.ReadDouble("phase_deg", s.phase_deg);
      c.Finish();
      if (s.dof == 4) max_pitch += std::abs(s.amplitude);
      pm.sinusoids.push_back(s);
    }
  }
  if (r.ReadString("table_csv", pm.table_csv) && !pm.table_csv.empty()) {
    std::string resolved;
    if (ReadFileKey(r, "table_csv", "prescribed-motion table", base_dir, pm.table_csv, resolved)) {
      pm.table_csv_resolved = resolved;
      const std::string shown = Resolve(base_dir, pm.table_csv).shown;
      std::vector<std::vector<double>> rows;
      std::vector<int> lines;
      const std::string where = r.PathOf("table_csv");
      if (ReadCsvRows(sink, where, shown, {"t_s", "surge_m", "sway_m", "heave_m", "roll_deg", "pitch_deg", "yaw_deg"},
                       rows, lines)) {
        double table_pitch = 0.0;
        for (std::size_t i = 0; i < rows.size(); ++i) {
          if (i > 0 && rows[i][0] <= rows[i - 1][0]) {
            sink.Add(InputProblem{where, "t_s must be strictly increasing: " + Num(rows[i][0]) + " follows " +
                                             Num(rows[i - 1][0]), shown, lines[i]});
            continue;
          }
          Vec6 o;
          for (int k = 0; k < 6; ++k) o(k) = rows[i][k + 1];
          table_pitch = std::max(table_pitch, std::abs(o(4)));
          pm.table_t_s.push_back(rows[i][0]);
          pm.table_offsets.push_back(o);
        }
        if (pm.table_t_s.size() < 2)
          sink.Add(InputProblem{where, "a motion table needs at least 2 rows to interpolate, got " +
                                           std::to_string(pm.table_t_s.size()), shown, 0});
        max_pitch += table_pitch;
      }
    }
  }
  r.ReadBool("ramp", pm.ramp);
  r.Finish();
  if (max_pitch >= kMaxPitch_deg)
    sink.Add(r.path(), r.mark(),
             "the pitch may reach " + Num(max_pitch) + " deg (mean + amplitudes); it must stay within ±89 deg "
             "(Euler-angle singularity at ±90 deg)");
}

}  // namespace

const char* CouplingName(CouplingKind k) {
  for (const auto& [w, v] : kCouplings)
    if (v == k) return w.c_str();
  return "?";
}

void LoadHullSection(ProblemSink& sink, const YAML::Node& node, const EnvironmentSpec& env, HullSpec& h) {
  LoadHullSection(sink, node, env, fs::path(sink.file()).parent_path().string(), h);
}

void LoadHullSection(ProblemSink& sink, const YAML::Node& node, const EnvironmentSpec& env,
                     const std::string& base_dir, HullSpec& h) {
  if (!node.IsDefined() || node.IsNull()) return;
  h.present = true;
  h.line = LineOf(node.Mark());
  const bool env_ok = !EnvironmentHasProblems(sink);
  MapReader m(sink, node, "hull");
  m.ReadString("name", h.name);
  if (const YAML::Node mass = m.Child("mass_kg"); mass.IsScalar() && mass.Scalar() == "balance") {
    m.Has("mass_kg");  // consumed
    h.mass_balance = true;
  } else {
    m.ReadDouble("mass_kg", h.mass_kg, Need::kRequired, Range{0.0, std::numeric_limits<double>::infinity(), true, false, "> 0, or the word balance"});
  }
  const bool cg_ok = m.ReadVec3("cg_m", h.cg_m, Need::kRequired);
  const bool euler_ok = m.ReadVec3("euler_deg", h.euler_deg) || !m.Has("euler_deg");
  m.ReadVec3("initial_offset_m", h.initial_offset_m);
  if (m.ReadVec3("radii_of_gyration_m", h.radii_of_gyration_m, Need::kRequired))
    for (int i = 0; i < 3; ++i)
      if (!(h.radii_of_gyration_m(i) > 0.0))
        sink.Add(m.PathOf("radii_of_gyration_m") + "[" + std::to_string(i) + "]", m.MarkOf("radii_of_gyration_m"),
                 "must be > 0, got " + Num(h.radii_of_gyration_m(i)));
  if (std::abs(h.euler_deg.y()) >= kMaxPitch_deg)
    sink.Add(m.PathOf("euler_deg") + "[1]", m.MarkOf("euler_deg"),
             "pitch must be within ±89° (Euler-angle singularity at ±90°), got " + Num(h.euler_deg.y()));

  LoadMembers(sink, m, h, cg_ok && euler_ok, h);
  LoadPotentialFlow(sink, m, env, base_dir, env_ok, h.potential_flow);
  LoadLinearHydrostatics(sink, m, h);

  // Which hydrostatics: explicit, or from what is given (ResolvedHydrostaticsModel).
  h.hydrostatics_model = HydrostaticsModel::kAuto;
  const bool model_given = m.ReadChoice("hydrostatics_model", h.hydrostatics_model, kHydrostaticsModels);
  const PotentialFlowSpec& pf = h.potential_flow;
  if (!pf.hydrostatics_file.empty() && !h.hydrostatics.present)
    sink.Add("hull.potential_flow.hydrostatics_file", m.MarkOf("potential_flow"),
             "needs a hull.hydrostatics block with displaced_volume_m3 and buoyancy_centre_m (the .hst has "
             "only the stiffness)");
  if (!model_given) h.hydrostatics_model = ResolvedHydrostaticsModel(h);
  const std::string model_word = WordOf(h.hydrostatics_model, kHydrostaticsModels);
  switch (h.hydrostatics_model) {
    case HydrostaticsModel::kLinear:
      if (!h.hydrostatics.present)
        sink.Add(m.PathOf("hydrostatics_model"), m.MarkOf("hydrostatics_model"),
                 "linear needs a hull.hydrostatics block");
      break;
    case HydrostaticsModel::kMembers: {
      bool buoyant = false;
      for (const auto& mb : h.members) buoyant = buoyant || mb.buoyancy;
      if (!buoyant)
        sink.Add(m.PathOf("hydrostatics_model"), m.MarkOf("hydrostatics_model"),
                 "members needs at least one member with buoyancy: true in hull.members");
      [[fallthrough]];
    }
    case HydrostaticsModel::kNone:
    case HydrostaticsModel::kAuto:
      if (h.hydrostatics.present)
        sink.Add(m.PathOf("hydrostatics"), m.MarkOf("hydrostatics"),
                 "not used with hydrostatics_model: " + model_word + " (remove one of them)");
      else if (!pf.hydrostatics_file.empty())
        sink.Add("hull.potential_flow.hydrostatics_file", m.MarkOf("potential_flow"),
                 "not used with hydrostatics_model: " + model_word);
      break;
  }

  LoadHullWind(sink, m, base_dir, h.wind);
  LoadPrescribedMotion(sink, m, h, base_dir, h.prescribed_motion);
  ReadMatrix6(m, "added_mass", h.added_mass, /*symmetric_required=*/true);
  ReadMatrix6(m, "damping", h.damping, /*symmetric_required=*/false);
  {
    const YAML::Node f = m.Child("statics_fixed_dofs");
    if (ExpectSequence(sink, f, m.PathOf("statics_fixed_dofs"))) {
      for (std::size_t i = 0; i < f.size(); ++i) {
        int idx = -1;
        for (int k = 0; k < 6; ++k)
          if (f[i].IsScalar() && f[i].Scalar() == kDofNames[k]) idx = k;
        if (idx < 0) {
          std::string msg = "must be one of surge, sway, heave, roll, pitch, yaw, got " + Describe(f[i]);
          sink.Add(m.PathOf("statics_fixed_dofs") + "[" + std::to_string(i) + "]", f[i].Mark(), msg);
        } else {
          h.statics_fixed_dofs.push_back(idx);
        }
      }
    }
  }
  m.Finish();
}

void LoadCouplingSection(ProblemSink& sink, const YAML::Node& node, CouplingSpec& c) {
  MapReader m(sink, node, "analysis.coupling");
  m.ReadChoice("type", c.kind, kCouplings);
  m.ReadInt("line_substeps", c.line_substeps, Need::kOptional, Range::AtLeast(1, ">= 1"));
  m.ReadBool("pipelined", c.pipelined);
  m.ReadBool("wavefront", c.wavefront);
  m.ReadChoice("ordering", c.ordering, kOrderings);
  m.ReadChoice("factorization", c.factorization, kFactors);
  m.ReadBool("symmetric_tangent", c.symmetric_tangent);
  m.ReadChoice("connection", c.connection, kConnections);
  m.ReadDouble("connection_stiffness_factor", c.connection_stiffness_factor, Need::kOptional, Range::Positive());
  m.ReadChoice("hull_jacobian", c.hull_jacobian_per_step, kHullJacobian);
  m.ReadInt("hull_jacobian_interval_steps", c.hull_jacobian_interval_steps, Need::kOptional,
            Range::AtLeast(1, ">= 1"));
  m.ReadDouble("seabed_tangent_refresh", c.seabed_tangent_refresh, Need::kOptional, Range::NonNegative());
  m.ReadChoice("seabed_refresh", c.seabed_refresh_nodes, kSeabedRefreshScopes);
  m.ReadInt("line_iterations", c.line_iterations, Need::kOptional, Range::AtLeast(0, ">= 0"));
  m.Finish();
  if (c.pipelined && c.kind != CouplingKind::kWkc)
    sink.Add("analysis.coupling.pipelined", m.MarkOf("pipelined"),
             "is a weak-coupling scheme: true needs type wkc (strong coupling solves the hull with the lines)");
  if (c.kind == CouplingKind::kStcGlobal && !c.symmetric_tangent)
    sink.Add("analysis.coupling.symmetric_tangent", m.MarkOf("symmetric_tangent"),
             "must be true for type stc-global (the global Cholesky factorisation needs a symmetric matrix)");
}

void CheckHullAndCoupling(ProblemSink& sink, const Scenario& s) {
  // Per-line time steps: weak coupling (or a prescribed hull) only, each dividing the hull step.
  const bool per_line_ok = s.hull.present && (s.analysis.coupling.kind == CouplingKind::kWkc);
  std::vector<double> dts;
  std::vector<std::string> names;
  for (std::size_t i = 0; i < s.lines.size(); ++i) {
    const auto& l = s.lines[i];
    if (l.dt_s > 0.0 && !per_line_ok)
      sink.Add(InputProblem{l.source.path + ".dt_s",
                            "a line's own time step needs a hull with analysis.coupling.type wkc (StC advances "
                            "every line with the system step; without a hull use analysis.dt_s)",
                            sink.file(), l.source.line});
    dts.push_back(l.dt_s);
    names.push_back(l.name);
  }
  if (per_line_ok && s.analysis.dt_s > 0.0) {
    try {
      LineSubstepsFromDt(s.analysis.dt_s, dts, names);
    } catch (const InputError& e) {
      for (InputProblem p : e.problems()) {
        p.file = sink.file();
        for (std::size_t i = 0; i < s.lines.size(); ++i)
          if (p.path == s.lines[i].source.path + ".dt_s") p.line = s.lines[i].source.line;
        sink.Add(p);
      }
    }
  }
  if (!s.hull.present) return;
  for (std::size_t i = 0; i < s.lines.size(); ++i) {
    const auto& l = s.lines[i];
    if (!l.top_motion.sinusoids.empty() || !l.top_motion.table_csv.empty())
      sink.Add(InputProblem{l.source.path + ".top_motion",
                            "a line attached to the hull follows the hull; remove its top_motion (or remove "
                            "the hull for an uncoupled run)",
                            sink.file(), s.hull.line});
  }
  const HullSpec& h = s.hull;
  if (h.prescribed_motion.present && s.analysis.coupling.kind != CouplingKind::kWkc)
    sink.Add(InputProblem{"hull.prescribed_motion",
                          std::string("a prescribed hull drives its lines as in weak coupling: analysis.coupling.type "
                                      "must be wkc, got ") + CouplingName(s.analysis.coupling.kind),
                          sink.file(), h.line});
  if (h.potential_flow.radiation == RadiationModel::kMemory && s.analysis.dt_s > 0.0 &&
      h.potential_flow.truncation_s < s.analysis.dt_s)
    sink.Add(InputProblem{"hull.potential_flow.radiation.truncation_s",
                          "must be >= analysis.dt_s = " + Num(s.analysis.dt_s) +
                              " (the kernel is sampled at the hull step), got " + Num(h.potential_flow.truncation_s),
                          sink.file(), h.line});
}

void WriteHullYaml(std::ostream& o, const HullSpec& h) {
  if (!h.present) return;
  o << "hull:\n";
  o << "  name: " << h.name << "\n";
  if (h.mass_balance)
    o << "  mass_kg: balance\n";
  else
    o << "  mass_kg: " << Num(h.mass_kg) << "\n";
  o << "  cg_m: " << Vec(h.cg_m) << "\n";
  o << "  euler_deg: " << Vec(h.euler_deg) << "\n";
  o << "  initial_offset_m: " << Vec(h.initial_offset_m) << "\n";
  o << "  radii_of_gyration_m: " << Vec(h.radii_of_gyration_m) << "\n";
  o << "  hydrostatics_model: " << WordOf(ResolvedHydrostaticsModel(h), kHydrostaticsModels) << "\n";
  if (h.hydrostatics.present) {
    const auto& hs = h.hydrostatics;
    o << "  hydrostatics:\n";
    o << "    reference_point_m: " << Vec(hs.reference_point_m) << "\n";
    if (!hs.stiffness_from_file) WriteMatrix(o, "    ", "stiffness", hs.stiffness);
    o << "    displaced_volume_m3: " << Num(hs.displaced_volume_m3) << "\n";
    o << "    buoyancy_centre_m: " << Vec(hs.buoyancy_centre_m) << "\n";
  }
  o << "  members:" << (h.members.empty() ? " []" : "") << "\n";
  for (const auto& mb : h.members) {
    o << "    - name: " << Quote(mb.name) << "\n";
    o << "      end_a_m: " << Vec(mb.end_a_m) << "\n";
    o << "      end_b_m: " << Vec(mb.end_b_m) << "\n";
    o << "      diameter_m: " << Num(mb.diameter_m) << "\n";
    o << "      Cd_normal: " << Num(mb.Cd_normal) << "\n";
    o << "      Ca_normal: " << Num(mb.Ca_normal) << "\n";
    o << "      Cd_axial: " << Num(mb.Cd_axial) << "\n";
    o << "      Ca_axial: " << Num(mb.Ca_axial) << "\n";
    o << "      cap_a: " << (mb.cap_a ? "true" : "false") << "\n";
    o << "      cap_b: " << (mb.cap_b ? "true" : "false") << "\n";
    o << "      strips: " << mb.strips << "\n";
    o << "      buoyancy: " << (mb.buoyancy ? "true" : "false") << "\n";
  }
  if (h.potential_flow.present) {
    const PotentialFlowSpec& pf = h.potential_flow;
    o << "  potential_flow:\n";
    // Resolved absolute paths: the expanded file is written beside a run's outputs.
    if (!pf.radiation_file.empty()) o << "    radiation_file: " << Quote(pf.radiation_path) << "\n";
    if (!pf.excitation_file.empty()) o << "    excitation_file: " << Quote(pf.excitation_path) << "\n";
    if (!pf.hydrostatics_file.empty()) o << "    hydrostatics_file: " << Quote(pf.hydrostatics_path) << "\n";
    if (!pf.drift_file.empty()) o << "    drift_file: " << Quote(pf.drift_path) << "\n";
    if (!pf.drift_csv_case.empty()) o << "    drift_csv_case: " << Quote(pf.drift_csv_case) << "\n";
    o << "    ulen_m: " << Num(pf.ulen_m) << "\n";
    o << "    bem_water_density_kg_m3: " << Num(pf.bem_water_density_kg_m3) << "\n";
    o << "    bem_gravity_m_s2: " << Num(pf.bem_gravity_m_s2) << "\n";
    o << "    origin_m: " << Vec(pf.origin_m) << "\n";
    o << "    radiation:\n";
    o << "      model: " << WordOf(pf.radiation, kRadiationModels) << "\n";
    if (pf.radiation == RadiationModel::kMemory) o << "      truncation_s: " << Num(pf.truncation_s) << "\n";
    if (pf.radiation == RadiationModel::kConstant) o << "      frequency_rad_s: " << Num(pf.frequency_rad_s) << "\n";
    o << "    drift: " << WordOf(pf.drift, kDriftModels) << "\n";
  }
  if (h.wind.present) {
    const HullWindSpec& w = h.wind;
    o << "  wind:\n";
    o << "    frontal_area_m2: " << Num(w.frontal_area_m2) << "\n";
    o << "    lateral_area_m2: " << Num(w.lateral_area_m2) << "\n";
    o << "    reference_length_m: " << Num(w.reference_length_m) << "\n";
    o << "    centre_of_pressure_m: " << Vec(w.centre_of_pressure_m) << "\n";
    o << "    relative_velocity: " << (w.relative_velocity ? "true" : "false") << "\n";
    // Inline, whether they came from a CSV or not: the expanded file needs no other file and its
    // hash covers the values.
    o << "    coefficients:\n";
    for (const auto& r : w.coefficients)
      o << "      - [" << Num(r.angle_deg) << ", " << Num(r.cx) << ", " << Num(r.cy) << ", " << Num(r.cmz) << "]\n";
  }
  if (h.prescribed_motion.present) {
    const PrescribedMotionInput& pm = h.prescribed_motion;
    o << "  prescribed_motion:\n";
    o << "    mean_position_m: " << Vec(pm.mean_position_m) << "\n";
    o << "    mean_euler_deg: " << Vec(pm.mean_euler_deg) << "\n";
    o << "    sinusoids:" << (pm.sinusoids.empty() ? " []" : "") << "\n";
    for (const auto& s : pm.sinusoids)
      o << "      - {dof: " << kDofNames[s.dof] << ", " << (s.dof >= 3 ? "amplitude_deg: " : "amplitude_m: ")
        << Num(s.amplitude) << ", period_s: " << Num(s.period_s) << ", phase_deg: " << Num(s.phase_deg) << "}\n";
    if (!pm.table_csv.empty()) o << "    table_csv: " << Quote(pm.table_csv_resolved) << "\n";
    o << "    ramp: " << (pm.ramp ? "true" : "false") << "\n";
  }
  WriteMatrix(o, "  ", "added_mass", h.added_mass);
  WriteMatrix(o, "  ", "damping", h.damping);
  o << "  statics_fixed_dofs: [";
  for (std::size_t i = 0; i < h.statics_fixed_dofs.size(); ++i)
    o << (i ? ", " : "") << kDofNames[h.statics_fixed_dofs[i]];
  o << "]\n";
}

void WriteCouplingYaml(std::ostream& o, const CouplingSpec& c) {
  o << "  coupling:\n";
  o << "    type: " << CouplingName(c.kind) << "\n";
  o << "    line_substeps: " << c.line_substeps << "\n";
  o << "    pipelined: " << (c.pipelined ? "true" : "false") << "\n";
  o << "    wavefront: " << (c.wavefront ? "true" : "false") << "\n";
  for (const auto& [w, v] : kOrderings)
    if (v == c.ordering) o << "    ordering: " << w << "\n";
  for (const auto& [w, v] : kFactors)
    if (v == c.factorization) o << "    factorization: " << w << "\n";
  o << "    symmetric_tangent: " << (c.symmetric_tangent ? "true" : "false") << "\n";
  for (const auto& [w, v] : kConnections)
    if (v == c.connection) o << "    connection: " << w << "\n";
  o << "    connection_stiffness_factor: " << Num(c.connection_stiffness_factor) << "\n";
  o << "    hull_jacobian: " << (c.hull_jacobian_per_step ? "per_step" : "per_iteration") << "\n";
  o << "    hull_jacobian_interval_steps: " << c.hull_jacobian_interval_steps << "\n";
  o << "    seabed_tangent_refresh: " << Num(c.seabed_tangent_refresh) << "\n";
  o << "    seabed_refresh: " << (c.seabed_refresh_nodes ? "nodes" : "line") << "\n";
  o << "    line_iterations: " << c.line_iterations << "\n";
}

}  // namespace fps::engine
