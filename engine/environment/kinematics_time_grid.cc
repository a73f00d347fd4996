#include "engine/environment/kinematics_time_grid.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <utility>

#include "engine/core/error.h"
#include "engine/core/ramp.h"
#include "engine/environment/airy_kernels.h"

namespace fps::engine {

namespace {

// The sample rows (SampleArrays::values, kValues of them) and EvaluateFused's 7 output rows are
// n + kRowPad doubles apart (stride): HermiteRunsBody may run up to 7 doubles (an AVX-512 vector
// less one) past a run's end.
constexpr std::size_t kRowPad = 8;
std::size_t RowStride(std::size_t n) { return n + kRowPad; }

// Output row r of 7 (u x, y, z, a x, y, z, η) for points [begin, end): with f the sample's value
// (SampleArrays row r, or 12 for η) and f' its rate (row r + 6, or 13),
//   out = ((h00 f(T_k) + h10 f'(T_k)) + h01 f(T_{k+1})) + h11 f'(T_{k+1}),
// the operations and order of Evaluate's Eigen expressions; -ffp-contract=off keeps every variant
// from fusing them, so each gives the same bits.
[[gnu::always_inline]] inline void HermiteRowsBody(const double* s0, const double* s1, std::size_t stride,
                                                   std::size_t begin, std::size_t end,
                                                   const KinematicsTimeGrid::HermiteWeights& w,
                                                   bool skip_y, double* out) {
  const double h00 = w.h00, h10 = w.h10, h01 = w.h01, h11 = w.h11;
  for (std::size_t r = 0; r < 7; ++r) {
    if (skip_y && (r == 1 || r == 4)) continue;  // +0.0 rows (FluidField::WaveSamplesAlongX)
    const std::size_t f = r < 6 ? r : 12, d = r < 6 ? r + 6 : 13;
    const double* __restrict p0 = s0 + f * stride;
    const double* __restrict p1 = s0 + d * stride;
    const double* __restrict q0 = s1 + f * stride;
    const double* __restrict q1 = s1 + d * stride;
    double* __restrict o = out + r * stride;
    for (std::size_t i = begin; i < end; ++i) o[i] = h00 * p0[i] + h10 * p1[i] + h01 * q0[i] + h11 * q1[i];
  }
}

void HermiteRowsBaseline(const double* s0, const double* s1, std::size_t n, std::size_t begin,
                         std::size_t end, const KinematicsTimeGrid::HermiteWeights& w, bool skip_y,
                         double* out) {
  HermiteRowsBody(s0, s1, n, begin, end, w, skip_y, out);
}
#if defined(__x86_64__) && defined(__GNUC__)
#define FPS_HAVE_X86_VARIANTS 1
[[gnu::target("avx2")]] void HermiteRowsAvx2(const double* s0, const double* s1, std::size_t n,
                                             std::size_t begin, std::size_t end,
                                             const KinematicsTimeGrid::HermiteWeights& w, bool skip_y,
                                             double* out) {
  HermiteRowsBody(s0, s1, n, begin, end, w, skip_y, out);
}
[[gnu::target("avx512f")]] void HermiteRowsAvx512(const double* s0, const double* s1, std::size_t n,
                                                  std::size_t begin, std::size_t end,
                                                  const KinematicsTimeGrid::HermiteWeights& w,
                                                  bool skip_y, double* out) {
  HermiteRowsBody(s0, s1, n, begin, end, w, skip_y, out);
}
#endif

// The adaptive path's rows, one run of points at a time (KinematicsTimeGrid::Run: consecutive active
// points sharing their interval [T_a, T_a + L], so sharing s and the weights): per run
//   s = clamp((t - T_a)/L, 0, 1), (h00, h10, h01, h11) = Weights(s, L),
// once, then out = ((h00 f(T_k) + h10 f'(T_k)) + h01 f(T_{k+1})) + h11 f'(T_{k+1}) (HermiteRowsBody's
// sum) for the run's points, W at a time with the weights broadcast (GCC vector extensions: each lane
// the scalar IEEE operations in that order; -ffp-contract=off keeps them unfused). Evaluate computes
// the same s and Weights(s, L) per point, so these are its bits. A run is done in whole vectors: its
// last one may cover up to W - 1 points past its end, which hold a later run's points (written again
// by that run, after this one), or inactive or padding points (whose rows nobody reads); the rows are
// kRowPad >= W - 1 doubles longer than n, so every access is inside them.
typedef double Vec2d __attribute__((vector_size(2 * sizeof(double))));
typedef double Vec4d __attribute__((vector_size(4 * sizeof(double))));
typedef double Vec8d __attribute__((vector_size(8 * sizeof(double))));
template <typename V>
[[gnu::always_inline]] inline void HermiteRunsBody(const double* s0, const double* s1, std::size_t stride,
                                                   const KinematicsTimeGrid::Run* runs, std::size_t count,
                                                   double t_s, bool skip_y, double* out) {
  constexpr std::size_t W = sizeof(V) / sizeof(double);
  static_assert(W >= 1 && W - 1 <= kRowPad);
  for (std::size_t j = 0; j < count; ++j) {
    const KinematicsTimeGrid::Run& run = runs[j];
    const std::size_t begin = run.begin, end = run.end;
    const double s = std::clamp((t_s - run.start_s) / run.length_s, 0.0, 1.0);
    const KinematicsTimeGrid::HermiteWeights w = KinematicsTimeGrid::Weights(s, run.length_s);
    // The weights in every lane (1 · h = h exactly, signed zeros included).
    const V one = V{} + 1.0;
    const V h00 = one * w.h00, h10 = one * w.h10, h01 = one * w.h01, h11 = one * w.h11;
    for (std::size_t r = 0; r < 7; ++r) {
      if (skip_y && (r == 1 || r == 4)) continue;  // +0.0 rows (FluidField::WaveSamplesAlongX)
      const std::size_t f = r < 6 ? r : 12, d = r < 6 ? r + 6 : 13;
      const double* p0 = s0 + f * stride;
      const double* p1 = s0 + d * stride;
      const double* q0 = s1 + f * stride;
      const double* q1 = s1 + d * stride;
      double* o = out + r * stride;
      for (std::size_t i = begin; i < end; i += W) {
        V a, b, c, e;
        std::memcpy(&a, p0 + i, sizeof a);
        std::memcpy(&b, p1 + i, sizeof b);
        std::memcpy(&c, q0 + i, sizeof c);
        std::memcpy(&e, q1 + i, sizeof e);
        const V v = h00 * a + h10 * b + h01 * c + h11 * e;
        std::memcpy(o + i, &v, sizeof v);
      }
    }
  }
}

void HermiteRunsBaseline(const double* s0, const double* s1, std::size_t stride, const KinematicsTimeGrid::Run* runs,
                         std::size_t count, double t_s, bool skip_y, double* out) {
  HermiteRunsBody<Vec2d>(s0, s1, stride, runs, count, t_s, skip_y, out);  // SSE2
}
#ifdef FPS_HAVE_X86_VARIANTS
[[gnu::target("avx2")]] void HermiteRunsAvx2(const double* s0, const double* s1, std::size_t stride,
                                             const KinematicsTimeGrid::Run* runs, std::size_t count, double t_s,
                                             bool skip_y, double* out) {
  HermiteRunsBody<Vec4d>(s0, s1, stride, runs, count, t_s, skip_y, out);
}
[[gnu::target("avx512f")]] void HermiteRunsAvx512(const double* s0, const double* s1, std::size_t stride,
                                                  const KinematicsTimeGrid::Run* runs, std::size_t count,
                                                  double t_s, bool skip_y, double* out) {
  HermiteRunsBody<Vec8d>(s0, s1, stride, runs, count, t_s, skip_y, out);
}
#endif

}  // namespace

void KinematicsTimeGrid::HermiteRuns(const double* s0, const double* s1, std::size_t stride, const Run* runs,
                                     std::size_t count, double t_s, bool skip_y, double* out) {
#ifdef FPS_HAVE_X86_VARIANTS
  switch (ActiveVectorIsa()) {
    case VectorIsa::kAvx512:
      return HermiteRunsAvx512(s0, s1, stride, runs, count, t_s, skip_y, out);
    case VectorIsa::kAvx2:
      return HermiteRunsAvx2(s0, s1, stride, runs, count, t_s, skip_y, out);
    case VectorIsa::kBaseline:
      break;
  }
#endif
  HermiteRunsBaseline(s0, s1, stride, runs, count, t_s, skip_y, out);
}

void KinematicsTimeGrid::HermiteRows(const double* s0, const double* s1, std::size_t n,
                                     std::size_t begin, std::size_t end, const HermiteWeights& w,
                                     bool skip_y, double* out) {
#ifdef FPS_HAVE_X86_VARIANTS
  switch (ActiveVectorIsa()) {
    case VectorIsa::kAvx512:
      return HermiteRowsAvx512(s0, s1, n, begin, end, w, skip_y, out);
    case VectorIsa::kAvx2:
      return HermiteRowsAvx2(s0, s1, n, begin, end, w, skip_y, out);
    case VectorIsa::kBaseline:
      break;
  }
#endif
  HermiteRowsBaseline(s0, s1, n, begin, end, w, skip_y, out);
}

KinematicsTimeGrid::KinematicsTimeGrid(double interval_s, std::size_t points)
    : interval_s_(interval_s) {
  FPS_DEMAND(interval_s > 0.0 && std::isfinite(interval_s), "kinematics interval " << interval_s);
  s0_.assign(points, WaveSample{});
  s1_.assign(points, WaveSample{});
  predicted_.assign(points, Vec3::Zero());
  state_.assign(points, WaveState{});
  for (SampleArrays* s : {&a0_, &a1_}) {
    s->values.assign(SampleArrays::kValues * RowStride(points), 0.0);
    s->eta_known.assign(points, 1);
    s->zero.assign(points, 0);
  }
  active_.assign(points, 1);
  eta_known_.assign(points, 1);
  fused_state_.assign(7 * RowStride(points), 0.0);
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
  runs_.assign(points, Run{});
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

void KinematicsTimeGrid::StorePoint(const WaveSample& w, std::size_t i, std::size_t stride, SampleArrays* out) {
  double* v = out->values.data();
  const double vals[SampleArrays::kValues] = {w.u.x(),     w.u.y(),     w.u.z(),     w.a.x(),    w.a.y(),
                                              w.a.z(),     w.du_dt.x(), w.du_dt.y(), w.du_dt.z(), w.da_dt.x(),
                                              w.da_dt.y(), w.da_dt.z(), w.eta_m,     w.deta_dt};
  bool all_plus_zero = true;  // every value +0.0 (bit pattern 0)
  for (std::size_t k = 0; k < SampleArrays::kValues; ++k) {
    v[k * stride + i] = vals[k];
    all_plus_zero = all_plus_zero && std::bit_cast<std::uint64_t>(vals[k]) == 0;
  }
  out->eta_known[i] = w.eta_known ? 1 : 0;
  out->zero[i] = !w.eta_known && all_plus_zero ? 1 : 0;
}

void KinematicsTimeGrid::ToArrays(const std::vector<WaveSample>& in, SampleArrays* out) {
  const std::size_t n = in.size(), stride = RowStride(n);
  for (std::size_t i = 0; i < n; ++i) StorePoint(in[i], i, stride, out);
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
  const std::size_t n = s0_.size(), stride = RowStride(n);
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
      for (std::size_t r = 0; r < SampleArrays::kValues; ++r)
        a0_.values[r * stride + i] = a1_.values[r * stride + i];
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
        StorePoint(compact_s_[q], i, stride, &a1_);
      }
    }
  }
  UpdateActive(n);
  UpdateRuns();
  k_ = k;
  valid_ = true;
}

