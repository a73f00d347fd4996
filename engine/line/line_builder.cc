#include "engine/line/line_builder.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "engine/core/error.h"

namespace fps::engine {

std::vector<double> MeshArclengths(const std::vector<double>& seg_len,
                                   const std::vector<double>& seg_h, const std::vector<int>& seg_n,
                                   const std::vector<std::pair<double, double>>& zones,
                                   const std::vector<double>& zone_h) {
  std::vector<double> s{0.0};
  double s0 = 0.0;
  for (std::size_t k = 0; k < seg_len.size(); ++k) {
    const double s1 = s0 + seg_len[k];
    if (seg_n[k] > 0) {  // an explicit count: uniform, refinement does not apply
      for (int i = 1; i <= seg_n[k]; ++i) s.push_back(i == seg_n[k] ? s1 : s0 + seg_len[k] * i / seg_n[k]);
      s0 = s1;
      continue;
    }
    // Breakpoints: the segment ends and every zone edge inside the segment. Each interval between
    // breakpoints gets uniform elements no longer than its target size.
    std::vector<double> br{s0, s1};
    for (const auto& z : zones)
      for (double b : {z.first, z.second})
        if (b > s0 && b < s1) br.push_back(b);
    std::sort(br.begin(), br.end());
    for (std::size_t i = 0; i + 1 < br.size(); ++i) {
      const double a = br[i], b = br[i + 1];
      if (b - a <= 1e-9) continue;
      const double mid = 0.5 * (a + b);
      double h = seg_h[k];
      for (std::size_t z = 0; z < zones.size(); ++z)
        if (mid > zones[z].first && mid < zones[z].second && zone_h[z] > 0) h = std::min(h, zone_h[z]);
      // 1e-9 relative slack so an exact multiple does not get an extra element from round-off.
      const int n = std::max(1, static_cast<int>(std::ceil((b - a) / h - 1e-9)));
      for (int j = 1; j <= n; ++j) s.push_back(j == n ? b : a + (b - a) * j / n);
    }
    s0 = s1;
  }
  return s;
}

BuiltLine BuildLine(const Scenario& sc, const LineSpec& spec) {
  const auto& env = sc.environment;
  const double rho = env.water_density_kg_m3, g = env.gravity_m_s2;
  BuiltLine out;
  LineModel& m = out.model;
  m.name = spec.name;
  m.anchor = spec.anchor;
  m.gravity_m_s2 = g;
  m.kinematics_interval_s = env.kinematics_interval_s;
  m.kinematics_interval_max_s = env.kinematics_interval_max_s;
  m.seabed.z_m = -env.depth_m;
  m.seabed.stiffness_Pa_per_m = env.seabed.stiffness_Pa_per_m;
  m.seabed.damping_Pa_s_per_m = env.seabed.damping_Pa_s_per_m;
  m.seabed.friction_coefficient = env.seabed.friction_coefficient;
  m.seabed.friction_velocity_m_s = env.seabed.friction_velocity_m_s;
  m.seabed.smoothing_fraction = env.seabed.smoothing_fraction;

  // --- The analytic catenary in the vertical plane through anchor and top ----------------------
  const Vec3 span = spec.top - spec.anchor;
  const double hspan = std::hypot(span.x(), span.y());
  CatenaryProblem& cp = out.catenary_problem;
  std::vector<const LineTypeSpec*> types;
  for (const auto& seg : spec.segments) {
    const LineTypeSpec* t = sc.FindLineType(seg.type);
    FPS_DEMAND(t != nullptr, "validated line type " << seg.type);
    types.push_back(t);
    const double Ab = 0.25 * kPi * t->buoyancy_diameter_m * t->buoyancy_diameter_m;
    cp.segments.push_back({seg.length_m, (t->mass_per_length_kg_m - rho * Ab) * g, t->EA_N});
  }
  cp.horizontal_span_m = hspan;
  cp.vertical_span_m = span.z();
  cp.anchor_on_seabed = std::abs(spec.anchor.z() + env.depth_m) <= kOnSeabedTolerance_m;
  // A weightless line (neutrally buoyant, e.g. the taut-string verification case) has no catenary:
  // it starts straight along the chord with the uniform tension T that stretches the segments to
  // reach it, sum L_k (1 + T / EA_k) = chord. "Weightless" allows the rounding of m - rho A_b.
  constexpr double kWeightlessRelTol = 1e-9;  // of the weight in air
  bool weightless = true;
  for (std::size_t k = 0; k < cp.segments.size(); ++k)
    weightless = weightless && std::abs(cp.segments[k].wet_weight_N_m) <=
                                   kWeightlessRelTol * types[k]->mass_per_length_kg_m * g;
  const double chord = span.norm();
  double straight_T = 0.0;
  if (weightless) {
    double L = 0.0, compliance = 0.0;
    for (const auto& s : cp.segments) {
      L += s.length_m;
      compliance += s.length_m / s.EA_N;
    }
    straight_T = (chord - L) / compliance;
    CatenarySolution& c = out.catenary;
    c.converged = straight_T > 0.0;
    c.message = c.converged ? "weightless line: straight along the chord"
                            : "weightless line as long as or longer than the chord: slack, no unique shape";
    c.H_N = straight_T * hspan / chord;
    c.V_anchor_N = c.V_top_N = straight_T * span.z() / chord;
  } else {
    out.catenary = SolveElasticCatenary(cp);
  }
  if (!out.catenary.converged) {
    NumericalFailure f;
    f.line = spec.name;
    f.what = "no elastic-catenary start shape: " + out.catenary.message;
    throw NumericalError(f);
  }

  // --- Mesh ---------------------------------------------------------------------------------------
  std::vector<double> seg_len, seg_h;
  std::vector<int> seg_n;
  double total = 0.0;
  for (const auto& seg : spec.segments) {
    seg_len.push_back(seg.length_m);
    seg_h.push_back(seg.element_length_m);
    seg_n.push_back(seg.element_count);
    total += seg.length_m;
  }
  std::vector<std::pair<double, double>> zones;
  std::vector<double> zone_h;
  if (spec.top_refinement.element_length_m > 0) {
    zones.emplace_back(total - spec.top_refinement.length_m, total);
    zone_h.push_back(spec.top_refinement.element_length_m);
  }
  if (spec.touchdown_refinement.element_length_m > 0) {
    // Taut lines touch down at the anchor.
    const double td = out.catenary.touchdown_arclength_m;
    zones.emplace_back(td - spec.touchdown_refinement.length_m, td + spec.touchdown_refinement.length_m);
    zone_h.push_back(spec.touchdown_refinement.element_length_m);
  }
  m.s0_m = MeshArclengths(seg_len, seg_h, seg_n, zones, zone_h);
  const int nn = m.num_nodes();

  // --- Element properties ---------------------------------------------------------------------------
  std::vector<double> seg_end(seg_len.size());
  std::partial_sum(seg_len.begin(), seg_len.end(), seg_end.begin());
  m.elements.resize(nn - 1);
  m.node_segment.assign(nn, 0);
  std::size_t k = 0;
  for (int e = 0; e + 1 < nn; ++e) {
    const double mid = 0.5 * (m.s0_m[e] + m.s0_m[e + 1]);
    while (k + 1 < seg_end.size() && mid > seg_end[k]) ++k;
    const LineTypeSpec& t = *types[k];
    ElementProps& p = m.elements[e];
    const double L0 = m.s0_m[e + 1] - m.s0_m[e];
    const double D = t.diameter_m;
    const double Ab = 0.25 * kPi * t.buoyancy_diameter_m * t.buoyancy_diameter_m;
    p.L0 = L0;
    p.EA = t.EA_N;
    p.c_axial = t.axial_damping_Ns;
    p.mass = t.mass_per_length_kg_m * L0;
    p.wet_weight = (t.mass_per_length_kg_m - rho * Ab) * g * L0;
    p.drag_n = 0.5 * rho * t.Cdn * D * L0;
    p.drag_t = 0.5 * rho * t.Cdt * kPi * D * L0;
    p.added_n = rho * t.Can * Ab * L0;
    p.added_t = rho * t.Cat * Ab * L0;
    p.displaced = rho * Ab * L0;
    p.contact = D * L0;
    p.compression = t.compression;
    m.node_segment[e] = static_cast<int>(k);
  }
  m.node_segment[nn - 1] = m.node_segment[nn - 2];
  m.node_contact_m2.assign(nn, 0.0);
  m.node_weight_N.assign(nn, 0.0);
  for (int e = 0; e + 1 < nn; ++e) {
    for (int j : {e, e + 1}) {
      m.node_contact_m2[j] += 0.5 * m.elements[e].contact;
      m.node_weight_N[j] += 0.5 * m.elements[e].wet_weight;
    }
  }

  // --- Start shape ---------------------------------------------------------------------------------------
  const Vec3 eh = hspan > 0 ? Vec3(span.x() / hspan, span.y() / hspan, 0.0) : Vec3(1, 0, 0);
  out.x0.resize(nn);
  for (int i = 0; i < nn; ++i) {
    if (weightless) {
      // Stretched arclength along the chord: each segment's share grows by T / EA_k.
      double stretched = 0.0, s_left = m.s0_m[i];
      for (const auto& seg : cp.segments) {
        const double l = std::min(s_left, seg.length_m);
        stretched += l * (1.0 + straight_T / seg.EA_N);
        s_left -= l;
        if (s_left <= 0.0) break;
      }
      out.x0[i] = spec.anchor + (stretched / chord) * span;
      continue;
    }
    const CatenaryPoint cpnt = EvaluateCatenary(cp, out.catenary, m.s0_m[i]);
    out.x0[i] = spec.anchor + cpnt.x_m * eh + Vec3(0, 0, cpnt.z_m);
  }
  // Grounded nodes start at the penetration where the seabed spring carries their weight, so the
  // first Newton iteration already sees the contact force (the penalty's kink at zero penetration
  // otherwise makes Newton bounce between free fall and a stiff spring).
  for (int i = 1; i + 1 < nn; ++i) {
    if (out.x0[i].z() > m.seabed.z_m + kOnSeabedTolerance_m) continue;
    const double kA = m.seabed.stiffness_Pa_per_m * m.node_contact_m2[i];
    if (m.node_weight_N[i] > 0.0 && kA > 0.0) out.x0[i].z() = m.seabed.z_m - m.node_weight_N[i] / kA;
  }
  out.x0.front() = spec.anchor;
  out.x0.back() = spec.top;
  return out;
}

bool LineHasFrames(const Scenario& sc, const LineSpec& spec) {
  for (const auto& seg : spec.segments) {
    const LineTypeSpec* t = sc.FindLineType(seg.type);
    if (t != nullptr && t->element == LineElementKind::kFrame) return true;
  }
  return false;
}

FrameLineModel BuildFrameLine(const Scenario& sc, const LineSpec& spec, const BuiltLine& built) {
  FrameLineModel f;
  f.line = built.model;
  const LineModel& m = f.line;
  const int ne = m.num_elements();
  f.kind.assign(ne, ElementKind::kTruss);
  f.frame.resize(ne);
  f.node_rotary_inertia_kg_m2.assign(m.num_nodes(), 0.0);
  for (int e = 0; e < ne; ++e) {
    const SegmentSpec& seg = spec.segments[m.node_segment[e]];
    const LineTypeSpec* t = sc.FindLineType(seg.type);
    FPS_DEMAND(t != nullptr, "validated line type " << seg.type);
    if (t->element != LineElementKind::kFrame) continue;
    const ElementProps& p = m.elements[e];
    f.kind[e] = ElementKind::kFrame;
    f.frame[e] = {p.L0, p.EA, p.c_axial, t->EI_Nm2, t->EI_Nm2, t->GJ_Nm2};
    f.line.elements[e].compression = true;
    const double r2 = t->diameter_m * t->diameter_m / 16.0;
    for (int j : {e, e + 1}) f.node_rotary_inertia_kg_m2[j] += 0.5 * p.mass * r2;
  }
  f.anchor_end = spec.anchor_end == LineEndKind::kClamped ? EndCondition::kClamped : EndCondition::kPinned;
  f.top_end = spec.top_end == LineEndKind::kClamped ? EndCondition::kClamped : EndCondition::kPinned;
  f.top_spring_Nm_rad = spec.top_rotational_stiffness_Nm_rad;
  return f;
}

}  // namespace fps::engine
