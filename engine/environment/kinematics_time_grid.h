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
// Depth-adaptive interval (scenario key environment.waves.kinematics_interval_max_s = M Δ; the
// second constructor, M > 1). Point i uses its own interval [T_a, T_a + m_i Δ], T_a = a_i Δ, m_i a
// power of two in [1, M]. Its samples are at the interval's two ends; the end sample of one
// interval is the start sample of the next (C¹ as above), and only the points whose interval ends
// at a grid time T_k enter a new one there: at the first step with t > T_k they take their new m_i
// from the converged state then, sample the end at the predicted X_i = x_i(T_k) + m_i Δ v_i(T_k),
// gathered by m into compact lists (one SampleWaves call per m and grid time). Between samples
// s_i = (t - T_a)/(m_i Δ) and the Hermite weights are per point (EvaluateFused: per run of
// consecutive points sharing T_a and m_i, see Run). (A jump in time restarts every
// point at T_k at its current position.)
//
// The criterion. The bound above, for interval L = m Δ at a point whose evaluation depth is at most
// z' (the depth profiles of the components decay with depth), is
//   B(L, z') = H(z') L⁴ + D(z') (|v| L/4 + a_max L²/2),
//   H(z') = Σ_j a_j ω_j⁵ P_j(z') / 384,  D(z') = Σ_j a_j ω_j k_j P_j(z')    (for u)
// (for a the same with one more ω_j in each term: Σ a ω⁶ P / 384 and Σ a ω² k P), with P_j the
// amplitudes' depth bound P_j(z') = C_j(z') = cosh k_j(z'+h) / sinh k_j h >= |C_j|, |S_j| at every
// evaluation depth <= z' (C, S increase with z' above the seabed), so that P_j(0) = coth k_j h is the
// surface value; every component is summed, the ones the tolerance drops at that depth included
// (a larger sum: conservative). FluidField::WaveErrorScalesAt gives H and D for a point at z at the
// highest evaluation depth any elevation |η| <= Σ a_j allows it (Wheeler: z' = h (z + Σa)/(h - Σa)),
// and the surface values for points that can ever be dry (z > -Σ a_j). Class j (m = 2^j) is allowed
// at z when, for u and for a,
//   H(z) m⁴ <= H(0)  and  D(z) m² <= D(0),
// so that B(m Δ, z) <= B(Δ, 0) for every |v| and a_max whatsoever (m² >= m covers the |v| term):
// no point's bound exceeds the one the user accepts with Δ at the surface, the worst point of the
// uniform grid. (The ramp's factor r(t) <= 1 scales both sides alike.) H, D increase with z, so class
// j holds below a depth Z_j, found once by bisection at construction (class_depth(j)). Which depth:
// the point moves, so a point entering at T_k with candidate L = m Δ uses the highest of its start
// sample's z (the previous end sample's predicted position), its z now and its predicted end z
// (z + L v_z), plus the margin kAccelerationBound L²/2 for the path's departure from that straight
// prediction:
//   z_c(L) = max(z_start, z, z + L v_z) + kAccelerationBound L² / 2,
// and m_i is the largest power of two <= M with z_c(m_i Δ) <= Z_{log2 m_i} (else 1). Points that can
// be dry keep Δ. The interpolated elevation, whose error E_η = Σ a ω⁴ (mΔ)⁴/384 does not decay with
// depth, feeds only the wet test and the current's reference; class j also requires
// z <= -Σ a - E_η(2^j Δ), so a point with m > 1 stays wet whatever that error, and its current's
// reference moves by at most E_η. (The case-study sea: Z_2 = -45.7 m, far below -Σ a - E_η = -28 m.)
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
  // The depth-adaptive interval (see above): max_multiple = M >= 1, a power of two; the class depths
  // from field.WaveErrorScalesAt (a field without them leaves every point at Δ). M = 1 is the
  // constructor above exactly (the same code path, the same bits).
  KinematicsTimeGrid(double interval_s, std::size_t points, const FluidField& field, int max_multiple);

  // The vertical acceleration [m/s²] a line node's path is assumed not to exceed in the class depth's
  // margin: g. (The coupled test's chains reach 0.84 m/s²; a node falling freely reaches g.)
  static constexpr double kAccelerationBound = 9.81;
  // Bisections of each class depth, from a bracket [2 z, z] found by doubling z from -1 m (at most
  // ~1e7 m wide, so 40 halvings leave < 1e-5 m; a class depth is a bound's level, not a measurement).
  static constexpr int kClassBisections = 40;

  // u, a at time t for points now at x with velocities v (the last converged state): interpolated
  // wave part, then field.CompleteKinematics at x. The waves ramp in as r(t) = Ramp(t, ramp_s), the
  // current as r(t) if ramp_current else 1 (LineSolver's LoadSchedule).
  void Evaluate(const FluidField& field, std::span<const Vec3> x, std::span<const Vec3> v, double t_s,
                double ramp_s, bool ramp_current, std::span<Vec3> u, std::span<Vec3> a);

  // The same u, a bits in two passes over structure-of-arrays: the Hermite interpolation as one
  // vectorised loop per quantity (compiled for baseline, AVX2 and AVX-512F, airy_kernels.h
  // ActiveVectorIsa: the same IEEE operations per point on each) over the points between the first
  // and the last one not below the wave zone at both grid times (M > 1: over each Run, with the
  // run's weights), then FluidField::CompleteKinematicsArrays (which skips those below). states()
  // is not written (it keeps the last Evaluate's). LineSolver's per-step path.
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
  int max_multiple() const { return max_multiple_; }
  // Z_j of the criterion: class j (m = 2^j) is allowed at z <= class_depth(j); class_depth(0) = +inf;
  // -inf when a class is never allowed. For tests.
  double class_depth(int j) const { return class_depth_[static_cast<std::size_t>(j)]; }
  // The multiple the criterion gives a point entering an interval with its start sample at z_start,
  // now at z moving at v_z (M = 1: 1).
  int MultipleFor(double z_start, double z, double v_z) const;
  // Per point: the current interval's multiple m_i and its first grid index a_i (T_a = a_i Δ).
  std::span<const std::int32_t> multiples() const { return mult_; }
  std::span<const std::int64_t> interval_starts() const { return start_k_; }
  // Point samples taken so far (a sampling pass over n points counts n), and per class j the number
  // of intervals entered with m = 2^j (M > 1 only), for tests and diagnostics.
  std::int64_t point_samples() const { return point_samples_; }
  std::span<const std::int64_t> class_entries() const { return class_entries_; }
  // The interpolated wave part at the last Evaluate's time (before the current), for tests.
  std::span<const WaveState> states() const { return state_; }
  // Number of sampling passes (one per grid time; two after a jump; M > 1: one per multiple whose
  // points end an interval there), for tests.
  std::int64_t sample_passes() const { return sample_passes_; }
  // Points whose two current samples are not both below the wave zone, for tests and diagnostics.
  std::size_t active_points() const;

  // M > 1: a run of consecutive active points [begin, end) whose current intervals are the same
  // [T_a, T_a + L] (equal a_i and m_i), so whose s = (t - T_a)/L and Hermite weights are the same:
  // EvaluateFused computes them once per run. The runs are rebuilt at every grid time (when points
  // enter new intervals) and cover exactly the active points, in ascending order; an inactive point
  // or a change of T_a or L ends a run.
  struct Run {
    std::uint32_t begin = 0, end = 0;
    double start_s = 0.0, length_s = 0.0;  // T_a, L = m Δ [s]
  };
  std::span<const Run> runs() const { return {runs_.data(), run_count_}; }

 private:
  // The samples as structure-of-arrays: value k of point i at values[k S + i], k in the order of
  // WaveSample (u, a, du_dt, da_dt by component, eta_m, deta_dt), the row stride S = n + 8 (the
  // adaptive path's rows run whole vectors, up to 7 doubles past n); zero[i] = 1 when the sample is
  // WaveSample{} below the wave zone (eta_known false, every value +0.0).
  struct SampleArrays {
    static constexpr std::size_t kValues = 14;
    std::vector<double> values;
    std::vector<std::uint8_t> eta_known, zero;
  };
  void Sample(const FluidField& field, std::span<const Vec3> p, double t_s, double ramp_s,
              std::vector<WaveSample>* out);
  // EvaluateFused's interpolation: the 7 rows (u, a, η) of out, stride apart, at points [begin, end)
  // from the SampleArrays values s0 (at T_k) and s1 (at T_{k+1}); the ISA variant ActiveVectorIsa says.
  // skip_y: rows 1 and 4 (u y, a y) are not written (FluidField::WaveSamplesAlongX).
  static void HermiteRows(const double* s0, const double* s1, std::size_t stride, std::size_t begin,
                          std::size_t end, const HermiteWeights& w, bool skip_y, double* out);
  static void ToArrays(const std::vector<WaveSample>& in, SampleArrays* out);
  // Takes the samples the interval holding t needs (none when it has them) and returns its T_k.
  double EnterInterval(const FluidField& field, std::span<const Vec3> x, std::span<const Vec3> v,
                       double t_s, double ramp_s);

  // The adaptive path's EnterInterval (M > 1), its runs, and its rows for EvaluateFused: the 7 rows
  // of out at the points of runs[0, count) at time t, each run with its own weights (ActiveVectorIsa).
  void EnterAdaptive(const FluidField& field, std::span<const Vec3> x, std::span<const Vec3> v,
                     std::int64_t k, double ramp_s);
  void UpdateRuns();
  static void HermiteRuns(const double* s0, const double* s1, std::size_t stride, const Run* runs,
                          std::size_t count, double t_s, bool skip_y, double* out);
  static void StorePoint(const WaveSample& w, std::size_t i, std::size_t stride, SampleArrays* out);
  void UpdateActive(std::size_t n);

  double interval_s_;
  int max_multiple_ = 1;
  int classes_ = 1;  // log2(M) + 1
  std::vector<double> class_depth_;  // Z_j, j < classes_
  // Per point (M > 1): first grid index a_i, multiple m_i, class log2 m_i, T_a and m_i Δ in seconds.
  std::vector<std::int64_t> start_k_;
  std::vector<std::int32_t> mult_;
  std::vector<std::uint8_t> class_;
  std::vector<double> start_s_, length_s_;
  std::vector<Run> runs_;                  // n entries; the first run_count_ are the current runs
  std::size_t run_count_ = 0;
  std::vector<std::uint32_t> order_;       // the points to sample, grouped by class
  std::vector<Vec3> compact_x_;            // their predicted positions, in that order
  std::vector<WaveSample> compact_s_;      // their samples
  std::vector<std::int64_t> class_entries_;
  std::int64_t point_samples_ = 0;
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
  std::vector<double> fused_state_;      // EvaluateFused's u (3 rows), a (3 rows), eta_m, stride S apart
  bool y_rows_zero_ = true;              // fused_state_'s u y and a y rows are all +0.0
  std::vector<std::uint32_t> segment_;   // CompleteKinematicsArrays' per-point scratch
};

}  // namespace fps::engine
