// The grid-sampling kernels of engine/environment/airy_kernels.h (AiryWaves::SampleAt's passes)
// against scalar references written here from the header's formulas, with the operations in the
// order the session-start kernels did them (a ω³ formed per component and point as a ω² · ω, the
// C/S loop and the sums' loop separate, the elevation and its rate summed in two calls). Session 21
// (docs/performance.md §29) fused the elevation rate into the phases' kernel, moved a ω² · ω to
// BuildSoa, split the depth loops where e^{-2k(z'+h)} is negligible (C = S = e^{kz'}/(1 - e^{-2kh})
// without the division) and compiled the file without -ftrapping-math (which lets the AVX2/SSE2
// depth loops vectorise): all of that claims the same bits, so every comparison here is exact, on
// every instruction set the machine runs, with the split taken and not.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <vector>

#include "engine/core/fast_exp.h"
#include "engine/core/fast_sincos.h"
#include "engine/environment/airy_kernels.h"
#include "engine/environment/airy_waves.h"
#include "engine/environment/sea_state.h"

namespace fps::engine {
namespace {

constexpr double kDepth_m = 1800.0;
constexpr std::size_t kL = kAiryLanes;

// The case study's sea (JONSWAP Hs 7.16 m, Tp 14.78 s, γ 2, 200 components: 25 whole vectors) and,
// for the padding, a 13-component one (3 zero lanes of padding).
AiryWaves Sea(int components) {
  EnvironmentSpec env;
  env.depth_m = kDepth_m;
  env.gravity_m_s2 = 9.81;
  env.stretching = Stretching::kWheeler;
  SeaStateSpec sea;
  sea.type = SpectrumType::kJonswap;
  sea.Hs_m = 7.16;
  sea.Tp_s = 14.78;
  sea.gamma = 2.0;
  sea.components = components;
  sea.seed = 2012;
  env.spectra.push_back(sea);
  return AiryWaves(env.depth_m, env.gravity_m_s2, EnvironmentWaveComponents(env), env.stretching, 1e-6);
}

// AiryWaves::BuildSoa's arrays, rebuilt from the public components (padding as there).
AirySoa Soa(const AiryWaves& w) {
  const auto comps = w.components();
  const std::size_t n = comps.size(), m = (n + kL - 1) / kL * kL;
  AirySoa s;
  s.count = m;
  auto fill = [&](std::vector<double>& v, auto get, double pad) {
    v.assign(m, pad);
    for (std::size_t j = 0; j < n; ++j) v[j] = get(comps[j]);
  };
  fill(s.kx, [](const AiryComponent& c) { return c.kx_rad_m; }, 0.0);
  fill(s.ky, [](const AiryComponent& c) { return c.ky_rad_m; }, 0.0);
  fill(s.omega, [](const AiryComponent& c) { return c.omega_rad_s; }, 0.0);
  fill(s.phase, [](const AiryComponent& c) { return c.phase_rad; }, 0.0);
  fill(s.amp, [](const AiryComponent& c) { return c.amplitude_m; }, 0.0);
  fill(s.a_omega, [](const AiryComponent& c) { return c.a_omega; }, 0.0);
  fill(s.a_omega2, [](const AiryComponent& c) { return c.a_omega2; }, 0.0);
  fill(s.a_omega3, [](const AiryComponent& c) { return c.a_omega2 * c.omega_rad_s; }, 0.0);
  fill(s.k, [](const AiryComponent& c) { return c.k_rad_m; }, 0.0);
  fill(s.inv_one_minus_e2kh, [](const AiryComponent& c) { return c.inv_one_minus_e2kh; }, 1.0);
  fill(s.e_minus_2kh, [](const AiryComponent& c) { return c.e_minus_2kh; }, 0.0);
  fill(s.coth_kh, [](const AiryComponent& c) { return c.coth_kh; }, 1.0);
  fill(s.cos_dir, [](const AiryComponent& c) { return c.cos_dir; }, 1.0);
  fill(s.sin_dir, [](const AiryComponent& c) { return c.sin_dir; }, 0.0);
  s.sorted_count = std::is_sorted(s.k.begin(), s.k.begin() + static_cast<std::ptrdiff_t>(n)) ? n : 0;
  return s;
}

// Scalar reference of the phases, the elevation and its rate (lane partials j % 8, added 0..7).
void RefPhases(const AirySoa& s, double x, double y, double t, std::vector<double>* c,
               std::vector<double>* sn, double* eta, double* rate) {
  double pe[kL] = {}, pr[kL] = {};
  for (std::size_t j = 0; j < s.count; ++j) {
    FastSinCos(s.kx[j] * x + s.ky[j] * y - s.omega[j] * t + s.phase[j], &(*sn)[j], &(*c)[j]);
    pe[j % kL] += s.amp[j] * (*c)[j];
    pr[j % kL] += s.a_omega[j] * (*sn)[j];
  }
  *eta = *rate = 0.0;
  for (std::size_t l = 0; l < kL; ++l) {
    *eta += pe[l];
    *rate += pr[l];
  }
}

// Scalar reference of AiryDepthRateSums (the header's table). a3_of(j): how a ω³ is formed.
template <class A3>
void RefDepthRate(const AirySoa& s, std::size_t m, const double* cs, const double* sn, double ze,
                  double zeta, double zdot, A3 a3_of, double out[12]) {
  double p[12][kL] = {};
  for (std::size_t j = 0; j < m; ++j) {
    const double e_kz = FastExpNonPositive(s.k[j] * ze);
    const double ekz = e_kz * s.inv_one_minus_e2kh[j];
    const double x2 = 2.0 * s.k[j] * zeta;
    const double sq = e_kz * e_kz;
    const double em = (x2 < 37.5 && sq > 0.0) ? s.e_minus_2kh[j] / sq - 1.0 : -1.0;
    const double C = ekz * (2.0 + em), S = ekz * (-em);
    const double c = cs[j], sv = sn[j], a1 = s.a_omega[j], a2 = s.a_omega2[j], a3 = a3_of(j);
    const double kzd = zdot * s.k[j];
    const double uh = a1 * C * c, ah = a2 * C * sv, uw = a1 * S * sv, aw = -(a2 * S * c);
    const double duh = ah + kzd * (a1 * S * c), duw = aw + kzd * (a1 * C * sv);
    const double dah = kzd * (a2 * S * sv) - a3 * C * c;
    const double daw = -(a3 * S * sv) - kzd * (a2 * C * c);
    const double v[12] = {uh * s.cos_dir[j], uh * s.sin_dir[j], uw, ah * s.cos_dir[j], ah * s.sin_dir[j], aw,
                          duh * s.cos_dir[j], duh * s.sin_dir[j], duw, dah * s.cos_dir[j], dah * s.sin_dir[j], daw};
    for (int q = 0; q < 12; ++q) p[q][j % kL] += v[q];
  }
  for (int q = 0; q < 12; ++q) {
    out[q] = 0.0;
    for (std::size_t l = 0; l < kL; ++l) out[q] += p[q][l];
  }
}

// Scalar reference of AiryDepthSums.
void RefDepth(const AirySoa& s, std::size_t m, const double* cs, const double* sn, double ze, double zeta,
              double out[6]) {
  double p[6][kL] = {};
  for (std::size_t j = 0; j < m; ++j) {
    const double e_kz = FastExpNonPositive(s.k[j] * ze);
    const double ekz = e_kz * s.inv_one_minus_e2kh[j];
    const double x2 = 2.0 * s.k[j] * zeta;
    const double sq = e_kz * e_kz;
    const double em = (x2 < 37.5 && sq > 0.0) ? s.e_minus_2kh[j] / sq - 1.0 : -1.0;
    const double C = ekz * (2.0 + em), S = ekz * (-em);
    const double uh = s.a_omega[j] * C * cs[j], ah = s.a_omega2[j] * C * sn[j];
    const double v[6] = {uh * s.cos_dir[j], uh * s.sin_dir[j], s.a_omega[j] * S * sn[j], ah * s.cos_dir[j],
                         ah * s.sin_dir[j], -(s.a_omega2[j] * S * cs[j])};
    for (int q = 0; q < 6; ++q) p[q][j % kL] += v[q];
  }
  for (int q = 0; q < 6; ++q) {
    out[q] = 0.0;
    for (std::size_t l = 0; l < kL; ++l) out[q] += p[q][l];
  }
}

bool Same(double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }

struct Point {
  double x, y, t, ze, zdot;
};

// Points from the surface to the seabed: the case study's node depths, one near the seabed
// (x2 < 1), deep ones where every e^{-2k(z'+h)} term is negligible (x2 >= 37.5) and, at the seabed
// of the 1800 m sea, k z' < -708 for the short components (e^{kz'} flushed to 0: sq = 0, the
// quotient discarded), with Wheeler's ż' of either sign and zero.
std::vector<Point> Points() {
  std::vector<Point> pts;
  const double zes[] = {0.0, -0.3, -7.5, -27.0, -61.0, -140.0, -333.0, -780.0, -1415.0, -1799.2, -1800.0};
  int i = 0;
  for (double ze : zes) {
    for (double zdot : {0.0, 0.37, -1.9}) {
      pts.push_back({41.0 * i - 900.0, 13.0 * i - 120.0, 3.0 + 17.31 * i, ze, zdot});
      ++i;
    }
  }
  return pts;
}

TEST(AirySampleKernels, PhasesWithRateAreTheTwoCallPathAndTheReferenceBitForBit) {
  int isas = 0;
  const VectorIsa best = ActiveVectorIsa();
  for (int comps : {200, 13}) {
    const AiryWaves w = Sea(comps);
    const AirySoa s = Soa(w);
    ASSERT_EQ(s.count, w.padded_components());
    std::vector<double> c1(s.count), s1(s.count), c2(s.count), s2(s.count), cr(s.count), sr(s.count);
    for (VectorIsa isa : {VectorIsa::kBaseline, VectorIsa::kAvx2, VectorIsa::kAvx512}) {
      if (!SetVectorIsa(isa)) continue;
      ++isas;
      int differing = 0;
      for (const Point& p : Points()) {
        double rate = -1.0, eta_r, rate_r;
        const double eta = AiryPhasesElevationAndRate(s, p.x, p.y, p.t, c1.data(), s1.data(), &rate);
        const double eta2 = AiryPhasesAndElevation(s, p.x, p.y, p.t, c2.data(), s2.data());
        const double rate2 = AiryElevationRate(s, s2.data());
        RefPhases(s, p.x, p.y, p.t, &cr, &sr, &eta_r, &rate_r);
        differing += !Same(eta, eta2) + !Same(rate, rate2) + !Same(eta, eta_r) + !Same(rate, rate_r);
        for (std::size_t j = 0; j < s.count; ++j)
          differing += !Same(c1[j], cr[j]) + !Same(s1[j], sr[j]) + !Same(c2[j], cr[j]) + !Same(s2[j], sr[j]);
      }
      EXPECT_EQ(differing, 0) << VectorIsaName(isa) << " " << comps << " components";
    }
  }
  SetVectorIsa(best);
  std::printf("%d (sea, instruction set) pairs compared\n", isas);
  EXPECT_GE(isas, 2);
}

TEST(AirySampleKernels, DepthSumsAreTheReferenceBitForBitOnEveryInstructionSet) {
  const VectorIsa best = ActiveVectorIsa();
  int isas = 0, a3_order_differs = 0;
  for (int comps : {200, 13}) {
    const AiryWaves w = Sea(comps);
    AirySoa s = Soa(w);
    ASSERT_EQ(s.sorted_count, w.components().size());  // AiryWaves sorts by k: the split is taken
    std::vector<double> cs(s.count), sn(s.count), scratch(4 * s.count);
    for (int split = 1; split >= 0; --split)
    for (VectorIsa isa : {VectorIsa::kBaseline, VectorIsa::kAvx2, VectorIsa::kAvx512}) {
      // split 0: the order unknown, every lane by the general form (the loops unsplit).
      s.sorted_count = split ? w.components().size() : 0;
      if (!SetVectorIsa(isa)) continue;
      ++isas;
      int differing = 0, underflowed = 0, negligible = 0;
      for (const Point& p : Points()) {
        AiryPhasesAndElevation(s, p.x, p.y, p.t, cs.data(), sn.data());
        const double zeta = p.ze + kDepth_m;
        // Every component, and the active ones rounded up to whole vectors (as SampleAt passes them).
        const std::size_t active = w.ActiveComponents(p.ze);
        for (std::size_t m : {s.count, (active + kL - 1) / kL * kL}) {
          double got[12], ref[12], alt[12], got6[6], ref6[6];
          AiryDepthRateSums(s, m, cs.data(), sn.data(), p.ze, zeta, p.zdot, scratch.data(), got);
          RefDepthRate(s, m, cs.data(), sn.data(), p.ze, zeta, p.zdot,
                       [&](std::size_t j) { return s.a_omega2[j] * s.omega[j]; }, ref);
          AiryDepthSums(s, m, cs.data(), sn.data(), p.ze, zeta, scratch.data(), got6);
          RefDepth(s, m, cs.data(), sn.data(), p.ze, zeta, ref6);
          for (int q = 0; q < 12; ++q) differing += !Same(got[q], ref[q]);
          for (int q = 0; q < 6; ++q) differing += !Same(got6[q], ref6[q]);
          if (p.zdot == 0.0)  // the header's promise: du/dt = a bit for bit without z' motion
            for (int q = 0; q < 3; ++q) differing += !Same(got[6 + q], got[3 + q]);
          // The comparison can tell one rounding apart: a ω³ formed as (a ω) ω² moves some sums.
          RefDepthRate(s, m, cs.data(), sn.data(), p.ze, zeta, p.zdot,
                       [&](std::size_t j) { return s.a_omega[j] * (s.omega[j] * s.omega[j]); }, alt);
          for (int q = 9; q < 12; ++q) a3_order_differs += !Same(alt[q], ref[q]);
          for (std::size_t j = 0; j < m; ++j) {
            underflowed += s.k[j] * p.ze < -708.0;
            negligible += 2.0 * s.k[j] * zeta >= 37.5;
          }
        }
      }
      EXPECT_EQ(differing, 0) << VectorIsaName(isa) << " " << comps << " components, split " << split;
      if (comps == 200) {  // the points reach both special branches of the depth loop
        EXPECT_GT(underflowed, 0);
        EXPECT_GT(negligible, 0);
      }
    }
  }
  SetVectorIsa(best);
  std::printf("%d (sea, instruction set) pairs; a omega^3 rounding order moved %d sums\n", isas,
              a3_order_differs);
  EXPECT_GE(isas, 2);
  EXPECT_GT(a3_order_differs, 0);
}

TEST(AirySampleKernels, SampleAtIsTheSameOnEveryInstructionSet) {
  // The whole sample (Wheeler, with a ramp rate) through AiryWaves::SampleAt, which now takes the
  // fused phases-and-rate kernel and BuildSoa's a ω³: variants against each other.
  const AiryWaves w = Sea(200);
  std::vector<double> storage(AiryWaves::kRateWorkspacePerComponent * w.padded_components());
  const VectorIsa best = ActiveVectorIsa();
  std::vector<WaveSample> ref;
  int isas = 0, wet = 0;
  for (VectorIsa isa : {VectorIsa::kBaseline, VectorIsa::kAvx2, VectorIsa::kAvx512}) {
    if (!SetVectorIsa(isa)) continue;
    ++isas;
    std::vector<WaveSample> got;
    for (const Point& p : Points()) got.push_back(w.SampleAt(Vec3(p.x, p.y, p.ze + 2.0), p.t, 0.7, 0.013, storage));
    if (ref.empty()) ref = got;
    for (std::size_t i = 0; i < got.size(); ++i) {
      const double a[] = {got[i].u.x(), got[i].u.z(), got[i].a.y(), got[i].du_dt.x(), got[i].da_dt.z(),
                          got[i].eta_m, got[i].deta_dt};
      const double b[] = {ref[i].u.x(), ref[i].u.z(), ref[i].a.y(), ref[i].du_dt.x(), ref[i].da_dt.z(),
                          ref[i].eta_m, ref[i].deta_dt};
      for (int q = 0; q < 7; ++q) EXPECT_TRUE(Same(a[q], b[q])) << VectorIsaName(isa) << " " << i << " " << q;
      wet += got[i].u.norm() > 0.0;
    }
  }
  SetVectorIsa(best);
  EXPECT_GE(isas, 2);
  EXPECT_GT(wet, 10);
}

}  // namespace
}  // namespace fps::engine
