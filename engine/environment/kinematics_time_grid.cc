#include "engine/environment/kinematics_time_grid.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <limits>
#include <utility>

#include "engine/core/error.h"
#include "engine/core/ramp.h"
#include "engine/environment/airy_kernels.h"

namespace fps::engine {

namespace {

// Output row r of 7 (u x, y, z, a x, y, z, η) for points [begin, end): with f the sample's value
// (SampleArrays row r, or 12 for η) and f' its rate (row r + 6, or 13),
//   out = ((h00 f(T_k) + h10 f'(T_k)) + h01 f(T_{k+1})) + h11 f'(T_{k+1}),
// the operations and order of Evaluate's Eigen expressions; -ffp-contract=off keeps every variant
// from fusing them, so each gives the same bits.
[[gnu::always_inline]] inline void HermiteRowsBody(const double* s0, const double* s1, std::size_t n,
                                                   std::size_t begin, std::size_t end,
                                                   const KinematicsTimeGrid::HermiteWeights& w,
                                                   double* out) {
  const double h00 = w.h00, h10 = w.h10, h01 = w.h01, h11 = w.h11;
  for (std::size_t r = 0; r < 7; ++r) {
    const std::size_t f = r < 6 ? r : 12, d = r < 6 ? r + 6 : 13;
    const double* __restrict p0 = s0 + f * n;
    const double* __restrict p1 = s0 + d * n;
    const double* __restrict q0 = s1 + f * n;
    const double* __restrict q1 = s1 + d * n;
    double* __restrict o = out + r * n;
    for (std::size_t i = begin; i < end; ++i) o[i] = h00 * p0[i] + h10 * p1[i] + h01 * q0[i] + h11 * q1[i];
  }
}

void HermiteRowsBaseline(const double* s0, const double* s1, std::size_t n, std::size_t begin,
                         std::size_t end, const KinematicsTimeGrid::HermiteWeights& w, double* out) {
  HermiteRowsBody(s0, s1, n, begin, end, w, out);
}
#if defined(__x86_64__) && defined(__GNUC__)
#define FPS_HAVE_X86_VARIANTS 1
[[gnu::target("avx2")]] void HermiteRowsAvx2(const double* s0, const double* s1, std::size_t n,
                                             std::size_t begin, std::size_t end,
                                             const KinematicsTimeGrid::HermiteWeights& w, double* out) {
  HermiteRowsBody(s0, s1, n, begin, end, w, out);
}
[[gnu::target("avx512f")]] void HermiteRowsAvx512(const double* s0, const double* s1, std::size_t n,
                                                  std::size_t begin, std::size_t end,
                                                  const KinematicsTimeGrid::HermiteWeights& w,
                                                  double* out) {
  HermiteRowsBody(s0, s1, n, begin, end, w, out);
}
#endif

// The adaptive path's per-point weights (rows h00, h10, h01, h11 of w, n doubles apart):
// s = clamp((t - T_a)/L, 0, 1), r = 1 - s, then Weights(s, L)'s expressions in their order.
[[gnu::always_inline]] inline void PointWeightsBody(const double* start_s, const double* length_s,
                                                    double t_s, std::size_t n, std::size_t begin,
                                                    std::size_t end, double* w) {
  const double* __restrict ta = start_s;
  const double* __restrict len = length_s;
  double* __restrict h00 = w;
  double* __restrict h10 = w + n;
  double* __restrict h01 = w + 2 * n;
  double* __restrict h11 = w + 3 * n;
  for (std::size_t i = begin; i < end; ++i) {
    const double L = len[i];
    const double q = (t_s - ta[i]) / L;
    const double s = q < 0.0 ? 0.0 : (1.0 < q ? 1.0 : q);  // std::clamp(q, 0, 1)
    const double r = 1.0 - s;
    h00[i] = (1.0 + 2.0 * s) * r * r;
    h10[i] = L * s * r * r;
    h01[i] = s * s * (3.0 - 2.0 * s);
    h11[i] = -(L * s * s * r);
  }
}

// HermiteRowsBody with per-point weights (rows of w as PointWeightsBody writes them).
[[gnu::always_inline]] inline void HermiteRowsPerPointBody(const double* s0, const double* s1,
                                                           std::size_t n, std::size_t begin,
                                                           std::size_t end, const double* w,
                                                           double* out) {
  const double* __restrict h00 = w;
  const double* __restrict h10 = w + n;
  const double* __restrict h01 = w + 2 * n;
  const double* __restrict h11 = w + 3 * n;
  for (std::size_t r = 0; r < 7; ++r) {
    const std::size_t f = r < 6 ? r : 12, d = r < 6 ? r + 6 : 13;
    const double* __restrict p0 = s0 + f * n;
    const double* __restrict p1 = s0 + d * n;
    const double* __restrict q0 = s1 + f * n;
    const double* __restrict q1 = s1 + d * n;
    double* __restrict o = out + r * n;
    for (std::size_t i = begin; i < end; ++i)
      o[i] = h00[i] * p0[i] + h10[i] * p1[i] + h01[i] * q0[i] + h11[i] * q1[i];
  }
}

void PointWeightsBaseline(const double* ta, const double* len, double t, std::size_t n, std::size_t b,
                          std::size_t e, double* w) {
  PointWeightsBody(ta, len, t, n, b, e, w);
}
void HermiteRowsPerPointBaseline(const double* s0, const double* s1, std::size_t n, std::size_t b,
                                 std::size_t e, const double* w, double* out) {
  HermiteRowsPerPointBody(s0, s1, n, b, e, w, out);
}
#ifdef FPS_HAVE_X86_VARIANTS
[[gnu::target("avx2")]] void PointWeightsAvx2(const double* ta, const double* len, double t, std::size_t n,
                                              std::size_t b, std::size_t e, double* w) {
  PointWeightsBody(ta, len, t, n, b, e, w);
}
[[gnu::target("avx512f")]] void PointWeightsAvx512(const double* ta, const double* len, double t,
                                                   std::size_t n, std::size_t b, std::size_t e, double* w) {
  PointWeightsBody(ta, len, t, n, b, e, w);
}
[[gnu::target("avx2")]] void HermiteRowsPerPointAvx2(const double* s0, const double* s1, std::size_t n,
                                                     std::size_t b, std::size_t e, const double* w,
                                                     double* out) {
  HermiteRowsPerPointBody(s0, s1, n, b, e, w, out);
}
[[gnu::target("avx512f")]] void HermiteRowsPerPointAvx512(const double* s0, const double* s1, std::size_t n,
                                                          std::size_t b, std::size_t e, const double* w,
                                                          double* out) {
  HermiteRowsPerPointBody(s0, s1, n, b, e, w, out);
}
#endif

}  // namespace

void KinematicsTimeGrid::PointWeights(const double* start_s, const double* length_s, double t_s,
                                      std::size_t n, std::size_t begin, std::size_t end, double* w) {
#ifdef FPS_HAVE_X86_VARIANTS
  switch (ActiveVectorIsa()) {
    case VectorIsa::kAvx512:
      return PointWeightsAvx512(start_s, length_s, t_s, n, begin, end, w);
    case VectorIsa::kAvx2:
      return PointWeightsAvx2(start_s, length_s, t_s, n, begin, end, w);
    case VectorIsa::kBaseline:
      break;
  }
#endif
  PointWeightsBaseline(start_s, length_s, t_s, n, begin, end, w);
}

void KinematicsTimeGrid::HermiteRowsPerPoint(const double* s0, const double* s1, std::size_t n,
                                             std::size_t begin, std::size_t end, const double* w,
                                             double* out) {
#ifdef FPS_HAVE_X86_VARIANTS
  switch (ActiveVectorIsa()) {
    case VectorIsa::kAvx512:
      return HermiteRowsPerPointAvx512(s0, s1, n, begin, end, w, out);
    case VectorIsa::kAvx2:
      return HermiteRowsPerPointAvx2(s0, s1, n, begin, end, w, out);
    case VectorIsa::kBaseline:
      break;
  }
#endif
  HermiteRowsPerPointBaseline(s0, s1, n, begin, end, w, out);
}

void KinematicsTimeGrid::HermiteRows(const double* s0, const double* s1, std::size_t n,
                                     std::size_t begin, std::size_t end, const HermiteWeights& w,
                                     double* out) {
#ifdef FPS_HAVE_X86_VARIANTS
  switch (ActiveVectorIsa()) {
    case VectorIsa::kAvx512:
      return HermiteRowsAvx512(s0, s1, n, begin, end, w, out);
    case VectorIsa::kAvx2:
      return HermiteRowsAvx2(s0, s1, n, begin, end, w, out);
    case VectorIsa::kBaseline:
      break;
  }
#endif
  HermiteRowsBaseline(s0, s1, n, begin, end, w, out);
}

KinematicsTimeGrid::KinematicsTimeGrid(double interval_s, std::size_t points)
    : interval_s_(interval_s) {
  FPS_DEMAND(interval_s > 0.0 && std::isfinite(interval_s), "kinematics interval " << interval_s);
  s0_.assign(points, WaveSample{});
  s1_.assign(points, WaveSample{});
  predicted_.assign(points, Vec3::Zero());
  state_.assign(points, WaveState{});
  for (SampleArrays* s : {&a0_, &a1_}) {
    s->values.assign(SampleArrays::kValues * points, 0.0);
    s->eta_known.assign(points, 1);
    s->zero.assign(points, 0);
  }
  active_.assign(points, 1);
  eta_known_.assign(points, 1);
  fused_state_.assign(7 * points, 0.0);
  segment_.assign(points, 0);
  class_depth_.assign(1, std::numeric_limits<double>::infinity());  // M = 1: class 0 only
  class_entries_.assign(1, 0);
}

KinematicsTimeGrid::KinematicsTimeGrid(double interval_s, std::size_t points, const FluidField& field,
                                       int max_multiple)
    : KinematicsTimeGrid(interval_s, points) {
  FPS_DEMAND(max_multiple >= 1 && max_multiple <= (1 << 30) &&
                 std::has_single_bit(static_cast<unsigned>(max_multiple)),
             "kinematics interval multiple " << max_multiple << " is not a power of two");
  max_multiple_ = max_multiple;
  classes_ = std::countr_zero(static_cast<unsigned>(max_multiple)) + 1;
  class_depth_.assign(static_cast<std::size_t>(classes_), -std::numeric_limits<double>::infinity());
  class_depth_[0] = std::numeric_limits<double>::infinity();
  class_entries_.assign(static_cast<std::size_t>(classes_), 0);
  if (max_multiple_ == 1) return;
  start_k_.assign(points, 0);
  mult_.assign(points, 1);
  class_.assign(points, 0);
  start_s_.assign(points, 0.0);
  length_s_.assign(points, interval_s);
  weights_.assign(4 * points, 0.0);
  order_.assign(points, 0);
  compact_x_.assign(points, Vec3::Zero());
  compact_s_.assign(points, WaveSample{});
  // The class depths Z_j (header): the highest z where H(z) m⁴ <= H(0) and D(z) m² <= D(0) for u and
  // a; the scales increase with z, so bisection between a depth where it holds and one where not.
  WaveErrorScales ref;
  if (!field.WaveErrorScalesAt(0.0, &ref)) return;  // no scales: every point keeps Δ
  auto allowed = [&](double z, double m) {
    WaveErrorScales e;
    FPS_DEMAND(field.WaveErrorScalesAt(z, &e), "wave error scales at z = " << z);
    const double m2 = m * m, m4 = m2 * m2, L = m * interval_s_, L2 = L * L;
    // ... and wet whatever the interpolated elevation's error: z <= -Σ a - Σ a ω⁴ L⁴/384.
    return e.hermite_u * m4 <= ref.hermite_u && e.hermite_a * m4 <= ref.hermite_a &&
           e.gradient_u * m2 <= ref.gradient_u && e.gradient_a * m2 <= ref.gradient_a &&
           z <= -ref.eta_max - ref.hermite_eta * L2 * L2;
  };
  constexpr double kDeepest = -1e7;  // below any sea's seabed, where the scales stop changing
  for (int j = 1; j < classes_; ++j) {
    const double m = static_cast<double>(1 << j);
    double& zj = class_depth_[static_cast<std::size_t>(j)];
    if (allowed(0.0, m)) {  // no waves: every depth (the scales are all zero)
      zj = std::numeric_limits<double>::infinity();
      continue;
    }
    double lo = -1.0;
    while (!allowed(lo, m) && lo > kDeepest) lo *= 2.0;
    if (!allowed(lo, m)) continue;  // never allowed: -inf
    double hi = lo < -1.0 ? 0.5 * lo : 0.0;  // not allowed at hi (or hi = 0, not allowed)
    for (int it = 0; it < kClassBisections; ++it) {
      const double mid = 0.5 * (lo + hi);
      (allowed(mid, m) ? lo : hi) = mid;
    }
    zj = lo;  // the allowed side: conservative
  }
}

int KinematicsTimeGrid::MultipleFor(double z_start, double z, double v_z) const {
  for (int j = classes_ - 1; j >= 1; --j) {
    const double L = static_cast<double>(1 << j) * interval_s_;
    const double zc = std::max({z_start, z, z + L * v_z}) + 0.5 * kAccelerationBound * L * L;
    if (zc <= class_depth_[static_cast<std::size_t>(j)]) return 1 << j;
  }
  return 1;
}

std::int64_t KinematicsTimeGrid::IntervalOf(double t_s) const {
  return static_cast<std::int64_t>(std::ceil(t_s / interval_s_ - kGridSnap)) - 1;
}

KinematicsTimeGrid::HermiteWeights KinematicsTimeGrid::Weights(double s, double interval_s) {
  const double r = 1.0 - s;
  return {(1.0 + 2.0 * s) * r * r, interval_s * s * r * r, s * s * (3.0 - 2.0 * s),
          -(interval_s * s * s * r)};
}

void KinematicsTimeGrid::Sample(const FluidField& field, std::span<const Vec3> p, double t_s,
                                double ramp_s, std::vector<WaveSample>* out) {
  const RampValue r = Ramp(t_s, ramp_s);
  field.SampleWaves(p, t_s, r.r, r.dr, *out);
  ++sample_passes_;
}

void KinematicsTimeGrid::StorePoint(const WaveSample& w, std::size_t i, std::size_t n, SampleArrays* out) {
  double* v = out->values.data();
  const double vals[SampleArrays::kValues] = {w.u.x(),     w.u.y(),     w.u.z(),     w.a.x(),    w.a.y(),
                                              w.a.z(),     w.du_dt.x(), w.du_dt.y(), w.du_dt.z(), w.da_dt.x(),
                                              w.da_dt.y(), w.da_dt.z(), w.eta_m,     w.deta_dt};
  bool all_plus_zero = true;  // every value +0.0 (bit pattern 0)
  for (std::size_t k = 0; k < SampleArrays::kValues; ++k) {
    v[k * n + i] = vals[k];
    all_plus_zero = all_plus_zero && std::bit_cast<std::uint64_t>(vals[k]) == 0;
  }
  out->eta_known[i] = w.eta_known ? 1 : 0;
  out->zero[i] = !w.eta_known && all_plus_zero ? 1 : 0;
}

void KinematicsTimeGrid::ToArrays(const std::vector<WaveSample>& in, SampleArrays* out) {
  const std::size_t n = in.size();
  for (std::size_t i = 0; i < n; ++i) StorePoint(in[i], i, n, out);
}

std::size_t KinematicsTimeGrid::active_points() const {
  return static_cast<std::size_t>(std::count(active_.begin(), active_.end(), std::uint8_t{1}));
}

void KinematicsTimeGrid::UpdateActive(std::size_t n) {
  active_begin_ = n;
  active_end_ = 0;
  for (std::size_t i = 0; i < n; ++i) {
    active_[i] = a0_.zero[i] && a1_.zero[i] ? 0 : 1;
    eta_known_[i] = a0_.eta_known[i] && a1_.eta_known[i] ? 1 : 0;
    if (active_[i]) {
      active_begin_ = std::min(active_begin_, i);
      active_end_ = i + 1;
    }
  }
  if (active_end_ == 0) active_begin_ = 0;
}

double KinematicsTimeGrid::EnterInterval(const FluidField& field, std::span<const Vec3> x,
                                         std::span<const Vec3> v, double t_s, double ramp_s) {
  const std::size_t n = s0_.size();
  FPS_DEMAND(x.size() == n && v.size() == n, "points " << n << ": x=" << x.size() << " v=" << v.size());
  const double dg = interval_s_;
  const std::int64_t k = IntervalOf(t_s);
  const double t_k = static_cast<double>(k) * dg;
  if (max_multiple_ > 1) {
    if (!valid_ || k != k_) EnterAdaptive(field, x, v, k, ramp_s);
    return t_k;
  }
  if (!valid_ || k != k_) {
    if (valid_ && k == k_ + 1) {
      std::swap(s0_, s1_);  // the old end sample starts the new interval (no allocation)
      std::swap(a0_, a1_);
    } else {
      Sample(field, x, t_k, ramp_s, &s0_);  // a jump: start afresh at the current positions
      ToArrays(s0_, &a0_);
    }
    for (std::size_t i = 0; i < n; ++i) predicted_[i] = x[i] + dg * v[i];
    Sample(field, predicted_, static_cast<double>(k + 1) * dg, ramp_s, &s1_);
    ToArrays(s1_, &a1_);
    UpdateActive(n);
    k_ = k;
    valid_ = true;
  }
  return t_k;
}

void KinematicsTimeGrid::EnterAdaptive(const FluidField& field, std::span<const Vec3> x,
                                       std::span<const Vec3> v, std::int64_t k, double ramp_s) {
  const std::size_t n = s0_.size();
  const double dg = interval_s_;
  const bool jump = !valid_ || k != k_ + 1;
  if (jump) {  // every point starts afresh at T_k at its current position
    Sample(field, x, static_cast<double>(k) * dg, ramp_s, &s0_);
    ToArrays(s0_, &a0_);
    point_samples_ += static_cast<std::int64_t>(n);
    for (std::size_t i = 0; i < n; ++i) predicted_[i] = x[i];  // the start sample's position
  }
  // The points entering an interval at T_k: their multiple, and their class counts.
  std::array<std::size_t, 32> count{};
  std::size_t entering = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!jump && start_k_[i] + mult_[i] != k) continue;  // still inside its interval
    if (!jump) {  // the old end sample starts the new interval
      s0_[i] = s1_[i];
      for (std::size_t r = 0; r < SampleArrays::kValues; ++r) a0_.values[r * n + i] = a1_.values[r * n + i];
      a0_.eta_known[i] = a1_.eta_known[i];
      a0_.zero[i] = a1_.zero[i];
    }
    const int m = MultipleFor(predicted_[i].z(), x[i].z(), v[i].z());
    const int j = std::countr_zero(static_cast<unsigned>(m));
    start_k_[i] = k;
    mult_[i] = m;
    class_[i] = static_cast<std::uint8_t>(j);
    start_s_[i] = static_cast<double>(k) * dg;
    length_s_[i] = static_cast<double>(m) * dg;
    predicted_[i] = x[i] + length_s_[i] * v[i];
    ++count[static_cast<std::size_t>(j)];
    ++class_entries_[static_cast<std::size_t>(j)];
    ++entering;
  }
  if (entering > 0) {
    // Gather by class (ascending point index within each), sample each class at its end time, scatter.
    std::array<std::size_t, 33> offset{};
    for (int j = 0; j < classes_; ++j) offset[j + 1] = offset[j] + count[j];
    std::array<std::size_t, 32> fill{};
    for (int j = 0; j < classes_; ++j) fill[j] = offset[j];
    for (std::size_t i = 0; i < n; ++i) {
      if (start_k_[i] != k) continue;
      const std::size_t slot = fill[class_[i]]++;
      order_[slot] = static_cast<std::uint32_t>(i);
      compact_x_[slot] = predicted_[i];
    }
    for (int j = 0; j < classes_; ++j) {
      const std::size_t b = offset[j], c = count[j];
      if (c == 0) continue;
      const double t_end = static_cast<double>(k + (std::int64_t{1} << j)) * dg;
      const RampValue r = Ramp(t_end, ramp_s);
      field.SampleWaves(std::span<const Vec3>(compact_x_).subspan(b, c), t_end, r.r, r.dr,
                        std::span<WaveSample>(compact_s_).subspan(b, c));
      ++sample_passes_;
      point_samples_ += static_cast<std::int64_t>(c);
      for (std::size_t q = b; q < b + c; ++q) {
        const std::size_t i = order_[q];
        s1_[i] = compact_s_[q];
        StorePoint(compact_s_[q], i, n, &a1_);
      }
    }
  }
  UpdateActive(n);
  k_ = k;
  valid_ = true;
}

