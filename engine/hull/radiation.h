#pragma once
// Wave-radiation loads in the time domain from frequency-domain coefficients (Cummins 1962; Ogilvie
// 1964), about the WAMIT reference point O in global axes (small-angle, as OpenFAST HydroDyn):
//   F_rad(t) = -A∞ ẍ_O(t) - ∫₀^{T_c} K(τ) ẋ_O(t - τ) dτ,    K(t) = (2/π) ∫₀^Ω B(ω) cos(ωt) dω
// with ẋ_O = [v_O; ω_g] the 6-DOF reference-point velocity (see wamit_reference_point.h).
#include <span>
#include <cstddef>
#include <vector>

#include "engine/core/types.h"
#include "engine/hull/hull_types.h"
#include "engine/hull/wamit_files.h"

namespace fps::engine {

// Default truncation time of the convolution, T_c [s]. 60 s is OpenFAST HydroDyn's default
// (RdtnTMax); for the OC4 semi |K_ii| has decayed there to 1.6e-3 (surge), 4.6e-3 (heave) and 8e-4
// (pitch) of K_ii(0) (radiation_test measures it), and the A(ω) rebuilt from it by Kramers-Kronig
// matches the file within 0.4 % over 0.05-4.9 rad/s. The cost per step is linear in T_c / dt.
inline constexpr double kDefaultRetardationTruncation_s = 60.0;

// Retardation kernel sampled at τ_n = n dt, n = 0..N, N = round(T_c / dt); K_ij has the units of
// B_ij per second ([N/m] for translations: ∫K ẋ dτ is a force).
struct RetardationKernel {
  double dt_s = 0.0;
  std::vector<Mat6> k;  // K(n dt)
  double truncation_s() const { return dt_s * static_cast<double>(k.size() - 1); }
};

// K(t) from a damping table B(ω_n), ω ascending and >= 0 (B(ω) in [N s/m, N s, N m s]).
// B is taken piecewise linear between rows, linear from B(0) = 0 to the first row when the table
// starts above ω = 0 (radiation damping vanishes in long waves), and zero beyond the last row Ω.
// Each linear piece times cos(ωt) is integrated exactly (integration by parts), so the only
// errors are those of the linear interpolant of B (O(Δω²) for smooth B) and of cutting B at Ω:
// the jump of B to 0 at Ω rings in K as (2/π) B(Ω) sin(Ωt)/t, so the last rows should have decayed (OC4, Ω = 4.98 rad/s: B(Ω)/max B = 1.7e-2 surge, 3.7e-3 heave, 5e-4 pitch).
// Tabulated data also make K echo near t = 2π/Δω (628 s for OC4, 126 s for the semisub): keep
// T_c below that.
Mat6 RetardationAt(std::span<const double> omega_rad_s, std::span<const Mat6> damping, double t_s);

// K on the grid n dt up to truncation_s (rounded to a whole number of steps, >= 1).
RetardationKernel ComputeRetardationKernel(std::span<const double> omega_rad_s,
                                           std::span<const Mat6> damping, double dt_s,
                                           double truncation_s = kDefaultRetardationTruncation_s);
RetardationKernel ComputeRetardationKernel(const RadiationTable& table, double dt_s,
                                           double truncation_s = kDefaultRetardationTruncation_s);

// Radiation memory (Cummins) as a hull load model, with a ring buffer of past reference-point
// velocities h_n = ẋ_O(t_m - n dt), n = 0..N, t_m the last accepted time (sized at construction).
//
// What a trial state sees (RK4 stage or Newton iterate at t = t_m + c dt, 0 <= c <= 1, c from
// ctx.t_s): the convolution by the trapezoid rule on lags τ_n = n dt,
//   I = dt [½ K_0 u_0 + Σ_{n=1}^{N-1} K_n u_n + ½ K_N u_N],
//   u_0 = ẋ_O of the trial state itself, u_n = c h_{n-1} + (1 - c) h_n (n >= 1),
// i.e. the accepted history linearly interpolated to the stage's own lags. Stage 1 (c = 0) thus sees
// exactly the accepted history, stages 2-3 (c = ½) midpoints, stage 4 and implicit iterates at
// t_{m+1} (c = 1) the history shifted by one step; the error is O(dt²), and every stage sees its own
// velocity at τ = 0. Since u_n is affine in c, Σ K_n h_{n-1} and Σ K_n h_n are formed once per
// AcceptStep and Add() costs O(1); and since the new Σ K_n h_n is the previous Σ K_n h_{n-1} after
// the history shifts by one step, an AcceptStep sums only one of them: N products of 6×6 by 6.
// The body is taken at rest before start_time_s. AcceptStep at t = start_time_s (re)sets h_0 to the
// initial velocity; afterwards AcceptStep must come at every whole step t_m + dt (FPS_DEMAND). An
// AcceptStep strictly inside a step (a sub-step of an implicit integrator's step cut) changes nothing:
// the history keeps whole-step samples, and the trials of the rest of the step see it interpolated.
// Add() puts A∞ (moved to the CG) into out.added_mass and -I (force at O, moment moved to the CG)
// into out.force/out.moment. Radiation is the body's own motion: it is never ramped.
class RadiationMemory final : public HullLoadModel {
 public:
  RadiationMemory(RetardationKernel kernel, const Mat6& added_mass_infinite,
                  const Vec3& p_GO_body_m, double start_time_s = 0.0);