void KinematicsTimeGrid::UpdateRuns() {
  // Maximal runs of consecutive active points with equal (a_i, m_i), hence bitwise equal T_a = a_i Δ
  // and L = m_i Δ (the same products); the inactive points are not interpolated.
  run_count_ = 0;
  for (std::size_t i = active_begin_; i < active_end_; ++i) {
    if (active_[i] == 0) continue;
    if (run_count_ > 0) {
      Run& last = runs_[run_count_ - 1];
      if (last.end == i && start_k_[last.begin] == start_k_[i] && mult_[last.begin] == mult_[i]) {
        last.end = static_cast<std::uint32_t>(i + 1);
        continue;
      }
    }
    runs_[run_count_++] = {static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(i + 1), start_s_[i],
                           length_s_[i]};
  }
}

void KinematicsTimeGrid::EvaluateFused(const FluidField& field, std::span<const Vec3> x,
                                       std::span<const Vec3> v, double t_s, double ramp_s,
                                       bool ramp_current, std::span<Vec3> u, std::span<Vec3> a) {
  const std::size_t n = s0_.size(), stride = RowStride(n);
  FPS_DEMAND(u.size() == n && a.size() == n, "points " << n << ": u=" << u.size() << " a=" << a.size());
  const double t_k = EnterInterval(field, x, v, t_s, ramp_s);
  const double dg = interval_s_;
  double* st = fused_state_.data();
  // A sea along +x: the y rows of u and a stay the +0.0 they were constructed with, their
  // interpolation's bits (FluidField::WaveSamplesAlongX; nothing else writes them).
  const bool skip_y = field.WaveSamplesAlongX();
  if (skip_y && !y_rows_zero_) {  // written by a call with another field: +0.0 again
    std::fill_n(st + stride, stride, 0.0);
    std::fill_n(st + 4 * stride, stride, 0.0);
  }
  y_rows_zero_ = skip_y;
  if (max_multiple_ > 1) {  // s = (t - T_a)/(m Δ) and the weights once per run
    HermiteRuns(a0_.values.data(), a1_.values.data(), stride, runs_.data(), run_count_, t_s, skip_y, st);
  } else {
    const double s = std::clamp((t_s - t_k) / dg, 0.0, 1.0);
    const HermiteWeights hw = Weights(s, dg);
    HermiteRows(a0_.values.data(), a1_.values.data(), stride, active_begin_, active_end_, hw, skip_y, st);
  }
  const WaveStateArrays w{{st, st + stride, st + 2 * stride}, {st + 3 * stride, st + 4 * stride, st + 5 * stride},
                          st + 6 * stride,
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