void KinematicsTimeGrid::EvaluateFused(const FluidField& field, std::span<const Vec3> x,
                                       std::span<const Vec3> v, double t_s, double ramp_s,
                                       bool ramp_current, std::span<Vec3> u, std::span<Vec3> a) {
  const std::size_t n = s0_.size();
  FPS_DEMAND(u.size() == n && a.size() == n, "points " << n << ": u=" << u.size() << " a=" << a.size());
  const double t_k = EnterInterval(field, x, v, t_s, ramp_s);
  const double dg = interval_s_;
  double* st = fused_state_.data();
  if (max_multiple_ > 1) {  // per-point s = (t - T_a)/(m Δ) and weights
    PointWeights(start_s_.data(), length_s_.data(), t_s, n, active_begin_, active_end_, weights_.data());
    HermiteRowsPerPoint(a0_.values.data(), a1_.values.data(), n, active_begin_, active_end_,
                        weights_.data(), st);
  } else {
    const double s = std::clamp((t_s - t_k) / dg, 0.0, 1.0);
    const HermiteWeights hw = Weights(s, dg);
    HermiteRows(a0_.values.data(), a1_.values.data(), n, active_begin_, active_end_, hw, st);
  }
  const WaveStateArrays w{{st, st + n, st + 2 * n}, {st + 3 * n, st + 4 * n, st + 5 * n}, st + 6 * n,
                          eta_known_.data(), active_.data()};
  const RampValue r = Ramp(t_s, ramp_s);
  field.CompleteKinematicsArrays(x, w, {r.r, ramp_current ? r.r : 1.0}, u, a, segment_);
}

