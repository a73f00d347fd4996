// Every loop here is compiled without -ftrapping-math's assumption that a floating-point operation
// may trap (the project never unmasks FP exceptions: no feenableexcept anywhere). GCC otherwise
// sinks each lane's e^x polynomial and the e^{-2kh}/sq division under their selects and may not
// execute them speculatively, so the AVX2 and SSE2 variants of the depth loops stayed scalar (one
// vdivsd and one scalar e^x per component; AVX-512F masked them). This changes no value: the same
// IEEE-754 operations, rounding and order (-ffp-contract=off still holds); only exception flags of
// discarded lanes, which nothing reads.
#pragma GCC optimize("no-trapping-math")
#include "engine/environment/airy_kernels.h"

#include <algorithm>
#include <atomic>

#include "engine/core/fast_exp.h"
#include "engine/core/fast_sincos.h"

namespace fps::engine {

namespace {

constexpr std::size_t kL = kAiryLanes;

// Once 2k(z+h) exceeds 54 ln 2 = 37.43, e^{-2k(z+h)} <= 2^-54 and 1 ± it rounds to exactly 1 (as in
// airy_waves.cc).
constexpr double kNegligibleExponent = 37.5;

// The depth loops' split: the first multiple of kL from which every lane j < m has
// x2 = 2 k_j (z'+h) >= kNegligibleExponent, or is padding. There the general form's
// em = -1, so C = ekz (2 + em) = ekz · 1 and S = ekz (-em) = ekz · 1 are ekz exactly, and the
// tail's loop takes C = S = ekz without the division e^{-2kh} / e^{2kz'} and its select (the same
// doubles, so the same bits). The components are sorted by k (soa.sorted_count) and fl(fl(2 k) ζ)
// is nondecreasing in k for ζ >= 0, so a bisection finds the first such component; padding lanes
// (k = 0, e^{-2kh} = 0, 1/(1 - e^{-2kh}) = 1) give e^{0} = 1, em = 0/1 - 1 = -1 in the general
// form too. In the case-study sea at z' = -50 m only k < 37.5/3500 = 0.011 rad/m (periods above
// ≈ 19 s) need the general form. Returns m (no split) when the order is unknown (sorted_count 0).
inline std::size_t NegligibleTailFrom(const AirySoa& soa, std::size_t m, double zeta) {
  const std::size_t n = std::min(m, soa.sorted_count);
  if (n == 0 || !(zeta >= 0.0)) return m;
  const double* k = soa.k.data();
  std::size_t lo = 0, hi = n;  // the first j < n with x2 >= kNegligibleExponent, else n
  while (lo < hi) {
    const std::size_t mid = lo + (hi - lo) / 2;
    if (2.0 * k[mid] * zeta >= kNegligibleExponent) {
      hi = mid;
    } else {
      lo = mid + 1;
    }
  }
  // lo == n < m: lanes n.. are padding (n = sorted_count, the real components); lo == n == m: none.
  if (lo == n && n == m) return m;
  return std::min(m, (lo + kL - 1) / kL * kL);
}

// The loop bodies, inlined into one function per instruction set below.
// kRate: also Σ a ω sin θ into *rate (AiryPhasesElevationAndRate), its lane partials with the same
// operations in the same order as AiryElevationRate's, so the bits are those of the two-call path;
// here on the variant's vector width (AiryElevationRate is compiled for the baseline only).
template <bool kRate>
[[gnu::always_inline]] inline double PhasesBody(const AirySoa& soa, double x, double y, double t,
                                                double* __restrict cos_out, double* __restrict sin_out,
                                                double* rate) {
  const std::size_t m = soa.count;
  const double* __restrict kx = soa.kx.data();
  const double* __restrict ky = soa.ky.data();
  const double* __restrict om = soa.omega.data();
  const double* __restrict ph = soa.phase.data();
  const double* __restrict amp = soa.amp.data();
  for (std::size_t j = 0; j < m; ++j) {
    const double theta = kx[j] * x + ky[j] * y - om[j] * t + ph[j];
    double s, c;
    FastSinCos(theta, &s, &c);
    cos_out[j] = c;
    sin_out[j] = s;
  }
  double acc[kL] = {};
  for (std::size_t j0 = 0; j0 < m; j0 += kL)
    for (std::size_t l = 0; l < kL; ++l) acc[l] += amp[j0 + l] * cos_out[j0 + l];
  if constexpr (kRate) {
    // A loop of its own: with both sums in one, GCC's AVX2 variant took 1 565 more instructions per
    // 200-component call (callgrind) than the two loops.
    const double* __restrict a1 = soa.a_omega.data();
    double acc_r[kL] = {};
    for (std::size_t j0 = 0; j0 < m; j0 += kL)
      for (std::size_t l = 0; l < kL; ++l) acc_r[l] += a1[j0 + l] * sin_out[j0 + l];
    double r = 0.0;
    for (std::size_t l = 0; l < kL; ++l) r += acc_r[l];
    *rate = r;
  }
  double eta = 0.0;
  for (std::size_t l = 0; l < kL; ++l) eta += acc[l];
  return eta;
}

// kAlongX (soa.along_x): the horizontal products without the direction's factor 1 and no y sums,
// whose outputs are +0 (AirySoa::along_x: the same doubles as the general form).
template <bool kAlongX>
[[gnu::always_inline]] inline void DepthBodyOf(const AirySoa& soa, std::size_t m,
                                               const double* __restrict cs, const double* __restrict sn,
                                               double ze, double zeta, double* __restrict scratch,
                                               double out[6]) {
  const double* __restrict k = soa.k.data();
  const double* __restrict inv = soa.inv_one_minus_e2kh.data();
  const double* __restrict e2 = soa.e_minus_2kh.data();
  const double* __restrict a1 = soa.a_omega.data();
  const double* __restrict a2 = soa.a_omega2.data();
  double* __restrict uh = scratch;          // a ω C cos θ
  double* __restrict ah = scratch + m;      // a ω² C sin θ
  double* __restrict uw = scratch + 2 * m;  // a ω S sin θ
  double* __restrict aw = scratch + 3 * m;  // a ω² S cos θ
  const std::size_t tail = NegligibleTailFrom(soa, m, zeta);
  for (std::size_t j = 0; j < tail; ++j) {
    const double e_kz = FastExpNonPositive(k[j] * ze);
    const double ekz = e_kz * inv[j];
    const double x2 = 2.0 * k[j] * zeta;
    const double sq = e_kz * e_kz;
    // e^{-x2} - 1 = e^{-2kh} / e^{2kz'} - 1; -1 where negligible (or where e^{2kz'} underflows).
    const double em = (x2 < kNegligibleExponent && sq > 0.0) ? e2[j] / sq - 1.0 : -1.0;
    const double C = ekz * (2.0 + em);
    const double S = ekz * (-em);
    uh[j] = a1[j] * C * cs[j];
    ah[j] = a2[j] * C * sn[j];
    uw[j] = a1[j] * S * sn[j];
    aw[j] = a2[j] * S * cs[j];
  }
  for (std::size_t j = tail; j < m; ++j) {  // C = S = ekz (NegligibleTailFrom)
    const double C = FastExpNonPositive(k[j] * ze) * inv[j];
    uh[j] = a1[j] * C * cs[j];
    ah[j] = a2[j] * C * sn[j];
    uw[j] = a1[j] * C * sn[j];
    aw[j] = a2[j] * C * cs[j];
  }
  const double* __restrict cd = soa.cos_dir.data();
  const double* __restrict sd = soa.sin_dir.data();
  double ux[kL] = {}, uy[kL] = {}, w[kL] = {}, ax[kL] = {}, ay[kL] = {}, az[kL] = {};
  for (std::size_t j0 = 0; j0 < m; j0 += kL) {
    for (std::size_t l = 0; l < kL; ++l) {
      const std::size_t j = j0 + l;
      if constexpr (kAlongX) {
        ux[l] += uh[j];
        ax[l] += ah[j];
      } else {
        ux[l] += uh[j] * cd[j];
        uy[l] += uh[j] * sd[j];
        ax[l] += ah[j] * cd[j];
        ay[l] += ah[j] * sd[j];
      }
      w[l] += uw[j];
      az[l] -= aw[j];
    }
  }
  for (int q = 0; q < 6; ++q) out[q] = 0.0;
  for (std::size_t l = 0; l < kL; ++l) {
    out[0] += ux[l];
    out[1] += uy[l];
    out[2] += w[l];
    out[3] += ax[l];
    out[4] += ay[l];
    out[5] += az[l];
  }
}

[[gnu::always_inline]] inline void DepthBody(const AirySoa& soa, std::size_t m, const double* cs, const double* sn,
                                             double ze, double zeta, double* scratch, double out[6]) {
  if (soa.along_x) {
    DepthBodyOf<true>(soa, m, cs, sn, ze, zeta, scratch, out);
  } else {
    DepthBodyOf<false>(soa, m, cs, sn, ze, zeta, scratch, out);
  }
}

template <bool kAlongX>
[[gnu::always_inline]] inline void DepthRateBodyOf(const AirySoa& soa, std::size_t m,
                                                   const double* __restrict cs,
                                                   const double* __restrict sn, double ze, double zeta,
                                                   double zdot, double* __restrict scratch,
                                                   double out[12]) {
  const double* __restrict k = soa.k.data();
  const double* __restrict inv = soa.inv_one_minus_e2kh.data();
  const double* __restrict e2 = soa.e_minus_2kh.data();
  const double* __restrict a1 = soa.a_omega.data();
  const double* __restrict a2 = soa.a_omega2.data();
  const double* __restrict a3v = soa.a_omega3.data();
  double* __restrict cc = scratch;      // C
  double* __restrict ss = scratch + m;  // S
  const std::size_t tail = NegligibleTailFrom(soa, m, zeta);
  for (std::size_t j = 0; j < tail; ++j) {  // C and S exactly as DepthBody
    const double e_kz = FastExpNonPositive(k[j] * ze);
    const double ekz = e_kz * inv[j];
    const double x2 = 2.0 * k[j] * zeta;
    const double sq = e_kz * e_kz;
    const double em = (x2 < kNegligibleExponent && sq > 0.0) ? e2[j] / sq - 1.0 : -1.0;
    cc[j] = ekz * (2.0 + em);
    ss[j] = ekz * (-em);
  }
  for (std::size_t j = tail; j < m; ++j) {  // C = S = ekz (NegligibleTailFrom)
    const double ekz = FastExpNonPositive(k[j] * ze) * inv[j];
    cc[j] = ekz;
    ss[j] = ekz;
  }
  const double* __restrict cd = soa.cos_dir.data();
  const double* __restrict sd = soa.sin_dir.data();
  // The products of the header's table, summed at once into lane partial sums kept in separate
  // arrays (so that they stay in vector registers); horizontal ones times the direction.
  double s0[kL] = {}, s1[kL] = {}, s2[kL] = {}, s3[kL] = {}, s4[kL] = {}, s5[kL] = {};
  double s6[kL] = {}, s7[kL] = {}, s8[kL] = {}, s9[kL] = {}, s10[kL] = {}, s11[kL] = {};
  for (std::size_t j0 = 0; j0 < m; j0 += kL) {
    for (std::size_t l = 0; l < kL; ++l) {
      const std::size_t j = j0 + l;
      const double C = cc[j], S = ss[j];
      const double c = cs[j], s = sn[j];
      const double a3 = a3v[j];  // a ω³, the product a2[j] * om[j] once (BuildSoa), same bits
      const double kzd = zdot * k[j];   // ż' k
      const double uh = a1[j] * C * c, ah = a2[j] * C * s;
      const double uw = a1[j] * S * s, aw = -(a2[j] * S * c);
      const double duh = ah + kzd * (a1[j] * S * c);
      const double duw = aw + kzd * (a1[j] * C * s);
      const double dah = kzd * (a2[j] * S * s) - a3 * C * c;
      const double daw = -(a3 * S * s) - kzd * (a2[j] * C * c);
      if constexpr (kAlongX) {
        s0[l] += uh;
        s3[l] += ah;
        s6[l] += duh;
        s9[l] += dah;
      } else {
        s0[l] += uh * cd[j];
        s1[l] += uh * sd[j];
        s3[l] += ah * cd[j];
        s4[l] += ah * sd[j];
        s6[l] += duh * cd[j];
        s7[l] += duh * sd[j];
        s9[l] += dah * cd[j];
        s10[l] += dah * sd[j];
      }
      s2[l] += uw;
      s5[l] += aw;
      s8[l] += duw;
      s11[l] += daw;
    }
  }
  const double* acc[12] = {s0, s1, s2, s3, s4, s5, s6, s7, s8, s9, s10, s11};
  for (int q = 0; q < 12; ++q) {
    out[q] = 0.0;
    if (kAlongX && q % 3 == 1) continue;  // the y sums: +0
    for (std::size_t l = 0; l < kL; ++l) out[q] += acc[q][l];
  }
}

[[gnu::always_inline]] inline void DepthRateBody(const AirySoa& soa, std::size_t m, const double* cs,
                                                 const double* sn, double ze, double zeta, double zdot,
                                                 double* scratch, double out[12]) {
  if (soa.along_x) {
    DepthRateBodyOf<true>(soa, m, cs, sn, ze, zeta, zdot, scratch, out);
  } else {
    DepthRateBodyOf<false>(soa, m, cs, sn, ze, zeta, zdot, scratch, out);
  }
}

double PhasesBaseline(const AirySoa& s, double x, double y, double t, double* c, double* n) {
  return PhasesBody<false>(s, x, y, t, c, n, nullptr);
}
double PhasesRateBaseline(const AirySoa& s, double x, double y, double t, double* c, double* n,
                          double* r) {
  return PhasesBody<true>(s, x, y, t, c, n, r);
}
void DepthBaseline(const AirySoa& s, std::size_t m, const double* c, const double* n, double ze,
                   double zeta, double* w, double* o) {
  DepthBody(s, m, c, n, ze, zeta, w, o);
}

void DepthRateBaseline(const AirySoa& s, std::size_t m, const double* c, const double* n, double ze,
                       double zeta, double zd, double* w, double* o) {
  DepthRateBody(s, m, c, n, ze, zeta, zd, w, o);
}

#if defined(__x86_64__) && defined(__GNUC__)
#define FPS_HAVE_X86_VARIANTS 1
[[gnu::target("avx2")]] void DepthRateAvx2(const AirySoa& s, std::size_t m, const double* c,
                                           const double* n, double ze, double zeta, double zd,
                                           double* w, double* o) {
  DepthRateBody(s, m, c, n, ze, zeta, zd, w, o);
}
[[gnu::target("avx512f")]] void DepthRateAvx512(const AirySoa& s, std::size_t m, const double* c,
                                                const double* n, double ze, double zeta, double zd,
                                                double* w, double* o) {
  DepthRateBody(s, m, c, n, ze, zeta, zd, w, o);
}
[[gnu::target("avx2")]] double PhasesAvx2(const AirySoa& s, double x, double y, double t, double* c,
                                          double* n) {
  return PhasesBody<false>(s, x, y, t, c, n, nullptr);
}
[[gnu::target("avx2")]] double PhasesRateAvx2(const AirySoa& s, double x, double y, double t,
                                              double* c, double* n, double* r) {
  return PhasesBody<true>(s, x, y, t, c, n, r);
}
[[gnu::target("avx2")]] void DepthAvx2(const AirySoa& s, std::size_t m, const double* c,
                                       const double* n, double ze, double zeta, double* w, double* o) {
  DepthBody(s, m, c, n, ze, zeta, w, o);
}
[[gnu::target("avx512f")]] double PhasesAvx512(const AirySoa& s, double x, double y, double t,
                                               double* c, double* n) {
  return PhasesBody<false>(s, x, y, t, c, n, nullptr);
}
[[gnu::target("avx512f")]] double PhasesRateAvx512(const AirySoa& s, double x, double y, double t,
                                                   double* c, double* n, double* r) {
  return PhasesBody<true>(s, x, y, t, c, n, r);
}
[[gnu::target("avx512f")]] void DepthAvx512(const AirySoa& s, std::size_t m, const double* c,
                                            const double* n, double ze, double zeta, double* w,
                                            double* o) {
  DepthBody(s, m, c, n, ze, zeta, w, o);
}
#endif

VectorIsa BestIsa() {
#ifdef FPS_HAVE_X86_VARIANTS
  __builtin_cpu_init();  // this runs in a static initialiser
  if (__builtin_cpu_supports("avx512f")) return VectorIsa::kAvx512;
  if (__builtin_cpu_supports("avx2")) return VectorIsa::kAvx2;
#endif
  return VectorIsa::kBaseline;
}

}  // namespace

namespace airy_detail {
std::atomic<int> g_active_isa{static_cast<int>(BestIsa())};
}  // namespace airy_detail

bool VectorIsaSupported(VectorIsa isa) {
  switch (isa) {
    case VectorIsa::kBaseline:
      return true;
#ifdef FPS_HAVE_X86_VARIANTS
    case VectorIsa::kAvx2:
      return __builtin_cpu_supports("avx2");
    case VectorIsa::kAvx512:
      return __builtin_cpu_supports("avx512f");
#else
    default:
      return false;
#endif
  }
  return false;
}

bool SetVectorIsa(VectorIsa isa) {
  if (!VectorIsaSupported(isa)) return false;
  airy_detail::g_active_isa.store(static_cast<int>(isa), std::memory_order_relaxed);
  return true;
}

const char* VectorIsaName(VectorIsa isa) {
  switch (isa) {
    case VectorIsa::kBaseline:
      return "baseline";
    case VectorIsa::kAvx2:
      return "avx2";
    case VectorIsa::kAvx512:
      return "avx512f";
  }
  return "?";
}

double AiryPhasesAndElevation(const AirySoa& soa, double x, double y, double t, double* cos_out,
                              double* sin_out) {
#ifdef FPS_HAVE_X86_VARIANTS
  switch (ActiveVectorIsa()) {
    case VectorIsa::kAvx512:
      return PhasesAvx512(soa, x, y, t, cos_out, sin_out);
    case VectorIsa::kAvx2:
      return PhasesAvx2(soa, x, y, t, cos_out, sin_out);
    case VectorIsa::kBaseline:
      break;
  }
#endif
  return PhasesBaseline(soa, x, y, t, cos_out, sin_out);
}

void AiryDepthSums(const AirySoa& soa, std::size_t m, const double* cos_th, const double* sin_th,
                   double ze, double zeta, double* scratch, double out[6]) {
#ifdef FPS_HAVE_X86_VARIANTS
  switch (ActiveVectorIsa()) {
    case VectorIsa::kAvx512:
      return DepthAvx512(soa, m, cos_th, sin_th, ze, zeta, scratch, out);
    case VectorIsa::kAvx2:
      return DepthAvx2(soa, m, cos_th, sin_th, ze, zeta, scratch, out);
    case VectorIsa::kBaseline:
      break;
  }
#endif
  DepthBaseline(soa, m, cos_th, sin_th, ze, zeta, scratch, out);
}

double AiryPhasesElevationAndRate(const AirySoa& soa, double x, double y, double t, double* cos_out,
                                  double* sin_out, double* rate_out) {
#ifdef FPS_HAVE_X86_VARIANTS
  switch (ActiveVectorIsa()) {
    case VectorIsa::kAvx512:
      return PhasesRateAvx512(soa, x, y, t, cos_out, sin_out, rate_out);
    case VectorIsa::kAvx2:
      return PhasesRateAvx2(soa, x, y, t, cos_out, sin_out, rate_out);
    case VectorIsa::kBaseline:
      break;
  }
#endif
  return PhasesRateBaseline(soa, x, y, t, cos_out, sin_out, rate_out);
}

double AiryElevationRate(const AirySoa& soa, const double* sin_th) {
  const double* a1 = soa.a_omega.data();
  double acc[kL] = {};
  for (std::size_t j0 = 0; j0 < soa.count; j0 += kL)
    for (std::size_t l = 0; l < kL; ++l) acc[l] += a1[j0 + l] * sin_th[j0 + l];
  double r = 0.0;
  for (std::size_t l = 0; l < kL; ++l) r += acc[l];
  return r;
}

void AiryDepthRateSums(const AirySoa& soa, std::size_t m, const double* cos_th, const double* sin_th,
                       double ze, double zeta, double zdot, double* scratch, double out[12]) {
#ifdef FPS_HAVE_X86_VARIANTS
  switch (ActiveVectorIsa()) {
    case VectorIsa::kAvx512:
      return DepthRateAvx512(soa, m, cos_th, sin_th, ze, zeta, zdot, scratch, out);
    case VectorIsa::kAvx2:
      return DepthRateAvx2(soa, m, cos_th, sin_th, ze, zeta, zdot, scratch, out);
    case VectorIsa::kBaseline:
      break;
  }
#endif
  DepthRateBaseline(soa, m, cos_th, sin_th, ze, zeta, zdot, scratch, out);
}

}  // namespace fps::engine
