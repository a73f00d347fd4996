#pragma once
// The vectorised loops of the fast Airy kernel (AiryWaves with a kinematics tolerance): the
// components as structure-of-arrays, padded with zero-amplitude components to a multiple of kLanes.
//
// Each loop is compiled for three instruction sets — baseline x86-64 (SSE2), AVX2 and AVX-512F — and
// the best one the CPU supports is used. All three do the same IEEE-754 operations on each
// component (the project compiles with -ffp-contract=off, so no variant fuses a multiply-add) and
// every sum is kept in kLanes partial sums added in a fixed order, so the three give the same bits
// (tests/airy_kernels_test.cc checks it on every variant the machine can run).
#include <atomic>
#include <cstddef>
#include <vector>

namespace fps::engine {

inline constexpr std::size_t kAiryLanes = 8;
// Doubles of workspace per padded component: cos, sin and the depth loop's four scratch arrays.
inline constexpr std::size_t kAiryWorkspacePerComponent = 6;
// The same for the sums with time derivatives (AiryDepthRateSums): cos, sin, C and S.
inline constexpr std::size_t kAiryRateWorkspacePerComponent = 4;

struct AirySoa {
  std::size_t count = 0;  // padded to a multiple of kAiryLanes
  // The real components (the rest is padding), if they are sorted by nondecreasing k; 0 when that
  // is not known. The depth loops then skip the e^{-2k(z'+h)} term's division where it is
  // negligible, same bits (airy_kernels.cc, NegligibleTailFrom).
  std::size_t sorted_count = 0;
  // Every component (padding included) has cos_dir == 1 and sin_dir == 0 exactly: a sea along +x.
  // The depth loops then add the horizontal products without the factor 1 and leave the y sums
  // out: each y product was u·0 = ±0, added to a +0 partial sum, so the y outputs are +0 and the x
  // ones the same doubles either way (airy_kernels.cc; tests/airy_kernels_test.cc).
  bool along_x = false;
  std::vector<double> kx, ky, omega, phase, amp, a_omega, a_omega2, a_omega3, k, inv_one_minus_e2kh,
      e_minus_2kh, coth_kh, cos_dir, sin_dir;  // a_omega3 = a_omega2 * omega (that product, rounded)
};

enum class VectorIsa { kBaseline, kAvx2, kAvx512 };

namespace airy_detail {
// The active instruction set (a VectorIsa), set once at start-up to the best supported one and by
// SetVectorIsa; zero (kBaseline) only while static initialisation has not reached airy_kernels.cc,
// which changes no result (every variant gives the same bits), only the speed.
extern std::atomic<int> g_active_isa;
}  // namespace airy_detail
// The instruction set the kernels use (the best supported, unless SetVectorIsa chose another).
// Inline: every kernel dispatch reads it (≈ 1 800 times a step of the case study: 0.5 % of its time
// as an out-of-line call with a function-local static's guard, session 25's profile).
inline VectorIsa ActiveVectorIsa() {
  return static_cast<VectorIsa>(airy_detail::g_active_isa.load(std::memory_order_relaxed));
}
bool VectorIsaSupported(VectorIsa isa);
// For tests and benchmarks: use this variant from now on (process-wide). False if unsupported.
bool SetVectorIsa(VectorIsa isa);
const char* VectorIsaName(VectorIsa isa);

// θ_j = kx_j x + ky_j y - ω_j t + φ_j for j < soa.count: cos θ_j into cos_out, sin θ_j into
// sin_out; returns Σ_j a_j cos θ_j (unscaled elevation).
double AiryPhasesAndElevation(const AirySoa& soa, double x, double y, double t, double* cos_out,
                              double* sin_out);

// Over the first m components (m a multiple of kAiryLanes, <= soa.count), at evaluation depth
// ze <= 0 and height zeta = ze + h above the seabed, with the phases' cos/sin from
// AiryPhasesAndElevation:
//   out = Σ (a ω C cos θ d_x, a ω C cos θ d_y, a ω S sin θ, a ω² C sin θ d_x, a ω² C sin θ d_y,
//            -a ω² S cos θ),
//   C = e^{kz'} (1 + e^{-2k(z'+h)}) / (1 - e^{-2kh}), S likewise with a minus
// (AiryWaves::AtPoint's profiles; e^{-x} terms below 2^-54 are dropped, as there). scratch holds
// 4 m doubles.
void AiryDepthSums(const AirySoa& soa, std::size_t m, const double* cos_th, const double* sin_th,
                   double ze, double zeta, double* scratch, double out[6]);

// AiryPhasesAndElevation and AiryElevationRate in one call: the same cos/sin, the same returned
// elevation and *rate_out = AiryElevationRate(soa, sin_out), bit for bit (the same lane partials in
// the same order, on the variant's vector width, one call and dispatch instead of two).
// AiryWaves::SampleAt's first pass.
double AiryPhasesElevationAndRate(const AirySoa& soa, double x, double y, double t, double* cos_out,
                                  double* sin_out, double* rate_out);

// Σ_j a_j ω_j sin θ_j over all soa.count components (the unscaled ∂η/∂t, since θ = ... - ω t),
// kept in kAiryLanes partial sums added in a fixed order.
double AiryElevationRate(const AirySoa& soa, const double* sin_th);

// AiryDepthSums with the time derivatives at the fixed point, for interpolation in time
// (AiryWaves::SampleAt). zdot = dz'/dt, the rate of the evaluation depth (non-zero only under
// Wheeler stretching, where z' follows η). With ∂_t cos θ = ω sin θ, ∂_t sin θ = -ω cos θ,
// ∂C/∂z' = k S, ∂S/∂z' = k C, per component (direction d = (cos b, sin b) on the horizontal ones):
//   u_h = a ω C cos θ                  u_w = a ω S sin θ
//   a_h = a ω² C sin θ                 a_w = -a ω² S cos θ
//   du_h/dt = a_h + ż' k a ω S cos θ    du_w/dt = a_w + ż' k a ω C sin θ
//   da_h/dt = -a ω³ C cos θ + ż' k a ω² S sin θ
//   da_w/dt = -a ω³ S sin θ - ż' k a ω² C cos θ
// out[0..2] = Σ u, out[3..5] = Σ a, out[6..8] = Σ du/dt, out[9..11] = Σ da/dt (x, y, z each).
// With zdot = 0, out[6..8] equal out[3..5] bit for bit. scratch holds 2 m doubles.
void AiryDepthRateSums(const AirySoa& soa, std::size_t m, const double* cos_th, const double* sin_th,
                       double ze, double zeta, double zdot, double* scratch, double out[12]);

}  // namespace fps::engine
