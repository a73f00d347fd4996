// SeabedNodesZZ (seabed_law.h): a line's friction-free seabed terms, node by node or four nodes to a
// vector. Each AVX2 lane performs SeabedNodeZZ's IEEE operations in its order (the build has no
// contraction: -ffp-contract=off), so the two give the same bits:
//   p = z_b − z;  kA = k_s A, cA = c_s A;
//   in the band (p < b): s = p / b, φ = ((b s) s)(2 − s), φ' = s (4 − 3 s), ψ = (s s)(3 − 2 s),
//   ψ' = ((6 s)(1 − s)) / b; else φ = p, φ' = 1, ψ = 1, ψ' = 0 (both formed, the band's chosen per lane);
//   f_n = kA φ − (cA ψ) v_z,  ∂f_n/∂p = kA φ' − (cA ψ') v_z,  ∂f_n/∂v_z = −(cA ψ);
//   k = 0 + (w_x ∂f_n/∂p − w_v ∂f_n/∂v_z), and k = f_n = +0.0 unless p > 0 and f_n > 0 (ordered
//   compares: a NaN gives +0.0, as SeabedNodeZZ's branches do).
// The band's division by b = 0 and the discarded branch's infinities are never stored.
#include "engine/line/seabed_law.h"

#include <immintrin.h>

#include "engine/environment/airy_kernels.h"

namespace fps::engine {
namespace {

void NodesScalar(const SeabedModel& sb, const double* contact_m2, const double* band_m, const double* d,
                 const double* v, int u0, int n, double wx, double wv, double* k, double* fn) {
  for (int u = u0; u < n; ++u)
    k[u] = SeabedNodeZZ(sb, contact_m2[u + 1], d[3 * u + 2], v[3 * u + 2], band_m[u + 1], wx, wv, fn + u);
}

[[gnu::target("avx2")]] void NodesAvx2(const SeabedModel& sb, const double* contact_m2, const double* band_m,
                                       const double* d, const double* v, int n, double wx, double wv, double* k,
                                       double* fn) {
  const __m256d zb = _mm256_set1_pd(sb.z_m);
  const __m256d ks = _mm256_set1_pd(sb.stiffness_Pa_per_m), cs = _mm256_set1_pd(sb.damping_Pa_s_per_m);
  const __m256d vwx = _mm256_set1_pd(wx), vwv = _mm256_set1_pd(wv);
  const __m256d zero = _mm256_setzero_pd(), one = _mm256_set1_pd(1.0), two = _mm256_set1_pd(2.0),
                three = _mm256_set1_pd(3.0), four = _mm256_set1_pd(4.0), six = _mm256_set1_pd(6.0);
  const __m256d sign = _mm256_set1_pd(-0.0);
  int u = 0;
  for (; u + 4 <= n; u += 4) {
    const double* const zp = d + 3 * u + 2;
    const double* const vp = v + 3 * u + 2;
    const __m256d z = _mm256_set_pd(zp[9], zp[6], zp[3], zp[0]);
    const __m256d vz = _mm256_set_pd(vp[9], vp[6], vp[3], vp[0]);
    const __m256d area = _mm256_loadu_pd(contact_m2 + u + 1);
    const __m256d b = _mm256_loadu_pd(band_m + u + 1);
    const __m256d p = _mm256_sub_pd(zb, z);
    const __m256d kA = _mm256_mul_pd(ks, area), cA = _mm256_mul_pd(cs, area);
    const __m256d s = _mm256_div_pd(p, b);
    const __m256d phi_b = _mm256_mul_pd(_mm256_mul_pd(_mm256_mul_pd(b, s), s), _mm256_sub_pd(two, s));
    const __m256d dphi_b = _mm256_mul_pd(s, _mm256_sub_pd(four, _mm256_mul_pd(three, s)));
    const __m256d psi_b = _mm256_mul_pd(_mm256_mul_pd(s, s), _mm256_sub_pd(three, _mm256_mul_pd(two, s)));
    const __m256d dpsi_b = _mm256_div_pd(_mm256_mul_pd(_mm256_mul_pd(six, s), _mm256_sub_pd(one, s)), b);
    const __m256d in_band = _mm256_cmp_pd(p, b, _CMP_LT_OQ);
    const __m256d phi = _mm256_blendv_pd(p, phi_b, in_band);
    const __m256d dphi = _mm256_blendv_pd(one, dphi_b, in_band);
    const __m256d psi = _mm256_blendv_pd(one, psi_b, in_band);
    const __m256d dpsi = _mm256_blendv_pd(zero, dpsi_b, in_band);
    const __m256d cpsi = _mm256_mul_pd(cA, psi);
    const __m256d f = _mm256_sub_pd(_mm256_mul_pd(kA, phi), _mm256_mul_pd(cpsi, vz));
    const __m256d dfn_dp = _mm256_sub_pd(_mm256_mul_pd(kA, dphi), _mm256_mul_pd(_mm256_mul_pd(cA, dpsi), vz));
    const __m256d dfn_dvz = _mm256_xor_pd(cpsi, sign);
    const __m256d zz = _mm256_sub_pd(_mm256_mul_pd(vwx, dfn_dp), _mm256_mul_pd(vwv, dfn_dvz));
    const __m256d kk = _mm256_add_pd(zero, zz);
    const __m256d on = _mm256_and_pd(_mm256_cmp_pd(p, zero, _CMP_GT_OQ), _mm256_cmp_pd(f, zero, _CMP_GT_OQ));
    _mm256_storeu_pd(k + u, _mm256_and_pd(on, kk));
    _mm256_storeu_pd(fn + u, _mm256_and_pd(on, f));
  }
  NodesScalar(sb, contact_m2, band_m, d, v, u, n, wx, wv, k, fn);
}

}  // namespace

void SeabedNodesZZ(const SeabedModel& sb, const double* contact_m2, const double* band_m, const double* d,
                   const double* v, int n, double wx, double wv, double* k, double* fn) {
  if (ActiveVectorIsa() != VectorIsa::kBaseline)
    NodesAvx2(sb, contact_m2, band_m, d, v, n, wx, wv, k, fn);
  else
    NodesScalar(sb, contact_m2, band_m, d, v, 0, n, wx, wv, k, fn);
}

}  // namespace fps::engine
