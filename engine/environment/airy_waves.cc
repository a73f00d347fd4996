#include "engine/environment/airy_waves.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "engine/core/error.h"
#include "engine/core/fast_exp.h"
#include "engine/core/fast_sincos.h"

namespace fps::engine {

namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();

// Guo (2002), "Simple and explicit solution of wave dispersion equation", Coastal Eng. 45:
// kh ≈ x² (1 - exp(-x^β))^{-1/β}, x = ω sqrt(h/g), β = 2.4908; within 0.75 % everywhere, so two or
// three Newton steps reach round-off.
constexpr double kGuoBeta = 2.4908;

// Newton on y tanh y = x0 converges quadratically with relative error ~ (dy/y)² / 2 after a step, so a
// step below 1e-10 y leaves the new iterate at round-off. The cap only guards against pathologies.
constexpr double kNewtonStepTol = 1e-10;
constexpr int kNewtonMaxIterations = 30;

// Once 2k(z+h) exceeds 54 ln 2 = 37.43, e^{-2k(z+h)} <= 2^-54 and 1 ± it rounds to exactly 1: the
// expm1 call can be skipped with a bit-identical result.
constexpr double kNegligibleExponent = 37.5;

// ln(kDecayCutoff): a component is skipped where k z' < this.
const double kLogDecayCutoff = std::log(AiryWaves::kDecayCutoff);

// Bisections of each cut depth on [-h, 0]: 2^-40 h is below a micrometre in any ocean, far finer
// than the depth changes that matter (the bound's e-folding length 1/k is metres or more).
constexpr int kCutBisections = 40;

}  // namespace

double SolveWavenumber(double omega_rad_s, double depth_m, double gravity_m_s2) {
  FPS_DEMAND(omega_rad_s > 0.0 && std::isfinite(omega_rad_s), "omega=" << omega_rad_s);
  FPS_DEMAND(depth_m > 0.0 && std::isfinite(depth_m), "depth=" << depth_m);
  FPS_DEMAND(gravity_m_s2 > 0.0, "g=" << gravity_m_s2);
  const double k_deep = omega_rad_s * omega_rad_s / gravity_m_s2;
  const double x0 = k_deep * depth_m;  // y tanh y = x0, y = kh >= x0
  if (x0 >= kDeepWaterKh) return k_deep;  // tanh(kh) == 1 in double: ω² = g k exactly

  const double x = std::sqrt(x0);
  double y = x0 / std::pow(-std::expm1(-std::pow(x, kGuoBeta)), 1.0 / kGuoBeta);
  for (int it = 0; it < kNewtonMaxIterations; ++it) {
    const double t = std::tanh(y);
    const double c = std::cosh(y);
    const double f = y * t - x0;
    const double df = t + y / (c * c);
    const double dy = f / df;
    y -= dy;
    if (std::abs(dy) <= kNewtonStepTol * y) break;
  }
  return y / depth_m;
}

