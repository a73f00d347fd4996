#pragma once
// Wave kinematics of a set of moving points (a line's nodes) on a coarser time grid than the
// integrator's: the waves are summed at grid times T_k = k Δ only, and interpolated in between by
// cubic Hermite in time with their exact time derivatives (FluidField::SampleWaves). The steady
// current and the wet test are applied every step at the points' positions then
// (FluidField::CompleteKinematics). Scenario key environment.waves.kinematics_interval_s (= Δ).
//
// Where in space. Over the interval (T_k, T_{k+1}] the samples are those at T_k and T_{k+1}. The one
// at T_{k+1} is taken when the interval is entered (at the first step with t > T_k, whose start
// state is the last converged one, at T_k), at the position predicted for T_{k+1}:
//   X_i = x_i(T_k) + Δ v_i(T_k);
// the one at T_k is the previous interval's end sample, so each sample is used on both sides of its
// grid time and the interpolated kinematics are C¹ in time. (After a jump in time, e.g. the first
// step, the start sample is taken at T_k at the current positions.)
//
// Error. For one component of amplitude A and frequency ω at a fixed point the Hermite error is at
// most A ω⁴ Δ⁴ / 384 (the (ωΔ)⁴/384 of the amplitude; for u, A = a ω C). The points move: the
// samples are taken at the predicted positions, off the true ones by at most a_max Δ²/2 (a_max the
// node's largest acceleration), and their slopes are the derivatives at fixed points, missing the
// convective part v·∇u of the derivative along the path; since |h10| + |h11| = s(1-s) <= 1/4 that
// costs at most (Δ/4) |v| |∇u|. So, with |∇u| <= Σ a ω k G(z) (G of AiryWaves' cut-off bound),
//   |δu| <= Σ A ω⁴ Δ⁴/384 + |∇u| (|v|_max Δ/4 + a_max Δ²/2),
// and likewise for a (one more ω per component). The per-step path (Δ = 0) has its own lag: it
// evaluates at the start-of-step position, |∇u| |v| dt. docs/performance.md §7 has the numbers.
//
// Same bits for any thread count (each point's samples depend only on its own state); no allocation
// after construction (the field's per-thread buffer grows once per thread).
#include <cstdint>
#include <span>
#include <vector>

#include "engine/core/types.h"
#include "engine/environment/fluid_field.h"

namespace fps::engine {

class KinematicsTimeGrid {
 public:
  // A time within this fraction of Δ past a grid time counts as that grid time (the integrators
  // accumulate t += dt, whose rounding is ~1e-8 s after 1e5 steps: far below 1e-4 Δ for any Δ >=
  // 1e-3 s, and far below any step, so no step is assigned to the wrong interval).
  static constexpr double kGridSnap = 1e-4;

  // interval_s > 0; points: how many points every call passes.
  KinematicsTimeGrid(double interval_s, std::size_t points);

  // u, a at time t for points now at x with velocities v (the last converged state): interpolated
  // wave part, then field.CompleteKinematics at x. The waves ramp in as r(t) = Ramp(t, ramp_s), the
  // current as r(t) if ramp_current else 1 (LineSolver's LoadSchedule).
  void Evaluate(const FluidField& field, std::span<const Vec3> x, std::span<const Vec3> v, double t_s,
                double ramp_s, bool ramp_current, std::span<Vec3> u, std::span<Vec3> a);

  // The same u, a bits in two passes over structure-of-arrays: the Hermite interpolation as one
  // vectorised loop per quantity (compiled for baseline, AVX2 and AVX-512F, airy_kernels.h
  // ActiveVectorIsa: the same IEEE operations per point on each) over the points between the first
  // and the last one not below the wave zone at both grid times, then
  // FluidField::CompleteKinematicsArrays (which skips those below). states() is not written (it
  // keeps the last Evaluate's). LineSolver's per-step path.
  void EvaluateFused(const FluidField& field, std::span<const Vec3> x, std::span<const Vec3> v,
                     double t_s, double ramp_s, bool ramp_current, std::span<Vec3> u, std::span<Vec3> a);

  // The interval (T_k, T_{k+1}] holding t: k = ceil(t/Δ - kGridSnap) - 1.
  std::int64_t IntervalOf(double t_s) const;

  // Cubic Hermite on [0, Δ] at s = τ/Δ in [0, 1]: f0, f1 the end values, d0, d1 their derivatives.
  //   p = h00 f0 + h10 Δ d0 + h01 f1 + h11 Δ d1,
  //   h00 = (1 + 2s)(1 - s)², h10 = s (1 - s)², h01 = s² (3 - 2s), h11 = s² (s - 1).
  struct HermiteWeights {
    double h00, h10, h01, h11;  // h10 and h11 already multiplied by Δ
  };
  static HermiteWeights Weights(double s, double interval_s);

  double interval_s() const { return interval_s_; }
  // The interpolated wave part at the last Evaluate's time (before the current), for tests.
  std::span<const WaveState> states() const { return state_; }
  // Number of sampling passes (one per grid time; two after a jump), for tests.
  std::int64_t sample_passes() const { return sample_passes_; }
  // Points whose two current samples are not both below the wave zone, for tests and diagnostics.
  std::size_t active_points() const;

 private:
  // The samples as structure-of-arrays: value k of point i at values[k n + i], k in the order of
  // WaveSample (u, a, du_dt, da_dt by component, eta_m, deta_dt); zero[i] = 1 when the sample is
  // WaveSample{} below the wave zone (eta_known false, every value +0.0).
  struct SampleArrays {
    static constexpr std::size_t kValues = 14;
    std::vector<double> values;
    std::vector<std::uint8_t> eta_known, zero;
  };
  void Sample(const FluidField& field, std::span<const Vec3> p, double t_s, double ramp_s,
              std::vector<WaveSample>* out);
  // EvaluateFused's interpolation: the 7 rows (u, a, η) of out, n each, at points [begin, end) from
  // the SampleArrays values s0 (at T_k) and s1 (at T_{k+1}); the ISA variant ActiveVectorIsa says.
  static void HermiteRows(const double* s0, const double* s1, std::size_t n, std::size_t begin,
                          std::size_t end, const HermiteWeights& w, double* out);
  static void ToArrays(const std::vector<WaveSample>& in, SampleArrays* out);
  // Takes the samples the interval holding t needs (none when it has them) and returns its T_k.
  double EnterInterval(const FluidField& field, std::span<const Vec3> x, std::span<const Vec3> v,
                       double t_s, double ramp_s);

  double interval_s_;
  std::int64_t k_ = 0;
  bool valid_ = false;
  std::int64_t sample_passes_ = 0;
  std::vector<WaveSample> s0_, s1_;  // samples at T_k and T_{k+1}
  std::vector<Vec3> predicted_;      // X_i for the T_{k+1} samples
  std::vector<WaveState> state_;     // the interpolated wave part at t
  SampleArrays a0_, a1_;                 // s0_, s1_ as structure-of-arrays (EvaluateFused)
  std::vector<std::uint8_t> active_;     // !(a0_.zero[i] && a1_.zero[i])
  std::vector<std::uint8_t> eta_known_;  // a0_.eta_known[i] && a1_.eta_known[i]
  std::size_t active_begin_ = 0, active_end_ = 0;  // the first active point, one past the last
  std::vector<double> fused_state_;      // EvaluateFused's u (3 rows), a (3 rows), eta_m, n each
  std::vector<std::uint32_t> segment_;   // CompleteKinematicsArrays' per-point scratch
};

}  // namespace fps::engine
