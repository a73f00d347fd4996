#include "engine/environment/kinematics_time_grid.h"

#include <algorithm>
#include <bit>
#include <cmath>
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

}  // namespace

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

void KinematicsTimeGrid::ToArrays(const std::vector<WaveSample>& in, SampleArrays* out) {
  const std::size_t n = in.size();
  double* v = out->values.data();
  for (std::size_t i = 0; i < n; ++i) {
    const WaveSample& w = in[i];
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
}

std::size_t KinematicsTimeGrid::active_points() const {
  return static_cast<std::size_t>(std::count(active_.begin(), active_.end(), std::uint8_t{1}));
}

double KinematicsTimeGrid::EnterInterval(const FluidField& field, std::span<const Vec3> x,
                                         std::span<const Vec3> v, double t_s, double ramp_s) {
  const std::size_t n = s0_.size();
  FPS_DEMAND(x.size() == n && v.size() == n, "points " << n << ": x=" << x.size() << " v=" << v.size());
  const double dg = interval_s_;
  const std::int64_t k = IntervalOf(t_s);
  const double t_k = static_cast<double>(k) * dg;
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
    k_ = k;
    valid_ = true;
  }
  return t_k;
}

void KinematicsTimeGrid::EvaluateFused(const FluidField& field, std::span<const Vec3> x,
                                       std::span<const Vec3> v, double t_s, double ramp_s,
                                       bool ramp_current, std::span<Vec3> u, std::span<Vec3> a) {
  const std::size_t n = s0_.size();
  FPS_DEMAND(u.size() == n && a.size() == n, "points " << n << ": u=" << u.size() << " a=" << a.size());
  const double t_k = EnterInterval(field, x, v, t_s, ramp_s);
  const double dg = interval_s_;
  const double s = std::clamp((t_s - t_k) / dg, 0.0, 1.0);
  const HermiteWeights hw = Weights(s, dg);
  double* st = fused_state_.data();
  HermiteRows(a0_.values.data(), a1_.values.data(), n, active_begin_, active_end_, hw, st);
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
  const double s = std::clamp((t_s - t_k) / dg, 0.0, 1.0);
  const HermiteWeights w = Weights(s, dg);
  for (std::size_t i = 0; i < n; ++i) {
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
