#pragma once
// The interface through which structural models see the water: velocity and acceleration of the
// undisturbed fluid (waves + current) at given points and time. Batched over points so one virtual
// call serves a whole line. Implementations are immutable after construction and thread-safe.
#include <cstddef>
#include <cstdint>
#include <span>

#include "engine/core/error.h"
#include "engine/core/types.h"

namespace fps::engine {

// Scale factors applied to the environmental fields, e.g. by a start-up ramp. 1 = full load.
struct FieldScale {
  double waves = 1.0;
  double current = 1.0;
};

// The wave part of the kinematics at one point and time, with its time derivatives at that fixed
// point, for interpolating in time (FluidField::SampleWaves, KinematicsTimeGrid). Everything is
// already multiplied by the wave scale r(t), and the derivatives include the scale's rate:
// du_dt = d/dt [r u] = r' u + r du/dt, where du/dt is the total derivative at the fixed point (the
// local acceleration, plus the stretching's ∂u/∂z' dz'/dt when the evaluation depth moves with η).
struct WaveSample {
  Vec3 u = Vec3::Zero();      // m/s
  Vec3 a = Vec3::Zero();      // m/s^2 (local acceleration, as FluidField::Kinematics gives it)
  Vec3 du_dt = Vec3::Zero();  // m/s^2
  Vec3 da_dt = Vec3::Zero();  // m/s^3
  double eta_m = 0.0;         // scaled elevation above (x, y)
  double deta_dt = 0.0;       // m/s
  bool eta_known = true;      // false below the wave zone (see AiryWaves::WaveZoneBottom): u = a = 0
};

// The wave part of the kinematics at a point at one time, as interpolated from WaveSamples; the
// field completes it (wet test, current) in CompleteKinematics.
struct WaveState {
  Vec3 u = Vec3::Zero();
  Vec3 a = Vec3::Zero();
  double eta_m = 0.0;
  bool eta_known = true;  // false: the point is below the wave zone (wet, no waves)
};

// The wave parts of n points as structure-of-arrays (KinematicsTimeGrid's fused path, interpolated
// in time there; FluidField::CompleteKinematicsArrays completes them). Point i's state is
//   active[i] != 0: WaveState{(u[0][i], u[1][i], u[2][i]), (a[0][i], ...), eta_known[i] ? eta_m[i] : 0,
//                             eta_known[i] != 0};
//   active[i] == 0: WaveState{+0, +0, 0, false} (below the wave zone at both grid samples, which are
//                   then all +0.0, so their interpolation is +0.0: each term h · (+0.0) is ±0.0 and
//                   the sum from h00 · (+0.0) = +0.0 on, h00 >= 0, stays +0.0); its u, a, eta_m
//                   entries are not read.
struct WaveStateArrays {
  const double* u[3];
  const double* a[3];
  const double* eta_m;
  const std::uint8_t* eta_known;
  const std::uint8_t* active;
};
inline WaveState StateAt(const WaveStateArrays& w, std::size_t i) {
  WaveState st;
  if (w.active[i] == 0) {
    st.eta_known = false;
    return st;
  }
  st.u = Vec3(w.u[0][i], w.u[1][i], w.u[2][i]);
  st.a = Vec3(w.a[0][i], w.a[1][i], w.a[2][i]);
  st.eta_known = w.eta_known[i] != 0;
  st.eta_m = st.eta_known ? w.eta_m[i] : 0.0;
  return st;
}

// Magnitude scales of the wave kinematics at a depth, for KinematicsTimeGrid's depth-adaptive
// interval (FluidField::WaveErrorScalesAt): per component j (amplitude a_j, frequency ω_j,
// wavenumber k_j) with P_j >= |C_j|, |S_j| a bound of its depth profiles where the point can be,
//   hermite_u = Σ a ω⁵ P / 384, hermite_a = Σ a ω⁶ P / 384  (Hermite error of u, a per Δ⁴),
//   gradient_u = Σ a ω k P,     gradient_a = Σ a ω² k P      (bounds of |∇u|, |∇a|),
// and, independent of the depth, the elevation's: eta_max = Σ a (>= |η|) and
// hermite_eta = Σ a ω⁴ / 384 (the Hermite error of η per Δ⁴).
struct WaveErrorScales {
  double hermite_u = 0.0, hermite_a = 0.0, gradient_u = 0.0, gradient_a = 0.0;
  double eta_max = 0.0, hermite_eta = 0.0;
};

class FluidField {
 public:
  virtual ~FluidField() = default;

  // Fluid particle velocity u [m/s] and acceleration a [m/s^2] (global frame, z up, z = 0 at the mean
  // free surface) at points p at time t. Points above the instantaneous free surface get zero.
  // u, a and p have equal sizes; written, never read.
  virtual void Kinematics(std::span<const Vec3> p, double t_s, FieldScale scale, std::span<Vec3> u,
                          std::span<Vec3> a) const = 0;

