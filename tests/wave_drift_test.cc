#include "engine/hull/wave_drift.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <vector>

#include "engine/core/error.h"
#include "engine/environment/airy_waves.h"
#include "engine/hull/wamit_reference_point.h"

namespace fps::engine {
namespace {

const std::string kData = std::string(FPS_SOURCE_DIR) + "/tests/data/wamit/";
constexpr double kRho = 1025.0;
constexpr double kG = 9.81;  // the Nemoh drift runs (README)
constexpr WamitScaling kNemoh{1.0, kRho, kG};

std::vector<AiryComponent> Sea(const std::vector<double>& omegas, const std::vector<double>& amps,
                               double dir_deg) {
  std::vector<WaveComponentSpec> specs;
  for (std::size_t j = 0; j < omegas.size(); ++j) {
    WaveComponentSpec c;
    c.height_m = 2.0 * amps[j];
    c.period_s = 2.0 * kPi / omegas[j];
    c.direction_deg = dir_deg;
    c.phase_deg = 37.0 * static_cast<double>(j * j) + 11.0;  // scattered phases, reproducible
    specs.push_back(c);
  }
  AiryWaves w(20000.0, kG, specs, Stretching::kVertical);  // deep water, as the Nemoh runs
  return {w.components().begin(), w.components().end()};
}

const MeanDriftTable& Restrained() {
  static const MeanDriftTable t = ReadWamitMeanDrift(kData + "semisub_jacob2012_restrained.9", kNemoh);
  return t;
}

// The .9 prints PER with 7 digits, so ω = 2π/PER sits ~1e-7 off the 0.05 rad/s grid of the run. For
// the tests that need exact table nodes and exactly commensurate frequencies, the same data with ω
// snapped to that grid.
const MeanDriftTable& Snapped() {
  static const MeanDriftTable t = [] {
    MeanDriftTable s = Restrained();
    for (double& w : s.omega_rad_s) w = 0.05 * std::round(w / 0.05);
    return s;
  }();
  return t;
}

// A hand-built deep-water component (only the fields the drift model reads).
AiryComponent Component(double amplitude_m, double omega, double dir_deg, double phase_rad) {
  AiryComponent c;
  c.amplitude_m = amplitude_m;
  c.omega_rad_s = omega;
  c.k_rad_m = omega * omega / kG;
  c.cos_dir = std::cos(dir_deg * kDegToRad);
  c.sin_dir = std::sin(dir_deg * kDegToRad);
  c.kx_rad_m = c.k_rad_m * c.cos_dir;
  c.ky_rad_m = c.k_rad_m * c.sin_dir;
  c.phase_rad = phase_rad;
  return c;
}

std::size_t IndexOf(const std::vector<double>& g, double x) {
  for (std::size_t i = 0; i < g.size(); ++i)
    if (std::abs(g[i] - x) < 1e-6 * std::max(1.0, std::abs(x))) return i;
  ADD_FAILURE() << x << " not in the grid";
  return 0;
}

// Table frequencies 0.30, 0.35, ..., 1.00 rad/s (multiples of 0.05), β = 22.5 (a table heading,
// so every DOF has a non-trivial, mixed-sign drift and no interpolation enters Σ a² D).
const std::vector<double> kOmegas = {0.30, 0.35, 0.40, 0.55, 0.60, 0.75, 0.90, 1.00};
const std::vector<double> kAmps = {0.4, 0.9, 1.6, 2.1, 1.8, 1.2, 0.7, 0.3};
constexpr double kBeta = 22.5;

Vec6 SumA2D(const MeanDriftTable& t) {
  Vec6 s = Vec6::Zero();
  const std::size_t ib = IndexOf(t.heading_deg, kBeta);
  for (std::size_t j = 0; j < kOmegas.size(); ++j)
    s += kAmps[j] * kAmps[j] * t.at(IndexOf(t.omega_rad_s, kOmegas[j]), ib);
  return s;
}

// All ω_j are multiples of Δ = 0.05 rad/s, so every product term cos((ω_j ± ω_k) t + ·) is periodic
// over T = 2π/Δ; N uniform samples over T average each to zero exactly when N exceeds the highest
// harmonic (2 ω_max / Δ = 40). The mean then equals Σ a² D to round-off of the 8x8 products.
TEST(WaveDrift, NewmanMeanOverCommonPeriodEqualsMeanDrift) {
  const MeanDriftTable& t = Snapped();
  std::vector<AiryComponent> sea;
  for (std::size_t j = 0; j < kOmegas.size(); ++j)
    sea.push_back(Component(kAmps[j], t.omega_rad_s[IndexOf(t.omega_rad_s, kOmegas[j])], kBeta, 0.6 * j * j + 0.2));
  WaveDrift newman(t, sea, DriftMode::kNewman, Vec3::Zero(), 15.0, -7.0);
  WaveDrift mean(t, sea, DriftMode::kMean, Vec3::Zero(), 15.0, -7.0);
  const Vec6 expected = SumA2D(t);
  const double period = 2.0 * kPi / 0.05;
  const int n = 1000;
  Vec6 avg = Vec6::Zero();
  for (int i = 0; i < n; ++i) avg += newman.LoadAtReference(period * i / n);
  avg /= n;
  // Round-off: sums of 64 products of magnitude up to Σ a² |D| (the instantaneous peaks) per sample.
  Vec6 scale = Vec6::Zero();
  const std::size_t ib = IndexOf(t.heading_deg, kBeta);
  for (std::size_t j = 0; j < kOmegas.size(); ++j)
    scale += kAmps[j] * kAmps[j] * t.at(IndexOf(t.omega_rad_s, kOmegas[j]), ib).cwiseAbs();
  constexpr double kExactMeanTol = 1e-11;
  for (int i = 0; i < 6; ++i) {
    EXPECT_NEAR(avg(i), expected(i), kExactMeanTol * 8 * scale(i)) << i;
    EXPECT_NEAR(mean.LoadAtReference(123.0)(i), expected(i), 1e-14 * scale(i)) << i;
    EXPECT_NEAR(mean.mean_load()(i), expected(i), 1e-14 * scale(i)) << i;
  }
  // The slowly varying part is real: the record is not constant.
  double spread = 0.0;
  for (int i = 0; i < 200; ++i) spread = std::max(spread, std::abs(newman.LoadAtReference(period * i / 200)(0) - expected(0)));
  EXPECT_GT(spread, 0.5 * std::abs(expected(0)));
}

// Incommensurate frequencies, a long finite record sampled at dt: the sample mean of
// cos(Ω t + ψ) over N samples is bounded by 1/(N |sin(Ω dt/2)|), so
//   |mean - Σ a² D| <= Σ_{j≠k} g_j g_k / (N |sin((ω_j-ω_k) dt/2)|) + Σ_{j,k} g_j g_k / (N |sin((ω_j+ω_k) dt/2)|)
// with g_j = a_j √|D_j| per DOF. The test asserts the measured error is inside this sampling bound.
TEST(WaveDrift, NewmanMeanOverLongRecordWithinSamplingBound) {
  const MeanDriftTable& t = Restrained();
  const std::vector<double> omegas = {0.312, 0.4437, 0.5291, 0.6873, 0.8119};
  const std::vector<double> amps = {0.8, 1.7, 2.0, 1.1, 0.5};
  const auto sea = Sea(omegas, amps, 30.0);  // between table headings: interpolated D
  WaveDrift newman(t, sea, DriftMode::kNewman, Vec3::Zero(), 0.0, 0.0);
  WaveDrift mean(t, sea, DriftMode::kMean, Vec3::Zero(), 0.0, 0.0);
  const double dt = 0.25, duration = 3.0 * 3600.0;
  const long n = static_cast<long>(duration / dt);
  Vec6 avg = Vec6::Zero();
  for (long i = 0; i < n; ++i) avg += newman.LoadAtReference(i * dt);
  avg /= static_cast<double>(n);
  for (int dof = 0; dof < 6; ++dof) {
    double bound = 0.0;
    for (std::size_t j = 0; j < sea.size(); ++j)
      for (std::size_t k = 0; k < sea.size(); ++k) {
        const double gj = sea[j].amplitude_m * std::sqrt(std::abs((*LookupMeanDrift(t, sea[j].omega_rad_s, 30.0))(dof)));
        const double gk = sea[k].amplitude_m * std::sqrt(std::abs((*LookupMeanDrift(t, sea[k].omega_rad_s, 30.0))(dof)));
        const double ws = sea[j].omega_rad_s + sea[k].omega_rad_s;
        bound += gj * gk / (n * std::abs(std::sin(0.5 * ws * dt)));
        if (j != k) bound += gj * gk / (n * std::abs(std::sin(0.5 * (sea[j].omega_rad_s - sea[k].omega_rad_s) * dt)));
      }
    const double err = std::abs(avg(dof) - mean.mean_load()(dof));
    std::printf("  dof %d: |mean - sum a^2 D| = %.3e, sampling bound %.3e, |sum a^2 D| = %.3e\n", dof + 1,
                err, bound, std::abs(mean.mean_load()(dof)));
    EXPECT_LE(err, bound) << dof;
  }
}

// One component: F = 2 a² s |D| cos² θ = a² D (1 + cos 2θ), θ = k·x_r - ωt + φ; for either sign of D.
TEST(WaveDrift, SingleComponentClosedForm) {
  const MeanDriftTable& t = Restrained();
  const std::vector<AiryComponent> sea = {Component(1.3, t.omega_rad_s[IndexOf(t.omega_rad_s, 0.6)], 45.0, 0.9)};
  const double xr = 20.0, yr = 4.0;
  WaveDrift newman(t, sea, DriftMode::kNewman, Vec3::Zero(), xr, yr);
  const Vec6 d = t.at(IndexOf(t.omega_rad_s, 0.6), IndexOf(t.heading_deg, 45.0));  // a node: exact
  ASSERT_LT(d.minCoeff(), 0.0);  // both signs occur (Mx negative in the file)
  ASSERT_GT(d.maxCoeff(), 0.0);
  const AiryComponent& c = sea[0];
  for (double time : {0.0, 2.2, 5.1}) {
    const double theta = c.kx_rad_m * xr + c.ky_rad_m * yr - c.omega_rad_s * time + c.phase_rad;
    const Vec6 expected = c.amplitude_m * c.amplitude_m * (1.0 + std::cos(2.0 * theta)) * d;
    EXPECT_LE((newman.LoadAtReference(time) - expected).norm(), 1e-12 * expected.norm()) << time;
  }
}

// Ramp: the drift scales with the square of the wave scale; the moment moves to the CG.
TEST(WaveDrift, ScaleSquaredAndTransferToCg) {
  const MeanDriftTable& t = Restrained();
  const auto sea = Sea(kOmegas, kAmps, kBeta);
  const Vec3 x_O(0.4, 0.56, 2.0);
  for (DriftMode mode : {DriftMode::kMean, DriftMode::kNewman}) {
    WaveDrift drift(t, sea, mode, x_O, 0.0, 0.0);
    RigidBodyState s;
    s.euler = Vec3(0.01, 0.02, -0.05);
    LoadContext ctx;
    ctx.t_s = 42.0;
    ctx.scale.waves = 0.5;
    HullLoads out;
    drift.Add(s, ctx, out);
    const Vec6 f = 0.25 * drift.LoadAtReference(ctx.t_s);
    const Vec3 r = ReferenceOffset(s, x_O);
    EXPECT_LE((out.force - f.head<3>()).norm(), 1e-12 * f.norm());
    EXPECT_LE((out.moment - f.tail<3>() - r.cross(Vec3(f.head<3>()))).norm(), 1e-12 * f.norm() * 10.0);
  }
}

// LookupMeanDrift: linear to zero below the table, the last row above it; heading range checked.
TEST(WaveDrift, InterpolationAndRangeRules) {
  const MeanDriftTable& t = Restrained();
  const double w0 = t.omega_rad_s.front();  // 0.05
  const Vec6 low = *LookupMeanDrift(t, 0.4 * w0, 0.0);
  EXPECT_LE((low - 0.4 * t.at(0, 0)).norm(), 1e-15 * t.at(0, 0).norm());
  const Vec6 high = *LookupMeanDrift(t, 3.0, 45.0);
  EXPECT_LE((high - t.at(t.omega_rad_s.size() - 1, 2)).norm(), 0.0);
  const double wm = 0.5 * (t.omega_rad_s[4] + t.omega_rad_s[5]);
  const Vec6 mid = *LookupMeanDrift(t, wm, 45.0);
  EXPECT_LE((mid - 0.5 * (t.at(4, 2) + t.at(5, 2))).norm(), 1e-12 * mid.norm());
  EXPECT_FALSE(LookupMeanDrift(t, 0.5, 135.0).has_value());
  const auto sea = Sea({0.5, 0.6}, {1.0, 1.0}, 135.0);
  EXPECT_THROW(WaveDrift(t, sea, DriftMode::kMean, Vec3::Zero(), 0.0, 0.0), InputError);
}

}  // namespace
}  // namespace fps::engine
