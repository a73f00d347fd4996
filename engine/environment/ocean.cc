#include "engine/environment/ocean.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#endif

#include "engine/core/error.h"
#include "engine/environment/airy_kernels.h"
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

namespace {

// The loop invariants of CompleteKinematicsArrays.
struct Completion {
  double z_b, band, cs;
  bool blend, moving_reference;
};

#if defined(__x86_64__) && defined(__GNUC__)
#define FPS_HAVE_X86_VARIANTS 1
// T[idx[l]] for the four lanes: a broadcast when they share one index (adjacent nodes of a line
// mostly share their segment of the current table), else four loads (no gathers: slow on this
// machine's AMD cores).
[[gnu::target("avx2")]] inline __m256d Table4(const double* T, const std::uint32_t* idx, bool uniform) {
  if (uniform) return _mm256_broadcast_sd(T + idx[0]);
  return _mm256_setr_pd(T[idx[0]], T[idx[1]], T[idx[2]], T[idx[3]]);
}
// Points [0, 4 floor(n/4)) of CompleteKinematicsArrays four at a time (AVX2), for a current table of
// rows >= 2 rows; returns the number done. Every branch of the scalar loop is computed for all four
// and the result selected, each lane through the scalar loop's IEEE operations in its order (the
// selects only pick which value is kept; a dry or inactive lane's +0.0 is the bit pattern 0):
//   known = active && eta_known, eta = known ? eta_m : +0, dry = known && z > eta,
//   weight = blend ? clamp((z - z_b)/band, 0, 1) : 1, shift = moving && known ? weight eta : +0,
//   d = -(z - shift); U = front row if d <= D_0, else last row if d >= D_last, else
//   U_{i0} + s (U_{i1} - U_{i0}), s = (d - D_{i0}) / (D_{i1} - D_{i0}) on the segment in `segment`
//   (checked D_{i0} <= d < D_{i1}, searched by upper_bound where not);
//   u = dry ? +0 : (active ? u_wave : +0) + cs U, a = dry || !active ? +0 : a_wave.
[[gnu::target("avx2")]] std::size_t CompleteAvx2(const Vec3* p, std::size_t n, const WaveStateArrays& w,
                                                 const CurrentProfile& current, const Completion& k,
                                                 Vec3* u, Vec3* a, std::uint32_t* segment) {
  const double* D = current.depths_m().data();
  const double* UX = current.ux_m_s().data();
  const double* UY = current.uy_m_s().data();
  const std::size_t rows = current.depths_m().size();
  const __m256d zero = _mm256_setzero_pd(), one = _mm256_set1_pd(1.0), sign = _mm256_set1_pd(-0.0);
  const __m256d vzb = _mm256_set1_pd(k.z_b), vband = _mm256_set1_pd(k.band), vcs = _mm256_set1_pd(k.cs);
  const __m256d d_front = _mm256_set1_pd(D[0]), d_back = _mm256_set1_pd(D[rows - 1]);
  const __m256d ux_front = _mm256_set1_pd(UX[0]), uy_front = _mm256_set1_pd(UY[0]);
  const __m256d ux_back = _mm256_set1_pd(UX[rows - 1]), uy_back = _mm256_set1_pd(UY[rows - 1]);
  const __m128i i_one = _mm_set1_epi32(1), i_last = _mm_set1_epi32(static_cast<int>(rows - 1));
  const __m256d cs_uz = _mm256_mul_pd(vcs, zero);  // cs · U_z, U_z = 0.0
  std::size_t i = 0;
  for (; i + 4 <= n; i += 4) {
    const __m256d z = _mm256_set_pd(p[i + 3].z(), p[i + 2].z(), p[i + 1].z(), p[i].z());
    std::int32_t act4, known4;
    std::memcpy(&act4, w.active + i, 4);
    std::memcpy(&known4, w.eta_known + i, 4);
    const __m256i zi = _mm256_setzero_si256();
    const __m256d act = _mm256_castsi256_pd(
        _mm256_cmpgt_epi64(_mm256_cvtepu8_epi64(_mm_cvtsi32_si128(act4)), zi));
    const __m256d known = _mm256_and_pd(
        act, _mm256_castsi256_pd(_mm256_cmpgt_epi64(_mm256_cvtepu8_epi64(_mm_cvtsi32_si128(known4)), zi)));
    const __m256d eta = _mm256_and_pd(known, _mm256_loadu_pd(w.eta_m + i));
    const __m256d dry = _mm256_and_pd(known, _mm256_cmp_pd(z, eta, _CMP_GT_OQ));
    __m256d shift = zero;
    if (k.moving_reference) {
      __m256d weight = one;
      if (k.blend) {
        // std::clamp(v, 0, 1) = v < 0 ? 0 : (1 < v ? 1 : v)
        const __m256d v = _mm256_div_pd(_mm256_sub_pd(z, vzb), vband);
        const __m256d r = _mm256_blendv_pd(v, one, _mm256_cmp_pd(one, v, _CMP_LT_OQ));
        weight = _mm256_blendv_pd(r, zero, _mm256_cmp_pd(v, zero, _CMP_LT_OQ));
      }
      shift = _mm256_and_pd(known, _mm256_mul_pd(weight, eta));
    }
    const __m256d d = _mm256_xor_pd(_mm256_sub_pd(z, shift), sign);
    const __m256d front = _mm256_cmp_pd(d, d_front, _CMP_LE_OQ);
    const __m256d back = _mm256_cmp_pd(d, d_back, _CMP_GE_OQ);
    // The segment i1 of each interior lane (clamped into [1, rows - 1] so every load is in the table).
    alignas(16) std::uint32_t i1[4], i0[4];
    _mm_store_si128(reinterpret_cast<__m128i*>(i1),
                    _mm_min_epu32(_mm_max_epu32(_mm_loadu_si128(reinterpret_cast<const __m128i*>(segment + i)), i_one),
                                  i_last));
    bool uniform = i1[0] == i1[1] && i1[0] == i1[2] && i1[0] == i1[3];
    for (int l = 0; l < 4; ++l) i0[l] = i1[l] - 1;
    __m256d d0 = Table4(D, i0, uniform), d1 = Table4(D, i1, uniform);
    const __m256d in_segment = _mm256_and_pd(_mm256_cmp_pd(d0, d, _CMP_LE_OQ), _mm256_cmp_pd(d, d1, _CMP_LT_OQ));
    const int stale = _mm256_movemask_pd(_mm256_andnot_pd(_mm256_or_pd(_mm256_or_pd(front, back), in_segment),
                                                          _mm256_castsi256_pd(_mm256_cmpeq_epi64(zi, zi))));
    if (stale != 0) {
      alignas(32) double dl[4];
      _mm256_store_pd(dl, d);
      for (int l = 0; l < 4; ++l)
        if (stale & (1 << l)) {
          i1[l] = static_cast<std::uint32_t>(std::upper_bound(D, D + rows, dl[l]) - D);
          i0[l] = i1[l] - 1;
        }
      uniform = i1[0] == i1[1] && i1[0] == i1[2] && i1[0] == i1[3];
      d0 = Table4(D, i0, uniform);
      d1 = Table4(D, i1, uniform);
    }
    std::memcpy(segment + i, i1, sizeof i1);
    const __m256d s = _mm256_div_pd(_mm256_sub_pd(d, d0), _mm256_sub_pd(d1, d0));
    const __m256d ux0 = Table4(UX, i0, uniform), ux1 = Table4(UX, i1, uniform);
    const __m256d uy0 = Table4(UY, i0, uniform), uy1 = Table4(UY, i1, uniform);
    __m256d ux = _mm256_add_pd(ux0, _mm256_mul_pd(s, _mm256_sub_pd(ux1, ux0)));
    __m256d uy = _mm256_add_pd(uy0, _mm256_mul_pd(s, _mm256_sub_pd(uy1, uy0)));
    ux = _mm256_blendv_pd(_mm256_blendv_pd(ux, ux_back, back), ux_front, front);
    uy = _mm256_blendv_pd(_mm256_blendv_pd(uy, uy_back, back), uy_front, front);
    alignas(32) double uo[3][4], ao[3][4];
    const __m256d keep_u = dry;  // andnot(dry, x): x, or +0.0 where dry
    const __m256d wet_active = _mm256_andnot_pd(dry, act);
    _mm256_store_pd(uo[0], _mm256_andnot_pd(keep_u, _mm256_add_pd(_mm256_and_pd(act, _mm256_loadu_pd(w.u[0] + i)),
                                                                  _mm256_mul_pd(vcs, ux))));
    _mm256_store_pd(uo[1], _mm256_andnot_pd(keep_u, _mm256_add_pd(_mm256_and_pd(act, _mm256_loadu_pd(w.u[1] + i)),
                                                                  _mm256_mul_pd(vcs, uy))));
    _mm256_store_pd(uo[2], _mm256_andnot_pd(keep_u, _mm256_add_pd(_mm256_and_pd(act, _mm256_loadu_pd(w.u[2] + i)),
                                                                  cs_uz)));
    for (int c = 0; c < 3; ++c) _mm256_store_pd(ao[c], _mm256_and_pd(wet_active, _mm256_loadu_pd(w.a[c] + i)));
    for (int l = 0; l < 4; ++l) {
      u[i + l] = Vec3(uo[0][l], uo[1][l], uo[2][l]);
      a[i + l] = Vec3(ao[0][l], ao[1][l], ao[2][l]);
    }
  }
  return i;
}
#endif

}  // namespace

