#include "engine/environment/ocean.h"

#include <algorithm>
#include <cmath>

#include "engine/core/error.h"
#include "engine/environment/sea_state.h"

namespace fps::engine {

Ocean::Ocean(const EnvironmentSpec& spec)
    : waves_(spec.depth_m, spec.gravity_m_s2, EnvironmentWaveComponents(spec), spec.stretching,
             spec.kinematics_tolerance),
      current_(spec.current),
      current_reference_(spec.current_reference),
      density_kg_m3_(spec.water_density_kg_m3) {}

void Ocean::Kinematics(std::span<const Vec3> p, double t_s, FieldScale scale, std::span<Vec3> u,
                       std::span<Vec3> a) const {
  FPS_DEMAND(u.size() == p.size() && a.size() == p.size(),
             "p=" << p.size() << " u=" << u.size() << " a=" << a.size());
  AiryWaves::Workspace ws(
      waves_, ThreadCosSinBuffer(AiryWaves::kWorkspacePerComponent * waves_.padded_components()));
  // With a kinematics tolerance the elevation is not computed below the wave zone (z_b), so there the
  // current is read at the mean depth; the reference moves from the mean level to the instantaneous
  // surface over the band z_b < z < z_b + kCurrentBlendFraction |z_b| (weight 0 to 1), keeping the
  // current continuous in z. Exact kinematics (zero tolerance): z_b = -inf, weight 1 everywhere.
  const double z_b = waves_.WaveZoneBottom(scale.waves);
  const double band = kCurrentBlendFraction * std::abs(z_b);
  for (std::size_t i = 0; i < p.size(); ++i) {
    const WavePoint w = waves_.AtPoint(p[i], t_s, scale.waves, ws);
    if (!w.wet) {
      u[i].setZero();
      a[i].setZero();
      continue;
    }
    u[i] = w.u + CurrentAt(p[i], w.eta_known, w.eta_m, z_b, band, scale.current);
    a[i] = w.a;
  }
}

Vec3 Ocean::CurrentAt(const Vec3& p, bool eta_known, double eta_m, double z_b, double band,
                       double current_scale) const {
  double shift = 0.0;  // how far the profile is moved up: weight * eta
  if (current_reference_ == CurrentReference::kInstantaneousSurface && eta_known) {
    const double weight =
        std::isfinite(z_b) && band > 0.0 ? std::clamp((p.z() - z_b) / band, 0.0, 1.0) : 1.0;
    shift = weight * eta_m;
  }
  // CurrentProfile::Velocity takes an elevation whose depth is d = -z_eff: z - η puts d = η - z.
  return current_scale * current_.Velocity(p.z() - shift);
}

void Ocean::SampleWaves(std::span<const Vec3> p, double t_s, double wave_scale, double wave_scale_rate,
                        std::span<WaveSample> out) const {
  FPS_DEMAND(out.size() == p.size(), "p=" << p.size() << " out=" << out.size());
  const std::span<double> storage =
      ThreadCosSinBuffer(AiryWaves::kRateWorkspacePerComponent * waves_.padded_components());
  for (std::size_t i = 0; i < p.size(); ++i)
    out[i] = waves_.SampleAt(p[i], t_s, wave_scale, wave_scale_rate, storage);
}

void Ocean::CompleteKinematics(std::span<const Vec3> p, std::span<const WaveState> waves,
                               FieldScale scale, std::span<Vec3> u, std::span<Vec3> a) const {
  FPS_DEMAND(waves.size() == p.size() && u.size() == p.size() && a.size() == p.size(),
             "p=" << p.size() << " waves=" << waves.size() << " u=" << u.size() << " a=" << a.size());
  // The second half of Kinematics, with the wave part given.
  const double z_b = waves_.WaveZoneBottom(scale.waves);
  const double band = kCurrentBlendFraction * std::abs(z_b);
  for (std::size_t i = 0; i < p.size(); ++i) {
    const WaveState& w = waves[i];
    if (w.eta_known && p[i].z() > w.eta_m) {  // dry
      u[i].setZero();
      a[i].setZero();
      continue;
    }
    u[i] = w.u + CurrentAt(p[i], w.eta_known, w.eta_m, z_b, band, scale.current);
    a[i] = w.a;
  }
}

double Ocean::Elevation(double x_m, double y_m, double t_s, FieldScale scale) const {
  return waves_.Elevation(x_m, y_m, t_s, scale.waves);
}

double Ocean::DynamicPressure(const Vec3& p, double t_s, FieldScale scale) const {
  AiryWaves::Workspace ws(
      waves_, ThreadCosSinBuffer(AiryWaves::kWorkspacePerComponent * waves_.padded_components()));
  return waves_.DynamicPressure(p, t_s, scale.waves, density_kg_m3_, ws);
}

}  // namespace fps::engine
