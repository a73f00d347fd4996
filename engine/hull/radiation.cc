#include "engine/hull/radiation.h"

#include <algorithm>
#include <cmath>

#include "engine/core/error.h"
#include "engine/hull/wamit_reference_point.h"

namespace fps::engine {

namespace {

// AcceptStep/Add times are compared with the step grid to this fraction of dt: far above the
// round-off of t = t0 + m dt after 1e6 steps, far below any real mismatch of step sizes.
constexpr double kTimeSlackFraction = 1e-6;

}  // namespace

// K(t) = (2/π) ∫₀^Ω B(ω) cos(ωt) dω, B linear on each [w_a, w_b] with slope s = (B_b - B_a)/(w_b - w_a).
// By parts, ∫ B cos(ωt) dω = [B sin(ωt)/t] + s [cos(ωt)/t²]; the first bracket telescopes over the
// pieces to B(Ω) sin(Ωt)/t (B is continuous, and B(w_0) sin(w_0 t) = 0 when w_0 = 0 or B(w_0) = 0 is
// prepended), and cos(w_b t) - cos(w_a t) = -2 sin(w̄ t) sin(h t / 2) avoids cancellation at small t.
// At t = 0 the integral of the linear pieces is the trapezoid rule, exactly.
Mat6 RetardationAt(std::span<const double> omega, std::span<const Mat6> damping, double t) {
  FPS_DEMAND(omega.size() == damping.size() && !omega.empty(),
             "omega.size()=" << omega.size() << " damping.size()=" << damping.size());
  FPS_DEMAND(omega[0] >= 0.0, "omega[0]=" << omega[0]);
  FPS_DEMAND(t >= 0.0, "t=" << t);
  const std::size_t m = omega.size();
  Mat6 integral = Mat6::Zero();
  if (t == 0.0) {
    integral = (0.5 * omega[0]) * damping[0];  // [0, ω_0] with B(0) = 0 (nothing when ω_0 = 0)
    for (std::size_t i = 0; i + 1 < m; ++i) {
      const double h = omega[i + 1] - omega[i];
      FPS_DEMAND(h > 0.0, "frequencies must be strictly ascending at row " << i);
      integral.noalias() += (0.5 * h) * (damping[i] + damping[i + 1]);
    }
    return (2.0 / kPi) * integral;
  }
  const double inv_t2 = 1.0 / (t * t);
  // -2 sin(w̄ t) sin(h t / 2) / (t² h): the slope factor of one piece.
  auto piece = [&](double wa, double wb) {
    const double h = wb - wa;
    return -2.0 * std::sin(0.5 * (wa + wb) * t) * std::sin(0.5 * h * t) * inv_t2 / h;
  };
  // Upper boundary term B(Ω) sin(Ωt)/t; the lower one is B(0) sin(0) = 0 in both cases below.
  integral = damping[m - 1] * (std::sin(omega[m - 1] * t) / t);
  if (omega[0] > 0.0) integral.noalias() += damping[0] * piece(0.0, omega[0]);  // B(0) = 0 prepended
  for (std::size_t i = 0; i + 1 < m; ++i) {
    FPS_DEMAND(omega[i + 1] > omega[i], "frequencies must be strictly ascending at row " << i);
    integral.noalias() += (damping[i + 1] - damping[i]) * piece(omega[i], omega[i + 1]);
  }
  return (2.0 / kPi) * integral;
}

RetardationKernel ComputeRetardationKernel(std::span<const double> omega,
                                           std::span<const Mat6> damping, double dt_s,
                                           double truncation_s) {
  FPS_DEMAND(dt_s > 0.0 && truncation_s >= dt_s, "dt=" << dt_s << " T_c=" << truncation_s);
  const auto n = static_cast<std::size_t>(std::lround(truncation_s / dt_s));
  RetardationKernel k;
  k.dt_s = dt_s;
  k.k.resize(n + 1);
  for (std::size_t i = 0; i <= n; ++i)
    k.k[i] = RetardationAt(omega, damping, dt_s * static_cast<double>(i));
  return k;
}

RetardationKernel ComputeRetardationKernel(const RadiationTable& table, double dt_s,
                                           double truncation_s) {
  return ComputeRetardationKernel(table.omega_rad_s, table.damping, dt_s, truncation_s);
}

// ---- RadiationMemory ----------------------------------------------------------------------------

RadiationMemory::RadiationMemory(RetardationKernel kernel, const Mat6& added_mass_infinite,
                                 const Vec3& p_GO_body_m, double start_time_s)
    : kernel_(std::move(kernel)),
      added_mass_inf_(added_mass_infinite),
      p_GO_body_(p_GO_body_m),
      t_last_s_(start_time_s) {
  FPS_DEMAND(kernel_.k.size() >= 2 && kernel_.dt_s > 0.0,
             "kernel needs >= 2 samples, has " << kernel_.k.size() << ", dt=" << kernel_.dt_s);
  history_.assign(kernel_.k.size(), Vec6::Zero());
  for (int b = 0; b < kSumBlocks; ++b) part_p_[b] = part_q_[b] = Vec6::Zero();
  decoupled_ = true;
  for (const Mat6& m : kernel_.k)
    for (int i = 0; i < 6; ++i)
      for (int j = 0; j < 6; ++j)
        if ((i % 2) != (j % 2) && m(i, j) != 0.0) decoupled_ = false;
  if (decoupled_) {  // the layout of AddDecoupled
    k_blocks_.reserve(18 * kernel_.k.size());
    for (const Mat6& m : kernel_.k)
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c)
          for (int side = 0; side < 2; ++side) k_blocks_.push_back(m(2 * r + side, 2 * c + side));
  }
}