void Ocean::CompleteKinematicsArrays(std::span<const Vec3> p, const WaveStateArrays& w,
                                     FieldScale scale, std::span<Vec3> u, std::span<Vec3> a,
                                     std::span<std::uint32_t> segment) const {
  FPS_DEMAND(u.size() == p.size() && a.size() == p.size() && segment.size() == p.size(),
             "p=" << p.size() << " u=" << u.size() << " a=" << a.size() << " segment=" << segment.size());
  // CompleteKinematics and CurrentAt with the loop invariants hoisted.
  const double z_b = waves_.WaveZoneBottom(scale.waves);
  const double band = kCurrentBlendFraction * std::abs(z_b);
  const Completion k{z_b, band, scale.current, std::isfinite(z_b) && band > 0.0,
                     current_reference_ == CurrentReference::kInstantaneousSurface};
  std::size_t begin = 0;
#ifdef FPS_HAVE_X86_VARIANTS
  if (ActiveVectorIsa() != VectorIsa::kBaseline && current_.depths_m().size() >= 2)
    begin = CompleteAvx2(p.data(), p.size(), w, current_, k, u.data(), a.data(), segment.data());
#endif
  const double cs = k.cs;
  for (std::size_t i = begin; i < p.size(); ++i) {
    const double z = p[i].z();
    if (w.active[i] == 0) {
      // WaveState{+0, +0, 0, eta_known = false}: wet, shift 0, u = (+0) + cs U, a = +0.
      const Vec3 c = current_.Velocity(z - 0.0, &segment[i]);
      u[i] = Vec3(0.0 + cs * c.x(), 0.0 + cs * c.y(), 0.0 + cs * c.z());
      a[i].setZero();
      continue;
    }
    const bool eta_known = w.eta_known[i] != 0;
    const double eta_m = eta_known ? w.eta_m[i] : 0.0;
    if (eta_known && z > eta_m) {  // dry
      u[i].setZero();
      a[i].setZero();
      continue;
    }
    double shift = 0.0;
    if (k.moving_reference && eta_known) {
      const double weight = k.blend ? std::clamp((z - z_b) / band, 0.0, 1.0) : 1.0;
      shift = weight * eta_m;
    }
    const Vec3 c = current_.Velocity(z - shift, &segment[i]);
    u[i] = Vec3(w.u[0][i] + cs * c.x(), w.u[1][i] + cs * c.y(), w.u[2][i] + cs * c.z());
    a[i] = Vec3(w.a[0][i], w.a[1][i], w.a[2][i]);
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
