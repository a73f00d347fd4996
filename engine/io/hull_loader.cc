#include "engine/io/hull_loader.h"

#include <cstdio>
#include <string>

namespace fps::engine {

namespace {

const std::vector<std::pair<std::string, CouplingKind>> kCouplings = {
    {"none", CouplingKind::kNone},
    {"wkc", CouplingKind::kWkc},
    {"stc-global", CouplingKind::kStcGlobal},
    {"stc-condensed", CouplingKind::kStcCondensed}};
const std::vector<std::pair<std::string, OrderingKind>> kOrderings = {
    {"natural", OrderingKind::kNatural}, {"amd", OrderingKind::kAmd}, {"metis", OrderingKind::kMetis}};
const std::vector<std::string> kDofNames = {"surge", "sway", "heave", "roll", "pitch", "yaw"};

std::string Num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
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

}  // namespace

const char* CouplingName(CouplingKind k) {
  for (const auto& [w, v] : kCouplings)
    if (v == k) return w.c_str();
  return "?";
}

void LoadHullSection(ProblemSink& sink, const YAML::Node& node, const EnvironmentSpec& env, HullSpec& h) {
  if (!node.IsDefined() || node.IsNull()) return;
  h.present = true;
  h.line = LineOf(node.Mark());
  MapReader m(sink, node, "hull");
  m.ReadString("name", h.name);
  m.ReadDouble("mass_kg", h.mass_kg, Need::kRequired, Range::Positive());
  m.ReadVec3("cg_m", h.cg_m, Need::kRequired);
  m.ReadVec3("euler_deg", h.euler_deg);
  if (m.ReadVec3("radii_of_gyration_m", h.radii_of_gyration_m, Need::kRequired))
    for (int i = 0; i < 3; ++i)
      if (!(h.radii_of_gyration_m(i) > 0.0))
        sink.Add(m.PathOf("radii_of_gyration_m") + "[" + std::to_string(i) + "]", m.MarkOf("radii_of_gyration_m"),
                 "must be > 0, got " + Num(h.radii_of_gyration_m(i)));
  if (std::abs(h.euler_deg.y()) >= 89.0)
    sink.Add(m.PathOf("euler_deg") + "[1]", m.MarkOf("euler_deg"),
             "pitch must be within ±89° (Euler-angle singularity at ±90°), got " + Num(h.euler_deg.y()));
  {
    const YAML::Node hn = m.Child("hydrostatics");
    if (hn.IsDefined() && !hn.IsNull()) {
      LinearHydrostaticsSpec& hs = h.hydrostatics;
      hs.present = true;
      MapReader r(sink, hn, "hull.hydrostatics");
      r.ReadVec3("reference_point_m", hs.reference_point_m, Need::kRequired);
      ReadMatrix6(r, "stiffness", hs.stiffness, /*symmetric_required=*/false);
      if (!r.Has("stiffness_diagonal") && !r.Has("stiffness_matrix"))
        sink.Add(r.PathOf("stiffness_diagonal"), r.mark(), "required: stiffness_diagonal or stiffness_matrix");
      r.ReadDouble("displaced_volume_m3", hs.displaced_volume_m3, Need::kRequired, Range::Positive());
      r.ReadVec3("buoyancy_centre_m", hs.buoyancy_centre_m, Need::kRequired);
      r.Finish();
      if (hs.buoyancy_centre_m.z() > 0.0)
        sink.Add("hull.hydrostatics.buoyancy_centre_m[2]", r.MarkOf("buoyancy_centre_m"),
                 "the centre of buoyancy must be below the mean water level (z <= 0), got " +
                     Num(hs.buoyancy_centre_m.z()));
    }
  }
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
  (void)env;
}

void LoadCouplingSection(ProblemSink& sink, const YAML::Node& node, CouplingSpec& c) {
  MapReader m(sink, node, "analysis.coupling");
  m.ReadChoice("type", c.kind, kCouplings);
  m.ReadInt("line_substeps", c.line_substeps, Need::kOptional, Range::AtLeast(1, ">= 1"));
  m.ReadChoice("ordering", c.ordering, kOrderings);
  m.ReadBool("symmetric_tangent", c.symmetric_tangent);
  m.Finish();
  if (c.kind == CouplingKind::kStcGlobal && !c.symmetric_tangent)
    sink.Add("analysis.coupling.symmetric_tangent", m.MarkOf("symmetric_tangent"),
             "must be true for type stc-global (the global Cholesky factorisation needs a symmetric matrix)");
}

void CheckHullAndCoupling(ProblemSink& sink, const Scenario& s) {
  if (!s.hull.present) return;
  for (std::size_t i = 0; i < s.lines.size(); ++i) {
    const auto& l = s.lines[i];
    if (!l.top_motion.sinusoids.empty() || !l.top_motion.table_csv.empty())
      sink.Add(InputProblem{l.source.path + ".top_motion",
                            "a line attached to the hull follows the hull; remove its top_motion (or remove "
                            "the hull for an uncoupled run)",
                            sink.file(), l.source.line});
  }
}

void WriteHullYaml(std::ostream& o, const HullSpec& h) {
  if (!h.present) return;
  o << "hull:\n";
  o << "  name: " << h.name << "\n";
  o << "  mass_kg: " << Num(h.mass_kg) << "\n";
  o << "  cg_m: " << Vec(h.cg_m) << "\n";
  o << "  euler_deg: " << Vec(h.euler_deg) << "\n";
  o << "  radii_of_gyration_m: " << Vec(h.radii_of_gyration_m) << "\n";
  if (h.hydrostatics.present) {
    const auto& hs = h.hydrostatics;
    o << "  hydrostatics:\n";
    o << "    reference_point_m: " << Vec(hs.reference_point_m) << "\n";
    WriteMatrix(o, "    ", "stiffness", hs.stiffness);
    o << "    displaced_volume_m3: " << Num(hs.displaced_volume_m3) << "\n";
    o << "    buoyancy_centre_m: " << Vec(hs.buoyancy_centre_m) << "\n";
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
  for (const auto& [w, v] : kOrderings)
    if (v == c.ordering) o << "    ordering: " << w << "\n";
  o << "    symmetric_tangent: " << (c.symmetric_tangent ? "true" : "false") << "\n";
}

}  // namespace fps::engine