AiryWaves::AiryWaves(double depth_m, double gravity_m_s2,
                     std::span<const WaveComponentSpec> components, Stretching stretching,
                     double kinematics_tolerance)
    : depth_m_(depth_m), gravity_m_s2_(gravity_m_s2), stretching_(stretching),
      tolerance_(kinematics_tolerance) {
  FPS_DEMAND(kinematics_tolerance >= 0.0 && kinematics_tolerance < 1.0,
             "kinematics_tolerance=" << kinematics_tolerance);
  FPS_DEMAND(depth_m > 0.0 && std::isfinite(depth_m), "depth_m=" << depth_m);
  FPS_DEMAND(gravity_m_s2 > 0.0, "gravity_m_s2=" << gravity_m_s2);
  components_.reserve(components.size());
  for (std::size_t j = 0; j < components.size(); ++j) {
    const WaveComponentSpec& s = components[j];
    FPS_DEMAND(s.period_s > 0.0, "waves[" << j << "].period_s=" << s.period_s);
    AiryComponent c;
    c.amplitude_m = 0.5 * s.height_m;
    c.omega_rad_s = 2.0 * kPi / s.period_s;
    c.k_rad_m = SolveWavenumber(c.omega_rad_s, depth_m, gravity_m_s2);
    c.cos_dir = std::cos(s.direction_deg * kDegToRad);
    c.sin_dir = std::sin(s.direction_deg * kDegToRad);
    c.kx_rad_m = c.k_rad_m * c.cos_dir;
    c.ky_rad_m = c.k_rad_m * c.sin_dir;
    c.phase_rad = s.phase_deg * kDegToRad;
    c.a_omega = c.amplitude_m * c.omega_rad_s;
    c.a_omega2 = c.a_omega * c.omega_rad_s;
    // expm1 keeps 1 - e^{-2kh} accurate in shallow water, where it is ~2kh.
    const double one_minus_e2kh = -std::expm1(-2.0 * c.k_rad_m * depth_m);
    c.inv_one_minus_e2kh = 1.0 / one_minus_e2kh;
    c.e_minus_2kh = std::exp(-2.0 * c.k_rad_m * depth_m);
    c.coth_kh = (2.0 - one_minus_e2kh) * c.inv_one_minus_e2kh;
    components_.push_back(c);
  }
  std::stable_sort(components_.begin(), components_.end(),
                   [](const AiryComponent& l, const AiryComponent& r) { return l.k_rad_m < r.k_rad_m; });
  for (const AiryComponent& c : components_) max_elevation_m_ += std::abs(c.amplitude_m);
  if (tolerance_ > 0.0) ComputeCutDepths();
  BuildSoa();
}

void AiryWaves::BuildSoa() {
  const std::size_t n = components_.size();
  const std::size_t m = (n + kAiryLanes - 1) / kAiryLanes * kAiryLanes;
  soa_.count = m;
  // Padding: zero amplitude, k = 0 (e^{k z} = 1, finite everywhere), phase 0: contributes exactly 0.
  auto fill = [&](std::vector<double>& v, auto get, double pad) {
    v.assign(m, pad);
    for (std::size_t j = 0; j < n; ++j) v[j] = get(components_[j]);
  };
  fill(soa_.kx, [](const AiryComponent& c) { return c.kx_rad_m; }, 0.0);
  fill(soa_.ky, [](const AiryComponent& c) { return c.ky_rad_m; }, 0.0);
  fill(soa_.omega, [](const AiryComponent& c) { return c.omega_rad_s; }, 0.0);
  fill(soa_.phase, [](const AiryComponent& c) { return c.phase_rad; }, 0.0);
  fill(soa_.amp, [](const AiryComponent& c) { return c.amplitude_m; }, 0.0);
  fill(soa_.a_omega, [](const AiryComponent& c) { return c.a_omega; }, 0.0);
  fill(soa_.a_omega2, [](const AiryComponent& c) { return c.a_omega2; }, 0.0);
  // a ω³ for AiryDepthRateSums: the product it formed per component and point, formed once here.
  fill(soa_.a_omega3, [](const AiryComponent& c) { return c.a_omega2 * c.omega_rad_s; }, 0.0);
  fill(soa_.k, [](const AiryComponent& c) { return c.k_rad_m; }, 0.0);
  fill(soa_.inv_one_minus_e2kh, [](const AiryComponent& c) { return c.inv_one_minus_e2kh; }, 1.0);
  fill(soa_.e_minus_2kh, [](const AiryComponent& c) { return c.e_minus_2kh; }, 0.0);
  fill(soa_.coth_kh, [](const AiryComponent& c) { return c.coth_kh; }, 1.0);
  fill(soa_.cos_dir, [](const AiryComponent& c) { return c.cos_dir; }, 1.0);
  fill(soa_.sin_dir, [](const AiryComponent& c) { return c.sin_dir; }, 0.0);
  // The constructor sorted the components by k; checked, since the depth loops' split relies on it.
  const bool sorted = std::is_sorted(components_.begin(), components_.end(),
                                     [](const AiryComponent& a, const AiryComponent& b) { return a.k_rad_m < b.k_rad_m; });
  soa_.sorted_count = sorted ? n : 0;
  // Every component along +x (direction 0: cos exactly 1, sin exactly 0; the padding's are too):
  // the depth loops then skip the products by the direction and the y sums, same bits (airy_kernels.h).
  soa_.along_x = std::all_of(soa_.cos_dir.begin(), soa_.cos_dir.end(), [](double c) { return c == 1.0; }) &&
                 std::all_of(soa_.sin_dir.begin(), soa_.sin_dir.end(), [](double s) { return s == 0.0; });
}