  // Free-surface elevation [m] at horizontal position (x, y), time t.
  virtual double Elevation(double x_m, double y_m, double t_s, FieldScale scale) const = 0;

  // --- Wave kinematics on a time grid (KinematicsTimeGrid; optional for a field) ---
  // True when the field implements SampleWaves and CompleteKinematics.
  virtual bool SupportsWaveSamples() const { return false; }
  // True when every WaveSample it gives has u, a, du_dt and da_dt with y components +0.0 (a sea all
  // of whose components travel along +x: AirySoa::along_x). KinematicsTimeGrid's fused path then
  // leaves the interpolated y rows at +0.0, which is their Hermite sum of +0.0 samples exactly
  // (h00, h10, h01 >= 0 give +0.0, h11 <= 0 gives ±0.0, and +0.0 + ±0.0 = +0.0): the same bits.
  virtual bool WaveSamplesAlongX() const { return false; }
  // The wave part at points p at time t under wave scale r = wave_scale, r' = wave_scale_rate
  // (the current is steady and is added per step by CompleteKinematics). out.size() == p.size().
  virtual void SampleWaves(std::span<const Vec3> p, double t_s, double wave_scale,
                           double wave_scale_rate, std::span<WaveSample> out) const {
    (void)p, (void)t_s, (void)wave_scale, (void)wave_scale_rate, (void)out;
    FPS_DEMAND(false, "this fluid field has no wave samples");
  }
  // u and a at points p from their wave parts `waves` (interpolated) under `scale`, exactly as
  // Kinematics combines them: points above waves[i].eta_m are dry (u = a = 0); wet ones get the
  // steady current added to u. The caller's p is the point's position now (the current and the wet
  // test use it); waves[i] was interpolated from samples taken near it.
  virtual void CompleteKinematics(std::span<const Vec3> p, std::span<const WaveState> waves,
                                  FieldScale scale, std::span<Vec3> u, std::span<Vec3> a) const {
    (void)p, (void)waves, (void)scale, (void)u, (void)a;
    FPS_DEMAND(false, "this fluid field has no wave samples");
  }
  // The scales above for a point at z (global frame) under any elevation and wave scale <= 1; false
  // when the field cannot say (KinematicsTimeGrid then keeps the uniform interval).
  virtual bool WaveErrorScalesAt(double z_m, WaveErrorScales* out) const {
    (void)z_m, (void)out;
    return false;
  }
  // CompleteKinematics on the states StateAt(w, i), the same bits (this default does exactly that,
  // one point at a time); for KinematicsTimeGrid::EvaluateFused. segment has p.size() entries of
  // scratch the caller keeps between calls (any initial value): a field may remember there where
  // each point was, e.g. Ocean its segment of the current table.
  virtual void CompleteKinematicsArrays(std::span<const Vec3> p, const WaveStateArrays& w,
                                        FieldScale scale, std::span<Vec3> u, std::span<Vec3> a,
                                        std::span<std::uint32_t> segment) const {
    FPS_DEMAND(u.size() == p.size() && a.size() == p.size() && segment.size() == p.size(),
               "p=" << p.size() << " u=" << u.size() << " a=" << a.size() << " segment=" << segment.size());
    for (std::size_t i = 0; i < p.size(); ++i) {
      const WaveState st = StateAt(w, i);
      CompleteKinematics(p.subspan(i, 1), std::span<const WaveState>(&st, 1), scale, u.subspan(i, 1),
                         a.subspan(i, 1));
    }
  }
};

// Still water: no waves, no current.
class StillWater final : public FluidField {
 public:
  void Kinematics(std::span<const Vec3> p, double, FieldScale, std::span<Vec3> u,
                  std::span<Vec3> a) const override {
    for (std::size_t i = 0; i < p.size(); ++i) {
      u[i].setZero();
      a[i].setZero();
    }
  }
  double Elevation(double, double, double, FieldScale) const override { return 0.0; }
  bool SupportsWaveSamples() const override { return true; }
  void SampleWaves(std::span<const Vec3>, double, double, double, std::span<WaveSample> out) const override {
    for (WaveSample& s : out) s = WaveSample{};
  }
  bool WaveErrorScalesAt(double, WaveErrorScales* out) const override {
    *out = WaveErrorScales{};  // no waves
    return true;
  }
  void CompleteKinematics(std::span<const Vec3> p, std::span<const WaveState>, FieldScale,
                          std::span<Vec3> u, std::span<Vec3> a) const override {
    for (std::size_t i = 0; i < p.size(); ++i) {
      u[i].setZero();
      a[i].setZero();
    }
  }
};

}  // namespace fps::engine
