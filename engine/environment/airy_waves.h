#pragma once
// Linear (Airy) waves in water of finite, constant depth: a sum of regular components, each with its
// constants precomputed once, evaluated point by point in one loop over components. The irregular sea
// (spectra → many components) reuses this class unchanged; only the construction of the list differs.
//
// Conventions (global frame, z up, z = 0 at the mean free surface, seabed at z = -h):
//   theta_j = k_j (cos b_j x + sin b_j y) - w_j t + phi_j          (b_j: propagation direction)
//   eta     = sum_j a_j cos theta_j                                 (a_j = H_j / 2)
//   u_h,j   = a_j w_j   C_j(z) cos theta_j  along (cos b_j, sin b_j), C = cosh(k(z+h)) / sinh(kh)
//   w_j     = a_j w_j   S_j(z) sin theta_j                          S = sinh(k(z+h)) / sinh(kh)
//   du_h/dt = a_j w_j^2 C_j(z) sin theta_j,   dw/dt = -a_j w_j^2 S_j(z) cos theta_j
// Accelerations are local (Eulerian) time derivatives, consistent with linear theory; convective terms
// are second order and belong to a nonlinear wave model.
#include <array>
#include <span>
#include <vector>

#include "engine/core/types.h"
#include "engine/environment/airy_kernels.h"
#include "engine/environment/fluid_field.h"
#include "engine/io/scenario.h"

namespace fps::engine {

// tanh(kh) rounds to exactly 1 in double once 2 e^{-2kh} <= 2^-54, i.e. kh >= 55 ln(2) / 2 = 19.06
// (checked against the libm in the tests). Beyond this the dispersion relation is ω² = g k exactly in
// double, so the solver returns ω²/g without iterating.
inline constexpr double kDeepWaterKh = 19.1;

// Wavenumber k [rad/m] solving ω² = g k tanh(k h), to machine precision (relative residual within a
// few ulp). Explicit start from Guo (2002), then Newton on y = kh: y tanh y = ω² h / g.
// Demands omega > 0, depth > 0, gravity > 0.
double SolveWavenumber(double omega_rad_s, double depth_m, double gravity_m_s2);

// One regular component with everything the kernel needs per point precomputed.
struct AiryComponent {
  double amplitude_m = 0.0;     // a = H / 2
  double omega_rad_s = 0.0;     // ω = 2π / T
  double k_rad_m = 0.0;         // from the dispersion relation
  double kx_rad_m = 0.0;        // k cos(direction)
  double ky_rad_m = 0.0;        // k sin(direction)
  double cos_dir = 1.0;         // propagation direction unit vector
  double sin_dir = 0.0;
  double phase_rad = 0.0;
  double a_omega = 0.0;         // a ω   (velocity amplitude at z = 0 over C or S)
  double a_omega2 = 0.0;        // a ω²  (acceleration amplitude)
  // 1 / (1 - e^{-2kh}): C = e^{kz} (1 + e^{-2k(z+h)}) / (1 - e^{-2kh}), and S likewise with a minus,
  // which never overflows (e^{kz} <= 1 below the mean level) unlike cosh/sinh at large kh.
  double inv_one_minus_e2kh = 1.0;
  double coth_kh = 1.0;         // C(0) = coth(kh); slope of S at z = 0 is k coth(kh)
  double e_minus_2kh = 0.0;     // e^{-2kh}
};

// Kinematics at one point: already scaled by the wave scale factor.
struct WavePoint {
  Vec3 u = Vec3::Zero();  // m/s
  Vec3 a = Vec3::Zero();  // m/s^2
  double eta_m = 0.0;     // total (scaled) elevation above the point's (x, y)
  bool wet = false;       // false: the point is above the instantaneous surface; u = a = 0
  // false: the point is below the wave zone (AiryWaves::WaveZoneBottom; only with a kinematics
  // tolerance): every component is negligible there, u = a = 0 and eta_m was not computed (0).
  bool eta_known = true;
};

// A per-thread buffer of `doubles` doubles for AiryWaves::Workspace, grown on first need and
// then reused (valid until the same thread asks again for a larger one). For kernels called every
// step: Ocean::Kinematics and AiryWaves::Kinematics use it; one Workspace per thread at a time.
std::span<double> ThreadCosSinBuffer(std::size_t doubles);

class AiryWaves {
 public:
  // A component's contribution is skipped (exactly zero) where its decay e^{k z'} at the evaluation
  // depth z' is below this: the dropped value is below 2e-12 of the component's surface amplitude
  // (the finite-depth factor (1 + e^{-2k(z+h)}) / (1 - e^{-2kh}) is < 2 whenever e^{kz} is this small).
  static constexpr double kDecayCutoff = 1e-12;