void AiryWaves::ComputeCutDepths() {
  // See the constructor's comment in the header: cut_depth_[j] is the highest evaluation depth at
  // which the tail j.. is within tolerance of the surface scales, found by bisection (the tail bounds
  // increase with z', and decrease with j, so cut_depth_ is nondecreasing and each bisection can start
  // from the previous cut).
  const std::size_t n = components_.size();
  double v0 = 0.0, a0 = 0.0;
  for (const AiryComponent& c : components_) {
    v0 += std::abs(c.a_omega) * c.coth_kh;
    a0 += std::abs(c.a_omega2) * c.coth_kh;
  }
  const double h = depth_m_;
  auto negligible = [&](std::size_t j, double z) {
    double v = 0.0, a = 0.0;
    for (std::size_t i = j; i < n; ++i) {
      const AiryComponent& c = components_[i];
      const double g = 2.0 * std::exp(c.k_rad_m * z) * c.inv_one_minus_e2kh;
      v += std::abs(c.a_omega) * g;
      a += std::abs(c.a_omega2) * g;
    }
    return v <= tolerance_ * v0 && a <= tolerance_ * a0;
  };
  cut_depth_.assign(n, 0.0);
  double lo_start = -h;
  for (std::size_t j = 0; j < n; ++j) {
    if (negligible(j, 0.0)) {  // this tail never matters: neither does any later one
      for (std::size_t i = j; i < n; ++i) cut_depth_[i] = 0.0;
      break;
    }
    if (!negligible(j, lo_start)) {
      // lo_start is the seabed here (a previous cut is negligible for every later tail too): this
      // tail matters at every depth, so component j is always evaluated.
      cut_depth_[j] = -std::numeric_limits<double>::infinity();
      continue;
    }
    double lo = lo_start, hi = 0.0;  // negligible at lo, not at hi
    for (int it = 0; it < kCutBisections; ++it) {
      const double mid = 0.5 * (lo + hi);
      (negligible(j, mid) ? lo : hi) = mid;
    }
    cut_depth_[j] = lo;  // the negligible side: conservative
    lo_start = lo;
  }
}

std::size_t AiryWaves::ActiveComponents(double z_eval) const {
  if (cut_depth_.empty()) return components_.size();
  return static_cast<std::size_t>(std::lower_bound(cut_depth_.begin(), cut_depth_.end(), z_eval) -
                                  cut_depth_.begin());
}

double AiryWaves::WaveZoneBottom(double scale) const {
  constexpr double kNone = -std::numeric_limits<double>::infinity();
  if (cut_depth_.empty() || !(cut_depth_[0] > -depth_m_)) return kNone;
  const double eta_b = std::abs(scale) * max_elevation_m_;  // |eta| <= eta_b
  const double h = depth_m_;
  const double cut0 = cut_depth_[0];
  double z_b = cut0;  // vertical stretching and extrapolation: z' = z below z = 0
  if (stretching_ == Stretching::kWheeler) {
    // z' = h (z - eta) / (h + eta) is largest for eta = -eta_b: z'_max = h (z + eta_b) / (h - eta_b).
    if (eta_b >= h) return kNone;
    z_b = cut0 * (h - eta_b) / h - eta_b;
  }
  return std::min(z_b, -eta_b);  // and always wet
}