  void Add(const RigidBodyState& s, const LoadContext& ctx, HullLoads& out) override;
  void AcceptStep(const RigidBodyState& s, double t_s) override;
  // The sums in kSumBlocks blocks of lags (HullLoadModel::BeginAccept): each a partial sum over its
  // lags in ascending order, the blocks then added in block order. AcceptStep runs the same calls,
  // so the bits do not depend on who runs the blocks. (Since session 22; before, one running sum
  // over all lags: the values differ by round-off.)
  static constexpr int kSumBlocks = 8;
  void BeginAccept(const RigidBodyState& s, double t_s) override;
  int AcceptParts() const override { return pending_ == Pending::kNone ? 0 : kSumBlocks; }
  void AcceptPart(int k) override;
  void EndAccept() override;

  // The memory load -I about O for a trial reference velocity at time t_s (the part of Add without
  // A∞ and without the CG transfer).
  Vec6 MemoryLoad(const Vec6& xdot_O, double t_s) const;
  const RetardationKernel& kernel() const { return kernel_; }
  // Whether the kernel is port-starboard decoupled: K_ij = 0 at every lag for i, j on different sides
  // of the partition {surge, heave, pitch} | {sway, roll, yaw} (a hull symmetric about its xz-plane,
  // as WAMIT writes it: the cross terms are exact zeros). The sums then skip those 18 of the 36
  // products per lag: half the work, and the same values (each skipped product is an exact zero).
  bool decoupled() const { return decoupled_; }

 private:
  double StageFraction(double t_s) const;
  // Lags [BlockBegin(b), BlockBegin(b + 1)) of block b; they partition 1..N.
  std::size_t BlockBegin(int b) const { return 1 + static_cast<std::size_t>(b) * (history_.size() - 1) / kSumBlocks; }
  // What EndAccept must form: nothing (a sub-step), P alone (Q already set, see AcceptStep), or both.
  enum class Pending { kNone, kShifted, kBoth };

  RetardationKernel kernel_;
  bool decoupled_ = false;
  // decoupled_: per lag n, the two 3x3 side blocks K_n(2r + s, 2c + s), s = 0 ({surge, heave, pitch})
  // and 1 ({sway, roll, yaw}), 18 doubles per lag at [18 n + 6 r + 2 c + s].
  std::vector<double> k_blocks_;
  Mat6 added_mass_inf_;
  Vec3 p_GO_body_;
  std::vector<Vec6> history_;  // ring buffer of N + 1 samples
  std::size_t head_ = 0;       // index of h_0
  double t_last_s_;
  Vec6 sum_shifted_ = Vec6::Zero();  // P = Σ_{n=1}^{N} w_n K_n h_{n-1}
  Vec6 sum_aligned_ = Vec6::Zero();  // Q = Σ_{n=1}^{N} w_n K_n h_n  (w_N = ½, else 1)
  Pending pending_ = Pending::kNone;
  Vec6 part_p_[kSumBlocks], part_q_[kSumBlocks];  // the blocks' partial sums of P and Q
};

// The simpler alternative: constant coefficients, F = -A ẍ_O - B ẋ_O about O (e.g. A(ω_p), B(ω_p)
// at a peak frequency, or a user's matrix). Exact for a regular wave at that ω; no memory.
class LinearRadiation final : public HullLoadModel {
 public:
  LinearRadiation(const Mat6& added_mass, const Mat6& damping, const Vec3& p_GO_body_m);
  void Add(const RigidBodyState& s, const LoadContext& ctx, HullLoads& out) override;

 private:
  Mat6 added_mass_;
  Mat6 damping_;
  Vec3 p_GO_body_;
};

}  // namespace fps::engine