  // Components keep their meaning but are stored sorted by increasing k, so that at a given depth the
  // decayed ones form a tail and the loop stops at the first of them. Zero-height components are kept
  // (they cost time, not accuracy). Demands depth > 0, gravity > 0 and every period > 0.
  //
  // kinematics_tolerance (relative, >= 0; 0 = exact): the amplitude-weighted depth cut-off. At an
  // evaluation depth z' the components from index j on are dropped when their summed bound
  //   V_j(z') = sum_{i>=j} a_i w_i   G_i(z'),  A_j(z') = sum_{i>=j} a_i w_i^2 G_i(z'),
  //   G_i(z') = 2 e^{k_i z'} / (1 - e^{-2 k_i h})   (>= |C_i(z')|, |S_i(z')|)
  // is within tolerance of the surface scales V_0 = sum a_i w_i coth(k_i h), A_0 likewise with w_i^2:
  // V_j <= tol V_0 and A_j <= tol A_0. So the velocity and acceleration dropped at any point are at
  // most tol times the largest surface value the sea can reach. Below the wave zone (every component
  // dropped even at the highest evaluation depth any elevation allows) a point costs nothing.
  AiryWaves(double depth_m, double gravity_m_s2, std::span<const WaveComponentSpec> components,
            Stretching stretching, double kinematics_tolerance = 0.0);

  // Workspace for one point's cos/sin of every component (needed twice: elevation first, then the
  // stretched kinematics). One per calling thread; reusing it across points avoids allocation.
  class Workspace {
   public:
    explicit Workspace(const AiryWaves& waves);
    // Over caller storage of at least kWorkspacePerComponent × padded_components() doubles: never
    // allocates.
    Workspace(const AiryWaves& waves, std::span<double> storage);
    Workspace(const Workspace&) = delete;  // cos_sin_ may point into inline_
    Workspace& operator=(const Workspace&) = delete;
    std::span<double> cos_sin() { return cos_sin_; }

   private:
    static constexpr std::size_t kInlineComponents = 16;  // typical regular-wave counts stay on stack
    std::array<double, kAiryWorkspacePerComponent * kInlineComponents> inline_{};
    std::vector<double> heap_;
    std::span<double> cos_sin_;
  };

  // Free-surface elevation at (x, y), multiplied by scale. (With a kinematics tolerance: by the
  // vectorised kernel, on the calling thread's ThreadCosSinBuffer.)
  double Elevation(double x_m, double y_m, double t_s, double scale) const;

  // Velocity, acceleration and elevation at p; every wave quantity (η included, hence also the
  // stretching and the "above the surface" test) is multiplied by scale.
  //
  // Points above the instantaneous surface (z > η) are dry: zero kinematics. Below it, the evaluation
  // depth z' of the linear profiles depends on the stretching:
  //   kVertical:      z' = min(z, 0): in a crest, points above z = 0 take the z = 0 values.
  //   kWheeler:       z' = h (z - η) / (h + η) over the whole column, so z = η maps to 0, -h to -h.
  //   kExtrapolation: z <= 0 unstretched; 0 < z <= η: value at 0 plus z times the z-gradient at 0.
  // With several components η is the total elevation (one stretching of the whole column), so
  // Wheeler-stretched kinematics are not the sum of each component's own Wheeler kinematics.
  // Points below the seabed (z < -h, e.g. a penetrating line node) take the seabed values.
  WavePoint AtPoint(const Vec3& p, double t_s, double scale, Workspace& ws) const;

  // Dynamic pressure of linear theory [Pa] at p (the total pressure is -ρ g z + p_d):
  //   p_d = ρ g Σ_j a_j K_j(z') cos θ_j,   K = cosh k(z'+h) / cosh kh = C(z') tanh kh,
  // at the same evaluation depth z' as the kinematics (see AtPoint), continued linearly above z = 0
  // for kExtrapolation (K(0) = 1, K'(0) = k tanh kh). At z' = 0 it is ρ g η: the instantaneous
  // surface is isobaric (p = 0) exactly where the stretching maps it to z' = 0 (Wheeler everywhere,
  // vertical stretching in crests). Dry points (z > η) give 0. Everything is multiplied by scale.
  double DynamicPressure(const Vec3& p, double t_s, double scale, double density_kg_m3, Workspace& ws) const;

  // AtPoint over a span; u, a, p of equal sizes. The cos/sin workspace is a per-thread buffer that
  // grows once (no allocation per call once a thread has seen this many components).
  void Kinematics(std::span<const Vec3> p, double t_s, double scale, std::span<Vec3> u,
                  std::span<Vec3> a) const;