WaveErrorScales AiryWaves::ErrorScalesAt(double z_m) const {
  const double h = depth_m_, e = max_elevation_m_;
  double ze = 0.0;  // the surface, for points that can be dry
  if (z_m <= -e && e < h) {
    ze = stretching_ == Stretching::kWheeler ? h * (z_m + e) / (h - e) : z_m;
    ze = std::clamp(ze, -h, 0.0);
  }
  WaveErrorScales out;
  for (const AiryComponent& c : components_) {
    const double k = c.k_rad_m, w = c.omega_rad_s;
    // e^{-2k(z'+h)} < 4e-18 once k(z'+h) > 20: below half an ulp of 1, so P is the same double.
    const double kz = k * (ze + h);
    const double p = std::exp(k * ze) * (1.0 + (kz < 20.0 ? std::exp(-2.0 * kz) : 0.0)) * c.inv_one_minus_e2kh;
    const double aw = std::abs(c.amplitude_m) * w * p;  // a ω P
    const double w4 = w * w * w * w;
    out.hermite_u += aw * w4 / 384.0;
    out.hermite_a += aw * w4 * w / 384.0;
    out.gradient_u += aw * k;
    out.gradient_a += aw * w * k;
    out.eta_max += std::abs(c.amplitude_m);
    out.hermite_eta += std::abs(c.amplitude_m) * w4 / 384.0;
  }
  return out;
}

AiryWaves::Workspace::Workspace(const AiryWaves& waves) {
  const std::size_t n = kWorkspacePerComponent * waves.padded_components();
  if (n <= inline_.size()) {
    cos_sin_ = std::span<double>(inline_.data(), n);
  } else {
    heap_.resize(n);
    cos_sin_ = std::span<double>(heap_);
  }
}

AiryWaves::Workspace::Workspace(const AiryWaves& waves, std::span<double> storage) {
  const std::size_t n = kWorkspacePerComponent * waves.padded_components();
  FPS_DEMAND(storage.size() >= n, "workspace storage " << storage.size() << " < " << n);
  cos_sin_ = storage.first(n);
}

std::span<double> ThreadCosSinBuffer(std::size_t doubles) {
  // One buffer per thread, grown to the largest sea seen: Kinematics is called every step by every
  // line task, and a per-call allocation (> 32 components) would be a heap allocation per step.
  thread_local std::vector<double> buffer;
  if (buffer.size() < doubles) buffer.resize(doubles);
  return std::span<double>(buffer.data(), doubles);
}

double AiryWaves::Elevation(double x_m, double y_m, double t_s, double scale) const {
  if (tolerance_ > 0.0) {  // the fast kernel's elevation (same sum, vectorised; lane-ordered)
    double* cs = ThreadCosSinBuffer(kWorkspacePerComponent * soa_.count).data();
    return scale * AiryPhasesAndElevation(soa_, x_m, y_m, t_s, cs, cs + soa_.count);
  }
  double eta = 0.0;
  for (const AiryComponent& c : components_) {
    double st, ct;
    FastSinCos(c.kx_rad_m * x_m + c.ky_rad_m * y_m - c.omega_rad_s * t_s + c.phase_rad, &st, &ct);
    eta += c.amplitude_m * ct;
  }
  return scale * eta;
}

