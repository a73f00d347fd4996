#include "engine/environment/wind.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "engine/core/error.h"
#include "engine/environment/wave_spectrum.h"

namespace fps::engine {

namespace {
constexpr double kTwoPi = 2.0 * std::numbers::pi;
constexpr double kApiSurfaceHeight_m = 20.0;  // z_s of the API turbulence intensity
constexpr double kNpdExponent = 0.468;
}  // namespace

double ApiTurbulenceIntensity(double z_m) {
  FPS_DEMAND(z_m > 0.0, "z_m=" << z_m);
  const double r = z_m / kApiSurfaceHeight_m;
  return 0.15 * std::pow(r, z_m <= kApiSurfaceHeight_m ? -0.125 : -0.275);
}

double ApiWindSpectrum(double f_hz, double mean_speed_m_s, double z_m, double a) {
  FPS_DEMAND(z_m > 0.0 && a > 0.0, "z_m=" << z_m << " a=" << a);
  if (f_hz < 0.0 || mean_speed_m_s <= 0.0) return 0.0;
  const double sigma = ApiTurbulenceIntensity(z_m) * mean_speed_m_s;
  const double fp = a * mean_speed_m_s / z_m;
  return sigma * sigma / (fp * std::pow(1.0 + 1.5 * f_hz / fp, 5.0 / 3.0));
}

double ApiWindVarianceBetween(double f1_hz, double f2_hz, double mean_speed_m_s, double z_m, double a) {
  FPS_DEMAND(z_m > 0.0 && a > 0.0 && f1_hz >= 0.0 && f2_hz >= f1_hz,
             "z_m=" << z_m << " a=" << a << " f1=" << f1_hz << " f2=" << f2_hz);
  if (mean_speed_m_s <= 0.0) return 0.0;
  const double sigma = ApiTurbulenceIntensity(z_m) * mean_speed_m_s;
  const double fp = a * mean_speed_m_s / z_m;
  // ∫ (1/fp)(1 + 1.5 f/fp)^{-5/3} df = -(1 + 1.5 f/fp)^{-2/3}.
  auto F = [fp](double f) { return std::isinf(f) ? 0.0 : std::pow(1.0 + 1.5 * f / fp, -2.0 / 3.0); };
  return sigma * sigma * (F(f1_hz) - F(f2_hz));
}

double NpdWindSpectrum(double f_hz, double U0_m_s, double z_m) {
  FPS_DEMAND(z_m > 0.0, "z_m=" << z_m);
  if (f_hz < 0.0 || U0_m_s <= 0.0) return 0.0;
  const double u = U0_m_s / 10.0, zr = z_m / 10.0;
  const double ft = 172.0 * f_hz * std::pow(zr, 2.0 / 3.0) * std::pow(u, -0.75);
  return 320.0 * u * u * std::pow(zr, 0.45) /
         std::pow(1.0 + std::pow(ft, kNpdExponent), 5.0 / (3.0 * kNpdExponent));
}

double NpdWindVariance(double U0_m_s, double z_m) {
  FPS_DEMAND(z_m > 0.0, "z_m=" << z_m);
  if (U0_m_s <= 0.0) return 0.0;
  const double n = kNpdExponent;
  const double u = U0_m_s / 10.0, zr = z_m / 10.0;
  const double shape = std::exp(std::lgamma(1.0 / n) + std::lgamma(2.0 / (3.0 * n)) -
                                std::lgamma(5.0 / (3.0 * n))) / n;
  return 320.0 * u * u * std::pow(zr, 0.45) / (172.0 * std::pow(zr, 2.0 / 3.0) * std::pow(u, -0.75)) * shape;
}

Wind::Wind(const WindSpec& spec) : spec_(spec) {
  FPS_DEMAND(spec.speed_m_s >= 0.0 && std::isfinite(spec.speed_m_s), "speed_m_s=" << spec.speed_m_s);
  FPS_DEMAND(spec.reference_height_m > 0.0, "reference_height_m=" << spec.reference_height_m);
  FPS_DEMAND(spec.profile != WindProfile::kLogarithmic ||
                 (spec.roughness_length_m > 0.0 && spec.roughness_length_m < kMinWindHeight_m &&
                  spec.reference_height_m > spec.roughness_length_m),
             "roughness_length_m=" << spec.roughness_length_m);
  dir_ = Vec3(std::cos(spec.direction_deg * kDegToRad), std::sin(spec.direction_deg * kDegToRad), 0.0);
  if (spec.gust == GustSpectrum::kNone || spec.speed_m_s == 0.0) return;
  const int n = spec.gust_components;
  FPS_DEMAND(n >= 1, "gust_components=" << n);
  FPS_DEMAND(spec.gust_f_min_hz > 0.0 && spec.gust_f_max_hz > spec.gust_f_min_hz,
             "gust_f_min_hz=" << spec.gust_f_min_hz << " gust_f_max_hz=" << spec.gust_f_max_hz);
  SplitMix64 rng(spec.seed ^ kWindStreamKey);
  const double log_ratio = std::log(spec.gust_f_max_hz / spec.gust_f_min_hz);
  for (int k = 0; k < n; ++k) {
    const double lo = spec.gust_f_min_hz * std::exp(log_ratio * k / n);
    const double hi = k + 1 == n ? spec.gust_f_max_hz : spec.gust_f_min_hz * std::exp(log_ratio * (k + 1) / n);
    const double f = lo + rng.NextUniform01() * (hi - lo);
    const double a = std::sqrt(2.0 * GustSpectrum(f) * (hi - lo));
    f_hz_.push_back(f);
    omega_.push_back(kTwoPi * f);
    amp_.push_back(a);
    phase_.push_back(kTwoPi * rng.NextUniform01());
  }
}

double Wind::MeanSpeed(double z_m) const {
  const double z = std::max(z_m, kMinWindHeight_m);
  switch (spec_.profile) {
    case WindProfile::kUniform:
      return spec_.speed_m_s;
    case WindProfile::kPowerLaw:
      return spec_.speed_m_s * std::pow(z / spec_.reference_height_m, spec_.power_law_exponent);
    case WindProfile::kLogarithmic:
      return spec_.speed_m_s * std::log(z / spec_.roughness_length_m) /
             std::log(spec_.reference_height_m / spec_.roughness_length_m);
  }
  return 0.0;
}

double Wind::Gust(double t_s) const {
  double u = 0.0;
  for (std::size_t k = 0; k < amp_.size(); ++k) u += amp_[k] * std::cos(omega_[k] * t_s + phase_[k]);
  return u;
}

Vec3 Wind::Velocity(double z_m, double t_s) const {
  if (spec_.speed_m_s == 0.0) return Vec3::Zero();
  return (MeanSpeed(z_m) + Gust(t_s)) * dir_;
}

double Wind::GustSpectrum(double f_hz) const {
  switch (spec_.gust) {
    case GustSpectrum::kNone:
      return 0.0;
    case GustSpectrum::kApi:
      return ApiWindSpectrum(f_hz, MeanSpeed(spec_.reference_height_m), spec_.reference_height_m, spec_.api_a);
    case GustSpectrum::kNpd:
      return NpdWindSpectrum(f_hz, MeanSpeed(10.0), spec_.reference_height_m);
  }
  return 0.0;
}

double Wind::GustVariance() const {
  switch (spec_.gust) {
    case GustSpectrum::kNone:
      return 0.0;
    case GustSpectrum::kApi:
      return ApiWindVarianceBetween(0.0, std::numeric_limits<double>::infinity(),
                                    MeanSpeed(spec_.reference_height_m), spec_.reference_height_m, spec_.api_a);
    case GustSpectrum::kNpd:
      return NpdWindVariance(MeanSpeed(10.0), spec_.reference_height_m);
  }
  return 0.0;
}

double Wind::GustVarianceInRange() const {
  switch (spec_.gust) {
    case GustSpectrum::kNone:
      return 0.0;
    case GustSpectrum::kApi:
      return ApiWindVarianceBetween(spec_.gust_f_min_hz, spec_.gust_f_max_hz, MeanSpeed(spec_.reference_height_m),
                                    spec_.reference_height_m, spec_.api_a);
    case GustSpectrum::kNpd:
      return SpectralMoment([this](double w) { return GustSpectrum(w); }, 0, spec_.gust_f_min_hz,
                            spec_.gust_f_max_hz, 200000);
  }
  return 0.0;
}

double Wind::RealisedGustVariance() const {
  double v = 0.0;
  for (double a : amp_) v += 0.5 * a * a;
  return v;
}

}  // namespace fps::engine