double RadiationMemory::StageFraction(double t_s) const {
  const double c = (t_s - t_last_s_) / kernel_.dt_s;
  FPS_DEMAND(c >= -kTimeSlackFraction && c <= 1.0 + kTimeSlackFraction,
             "radiation memory evaluated at t=" << t_s << " outside the step after the last accepted t="
                                                << t_last_s_ << " (dt=" << kernel_.dt_s << ")");
  return std::clamp(c, 0.0, 1.0);
}

// -I = -dt [½ K_0 ẋ + c P + (1 - c) Q]   (see the class comment).
Vec6 RadiationMemory::MemoryLoad(const Vec6& xdot_O, double t_s) const {
  const double c = StageFraction(t_s);
  return -kernel_.dt_s * (0.5 * (kernel_.k[0] * xdot_O) + c * sum_shifted_ + (1.0 - c) * sum_aligned_);
}

void RadiationMemory::Add(const RigidBodyState& s, const LoadContext& ctx, HullLoads& out) {
  const Vec3 r = ReferenceOffset(s, p_GO_body_);
  AddLoadAtReference(r, MemoryLoad(ReferenceVelocity(s, r), ctx.t_s), out);
  out.added_mass += AddedMassAboutCg(r, added_mass_inf_);
}

void RadiationMemory::AcceptStep(const RigidBodyState& s, double t_s) {
  BeginAccept(s, t_s);
  for (int b = 0; b < AcceptParts(); ++b) AcceptPart(b);
  EndAccept();
}

void RadiationMemory::BeginAccept(const RigidBodyState& s, double t_s) {
  const double dt = kernel_.dt_s;
  const Vec6 xdot = ReferenceVelocity(s, ReferenceOffset(s, p_GO_body_));
  const std::size_t size = history_.size();
  const double c = (t_s - t_last_s_) / dt;
  pending_ = Pending::kNone;
  if (std::abs(t_s - t_last_s_) <= kTimeSlackFraction * dt) {
    history_[head_] = xdot;  // the initial state: replaces h_0
    t_last_s_ = t_s;
    pending_ = Pending::kBoth;
  } else if (c > kTimeSlackFraction && c < 1.0 - kTimeSlackFraction) {
    // A sub-step of a halved step (an implicit integrator's step cut): the history stays on the grid
    // of whole steps. Until the step completes, trials at t_m + c dt keep seeing the history
    // interpolated to their own lags (StageFraction), the same O(dt²) rule as RK4's mid-stages.
    return;
  } else {
    FPS_DEMAND(std::abs(t_s - t_last_s_ - dt) <= kTimeSlackFraction * dt,
               "radiation memory needs accepted steps of exactly dt=" << dt << ": last t=" << t_last_s_
                                                                      << ", now t=" << t_s);
    head_ = (head_ + size - 1) % size;  // the oldest sample's slot becomes h_0
    history_[head_] = xdot;
    t_last_s_ = t_s;
    // After the shift h'_n = h_{n-1} for n >= 1 (only the oldest sample was overwritten), so the new
    // Q' = Σ w_n K_n h'_n is the old P term by term: the same products summed in the same blocks and
    // order, the same bits. Only P' (which holds the new h'_0) is summed again: half the work of both.
    sum_aligned_ = sum_shifted_;
    pending_ = Pending::kShifted;
  }
}