WavePoint AiryWaves::AtPoint(const Vec3& p, double t_s, double scale, Workspace& ws) const {
  if (tolerance_ > 0.0) return AtPointFast(p, t_s, scale, ws);
  WavePoint out;
  const std::span<double> cs = ws.cos_sin();
  const std::size_t n = components_.size();
  const double x = p.x(), y = p.y(), z = p.z();

  // Pass 1: phases and the total elevation, which the stretching and the wet test need.
  double eta = 0.0;
  for (std::size_t j = 0; j < n; ++j) {
    const AiryComponent& c = components_[j];
    const double theta = c.kx_rad_m * x + c.ky_rad_m * y - c.omega_rad_s * t_s + c.phase_rad;
    double st, ct;
    FastSinCos(theta, &st, &ct);
    cs[2 * j] = ct;
    cs[2 * j + 1] = st;
    eta += c.amplitude_m * ct;
  }
  eta *= scale;
  out.eta_m = eta;
  if (z > eta) return out;  // dry
  out.wet = true;
  if (n == 0 || scale == 0.0) return out;

  bool extrapolate = false;
  const double ze = EvaluationDepth(z, eta, &extrapolate);
  const double zeta = ze + depth_m_;  // height above the seabed, >= 0
  const std::size_t n_active = ActiveComponents(extrapolate ? 0.0 : ze);

  double uh_x = 0.0, uh_y = 0.0, w = 0.0, ah_x = 0.0, ah_y = 0.0, aw = 0.0;
  for (std::size_t j = 0; j < n_active; ++j) {
    const AiryComponent& c = components_[j];
    double C, S;  // cosh(k(z'+h)) / sinh(kh), sinh(k(z'+h)) / sinh(kh)
    if (extrapolate) {
      // C(0) = coth kh, C'(0) = k S(0) = k; S(0) = 1, S'(0) = k C(0) = k coth kh.
      C = c.coth_kh + c.k_rad_m * z;
      S = 1.0 + c.k_rad_m * z * c.coth_kh;
    } else {
      const double kz = c.k_rad_m * ze;
      if (kz < kLogDecayCutoff) break;  // sorted by k: every later component decays even more
      const double e_kz = std::exp(kz);
      const double ekz = e_kz * c.inv_one_minus_e2kh;
      const double x2 = 2.0 * c.k_rad_m * zeta;
      if (x2 < kNegligibleExponent) {
        // 1 ± e^{-x2}, x2 = 2k(z'+h). Near the seabed (x2 < 1) by expm1, so S stays accurate there
        // and is exactly 0 on it; above, e^{-x2} = e^{-2kh} / (e^{kz'})² costs a division instead of
        // a second exponential and loses nothing (|e^{-x2} - 1| >= 1 - 1/e, no cancellation).
        const double em = x2 < 1.0 ? std::expm1(-x2) : c.e_minus_2kh / (e_kz * e_kz) - 1.0;  // e^{-x2} - 1
        C = ekz * (2.0 + em);
        S = ekz * (-em);
      } else {
        C = ekz;
        S = ekz;
      }
    }
    const double ct = cs[2 * j], st = cs[2 * j + 1];
    const double uh = c.a_omega * C * ct;
    const double ah = c.a_omega2 * C * st;
    uh_x += uh * c.cos_dir;
    uh_y += uh * c.sin_dir;
    ah_x += ah * c.cos_dir;
    ah_y += ah * c.sin_dir;
    w += c.a_omega * S * st;
    aw -= c.a_omega2 * S * ct;
  }
  out.u = Vec3(scale * uh_x, scale * uh_y, scale * w);
  out.a = Vec3(scale * ah_x, scale * ah_y, scale * aw);
  return out;
}

WavePoint AiryWaves::AtPointFast(const Vec3& p, double t_s, double scale, Workspace& ws) const {
  WavePoint out;
  const double z = p.z();
  if (z <= WaveZoneBottom(scale)) {  // below the wave zone: nothing to add, no elevation needed
    out.wet = true;
    out.eta_known = false;
    return out;
  }
  const std::size_t m = soa_.count;
  double* cs = ws.cos_sin().data();
  double* sn = cs + m;
  const double eta = scale * AiryPhasesAndElevation(soa_, p.x(), p.y(), t_s, cs, sn);
  out.eta_m = eta;
  if (z > eta) return out;  // dry
  out.wet = true;
  if (components_.empty() || scale == 0.0) return out;

  bool extrapolate = false;
  const double ze = EvaluationDepth(z, eta, &extrapolate);
  double sums[6] = {};
  if (extrapolate) {
    // C = coth kh + k z, S = 1 + k z coth kh (linear continuation above z = 0): every component.
    for (std::size_t j = 0; j < m; ++j) {
      const double C = soa_.coth_kh[j] + soa_.k[j] * z;
      const double S = 1.0 + soa_.k[j] * z * soa_.coth_kh[j];
      const double uh = soa_.a_omega[j] * C * cs[j];
      const double ah = soa_.a_omega2[j] * C * sn[j];
      sums[0] += uh * soa_.cos_dir[j];
      sums[1] += uh * soa_.sin_dir[j];
      sums[2] += soa_.a_omega[j] * S * sn[j];
      sums[3] += ah * soa_.cos_dir[j];
      sums[4] += ah * soa_.sin_dir[j];
      sums[5] -= soa_.a_omega2[j] * S * cs[j];
    }
  } else {
    const std::size_t active = ActiveComponents(ze);
    const std::size_t m_active = (active + kAiryLanes - 1) / kAiryLanes * kAiryLanes;
    AiryDepthSums(soa_, m_active, cs, sn, ze, ze + depth_m_, sn + m, sums);
  }
  out.u = Vec3(scale * sums[0], scale * sums[1], scale * sums[2]);
  out.a = Vec3(scale * sums[3], scale * sums[4], scale * sums[5]);
  return out;
}

