#include "engine/hull/morison_hull.h"

#include <algorithm>
#include <bit>
#include <cstdint>
#include <cmath>
#include <sstream>
#include <utility>

#include "engine/core/ramp.h"
#include "engine/core/rotations.h"
#include "engine/hull/circular_segment.h"

namespace fps::engine {
namespace {

const StillWater kStillWater;

std::string Num(double v) {
  std::ostringstream os;
  os.precision(10);
  os << v;
  return os.str();
}

bool Finite(const Vec3& v) { return v.allFinite(); }

// Added mass m acting along the projector P at lever r (global, about the CG) on [a_G; ω̇_g]: the
// reaction is f = −m P (a_G + ω̇_g × r) = −m P (a_G − [r]× ω̇_g), its moment r × f, so
//   M += m [ P, −P [r]× ; [r]× P, −[r]× P [r]× ]   (symmetric, positive semi-definite: m Jᵀ P J,
// J = [I, −[r]×]). rot_inertia adds a mass spread along the axis about r: (m l²/12) P in the ω̇ block.
// The lower-left block is written as the transpose of the upper-right and the ω̇ block symmetrised,
// so M stays symmetric bit for bit.
// Added mass m acting along the projector P at lever r (global, about the CG) on [a_G; ω̇_g]: the
// reaction is f = −m P (a_G + ω̇_g × r) = −m P (a_G − [r]× ω̇_g), its moment r × f, so the increment is
//   m [ P, −P [r]× ; [r]× P, −[r]× P [r]× ]   (symmetric, positive semi-definite: m Jᵀ P J,
// J = [I, −[r]×]). rot_inertia adds a mass spread along the axis about r: (m l²/12) P in the ω̇ block.
// The lower-left block is written as the transpose of the upper-right and the ω̇ block symmetrised,
// so M stays symmetric bit for bit. Every entry of the 6×6 receives exactly one term, so summing
// these increments later, in the same order, is the same IEEE additions as adding each block in
// place (the running sum this replaced).
Mat6 PointAddedMass(double m, const Mat3& P, const Vec3& r, double rot_inertia) {
  const Mat3 S = Skew(r);
  const Mat3 PS = P * S;
  const Mat3 coupling = -m * PS;
  const Mat3 rr = -m * (S * PS) + rot_inertia * P;
  Mat6 C;
  C.block<3, 3>(0, 0) = m * P;
  C.block<3, 3>(0, 3) = coupling;
  C.block<3, 3>(3, 0) = coupling.transpose();
  C.block<3, 3>(3, 3) = 0.5 * (rr + rr.transpose());
  return C;
}

}  // namespace

std::vector<InputProblem> CheckHullMembers(std::span<const HullMemberSpec> members,
                                           const std::string& path) {
  std::vector<InputProblem> problems;
  for (std::size_t i = 0; i < members.size(); ++i) {
    const HullMemberSpec& m = members[i];
    const std::string p = path + "[" + std::to_string(i) + "].";
    auto add = [&](const std::string& field, const std::string& msg) {
      problems.push_back(InputProblem{p + field, msg, "", 0});
    };
    if (!Finite(m.end_a_body_m)) add("end_a_body_m", "must be finite");
    if (!Finite(m.end_b_body_m)) add("end_b_body_m", "must be finite");
    if (Finite(m.end_a_body_m) && Finite(m.end_b_body_m) && m.end_a_body_m == m.end_b_body_m)
      add("end_b_body_m", "must differ from end_a_body_m (a member needs a length)");
    if (!(m.diameter_m > 0.0 && std::isfinite(m.diameter_m)))
      add("diameter_m", "must be > 0, got " + Num(m.diameter_m));
    const std::pair<const char*, double> coefficients[] = {{"Cd_normal", m.Cd_normal},
                                                           {"Ca_normal", m.Ca_normal},
                                                           {"Cd_axial", m.Cd_axial},
                                                           {"Ca_axial", m.Ca_axial}};
    for (const auto& [name, value] : coefficients)
      if (!(value >= 0.0 && std::isfinite(value))) add(name, "must be >= 0, got " + Num(value));
    if (m.strips < 1) add("strips", "must be >= 1, got " + std::to_string(m.strips));
  }
  return problems;
}

MorisonHull::MorisonHull(std::vector<HullMemberSpec> members, double rho_kg_m3, double g_m_s2,
                         const FluidField* fluid, MorisonParts parts)
    : specs_(std::move(members)), rho_(rho_kg_m3), g_(g_m_s2), fluid_(fluid), parts_(parts) {
  FPS_DEMAND(rho_ > 0.0 && g_ > 0.0, "rho=" << rho_ << " g=" << g_);
  const std::vector<InputProblem> problems = CheckHullMembers(specs_, "members");
  FPS_DEMAND(problems.empty(), problems.front().ToString());
  int n_strips = 0, n_nodes = 0;
  members_.reserve(specs_.size());
  for (const HullMemberSpec& spec : specs_) {
    Member m;
    m.a_body = spec.end_a_body_m;
    m.b_body = spec.end_b_body_m;
    m.length = (m.b_body - m.a_body).norm();
    m.e_body = (m.b_body - m.a_body) / m.length;
    m.dl = m.length / spec.strips;
    m.radius = 0.5 * spec.diameter_m;
    m.area = kPi * m.radius * m.radius;
    m.cap_volume = kPi * spec.diameter_m * spec.diameter_m * spec.diameter_m / 12.0;
    m.first_strip = n_strips;
    m.first_node = n_nodes;
    n_strips += spec.strips;
    n_nodes += spec.strips + 1;
    members_.push_back(m);
  }
  nodes_.assign(n_nodes, Vec3::Zero());
  strips_.assign(n_strips, Wet{});
  waterplane_.assign(n_strips, 0.0);
  caps_.assign(2 * members_.size(), Wet{});
  axis_.assign(members_.size(), Vec3::Zero());
  sigma_.assign(members_.size(), 0.0);
  down_.assign(members_.size(), Vec3::Zero());
  projector_.assign(members_.size(), Mat3::Identity());
  centripetal_axis_.assign(members_.size(), Vec3::Zero());
  strip_member_.assign(n_strips, 0);
  for (std::size_t j = 0; j < members_.size(); ++j)
    for (int i = 0; i < specs_[j].strips; ++i) strip_member_[members_[j].first_strip + i] = static_cast<int>(j);
  const std::size_t n_items = n_strips + caps_.size();
  u_fluid_.assign(n_items, Vec3::Zero());
  a_fluid_.assign(n_items, Vec3::Zero());
  contribution_.assign(n_items, Contribution{});
  fully_wet_.assign(n_items, 0);
  on_grid_.assign(n_items, 0);
  SetRunner(nullptr, 1);
}

void MorisonHull::SetRunner(ParallelRunner* runner, int chunks) {
  FPS_DEMAND(chunks >= 1, "chunks " << chunks);
  runner_ = runner;
  chunks_ = chunks;
  const int n_items = static_cast<int>(contribution_.size());
  chunk_capacity_ = (n_items + chunks - 1) / chunks;
  const std::size_t n = static_cast<std::size_t>(chunk_capacity_) * static_cast<std::size_t>(chunks);
  wet_index_.assign(n, 0);
  wet_points_.assign(n, Vec3::Zero());
  wet_u_.assign(n, Vec3::Zero());
  wet_a_.assign(n, Vec3::Zero());
  grid_index_.assign(n, 0);
  grid_points_.assign(n, Vec3::Zero());
  grid_u_.assign(n, Vec3::Zero());
  grid_a_.assign(n, Vec3::Zero());
  grid_state_.assign(n, WaveState{});
  chunk_grid_items_.assign(chunks, 0);
  ahead_done_.assign(chunks, 0);
  ahead_ = false;
}

void MorisonHull::EnableTimeGrid(double interval_s, double ramp_s) {
  FPS_DEMAND(interval_s > 0.0 && std::isfinite(interval_s), "kinematics interval " << interval_s);
  FPS_DEMAND(fluid_ != nullptr && fluid_->SupportsWaveSamples(),
             "the hull's kinematics time grid needs a fluid field with wave samples");
  grid_interval_s_ = interval_s;
  grid_ramp_s_ = ramp_s;
  grid_valid_ = false;
  const std::size_t n_items = contribution_.size();
  grid_s0_.assign(n_items, WaveSample{});
  grid_s1_.assign(n_items, WaveSample{});
  grid_wet0_.assign(n_items, 0);
  grid_wet1_.assign(n_items, 0);
}

int MorisonHull::grid_items() const {
  int n = 0;
  for (int c : chunk_grid_items_) n += c;
  return n;
}

// The interval (T_k, T_{k+1}] holding t, k = ceil(t/Δ − kGridSnap) − 1 (KinematicsTimeGrid's).
// Entering the next interval, the old end samples start it (swapped, no allocation) and only the
// T_{k+1} ones are taken; any other change of interval is a jump: both are taken.
MorisonHull::GridStep MorisonHull::BeginGridStep(double t_s) {
  const double dg = grid_interval_s_;
  const std::int64_t k = static_cast<std::int64_t>(std::ceil(t_s / dg - KinematicsTimeGrid::kGridSnap)) - 1;
  GridStep g;
  g.on = true;
  if (!grid_valid_ || k != grid_k_) {
    if (grid_valid_ && k == grid_k_ + 1) {
      std::swap(grid_s0_, grid_s1_);
      std::swap(grid_wet0_, grid_wet1_);
      g.resample = 1;
    } else {
      g.resample = 2;
    }
    grid_k_ = k;
    grid_valid_ = true;
    ++grid_passes_;
  }
  g.t_k = static_cast<double>(k) * dg;
  g.t_k1 = static_cast<double>(k + 1) * dg;
  const RampValue r0 = Ramp(g.t_k, grid_ramp_s_), r1 = Ramp(g.t_k1, grid_ramp_s_);
  g.r0 = r0.r;
  g.dr0 = r0.dr;
  g.r1 = r1.r;
  g.dr1 = r1.dr;
  g.w = KinematicsTimeGrid::Weights(std::clamp((t_s - g.t_k) / dg, 0.0, 1.0), dg);
  return g;
}

// Item k's grid point now (strip centre, end-disc centre; nodes_ of this evaluation) and its
// velocity v + ω_g × (x − x_G); the samples at x + (T − t) v: the T_{k+1} one, and the T_k one too
// after a jump. Strips and closed caps sample at the point itself (u, a, η); open caps not at all.
// (Until session 25 a closed cap sampled η only, above the sea, and took its u, a per call. η does
// not depend on the sample's depth, so the cut's η has the same bits, except below the wave zone,
// where the sample has none and the cut takes the per-call elevation.)
void MorisonHull::SampleItem(int k, const FluidField& field, const RigidBodyState& s, double t_s,
                             const GridStep& g, bool /*mean_surface*/) {
  const int n_strips = static_cast<int>(strips_.size());
  Vec3 x;
  if (k < n_strips) {
    const Member& mb = members_[strip_member_[k]];
    const int i = k - mb.first_strip;
    x = 0.5 * (nodes_[mb.first_node + i] + nodes_[mb.first_node + i + 1]);
  } else {
    const int c = k - n_strips, j = c / 2, end = c % 2;
    const HullMemberSpec& spec = specs_[j];
    if (!(end == 0 ? spec.cap_a : spec.cap_b)) return;  // an open end carries no load
    x = nodes_[members_[j].first_node + (end == 0 ? 0 : spec.strips)];
  }
  const Vec3 v = s.velocity + omega_g_.cross(x - s.position);
  auto sample = [&](double T, double r, double dr, WaveSample* out, unsigned char* wet) {
    const Vec3 X = x + (T - t_s) * v;
    field.SampleWaves(std::span<const Vec3>(&X, 1), T, r, dr, std::span<WaveSample>(out, 1));
    *wet = out->eta_known && X.z() <= out->eta_m ? 1 : 0;  // as SampleAt's own dry test
  };
  if (g.resample == 2) sample(g.t_k, g.r0, g.dr0, &grid_s0_[k], &grid_wet0_[k]);
  sample(g.t_k1, g.r1, g.dr1, &grid_s1_[k], &grid_wet1_[k]);
}

// p = h00 f0 + h10 Δ d0 + h01 f1 + h11 Δ d1 (KinematicsTimeGrid::Weights), for η, u and a.
double MorisonHull::GridEta(int k, const GridStep& g) const {
  const WaveSample& p = grid_s0_[k];
  const WaveSample& q = grid_s1_[k];
  return g.w.h00 * p.eta_m + g.w.h10 * p.deta_dt + g.w.h01 * q.eta_m + g.w.h11 * q.deta_dt;
}

WaveState MorisonHull::GridWaves(int k, const GridStep& g) const {
  const WaveSample& p = grid_s0_[k];
  const WaveSample& q = grid_s1_[k];
  const KinematicsTimeGrid::HermiteWeights& w = g.w;
  WaveState st;
  st.u = w.h00 * p.u + w.h10 * p.du_dt + w.h01 * q.u + w.h11 * q.du_dt;
  st.a = w.h00 * p.a + w.h10 * p.da_dt + w.h01 * q.a + w.h11 * q.da_dt;
  st.eta_known = true;  // only asked where both samples were in the water
  st.eta_m = GridEta(k, g);
  return st;
}

void MorisonHull::Evaluate(const FluidField& field, const RigidBodyState& s, double t_s, FieldScale scale,
                           Hydro hydro, bool grid) {
  bool mean_surface = false;
  const GridStep g = EvaluateSetup(field, s, t_s, scale, hydro, grid, &mean_surface);
  // (2) Per item, in chunks: cut, kinematics, contribution (each writes its own items' slots only).
  if (runner_ != nullptr && chunks_ > 1) {
    runner_->ForEach(chunks_, [&](int c) { EvaluateChunk(c, field, s, t_s, scale, hydro, mean_surface, g); });
  } else {
    for (int c = 0; c < chunks_; ++c) EvaluateChunk(c, field, s, t_s, scale, hydro, mean_surface, g);
  }
}

MorisonHull::Hydro MorisonHull::HydroOf(MorisonParts parts) {
  const bool hydro = parts != MorisonParts::kBuoyancy;
  const bool inertia = parts == MorisonParts::kAll || parts == MorisonParts::kHydrodynamic;
  return !hydro ? Hydro::kNone : inertia ? Hydro::kFull : Hydro::kDragOnly;
}

void MorisonHull::BeginAhead(const RigidBodyState& s, const LoadContext& ctx) {
  ahead_state_ = s;
  ahead_t_s_ = ctx.t_s;
  ahead_scale_ = ctx.scale;
  ahead_hydro_ = HydroOf(parts_);
  ahead_grid_on_ = GridFor(ctx);
  ahead_grid_ = EvaluateSetup(fluid_ != nullptr ? *fluid_ : kStillWater, s, ctx.t_s, ctx.scale, ahead_hydro_,
                              ahead_grid_on_, &ahead_mean_surface_);
  std::fill(ahead_done_.begin(), ahead_done_.end(), 0);
  ahead_ = true;
}

void MorisonHull::AheadChunk(int c) {
  FPS_DEMAND(ahead_ && c >= 0 && c < chunks_, "look-ahead chunk " << c << " of " << chunks_);
  EvaluateChunk(c, fluid_ != nullptr ? *fluid_ : kStillWater, ahead_state_, ahead_t_s_, ahead_scale_, ahead_hydro_, ahead_mean_surface_, ahead_grid_);
  ahead_done_[c] = 1;
}

MorisonHull::GridStep MorisonHull::EvaluateSetup(const FluidField& field, const RigidBodyState& s, double t_s,
                                                 FieldScale scale, Hydro hydro, bool grid,
                                                 bool* mean_surface_out) {
  ahead_ = false;  // every evaluation rewrites the items' slots
  // (1) Serial: the pose, each member's axis and cut direction, the strip end points.
  body_to_global_ = GlobalToBody(s.euler).transpose();
  const Mat3& At = body_to_global_;
  const bool mean_surface = parts_ == MorisonParts::kDrag || parts_ == MorisonParts::kBuoyancyAndDrag;
  GridStep g;
  if (grid) {
    FPS_DEMAND(&field == fluid_ && scale.waves == Ramp(t_s, grid_ramp_s_).r,
               "the hull's time grid ramps the waves over " << grid_ramp_s_ << " s; wave scale " << scale.waves
                                                             << " at t = " << t_s);
    g = BeginGridStep(t_s);
  }
  if (hydro != Hydro::kNone || g.on) omega_g_ = At * s.omega;
  for (std::size_t j = 0; j < members_.size(); ++j) {
    const Member& mb = members_[j];
    const int n = specs_[j].strips;
    const Vec3 e = At * mb.e_body;
    axis_[j] = e;
    // σ = |e_h| = √(1 − e_z²) (hypot keeps it accurate near vertical); m = (e_z e − ẑ)/σ points down
    // inside the cross-section. For a vertical axis the sections are horizontal and m is not needed.
    const double sigma = std::hypot(e.x(), e.y());
    sigma_[j] = sigma;
    down_[j] = sigma > 0.0 ? Vec3(e.z() * e.x() / sigma, e.z() * e.y() / sigma, -sigma) : Vec3::Zero();
    if (hydro != Hydro::kNone) {
      projector_[j] = Mat3::Identity() - e * e.transpose();
      centripetal_axis_[j] = omega_g_.cross(omega_g_.cross(e));
    }
    // Strip end points: x = x_G + Aᵀ X, X on the axis at k/n of the way from end a to end b.
    const Vec3 d_body = mb.b_body - mb.a_body;
    for (int k = 0; k <= n; ++k) {
      const Vec3 X = (k == n) ? mb.b_body : Vec3(mb.a_body + (static_cast<double>(k) / n) * d_body);
      nodes_[mb.first_node + k] = s.position + At * X;
    }
  }
  *mean_surface_out = mean_surface;
  return g;
}

void MorisonHull::CutItem(int k, const FluidField& field, double t_s, FieldScale scale, bool mean_surface,
                          const GridStep& g) {
  const int n_strips = static_cast<int>(strips_.size());
  if (k < n_strips) {
    const int j = strip_member_[k];
    const Member& mb = members_[j];
    const int i = k - mb.first_strip;
    const Vec3& e = axis_[j];
    const Vec3& p0 = nodes_[mb.first_node + i];
    const Vec3& p1 = nodes_[mb.first_node + i + 1];
    const Vec3 c = 0.5 * (p0 + p1);
    // Locally flat water plane at the elevation above the strip centre (at the mean level when
    // potential flow supplies the incident-wave loads; see MorisonParts). On the time grid: the
    // interpolated elevation (when both samples have one).
    const double eta = mean_surface              ? 0.0
                       : g.on && GridEtaKnown(k) ? GridEta(k, g)
                                                 : field.Elevation(c.x(), c.y(), t_s, scale);
    const double h0 = p0.z() - eta, h1 = p1.z() - eta;
    const StripCut cut = CutCylinderStrip(mb.radius, mb.dl, sigma_[j], h0, h1);
    // Wholly under the plane (CutCylinderStrip's all-wet branch: every section has u <= −1, or a
    // vertical axis below it): the wet centroid is the centre c itself (zero moments).
    if (g.on) fully_wet_[k] = std::max(h0, h1) < -(mb.radius * sigma_[j]) ? 1 : 0;
    Wet& w = strips_[k];
    w.volume = cut.volume_m3;
    w.wet_length = cut.volume_m3 / mb.area;
    w.point = c;
    if (cut.volume_m3 > 0.0)
      w.point += (cut.axial_moment_m4 / cut.volume_m3) * e + (cut.radial_moment_m4 / cut.volume_m3) * down_[j];
    waterplane_[k] = cut.waterplane_area_m2;
    return;
  }
  // End caps: the end disc lies in a cross-section, so its wet part is a segment along the same m.
  const int cap = k - n_strips;
  const int j = cap / 2, end = cap % 2;
  const Member& mb = members_[j];
  const HullMemberSpec& spec = specs_[j];
  const bool closed = end == 0 ? spec.cap_a : spec.cap_b;
  const Vec3& p = nodes_[mb.first_node + (end == 0 ? 0 : spec.strips)];
  Wet& w = caps_[cap];
  w.point = p;
  w.volume = 0.0;
  if (closed) {
    const double eta = mean_surface              ? 0.0
                       : g.on && GridEtaKnown(k) ? GridEta(k, g)
                                                 : field.Elevation(p.x(), p.y(), t_s, scale);
    const DiscSegment seg = CutTiltedDisc(mb.radius, sigma_[j], p.z() - eta);
    w.volume = seg.area_m2 / mb.area;  // wet fraction φ
    w.point += seg.centroid_m() * down_[j];
    // Wholly under the plane (CutTiltedDisc's all-wet branch, h <= −R σ): the wet centroid is the
    // disc centre itself, the cap's grid point.
    if (g.on) fully_wet_[k] = p.z() - eta <= -(mb.radius * sigma_[j]) ? 1 : 0;
  } else if (g.on) {
    fully_wet_[k] = 0;
  }
}

void MorisonHull::EvaluateChunk(int c, const FluidField& field, const RigidBodyState& s, double t_s,
                                FieldScale scale, Hydro hydro, bool mean_surface, const GridStep& g) {
  const int n_strips = static_cast<int>(strips_.size());
  const int n_items = static_cast<int>(contribution_.size());
  for (int k = c; k < n_items; k += chunks_) {
    if (g.resample != 0) SampleItem(k, field, s, t_s, g, mean_surface);
    CutItem(k, field, t_s, scale, mean_surface, g);
  }
  if (hydro == Hydro::kNone) return;
  // The fluid is needed only where the contributions read it: wet strips and wet closed caps (a dry
  // strip or an open end carries no load). Each point's kinematics do not depend on the others, so
  // evaluating the chunk's wet ones alone gives them the bits of any other batch.
  const std::size_t base = static_cast<std::size_t>(c) * static_cast<std::size_t>(chunk_capacity_);
  std::size_t n_wet = 0, n_grid = 0;
  for (int k = c; k < n_items; k += chunks_) {
    const Wet& w = k < n_strips ? strips_[k] : caps_[k - n_strips];
    if (!g.on) {
      if (w.volume > 0.0) {
        wet_index_[base + n_wet] = static_cast<std::size_t>(k);
        wet_points_[base + n_wet] = w.point;
        ++n_wet;
      }
      continue;
    }
    // On the grid: fully wet strips and closed caps whose two samples were in the water take the
    // interpolated waves at their centre (= w.point); every other wet item the per-call path.
    on_grid_[k] = 0;
    if (!(w.volume > 0.0)) continue;
    if (fully_wet_[k] && grid_wet0_[k] && grid_wet1_[k]) {
      on_grid_[k] = 1;
      grid_index_[base + n_grid] = static_cast<std::size_t>(k);
      grid_points_[base + n_grid] = w.point;
      grid_state_[base + n_grid] = GridWaves(k, g);
      ++n_grid;
    } else {
      wet_index_[base + n_wet] = static_cast<std::size_t>(k);
      wet_points_[base + n_wet] = w.point;
      ++n_wet;
    }
  }
  if (g.on) chunk_grid_items_[c] = static_cast<int>(n_grid);
  const bool inertia = hydro == Hydro::kFull;
  if (n_wet > 0) {
    field.Kinematics(std::span<const Vec3>(wet_points_.data() + base, n_wet), t_s, scale,
                     std::span<Vec3>(wet_u_.data() + base, n_wet), std::span<Vec3>(wet_a_.data() + base, n_wet));
    for (std::size_t i = 0; i < n_wet; ++i) {
      const std::size_t k = wet_index_[base + i];
      u_fluid_[k] = wet_u_[base + i];
      a_fluid_[k] = wet_a_[base + i];
      ContributeItem(static_cast<int>(k), s, inertia);
    }
  }
  if (n_grid > 0) {
    field.CompleteKinematics(std::span<const Vec3>(grid_points_.data() + base, n_grid),
                             std::span<const WaveState>(grid_state_.data() + base, n_grid), scale,
                             std::span<Vec3>(grid_u_.data() + base, n_grid),
                             std::span<Vec3>(grid_a_.data() + base, n_grid));
    for (std::size_t i = 0; i < n_grid; ++i) {
      const std::size_t k = grid_index_[base + i];
      u_fluid_[k] = grid_u_[base + i];
      a_fluid_[k] = grid_a_[base + i];
      ContributeItem(static_cast<int>(k), s, inertia);
    }
  }
}

// A wet item's hydrodynamic force, moment about the CG and added-mass increment (the Loads above).
void MorisonHull::ContributeItem(int k, const RigidBodyState& s, bool inertia) {
  const int n_strips = static_cast<int>(strips_.size());
  const Vec3& omega_g = omega_g_;
  Contribution& out = contribution_[k];
  if (k < n_strips) {
    const int j = strip_member_[k];
    const HullMemberSpec& spec = specs_[j];
    const Vec3& e = axis_[j];
    const Mat3& P = projector_[j];
    const Wet& w = strips_[k];
    const Vec3 r = w.point - s.position;
    const Vec3 v_strip = s.velocity + omega_g.cross(r);
    const Vec3 u_rn = P * (u_fluid_[k] - v_strip);
    const Vec3& a_f = a_fluid_[k];
    const double m_added = inertia ? rho_ * spec.Ca_normal * w.volume : 0.0;
    const double m_fk = inertia ? rho_ * w.volume : 0.0;
    // ½ ρ Cd D l |u_rn| u_rn + ρ V a_f + ρ Ca V P a_f − ρ Ca V P (ω_g × (ω_g × r)).
    const Vec3 f = (0.5 * rho_ * spec.Cd_normal * spec.diameter_m * w.wet_length * u_rn.norm()) * u_rn +
                   m_fk * a_f + m_added * (P * a_f) - m_added * (P * omega_g.cross(omega_g.cross(r)));
    out.force = f;
    // The added mass spread over l along e adds −(m l²/12) e × (ω_g × (ω_g × e)) to the moment.
    const double rot_inertia = m_added * w.wet_length * w.wet_length / 12.0;
    out.moment = r.cross(f) - rot_inertia * e.cross(centripetal_axis_[j]);
    out.has_added = m_added > 0.0;
    if (out.has_added) out.added = PointAddedMass(m_added, P, r, rot_inertia);
    return;
  }
  const int cap = k - n_strips;
  const int j = cap / 2;
  const Member& mb = members_[j];
  const HullMemberSpec& spec = specs_[j];
  const Vec3& e = axis_[j];
  const Wet& w = caps_[cap];
  const Vec3 r = w.point - s.position;
  const Vec3 v_cap = s.velocity + omega_g.cross(r);
  const double u_ra = e.dot(u_fluid_[k] - v_cap);
  const double m_cap = inertia ? rho_ * spec.Ca_axial * mb.cap_volume * w.volume : 0.0;
  // ½ ρ Cd_a A φ |u_ra| u_ra e + m_cap (e·a_f) e − m_cap (e·(ω_g × (ω_g × r))) e.
  const double f_axial = 0.5 * rho_ * spec.Cd_axial * mb.area * w.volume * std::abs(u_ra) * u_ra +
                         m_cap * e.dot(a_fluid_[k]) - m_cap * e.dot(omega_g.cross(omega_g.cross(r)));
  const Vec3 f = f_axial * e;
  out.force = f;
  out.moment = r.cross(f);
  out.has_added = m_cap > 0.0;
  if (out.has_added) {
    const Mat3 Pa = e * e.transpose();
    out.added = PointAddedMass(m_cap, Pa, r, 0.0);
  }
}

// Buoyancy ρ g V_i ẑ at each wet centroid of the buoyant members; moment (p_i − x_G) × f.
void MorisonHull::AccumulateBuoyancy(const RigidBodyState& s, HullLoads& out,
                                     HullHydrostatics* diag) const {
  const double rho_g = rho_ * g_;
  Vec3 force = Vec3::Zero(), moment = Vec3::Zero(), first_moment = Vec3::Zero();
  double volume = 0.0, waterplane = 0.0;
  for (std::size_t j = 0; j < members_.size(); ++j) {
    if (!specs_[j].buoyancy) continue;
    const Member& mb = members_[j];
    for (int i = 0; i < specs_[j].strips; ++i) {
      const Wet& w = strips_[mb.first_strip + i];
      waterplane += waterplane_[mb.first_strip + i];
      if (w.volume <= 0.0) continue;
      const Vec3 f(0.0, 0.0, rho_g * w.volume);
      force += f;
      moment += (w.point - s.position).cross(f);
      volume += w.volume;
      first_moment += w.volume * w.point;
    }
  }
  out.force += force;
  out.moment += moment;
  if (diag != nullptr) {
    diag->volume_m3 = volume;
    diag->centre_of_buoyancy_m = volume > 0.0 ? Vec3(first_moment / volume) : s.position;
    diag->waterplane_area_m2 = waterplane;
    diag->force_N = force;
    diag->moment_Nm = moment;
  }
}

// (3) Σ over the wet items, member by member in input order, each member's strips then its caps.
void MorisonHull::AccumulateHydrodynamic(HullLoads& out) const {
  const std::size_t n_strips = strips_.size();
  Vec3 force = Vec3::Zero(), moment = Vec3::Zero();
  Mat6 added = Mat6::Zero();
  auto add = [&](const Contribution& c) {
    force += c.force;
    moment += c.moment;
    if (c.has_added) added += c.added;
  };
  for (std::size_t j = 0; j < members_.size(); ++j) {
    const Member& mb = members_[j];
    for (int i = 0; i < specs_[j].strips; ++i) {
      const int k = mb.first_strip + i;
      if (strips_[k].volume > 0.0) add(contribution_[k]);
    }
    for (int end = 0; end < 2; ++end)
      if (caps_[2 * j + end].volume > 0.0) add(contribution_[n_strips + 2 * j + end]);  // closed and wet
  }
  out.force += force;
  out.moment += moment;
  out.added_mass += added;
}

namespace {
bool SameBits(const Vec3& a, const Vec3& b) {
  for (int k = 0; k < 3; ++k)
    if (std::bit_cast<std::uint64_t>(a(k)) != std::bit_cast<std::uint64_t>(b(k))) return false;
  return true;
}
bool SameBits(const RigidBodyState& a, const RigidBodyState& b) {
  return SameBits(a.position, b.position) && SameBits(a.euler, b.euler) && SameBits(a.velocity, b.velocity) &&
         SameBits(a.omega, b.omega);
}
}  // namespace

void MorisonHull::AddParts(const RigidBodyState& s, const LoadContext& ctx, MorisonParts parts,
                           HullLoads& out) {
  const FluidField& field = fluid_ != nullptr ? *fluid_ : kStillWater;
  const Hydro hydro = HydroOf(parts);
  const bool buoyancy = parts == MorisonParts::kAll || parts == MorisonParts::kBuoyancy ||
                        parts == MorisonParts::kBuoyancyAndDrag;
  // The time grid for the time-marching callers only (never the statics; header comment).
  const bool grid = GridFor(ctx);
  // The look-ahead (BeginAhead) is this very evaluation when its arguments are: then only the sums.
  const bool ahead = ahead_ && hydro == ahead_hydro_ && grid == ahead_grid_on_ &&
                     ctx.t_s == ahead_t_s_ && ctx.scale.waves == ahead_scale_.waves &&
                     ctx.scale.current == ahead_scale_.current && SameBits(s, ahead_state_);
  if (ahead) {
    for (int c = 0; c < chunks_; ++c) FPS_DEMAND(ahead_done_[c] != 0, "look-ahead chunk " << c << " did not run");
  } else {
    Evaluate(field, s, ctx.t_s, ctx.scale, hydro, grid);
  }
  if (buoyancy) AccumulateBuoyancy(s, out, nullptr);
  if (hydro != Hydro::kNone) AccumulateHydrodynamic(out);
}

void MorisonHull::Add(const RigidBodyState& s, const LoadContext& ctx, HullLoads& out) {
  AddParts(s, ctx, parts_, out);
}

HullHydrostatics MorisonHull::Hydrostatics(const RigidBodyState& pose, const LoadContext& ctx) {
  HullHydrostatics diag;
  HullLoads scratch;
  Evaluate(fluid_ != nullptr ? *fluid_ : kStillWater, pose, ctx.t_s, ctx.scale, Hydro::kNone);
  AccumulateBuoyancy(pose, scratch, &diag);
  return diag;
}

HullHydrostatics MorisonHull::StillWaterHydrostatics(const RigidBodyState& pose) {
  HullHydrostatics diag;
  HullLoads scratch;
  Evaluate(kStillWater, pose, 0.0, FieldScale{}, Hydro::kNone);
  AccumulateBuoyancy(pose, scratch, &diag);
  return diag;
}

Vec6 MorisonHull::BuoyancyLoads(const FluidField& field, const RigidBodyState& pose, double t_s,
                                FieldScale scale) {
  HullLoads loads;
  Evaluate(field, pose, t_s, scale, Hydro::kNone);
  AccumulateBuoyancy(pose, loads, nullptr);
  Vec6 f;
  f << loads.force, loads.moment;
  return f;
}

// K(:, j) = −(L(q + δ_j) − L(q − δ_j)) / (2 δ_j), q = (x_G, θ), L = [F; M] of the buoyancy.
Mat6 MorisonHull::Stiffness(const FluidField& field, const RigidBodyState& pose, double t_s,
                            FieldScale scale, HydrostaticSteps steps) {
  FPS_DEMAND(steps.translation_m > 0.0 && steps.rotation_rad > 0.0,
             "steps " << steps.translation_m << " m, " << steps.rotation_rad << " rad");
  Mat6 K;
  for (int j = 0; j < 6; ++j) {
    const double delta = j < 3 ? steps.translation_m : steps.rotation_rad;
    RigidBodyState plus = pose, minus = pose;
    if (j < 3) {
      plus.position(j) += delta;
      minus.position(j) -= delta;
    } else {
      plus.euler(j - 3) += delta;
      minus.euler(j - 3) -= delta;
    }
    K.col(j) = -(BuoyancyLoads(field, plus, t_s, scale) - BuoyancyLoads(field, minus, t_s, scale)) /
               (2.0 * delta);
  }
  return K;
}

Mat6 MorisonHull::HydrostaticStiffness(const RigidBodyState& pose, const LoadContext& ctx,
                                       HydrostaticSteps steps) {
  return Stiffness(fluid_ != nullptr ? *fluid_ : kStillWater, pose, ctx.t_s, ctx.scale, steps);
}

Mat6 MorisonHull::StillWaterHydrostaticStiffness(const RigidBodyState& pose, HydrostaticSteps steps) {
  return Stiffness(kStillWater, pose, 0.0, FieldScale{}, steps);
}

Mat6 MorisonHull::StillWaterAddedMass(const RigidBodyState& pose) {
  RigidBodyState still = pose;
  still.velocity.setZero();
  still.omega.setZero();
  HullLoads loads;
  Evaluate(kStillWater, still, 0.0, FieldScale{}, Hydro::kFull);
  AccumulateHydrodynamic(loads);
  return loads.added_mass;
}

}  // namespace fps::engine
