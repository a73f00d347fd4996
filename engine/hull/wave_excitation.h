#pragma once
// First-order wave excitation (diffraction + Froude-Krylov) from a WAMIT .3 table, for a sea given
// as Airy components (environment/airy_waves.h), evaluated at the body's MEAN position (linear
// theory: the transfer functions belong to the body at rest).
//
// Component j has η_j = a_j cos(k_j·x - ω_j t + φ_j). At the reference point's mean horizontal
// position x_r its complex amplitude, for the e^{+iωt} convention of WAMIT, is
//   A_j = a_j e^{-i(k_j·x_r + φ_j)}      (η_j(x_r, t) = Re{A_j e^{iω_j t}}),
// and the load about O, global axes, per WAMIT's definition F = Re{A X e^{iωt}}, is
//   F(t) = s_w Σ_j Re{A_j X(ω_j, β_j) e^{iω_j t}} = s_w Σ_j (Re C_j cos ω_j t - Im C_j sin ω_j t),
// C_j = A_j X_j precomputed at construction, s_w = ctx.scale.waves (the ramp). X is interpolated
// in ω and β as LookupExcitation (wamit_files.h) states: above the table's highest ω a component
// contributes nothing; below its lowest ω towards the file's ω = 0 row, else the lowest row.
// The moment is moved from O to the CG with the current pose (wamit_reference_point.h).
#include <span>
#include <vector>

#include "engine/core/types.h"
#include "engine/environment/airy_waves.h"
#include "engine/hull/hull_types.h"
#include "engine/hull/load_cache.h"
#include "engine/hull/wamit_files.h"

namespace fps::engine {

// β_j = atan2(sin_dir, cos_dir) of an Airy component, degrees in (-180, 180].
double ComponentHeadingDeg(const AiryComponent& c);

class WaveExcitation final : public HullLoadModel {
 public:
  // p_GO_body_m: O relative to the CG, body axes. ref_x_m, ref_y_m: O's mean horizontal position in
  // the global frame. Throws InputError (path "waves[j].direction", file = the table's source) for
  // every component whose heading the table does not cover (see LookupExcitation).
  WaveExcitation(const ExcitationTable& table, std::span<const AiryComponent> components,
                 const Vec3& p_GO_body_m, double ref_x_m, double ref_y_m);

  void Add(const RigidBodyState& s, const LoadContext& ctx, HullLoads& out) override;
  // The sum over the components at t_s into the memo (HullLoadModel::Prefetch).
  void Prefetch(double t_s) override;

  // Unscaled load about O at time t [N, N m] (s_w = 1).
  Vec6 LoadAtReference(double t_s) const;

 private:
  struct Term {
    double omega_rad_s;
    Vec6 re;  // Re C_j
    Vec6 im;  // Im C_j
  };
  std::vector<Term> terms_;  // components above the table's frequencies are left out
  Vec3 p_GO_body_;
  LoadCache cache_;  // LoadAtReference by time
};

}  // namespace fps::engine
