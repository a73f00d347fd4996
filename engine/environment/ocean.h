#pragma once
// The sea of a scenario: Airy waves (regular components plus realised irregular sea states) and a
// depth-varying current, behind the FluidField interface.
#include <span>

#include "engine/environment/airy_waves.h"
#include "engine/environment/current_profile.h"
#include "engine/environment/fluid_field.h"
#include "engine/io/scenario.h"

namespace fps::engine {

class Ocean final : public FluidField {
 public:
  // With a kinematics tolerance (EnvironmentSpec::kinematics_tolerance > 0) the current's reference
  // moves from the mean level (below the wave zone, where no elevation is computed) to the
  // instantaneous surface over the lowest quarter of the wave zone's depth; see Kinematics.
  static constexpr double kCurrentBlendFraction = 0.25;

  // Depth, gravity, stretching and current table from the spec (already validated by the loader;
  // violations here are FPS_DEMAND failures). The wave components are EnvironmentWaveComponents(spec):
  // the regular components, then every sea state realised with its own seed (deterministic).
  explicit Ocean(const EnvironmentSpec& spec);

  // Wet points (z <= scale.waves · η): u = wave velocity (scaled by scale.waves) + current (scaled by
  // scale.current), added vectorially; a = wave acceleration only (the current is steady). The
  // current table is read at the depth d below the surface chosen by spec.current_reference:
  //   kInstantaneousSurface: d = η - z with η the (scaled) elevation above the point (the paper's
  //                           convention: the profile moves up and down with the waves);
  //   kMeanLevel:            d = -z.
  //   (with a kinematics tolerance, blended to kMeanLevel towards the bottom of the wave zone).
  // Dry points: u = a = 0. Waves and current do not interact (periods are absolute, no Doppler
  // shift). See AiryWaves::AtPoint for the stretching conventions.
  void Kinematics(std::span<const Vec3> p, double t_s, FieldScale scale, std::span<Vec3> u,
                  std::span<Vec3> a) const override;

  double Elevation(double x_m, double y_m, double t_s, FieldScale scale) const override;

  // Wave samples (AiryWaves::SampleAt per point, on the thread's ThreadCosSinBuffer: no allocation
  // once warm) and their completion: the wet test z <= η and the current, read at the same depth
  // below the surface as Kinematics (same reference, same blend towards the wave zone's bottom).
  bool SupportsWaveSamples() const override { return true; }
  bool WaveSamplesAlongX() const override { return waves_.soa().along_x; }
  void SampleWaves(std::span<const Vec3> p, double t_s, double wave_scale, double wave_scale_rate,
                   std::span<WaveSample> out) const override;
  void CompleteKinematics(std::span<const Vec3> p, std::span<const WaveState> waves, FieldScale scale,
                          std::span<Vec3> u, std::span<Vec3> a) const override;
  // AiryWaves::ErrorScalesAt.
  bool WaveErrorScalesAt(double z_m, WaveErrorScales* out) const override {
    *out = waves_.ErrorScalesAt(z_m);
    return true;
  }
  // CompleteKinematics on structure-of-arrays states (FluidField::CompleteKinematicsArrays), the
  // loop invariants hoisted, per point the same operations in the same order; points not w.active
  // get the current only (u = +0.0 + scale.current · U(z), a = +0) and the current table's segment
  // is remembered per point in `segment`.
  void CompleteKinematicsArrays(std::span<const Vec3> p, const WaveStateArrays& w, FieldScale scale,
                                std::span<Vec3> u, std::span<Vec3> a,
                                std::span<std::uint32_t> segment) const override;

  // Dynamic wave pressure [Pa] at p (AiryWaves::DynamicPressure with the water density), scaled by
  // scale.waves. Uses the thread's cos/sin buffer (ThreadCosSinBuffer): no allocation once warm.
  double DynamicPressure(const Vec3& p, double t_s, FieldScale scale) const;

  const AiryWaves& waves() const { return waves_; }
  const CurrentProfile& current() const { return current_; }
  CurrentReference current_reference() const { return current_reference_; }
  double depth_m() const { return waves_.depth_m(); }
  double density_kg_m3() const { return density_kg_m3_; }

 private:
  // The current at a wet point p, read at the depth below the surface that Kinematics describes:
  // eta_known/eta_m the (scaled) elevation above p, z_b/band the wave zone's bottom and blend band.
  Vec3 CurrentAt(const Vec3& p, bool eta_known, double eta_m, double z_b, double band,
                 double current_scale) const;

  AiryWaves waves_;
  CurrentProfile current_;
  CurrentReference current_reference_;
  double density_kg_m3_;
};

}  // namespace fps::engine
