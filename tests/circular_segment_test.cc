#include "engine/hull/circular_segment.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <vector>

namespace fps::engine {
namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();

// Composite Gauss–Legendre reference quadrature, independent of the code under test's rules: the
// nodes come from the same generator (checked below against exact polynomial integrals), but the
// integrands are arranged differently (swapped integration order) and panelled finely.
// Over [a, a + width]: the width is passed, not recomputed from the end points, so that narrow
// intervals far from the origin keep their width exactly.
double QuadWidth(const std::function<double(double)>& f, double a, double width, int panels) {
  static const segment_detail::GaussLegendreRule<12> rule;
  double sum = 0.0;
  const double h = width / panels;
  for (int p = 0; p < panels; ++p) {
    const double mid = a + (p + 0.5) * h;
    for (int k = 0; k < 12; ++k) sum += 0.5 * h * rule.w[k] * f(mid + 0.5 * h * rule.x[k]);
  }
  return sum;
}
double Quad(const std::function<double(double)>& f, double a, double b, int panels) {
  return QuadWidth(f, a, b - a, panels);
}

// ---------------------------------------------------------------------------------------------
// Gauss–Legendre rule

// An n-point rule integrates x^k exactly for k ≤ 2n − 1; the sum of 16 terms of size ≤ 2 rounds to
// a few ulp.
constexpr double kRuleTol = 8 * kEps;

TEST(GaussLegendreRule, IntegratesPolynomialsUpToDegree2nMinus1) {
  const auto& rule = segment_detail::StripRule();
  for (int k = 0; k <= 2 * segment_detail::kStripGaussPoints - 1; ++k) {
    double sum = 0.0;
    for (int i = 0; i < segment_detail::kStripGaussPoints; ++i) sum += rule.w[i] * std::pow(rule.x[i], k);
    const double exact = (k % 2 == 0) ? 2.0 / (k + 1) : 0.0;
    EXPECT_NEAR(sum, exact, kRuleTol) << "degree " << k;
  }
  // Degree 2n is not exact: the rule is what it claims and no more.
  double sum = 0.0;
  const int k = 2 * segment_detail::kStripGaussPoints;
  for (int i = 0; i < segment_detail::kStripGaussPoints; ++i) sum += rule.w[i] * std::pow(rule.x[i], k);
  EXPECT_GT(std::abs(sum - 2.0 / (k + 1)), 1e-12);
}

// ---------------------------------------------------------------------------------------------
// Disc segment

// Closed forms vs closed forms / quadrature: a handful of roundings of O(1) numbers.
constexpr double kSegmentTol = 16 * kEps;

TEST(CutDisc, LimitsEmptyHalfFull) {
  const double R = 2.5;
  EXPECT_EQ(CutDisc(R, -R).area_m2, kPi * R * R);
  EXPECT_EQ(CutDisc(R, -3 * R).area_m2, kPi * R * R);
  EXPECT_EQ(CutDisc(R, -R).moment_m3, 0.0);
  EXPECT_EQ(CutDisc(R, R).area_m2, 0.0);
  EXPECT_EQ(CutDisc(R, 2 * R).area_m2, 0.0);
  const DiscSegment half = CutDisc(R, 0.0);
  EXPECT_NEAR(half.area_m2, 0.5 * kPi * R * R, kSegmentTol * R * R);
  EXPECT_NEAR(half.centroid_m(), 4.0 * R / (3.0 * kPi), kSegmentTol * R);  // half-disc centroid
}

// Textbook form with the central angle θ = 2 acos(d/R): A = R²(θ − sin θ)/2,
// centroid 4 R sin³(θ/2) / (3 (θ − sin θ)).
TEST(CutDisc, MatchesCentralAngleForm) {
  const double R = 1.7;
  for (double u = -0.99; u < 1.0; u += 0.03) {
    const double theta = 2.0 * std::acos(u);
    const double area = 0.5 * R * R * (theta - std::sin(theta));
    const double centroid = 4.0 * R * std::pow(std::sin(0.5 * theta), 3) / (3.0 * (theta - std::sin(theta)));
    const DiscSegment s = CutDisc(R, u * R);
    EXPECT_NEAR(s.area_m2, area, kSegmentTol * R * R) << "u " << u;
    // Near u = 1 both forms lose relative accuracy (θ − sin θ ~ θ³/6 cancels): compare the moment.
    EXPECT_NEAR(s.moment_m3, centroid * area, kSegmentTol * R * R * R) << "u " << u;
  }
}

// Quadrature of the chord width 2√(R² − ξ²) over ξ > d, with ξ = R cos φ (smooth integrand
// 2 R² sin² φ), and of ξ times it.
constexpr double kSegmentQuadTol = 64 * kEps;
TEST(CutDisc, MatchesQuadrature) {
  const double R = 3.0;
  for (double u = -1.0; u <= 1.0; u += 0.05) {
    const double phi_max = std::acos(std::clamp(u, -1.0, 1.0));
    const double area = Quad([&](double p) { return 2.0 * R * R * std::sin(p) * std::sin(p); }, 0.0, phi_max, 8);
    const double moment = Quad(
        [&](double p) { return 2.0 * R * R * R * std::cos(p) * std::sin(p) * std::sin(p); }, 0.0, phi_max, 8);
    const DiscSegment s = CutDisc(R, u * R);
    EXPECT_NEAR(s.area_m2, area, kSegmentQuadTol * R * R) << "u " << u;
    EXPECT_NEAR(s.moment_m3, moment, kSegmentQuadTol * R * R * R) << "u " << u;
  }
}

TEST(CutTiltedDisc, HorizontalDiscIsAllOrNothing) {
  EXPECT_EQ(CutTiltedDisc(2.0, 0.0, -1e-9).area_m2, 4.0 * kPi);
  EXPECT_EQ(CutTiltedDisc(2.0, 0.0, 1e-9).area_m2, 0.0);
  // Tilted: chord at h / σ from the centre.
  const DiscSegment s = CutTiltedDisc(2.0, 0.5, 0.3);
  const DiscSegment r = CutDisc(2.0, 0.6);
  EXPECT_EQ(s.area_m2, r.area_m2);
  EXPECT_EQ(s.moment_m3, r.moment_m3);
}

// ---------------------------------------------------------------------------------------------
// Cylinder strip: reference by swapping the order of integration. For a point at in-section
// coordinate ξ (along m), the line parallel to the axis is wet where h_c + e_z s − σ ξ < 0; its wet
// interval [s_lo, s_hi] ⊂ [−L/2, L/2] is piecewise linear in ξ, and with ξ = R cos φ the chord width
// 2√(R² − ξ²) dξ = 2 R² sin² φ dφ is smooth, so composite Gauss on the pieces between the kinks
// (where the wet interval reaches a strip end) converges to round-off:
//   V = ∫ (s_hi − s_lo) c dξ,  M_e = ∫ (s_hi² − s_lo²)/2 c dξ,  M_m = ∫ ξ (s_hi − s_lo) c dξ,
//   A_wp = ∫ ∂(s_hi − s_lo)/∂η c dξ = (1/|e_z|) ∫_{kinked part} c dξ (e_z ≠ 0).
struct Reference {
  double volume = 0, axial = 0, radial = 0, waterplane = 0;
};

// Inputs as the code sees them: end heights h0, h1, σ. Breakpoints ξ_k = h_k/σ (kinks where the wet
// interval reaches a strip end). Pieces that touch ξ = ±R are integrated in φ (ξ = R cos φ removes
// the square-root end behaviour). The piece between the two kinks, when both lie inside the disc, is
// integrated directly in ξ with its width taken as |h1 − h0|/σ (exact difference) unless it comes
// closer to ±R than its own width (then in φ as well); in it the wet
// interval's end moves through the strip and A_wp's integrand is c / |e_z|, |e_z| = |h1 − h0|/L.
Reference ReferenceStrip(double R, double L, double sigma, double h0, double h1) {
  const double dh = h1 - h0, ez = dh / L, h_c = 0.5 * (h0 + h1);
  auto wet = [&](double xi, double& lo, double& hi) {
    lo = -0.5 * L;
    hi = 0.5 * L;
    const double g = sigma * xi - h_c;  // wet where e_z s < g
    if (ez == 0.0) {
      if (!(g > 0.0)) hi = lo;
      return;
    }
    const double s_star = g / ez;
    if (ez > 0.0) hi = std::clamp(s_star, lo, hi);
    else lo = std::clamp(s_star, lo, hi);
    if (hi < lo) hi = lo;
  };
  const double xa = std::min(h0, h1) / sigma, xb = std::max(h0, h1) / sigma;
  struct Piece {
    double a, width;
    bool polar;      // touches or nearly touches ±R: integrate in φ
    bool kinked;     // between the two kinks
  };
  std::vector<Piece> pieces;
  const double ca = std::clamp(xa, -R, R), cb = std::clamp(xb, -R, R);
  pieces.push_back({-R, ca + R, true, false});
  if (xa > -R && xb < R && dh != 0.0) {
    const double width = std::abs(dh) / sigma;
    // Near ±R (closer than its own width) the chord's square root is nearly singular: use φ there.
    const bool near_edge = std::min(xa + R, R - (xa + width)) < width;
    pieces.push_back({xa, width, near_edge, true});
  } else {
    pieces.push_back({ca, cb - ca, true, true});
  }
  pieces.push_back({cb, R - cb, true, false});
  Reference ref;
  for (const Piece& pc : pieces) {
    if (!(pc.width > 0.0)) continue;
    auto integrate = [&](auto g) {
      if (pc.polar) {
        const double p0 = std::acos(std::min((pc.a + pc.width) / R, 1.0)), p1 = std::acos(pc.a / R);
        return Quad([&](double p) { return g(R * std::cos(p), 2.0 * R * R * std::sin(p) * std::sin(p)); },
                    p0, p1, 40);
      }
      return QuadWidth([&](double xi) { return g(xi, 2.0 * std::sqrt(R * R - xi * xi)); }, pc.a, pc.width, 40);
    };
    ref.volume += integrate([&](double xi, double cw) {
      double lo, hi;
      wet(xi, lo, hi);
      return (hi - lo) * cw;
    });
    ref.axial += integrate([&](double xi, double cw) {
      double lo, hi;
      wet(xi, lo, hi);
      return 0.5 * (hi * hi - lo * lo) * cw;
    });
    ref.radial += integrate([&](double xi, double cw) {
      double lo, hi;
      wet(xi, lo, hi);
      return xi * (hi - lo) * cw;
    });
    if (pc.kinked && dh != 0.0)
      ref.waterplane += integrate([&](double, double cw) { return cw * L / std::abs(dh); });
  }
  if (dh == 0.0) {  // A_wp = L × chord at the water line: 2 L √(R² − d²), d = h/σ
    const double d = h_c / sigma;
    ref.waterplane = std::abs(d) < R ? 2.0 * L * std::sqrt(R * R - d * d) : 0.0;
  }
  return ref;
}

// Exact integrals vs the swapped-order quadrature, relative to the strip's full scales (π R² L for V,
// π R² L² for M_e, π R³ L for M_m, min(π R²/|e_z|, 2 R L/σ) for A_wp). The antiderivative path loses
// ~ eps/Δu (V) and eps/Δu² (M_e) with Δu ≥ 5e-2; the Gauss path's worst case is next to u = ±1.
// Measured (printed): ≤ ~3e-13 over this sweep and the near-kink scan; 1e-11 leaves margin for other
// libm's while catching any real error (a wrong term is O(1e-3) or more even for the tiny slivers).
constexpr double kStripTol = 1e-11;

TEST(CutCylinderStrip, MatchesSwappedOrderQuadratureOverASweep) {
  double worst[4] = {0, 0, 0, 0};
  for (double R : {1.0, 8.0})
    for (double L : {0.4, 5.0})
      for (double beta_deg : {90.0, 89.9, 80.0, 45.0, 10.0, 1.0, -1.0, 0.2, 0.02, 1e-3, 1e-5, 0.0,
                              -30.0, -89.0}) {
        const double beta = beta_deg * kDegToRad;
        const double ez = std::sin(beta), sigma = std::cos(beta);
        const double w = R * sigma, reach = w + std::abs(ez) * 0.5 * L;
        std::vector<double> hs;
        for (int i = -25; i <= 25; ++i) hs.push_back(1.1 * reach * i / 25.0);
        // Water line right at, and just off, a strip-end kink (u = ±1 at an end).
        for (double sgn : {-1.0, 1.0})
          for (double off : {0.0, 1e-9, -1e-9, 1e-4, -1e-4, 1e-2})
            hs.push_back(sgn * (w + std::abs(ez) * 0.5 * L) + off * R);
        for (double h_c : hs) {
          const double h0 = h_c - ez * 0.5 * L, h1 = h_c + ez * 0.5 * L;
          if (beta_deg == 90.0 || beta_deg == -90.0) continue;  // σ = cos β is not exactly 0: below
          const StripCut cut = CutCylinderStrip(R, L, sigma, h0, h1);
          const Reference ref = ReferenceStrip(R, L, sigma, h0, h1);
          const double vs = kPi * R * R * L;
          // A_wp scale: the whole cut ellipse π R²/|e_z|, or for a shallow axis the strip's
          // horizontal extent 2 R L / σ, whichever is smaller.
          const double wp_scale = std::min(kPi * R * R / std::abs(ez), 2.0 * R * L / sigma);
          const double e[4] = {std::abs(cut.volume_m3 - ref.volume) / vs,
                               std::abs(cut.axial_moment_m4 - ref.axial) / (vs * L),
                               std::abs(cut.radial_moment_m4 - ref.radial) / (vs * R),
                               std::abs(cut.waterplane_area_m2 - ref.waterplane) / wp_scale};
          for (int q = 0; q < 4; ++q) worst[q] = std::max(worst[q], e[q]);
          ASSERT_LT(e[0], kStripTol) << "R " << R << " L " << L << " beta " << beta_deg << " h_c " << h_c;
          ASSERT_LT(e[1], kStripTol) << "R " << R << " L " << L << " beta " << beta_deg << " h_c " << h_c;
          ASSERT_LT(e[2], kStripTol) << "R " << R << " L " << L << " beta " << beta_deg << " h_c " << h_c;
          ASSERT_LT(e[3], kStripTol) << "R " << R << " L " << L << " beta " << beta_deg << " h_c " << h_c;
        }
      }
  std::printf("max rel errors: V %.2e  M_e %.2e  M_m %.2e  A_wp %.2e\n", worst[0], worst[1], worst[2],
              worst[3]);
}

// The Gauss path's worst case: a kink (u = ±1) just outside the partially wet piece, for spans up to
// the switch to the antiderivatives. Scan the distance δ (in u) of the kink beyond a strip end.
TEST(CutCylinderStrip, GaussPathNearKinkWorstCase) {
  const double R = 2.0, L = 3.0;
  double worst[4] = {0, 0, 0, 0};
  for (double span_u : {1e-4, 1e-3, 1e-2, 0.999 * kClosedFormMinSpanU}) {
    const double sigma = 0.999, w = R * sigma, dh = span_u * w;
    for (double kink : {-1.0, 1.0})
      for (int side = 0; side < 2; ++side)
        for (double delta = 1e-12; delta < 1.0; delta *= 3.0) {
          // Strip end nearest the kink at u = kink ∓ δ (outside the piece); the other end span_u away.
          const double u_near = kink > 0 ? 1.0 - delta : -1.0 + delta;
          const double u_far = kink > 0 ? u_near - span_u : u_near + span_u;
          double h0 = u_far * w, h1 = u_near * w;
          if (side == 1) std::swap(h0, h1);
          (void)dh;
          const StripCut cut = CutCylinderStrip(R, L, sigma, h0, h1);
          const Reference ref = ReferenceStrip(R, L, sigma, h0, h1);
          const double vs = kPi * R * R * L, ez = (h1 - h0) / L;
          const double wp_scale = std::min(kPi * R * R / std::abs(ez), 2.0 * R * L / sigma);
          const double e[4] = {std::abs(cut.volume_m3 - ref.volume) / vs,
                               std::abs(cut.axial_moment_m4 - ref.axial) / (vs * L),
                               std::abs(cut.radial_moment_m4 - ref.radial) / (vs * R),
                               std::abs(cut.waterplane_area_m2 - ref.waterplane) / wp_scale};
          for (int q = 0; q < 4; ++q) {
            worst[q] = std::max(worst[q], e[q]);
            ASSERT_LT(e[q], kStripTol) << "q " << q << " span " << span_u << " delta " << delta;
          }
        }
  }
  std::printf("near-kink max rel errors: V %.2e  M_e %.2e  M_m %.2e  A_wp %.2e\n", worst[0], worst[1],
              worst[2], worst[3]);
}

// Vertical axis (σ = 0 exactly): horizontal sections, the cut is a step at h = 0. Exact arithmetic on
// the wet length; the waterplane area is the full section over |e_z| = 1, counted in the strip whose
// lower end is wet (h0 < 0 <= h1), so a water line exactly at a shared node is counted once.
TEST(CutCylinderStrip, VerticalAxisIsExactAndCountsTheWaterlineOnce) {
  const double R = 5.0, L = 2.0, A = kPi * R * R;
  const StripCut mid = CutCylinderStrip(R, L, 0.0, -0.5, 1.5);  // wet over s ∈ [−1, −0.5]
  EXPECT_DOUBLE_EQ(mid.volume_m3, A * 0.5);
  EXPECT_DOUBLE_EQ(mid.axial_moment_m4, A * 0.5 * -0.75);
  EXPECT_EQ(mid.radial_moment_m4, 0.0);
  EXPECT_DOUBLE_EQ(mid.waterplane_area_m2, A);
  // Axis pointing down (h decreasing along s): mirrored.
  const StripCut down = CutCylinderStrip(R, L, 0.0, 1.5, -0.5);
  EXPECT_DOUBLE_EQ(down.volume_m3, A * 0.5);
  EXPECT_DOUBLE_EQ(down.axial_moment_m4, A * 0.5 * 0.75);
  // Node exactly at the water line: below strip gets it, above strip does not.
  const StripCut below = CutCylinderStrip(R, L, 0.0, -2.0, 0.0);
  const StripCut above = CutCylinderStrip(R, L, 0.0, 0.0, 2.0);
  EXPECT_EQ(below.volume_m3, A * L);
  EXPECT_EQ(above.volume_m3, 0.0);
  EXPECT_EQ(below.waterplane_area_m2 + above.waterplane_area_m2, A);
}

// Splitting a strip in two at a shared end height gives the same totals (no gap or overlap): the
// halves' moments, moved to the whole strip's centre, add up to the whole's.
constexpr double kSplitTol = 1e-13;  // two evaluations of O(1)-conditioned closed forms, relative
TEST(CutCylinderStrip, HalvesAddUpToTheWhole) {
  const double R = 3.0, L = 4.0;
  for (double beta_deg : {70.0, 20.0, 0.5, -35.0}) {
    const double beta = beta_deg * kDegToRad, ez = std::sin(beta), sigma = std::cos(beta);
    for (double h_c : {-4.0, -2.1, -0.7, 0.0, 0.4, 1.9, 3.3}) {
      const double h0 = h_c - ez * 0.5 * L, h1 = h_c + ez * 0.5 * L, hm = h_c;
      const StripCut whole = CutCylinderStrip(R, L, sigma, h0, h1);
      const StripCut a = CutCylinderStrip(R, 0.5 * L, sigma, h0, hm);
      const StripCut b = CutCylinderStrip(R, 0.5 * L, sigma, hm, h1);
      const double vs = kPi * R * R * L;
      EXPECT_NEAR(a.volume_m3 + b.volume_m3, whole.volume_m3, kSplitTol * vs);
      EXPECT_NEAR(a.axial_moment_m4 - 0.25 * L * a.volume_m3 + b.axial_moment_m4 + 0.25 * L * b.volume_m3,
                  whole.axial_moment_m4, kSplitTol * vs * L);
      EXPECT_NEAR(a.radial_moment_m4 + b.radial_moment_m4, whole.radial_moment_m4, kSplitTol * vs * R);
      EXPECT_NEAR(a.waterplane_area_m2 + b.waterplane_area_m2, whole.waterplane_area_m2,
                  kSplitTol * std::min(kPi * R * R / std::abs(ez), 2.0 * R * L / sigma));
    }
  }
}

// A whole cylinder (length H, radius R, axis tilted by ψ from the vertical) cut by a plane that
// crosses its axis at height h above the bottom end and touches neither end: in the cylinder's frame
// the water line is Z' = h + tan ψ X', so V = π R² h, and the centroid is at X' = R² tan ψ/(4h),
// Z' = h/2 + R² tan² ψ /(8h) (integrate (h + tan ψ X') and its square over the disc).
constexpr double kObliqueTol = 1e-13;
TEST(CutCylinderStrip, ObliquelyCutCylinderClosedForm) {
  const double R = 4.0, H = 30.0;
  for (double psi_deg : {0.5, 5.0, 20.0}) {
    for (double h : {10.0, 18.0}) {
      const double psi = psi_deg * kDegToRad, t = std::tan(psi);
      const double ez = std::cos(psi), sigma = std::sin(psi);
      // Axis height above the plane: at the bottom end −h cos ψ, at the top (H − h) cos ψ.
      const StripCut cut = CutCylinderStrip(R, H, sigma, -h * ez, (H - h) * ez);
      const double V = kPi * R * R * h;
      const double Xc = R * R * t / (4.0 * h), Zc = 0.5 * h + R * R * t * t / (8.0 * h);
      EXPECT_NEAR(cut.volume_m3, V, kObliqueTol * V);
      // The cylinder frame's X' (towards where the plane stands highest on the cylinder, i.e. the
      // section's lowest side) is +m.
      EXPECT_NEAR(cut.axial_moment_m4 / V, Zc - 0.5 * H, kObliqueTol * H);
      EXPECT_NEAR(cut.radial_moment_m4 / V, Xc, kObliqueTol * H);
      // Waterplane: the full ellipse π R² / cos ψ.
      EXPECT_NEAR(cut.waterplane_area_m2, kPi * R * R / ez, kObliqueTol * kPi * R * R / ez);
    }
  }
}

}  // namespace
}  // namespace fps::engine