WaveSample AiryWaves::SampleAt(const Vec3& p, double t_s, double scale, double scale_rate,
                               std::span<double> storage) const {
  WaveSample out;
  const double z = p.z();
  if (z <= WaveZoneBottom(scale)) {  // below the wave zone: as AtPointFast
    out.eta_known = false;
    return out;
  }
  const std::size_t m = soa_.count;
  FPS_DEMAND(storage.size() >= kRateWorkspacePerComponent * m,
             "rate workspace " << storage.size() << " < " << kRateWorkspacePerComponent * m);
  double* cs = storage.data();
  double* sn = cs + m;
  double eta0_dot = 0.0;  // unscaled, as eta0: one pass for both sums (same bits as two)
  const double eta0 = AiryPhasesElevationAndRate(soa_, p.x(), p.y(), t_s, cs, sn, &eta0_dot);
  const double eta = scale * eta0;
  const double eta_dot = scale_rate * eta0 + scale * eta0_dot;
  out.eta_m = eta;
  out.deta_dt = eta_dot;
  if (z > eta) return out;  // dry
  if (components_.empty() || (scale == 0.0 && scale_rate == 0.0)) return out;

  bool extrapolate = false;
  const double ze = EvaluationDepth(z, eta, &extrapolate);
  double sums[12] = {};
  if (extrapolate) {
    // C = coth kh + k z, S = 1 + k z coth kh at the fixed z > 0: no z' motion (see AtPointFast).
    for (std::size_t j = 0; j < m; ++j) {
      const double C = soa_.coth_kh[j] + soa_.k[j] * z;
      const double S = 1.0 + soa_.k[j] * z * soa_.coth_kh[j];
      const double c = cs[j], s = sn[j];
      const double a3 = soa_.a_omega2[j] * soa_.omega[j];
      const double uh = soa_.a_omega[j] * C * c;
      const double ah = soa_.a_omega2[j] * C * s;
      const double dah = -(a3 * C * c);
      const double aw = -(soa_.a_omega2[j] * S * c);
      sums[0] += uh * soa_.cos_dir[j];
      sums[1] += uh * soa_.sin_dir[j];
      sums[2] += soa_.a_omega[j] * S * s;
      sums[3] += ah * soa_.cos_dir[j];
      sums[4] += ah * soa_.sin_dir[j];
      sums[5] += aw;
      sums[6] += ah * soa_.cos_dir[j];
      sums[7] += ah * soa_.sin_dir[j];
      sums[8] += aw;
      sums[9] += dah * soa_.cos_dir[j];
      sums[10] += dah * soa_.sin_dir[j];
      sums[11] -= a3 * S * s;
    }
  } else {
    double zdot = 0.0;
    if (stretching_ == Stretching::kWheeler) {
      const double h = depth_m_, denom = h + eta;
      const double ze_raw = denom > 0.0 ? h * (z - eta) / denom : -h;
      if (denom > 0.0 && ze_raw < 0.0 && ze_raw > -h) zdot = -h * (h + z) * eta_dot / (denom * denom);
    }
    const std::size_t active = ActiveComponents(ze);
    const std::size_t m_active = (active + kAiryLanes - 1) / kAiryLanes * kAiryLanes;
    AiryDepthRateSums(soa_, m_active, cs, sn, ze, ze + depth_m_, zdot, sn + m, sums);
  }
  out.u = Vec3(scale * sums[0], scale * sums[1], scale * sums[2]);
  out.a = Vec3(scale * sums[3], scale * sums[4], scale * sums[5]);
  out.du_dt = Vec3(scale_rate * sums[0] + scale * sums[6], scale_rate * sums[1] + scale * sums[7],
                   scale_rate * sums[2] + scale * sums[8]);
  out.da_dt = Vec3(scale_rate * sums[3] + scale * sums[9], scale_rate * sums[4] + scale * sums[10],
                   scale_rate * sums[5] + scale * sums[11]);
  return out;
}