void KinematicsTimeGrid::Evaluate(const FluidField& field, std::span<const Vec3> x,
                                  std::span<const Vec3> v, double t_s, double ramp_s,
                                  bool ramp_current, std::span<Vec3> u, std::span<Vec3> a) {
  const std::size_t n = s0_.size();
  FPS_DEMAND(x.size() == n && v.size() == n && u.size() == n && a.size() == n,
             "points " << n << ": x=" << x.size() << " v=" << v.size() << " u=" << u.size()
                       << " a=" << a.size());
  const double dg = interval_s_;
  const double t_k = EnterInterval(field, x, v, t_s, ramp_s);
  const bool adaptive = max_multiple_ > 1;
  HermiteWeights w = Weights(std::clamp((t_s - t_k) / dg, 0.0, 1.0), dg);
  for (std::size_t i = 0; i < n; ++i) {
    if (adaptive) w = Weights(std::clamp((t_s - start_s_[i]) / length_s_[i], 0.0, 1.0), length_s_[i]);
    const WaveSample& p = s0_[i];
    const WaveSample& q = s1_[i];
    WaveState& st = state_[i];
    st.u = w.h00 * p.u + w.h10 * p.du_dt + w.h01 * q.u + w.h11 * q.du_dt;
    st.a = w.h00 * p.a + w.h10 * p.da_dt + w.h01 * q.a + w.h11 * q.da_dt;
    st.eta_known = p.eta_known && q.eta_known;
    st.eta_m = st.eta_known ? w.h00 * p.eta_m + w.h10 * p.deta_dt + w.h01 * q.eta_m + w.h11 * q.deta_dt
                            : 0.0;
  }
  const RampValue r = Ramp(t_s, ramp_s);
  field.CompleteKinematics(x, state_, {r.r, ramp_current ? r.r : 1.0}, u, a);
}

}  // namespace fps::engine