namespace {
// acc += (K_n h) for a decoupled kernel (RadiationMemory::decoupled), times w on the last lag only
// (w = 1 elsewhere, and 1 * x = x exactly). kb holds the lag's two 3x3 side blocks interleaved:
// kb[6 r + 2 c + s] = K_n(2 r + s, 2 c + s), so rows 2r and 2r + 1 (one per side) pair up with the
// pairs h(2c), h(2c + 1) of h's own layout and the two lanes vectorise. Each row is summed over its
// side's columns in ascending order, as the dense 6x6 product does, so leaving out the exact-zero
// cross products changes no value.
template <bool kWeighted>
inline void AddDecoupled(const double* __restrict kb, double w, const double* __restrict h,
                         double* __restrict acc) {
  for (int r = 0; r < 3; ++r) {
    const double* k = kb + 6 * r;
    for (int s = 0; s < 2; ++s) {
      const double kh = (k[s] * h[s] + k[2 + s] * h[2 + s]) + k[4 + s] * h[4 + s];
      acc[2 * r + s] += kWeighted ? w * kh : kh;
    }
  }
}
}  // namespace

// Block b's partial sums over its lags n in ascending order: P_b = Σ w_n K_n h_{n-1} and (both) Q_b =
// Σ w_n K_n h_n, the weight ½ on n = N only (in the last block).
void RadiationMemory::AcceptPart(int b) {
  if (pending_ == Pending::kNone || b < 0 || b >= kSumBlocks) return;
  const bool both = pending_ == Pending::kBoth;
  const std::size_t size = history_.size();
  const std::size_t n_last = size - 1;  // N
  const std::size_t lo = BlockBegin(b), hi = BlockBegin(b + 1);
  const std::size_t plain_end = std::min(hi, n_last);  // lags before N: weight 1
  Vec6 p = Vec6::Zero(), q = Vec6::Zero();
  std::size_t prev = (head_ + lo - 1) % size;  // index of h_{lo-1}
  if (decoupled_) {
    const double* kb = k_blocks_.data() + 18 * lo;
    for (std::size_t n = lo; n < plain_end; ++n, kb += 18) {
      const std::size_t cur = prev + 1 == size ? 0 : prev + 1;
      AddDecoupled<false>(kb, 1.0, history_[prev].data(), p.data());
      if (both) AddDecoupled<false>(kb, 1.0, history_[cur].data(), q.data());
      prev = cur;
    }
    if (hi == n_last + 1 && lo <= n_last) {  // lag N, in the last block
      const std::size_t cur = prev + 1 == size ? 0 : prev + 1;
      AddDecoupled<true>(kb, 0.5, history_[prev].data(), p.data());
      if (both) AddDecoupled<true>(kb, 0.5, history_[cur].data(), q.data());
    }
  } else {
    for (std::size_t n = lo; n < hi; ++n) {
      const std::size_t cur = prev + 1 == size ? 0 : prev + 1;
      const double w = n == n_last ? 0.5 : 1.0;
      p.noalias() += w * (kernel_.k[n] * history_[prev]);
      if (both) q.noalias() += w * (kernel_.k[n] * history_[cur]);
      prev = cur;
    }
  }
  part_p_[b] = p;
  if (both) part_q_[b] = q;
}

void RadiationMemory::EndAccept() {
  if (pending_ == Pending::kNone) return;
  Vec6 p = Vec6::Zero(), q = Vec6::Zero();
  for (int b = 0; b < kSumBlocks; ++b) p += part_p_[b];
  sum_shifted_ = p;
  if (pending_ == Pending::kBoth) {
    for (int b = 0; b < kSumBlocks; ++b) q += part_q_[b];
    sum_aligned_ = q;
  }
  pending_ = Pending::kNone;
}

// ---- LinearRadiation ----------------------------------------------------------------------------

LinearRadiation::LinearRadiation(const Mat6& added_mass, const Mat6& damping, const Vec3& p_GO_body_m)
    : added_mass_(added_mass), damping_(damping), p_GO_body_(p_GO_body_m) {}

// F_O = -B ẋ_O, and A (moved to the CG) into the added mass.
void LinearRadiation::Add(const RigidBodyState& s, const LoadContext&, HullLoads& out) {
  const Vec3 r = ReferenceOffset(s, p_GO_body_);
  AddLoadAtReference(r, -(damping_ * ReferenceVelocity(s, r)), out);
  out.added_mass += AddedMassAboutCg(r, added_mass_);
}

}  // namespace fps::engine