  // The wave kinematics at p and t with their time derivatives at the fixed point p, for interpolation
  // in time (WaveSample; KinematicsTimeGrid). The wave scale is r = scale with rate r' = scale_rate:
  // u = r U, du/dt = r' U + r dU/dt, where U is the unscaled sum at the evaluation depth z'(r η) of
  // AtPoint and dU/dt its total derivative: the local acceleration plus, under Wheeler stretching,
  // ∂U/∂z' ż' with ż' = -h (h + z) η̇_s / (h + η_s)² (z' = h (z - η_s)/(h + η_s), η_s = r η,
  // η̇_s = r' η + r η̇; ż' = 0 where z' is clamped to 0 or -h). Vertical stretching and
  // extrapolation hold z' fixed, so there du/dt = a exactly. The same evaluation depth, wet test and
  // wave-zone bottom as AtPoint; the sums are AiryDepthRateSums (vectorised, same bits for every
  // instruction set) over the components active at z', all of them with a zero tolerance (so with
  // tolerance 0 the values agree with AtPoint's to round-off, not bit for bit). Dry points (z > η_s)
  // get zero kinematics and derivatives but their elevation. storage: at least
  // kRateWorkspacePerComponent × padded_components() doubles.
  WaveSample SampleAt(const Vec3& p, double t_s, double scale, double scale_rate,
                      std::span<double> storage) const;
  static constexpr std::size_t kRateWorkspacePerComponent = kAiryRateWorkspacePerComponent;

  // KinematicsTimeGrid's error scales (FluidField::WaveErrorScalesAt) for a point at z, every
  // component summed: z'_hi is the highest evaluation depth any elevation |η| <= max_elevation_m() = E
  // allows (Wheeler: z'_hi = h (z + E)/(h - E); otherwise z), clamped to [-h, 0], and
  //   P_j = C_j(z'_hi) = cosh k_j(z'_hi + h) / sinh k_j h
  // (as e^{k z'} (1 + e^{-2k(z'+h)}) / (1 - e^{-2kh})), which is >= |C_j(z')|, |S_j(z')| for every
  // z' <= z'_hi, C and S increasing with z' above the seabed. A point that can be dry or in a trough's
  // reach (z > -E, or E >= h) gets the surface values, z'_hi = 0, P_j = coth k_j h.
  WaveErrorScales ErrorScalesAt(double z_m) const;

  // Bottom of the wave zone at this wave scale: every point at or below this z (global frame) is wet
  // and has every component negligible whatever the elevation (so AtPoint returns eta_known = false).
  // -infinity with a zero tolerance (exact kinematics everywhere) or when some component reaches the
  // seabed.
  double WaveZoneBottom(double scale) const;
  // The number of leading components (sorted by k) not negligible at evaluation depth z'.
  std::size_t ActiveComponents(double z_eval) const;
  double kinematics_tolerance() const { return tolerance_; }
  // sum_j a_j: no elevation exceeds it in magnitude (before scaling).
  double max_elevation_m() const { return max_elevation_m_; }
  // Components rounded up to a whole number of kAiryLanes (the fast kernel's arrays). A Workspace's
  // storage needs kWorkspacePerComponent × this doubles (cos, sin and the depth loop's scratch).
  std::size_t padded_components() const { return soa_.count; }
  // The components as the fast kernel's arrays (airy_kernels.h), for tests and benchmarks.
  const AirySoa& soa() const { return soa_; }
  static constexpr std::size_t kWorkspacePerComponent = kAiryWorkspacePerComponent;

  std::span<const AiryComponent> components() const { return components_; }
  double depth_m() const { return depth_m_; }
  double gravity_m_s2() const { return gravity_m_s2_; }
  Stretching stretching() const { return stretching_; }
  bool empty() const { return components_.empty(); }

 private:
  // Evaluation depth z' in [-h, 0] of a wet point at z under total elevation eta (see AtPoint);
  // *extrapolate is set for kExtrapolation with z > 0 (profiles continued linearly from z = 0).
  double EvaluationDepth(double z, double eta, bool* extrapolate) const;
  void ComputeCutDepths();
  void BuildSoa();
  // AtPoint with a kinematics tolerance: the vectorised loops of airy_kernels.h (same bits for any
  // vector width).
  WavePoint AtPointFast(const Vec3& p, double t_s, double scale, Workspace& ws) const;


  AirySoa soa_;

  double depth_m_;
  double gravity_m_s2_;
  Stretching stretching_;
  std::vector<AiryComponent> components_;
  double tolerance_ = 0.0;
  double max_elevation_m_ = 0.0;
  // cut_depth_[j]: at evaluation depths z' <= cut_depth_[j] components j.. are negligible (see the
  // constructor); nondecreasing in j. Empty with a zero tolerance.
  std::vector<double> cut_depth_;
};

}  // namespace fps::engine
