#pragma once
// Second-order wave drift from mean-drift coefficients D_i(ω, β) (force per unit amplitude squared,
// about O, global axes; WAMIT .8/.9 or the CSV, wamit_files.h), for a sea of Airy components.
//
//   kMean:   F_i = s_w² Σ_j a_j² D_i(ω_j, β_j)                              (constant; statics)
//   kNewman: F_i(t) = 2 s_w² [Σ_j a_j s_ij √|D_ij| cos θ_j] [Σ_k a_k √|D_ik| cos θ_k]
//            (Newman 1974), s_ij = sign(D_ij), D_ij = D_i(ω_j, β_j),
//            θ_j = k_j·x_r - ω_j t + φ_j, the phase of component j at O's mean position x_r.
// s_w = ctx.scale.waves: a ramp of the wave amplitude ramps the drift with its square.
// Mean held (hold_mean, for a run that starts from the static equilibrium under the mean drift): the
// mean is at full scale from the start and only the oscillating part ramps,
//   F_i(t) = D̄_i + s_w² (F_i^{kNewman}(t) − D̄_i)   (kMean: F_i = D̄_i),   D̄_i = Σ_j a_j² D_ij,
// so the hull is not released from its statics by a drift that drops to zero at t = 0.
// In the coupled statics (LoadContext::statics) the load is D̄ at full scale in either case.
//
// Assumptions, to know before use:
// - Newman's approximation replaces the difference-frequency QTF T_jk by the diagonal (mean drift)
//   values, T_jk ≈ s √|D_j D_k|: good when the difference frequencies that excite the slow motions
//   (surge/sway/yaw natural frequencies) are small compared with the scale over which D varies.
//   When D_ij and D_ik differ in sign the product has the sign of D_ij (the usual convention).
// - Its time mean is exactly Σ_j a_j² D_ij when all ω_j are distinct (the cross terms oscillate at
//   ω_j ± ω_k ≠ 0); components of equal frequency in different directions (a spread sea) add
//   spurious mean cross terms, and D itself is a unidirectional (β1 = β2) quantity.
// - The sum-frequency part 2ω of the product is kept (it is the formula); it is a high-frequency
//   load the hull barely responds to.
// - D is interpolated as LookupMeanDrift states: linear in ω and β, → 0 below the table's lowest ω,
//   held at the highest row above it. Evaluated at the body's mean position (linear kinematics).
// - Only the second-order potential's mean (zero-frequency) part is represented: no sum-frequency
//   QTF, no slowly varying set-down, no wave-drift damping (current-wave interaction).
#include <span>
#include <vector>

#include "engine/core/types.h"
#include "engine/environment/airy_waves.h"
#include "engine/hull/hull_types.h"
#include "engine/hull/load_cache.h"
#include "engine/hull/wamit_files.h"

namespace fps::engine {

enum class DriftMode { kMean, kNewman };

class WaveDrift final : public HullLoadModel {
 public:
  // p_GO_body_m: O relative to the CG (body axes); ref_x_m, ref_y_m: O's mean horizontal position
  // (global). Throws InputError for components whose heading the table does not cover.
  WaveDrift(const MeanDriftTable& table, std::span<const AiryComponent> components, DriftMode mode,
            const Vec3& p_GO_body_m, double ref_x_m, double ref_y_m, bool hold_mean = false);

  void Add(const RigidBodyState& s, const LoadContext& ctx, HullLoads& out) override;
  // Newman's sums at t_s into the memo (HullLoadModel::Prefetch; nothing for the mean alone).
  void Prefetch(double t_s) override;

  // Unscaled load about O at time t (s_w = 1); kMean ignores t.
  Vec6 LoadAtReference(double t_s) const;
  // Σ_j a_j² D(ω_j, β_j): the kMean load and the exact time mean of kNewman (distinct ω_j).
  const Vec6& mean_load() const { return mean_; }
  DriftMode mode() const { return mode_; }
  bool hold_mean() const { return hold_mean_; }

 private:
  struct Term {
    double omega_rad_s;
    double phase0_rad;  // k_j·x_r + φ_j
    Vec6 g;             // a_j √|D_ij|
    Vec6 sg;            // a_j s_ij √|D_ij|
  };
  DriftMode mode_;
  bool hold_mean_ = false;
  std::vector<Term> terms_;
  Vec6 mean_ = Vec6::Zero();
  Vec3 p_GO_body_;
  LoadCache cache_;  // LoadAtReference by time (kNewman)
};

}  // namespace fps::engine
