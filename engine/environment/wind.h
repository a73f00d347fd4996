#pragma once
// Wind over the sea: a mean speed with a height profile plus an optional gust time series realised as
// a sum of harmonics from a gust spectrum. The gust is one time series for the whole height range
// (fully coherent), as is usual for the wind load on a hull; it rides on the mean direction.
//
// Spectra (one-sided, in frequency f [Hz], S in (m/s)²/Hz):
//   API RP 2A-WSD (21st ed., §2.3.2):
//     S(f) = σ² / (f_p (1 + 1.5 f/f_p)^{5/3}),   f_p = a U(z)/z,   σ = I(z) U(z),
//     I(z) = 0.15 (z/z_s)^-0.125 for z <= z_s = 20 m, 0.15 (z/z_s)^-0.275 above,
//     0.01 <= a <= 0.1 (0.025 recommended). With x = f/f_p, ∫0^∞ (1 + 1.5x)^{-5/3} dx = 1, so the
//     spectrum integrates to σ² exactly; over [f1, f2]: σ² [(1 + 1.5 f1/fp)^{-2/3} - (1 + 1.5 f2/fp)^{-2/3}].
//   NPD / Frøya (ISO 19901-1; DNV-RP-C205 §2.3.5), U0 the 1-hour mean at 10 m:
//     S(f) = 320 (U0/10)² (z/10)^0.45 / (1 + f̃^n)^{5/(3n)},  f̃ = 172 f (z/10)^{2/3} (U0/10)^{-3/4},
//     n = 0.468. With ∫0^∞ (1 + x^n)^{-5/(3n)} dx = Γ(1/n) Γ(2/(3n)) / (n Γ(5/(3n))) (a Beta
//     integral) its variance is 320 (U0/10)² (z/10)^0.45 / (172 (z/10)^{2/3} (U0/10)^{-3/4}) times that.
#include <cstdint>
#include <span>
#include <vector>

#include "engine/core/types.h"
#include "engine/io/scenario.h"

namespace fps::engine {

// Heights below this take the profile's value at it: the profiles (z^α, ln z) are not meaningful in
// the wave zone, and ln(z/z0) turns negative below z0.
inline constexpr double kMinWindHeight_m = 1.0;

double ApiTurbulenceIntensity(double z_m);
double ApiWindSpectrum(double f_hz, double mean_speed_m_s, double z_m, double a);
// ∫ S df over [f1_hz, f2_hz] in closed form (f2 = +inf allowed).
double ApiWindVarianceBetween(double f1_hz, double f2_hz, double mean_speed_m_s, double z_m, double a);

double NpdWindSpectrum(double f_hz, double U0_m_s, double z_m);
double NpdWindVariance(double U0_m_s, double z_m);  // ∫0^∞ S df, closed form (Gamma functions)

// The wind field of a scenario. Immutable after construction, thread-safe; Velocity and Gust allocate
// nothing.
class Wind {
 public:
  Wind() = default;  // no wind
  // Validated spec (loader); invariants are FPS_DEMAND. Realises the gust (if any): spec.gust_components
  // log-spaced bins over [gust_f_min_hz, gust_f_max_hz], bin k = [f_min r^k, f_min r^{k+1}],
  // r = (f_max/f_min)^{1/n}; in each a frequency f_k uniform in the bin, amplitude
  // a_k = sqrt(2 S(f_k) Δf_k), phase φ_k = 2π u. Draws from SplitMix64(seed ^ kWindStreamKey), per
  // bin in increasing f: first the frequency, then the phase. The XOR key makes the wind's stream
  // differ from a sea state's with the same seed.
  explicit Wind(const WindSpec& spec);

  static constexpr uint64_t kWindStreamKey = 0x57494E44'00000000ULL;  // "WIND"

  // Mean speed at height z [m/s]: power law U_ref (z/z_ref)^α, logarithmic U_ref ln(z/z0)/ln(z_ref/z0),
  // or uniform; z clamped to >= kMinWindHeight_m.
  double MeanSpeed(double z_m) const;
  // Gust u'(t) = Σ_k a_k cos(2π f_k t + φ_k) [m/s]; 0 without gusts.
  double Gust(double t_s) const;
  // Wind velocity at height z, time t: (U(z) + u'(t)) (cos β, sin β, 0), β the direction it blows to.
  Vec3 Velocity(double z_m, double t_s) const;

  // The gust spectrum at the reference height (API: U = U(z_ref), z = z_ref; NPD: U0 = U(10 m),
  // z = z_ref), 0 for none; its variance over (0, ∞), and over the realised range; and the realised
  // discrete variance Σ a_k²/2.
  double GustSpectrum(double f_hz) const;
  double GustVariance() const;
  double GustVarianceInRange() const;
  double RealisedGustVariance() const;

  std::span<const double> gust_frequencies_hz() const { return f_hz_; }
  std::span<const double> gust_amplitudes_m_s() const { return amp_; }
  const WindSpec& spec() const { return spec_; }

 private:
  WindSpec spec_;
  Vec3 dir_ = Vec3::UnitX();
  std::vector<double> f_hz_, omega_, amp_, phase_;
};

}  // namespace fps::engine