double AiryWaves::EvaluationDepth(double z, double eta, bool* extrapolate) const {
  const double h = depth_m_;
  // Evaluation depth z' of the linear profiles, in [-h, 0]; `extrapolate` marks 0 < z <= η under
  // kExtrapolation, where the profiles are continued linearly from z = 0 instead.
  double ze = z;
  *extrapolate = false;
  switch (stretching_) {
    case Stretching::kVertical:
      ze = std::min(z, 0.0);
      break;
    case Stretching::kWheeler: {
      const double denom = h + eta;
      // A trough below the seabed (h + η <= 0) leaves no water column; any wet point is then at or
      // below the seabed and takes its values.
      ze = denom > 0.0 ? h * (z - eta) / denom : -h;
      ze = std::min(ze, 0.0);  // z <= η gives ze <= 0 up to rounding
      break;
    }
    case Stretching::kExtrapolation:
      *extrapolate = z > 0.0;
      break;
  }
  return std::max(ze, -h);
}

double AiryWaves::DynamicPressure(const Vec3& p, double t_s, double scale, double density_kg_m3,
                                  Workspace& ws) const {
  const std::span<double> cs = ws.cos_sin();
  const std::size_t n = components_.size();
  double eta = 0.0;
  for (std::size_t j = 0; j < n; ++j) {
    const AiryComponent& c = components_[j];
    double st, ct;
    FastSinCos(c.kx_rad_m * p.x() + c.ky_rad_m * p.y() - c.omega_rad_s * t_s + c.phase_rad, &st, &ct);
    cs[2 * j] = ct;
    eta += c.amplitude_m * ct;
  }
  eta *= scale;
  const double z = p.z();
  if (z > eta || n == 0 || scale == 0.0) return 0.0;
  bool extrapolate = false;
  const double ze = EvaluationDepth(z, eta, &extrapolate);
  const double zeta = ze + depth_m_;
  double sum = 0.0;  // Σ a K cos θ
  for (std::size_t j = 0; j < n; ++j) {
    const AiryComponent& c = components_[j];
    const double tanh_kh = 1.0 / c.coth_kh;
    double K;
    if (extrapolate) {
      K = 1.0 + c.k_rad_m * z * tanh_kh;
    } else {
      const double kz = c.k_rad_m * ze;
      if (kz < kLogDecayCutoff) break;  // sorted by k, as in AtPoint
      // K = C tanh kh with C = e^{kz'} (1 + e^{-2k(z'+h)}) / (1 - e^{-2kh}).
      const double ekz = std::exp(kz) * c.inv_one_minus_e2kh;
      const double x2 = 2.0 * c.k_rad_m * zeta;
      const double C = x2 < kNegligibleExponent ? ekz * (2.0 + std::expm1(-x2)) : ekz;
      K = C * tanh_kh;
    }
    sum += c.amplitude_m * K * cs[2 * j];
  }
  return scale * density_kg_m3 * gravity_m_s2_ * sum;
}

void AiryWaves::Kinematics(std::span<const Vec3> p, double t_s, double scale, std::span<Vec3> u,
                           std::span<Vec3> a) const {
  FPS_DEMAND(u.size() == p.size() && a.size() == p.size(),
             "p=" << p.size() << " u=" << u.size() << " a=" << a.size());
  Workspace ws(*this, ThreadCosSinBuffer(kWorkspacePerComponent * padded_components()));
  for (std::size_t i = 0; i < p.size(); ++i) {
    const WavePoint wp = AtPoint(p[i], t_s, scale, ws);
    u[i] = wp.u;
    a[i] = wp.a;
  }
}

}  // namespace fps::engine
