#pragma once
// Plane cuts of a circular disc and of a straight strip of a circular cylinder: the submerged geometry
// of a Morison member under a locally flat, horizontal water plane (morison_hull.h).
//
// Disc of radius R, in-plane coordinate ξ along a unit direction m through its centre. The chord at
// signed distance d from the centre cuts off the SEGMENT ξ > d. With u = d / R:
//   area          A(d) = R² a(u),   a(u) = acos u − u √(1 − u²)
//   first moment  Q(d) = ∫ ξ dA = R³ q(u),   q(u) = (2/3) (1 − u²)^{3/2}   (centroid ξ̄ = Q / A)
// u ≤ −1: the whole disc (a = π, q = 0); u ≥ 1: nothing (a = q = 0). a and q are C¹ at u = ±1 but
// behave like |1 ∓ u|^{3/2} there, which is why the strip integrals below split at those points.
//
// Cylinder strip: axis unit vector e, length L, s ∈ [−L/2, L/2] from the strip centre along e. The
// water plane is horizontal; h(s) = height of the axis point above it, linear in s: h(−L/2) = h0,
// h(L/2) = h1 (so h1 − h0 = e_z L). σ = √(1 − e_z²) is the sine of the axis's angle from the vertical;
// m = (e_z e − ẑ)/σ is the unit vector in the cross-section pointing most steeply down. A point at
// in-section coordinate ξ along m lies σ ξ below the axis point, so the wet part of the section at s is
// the segment ξ > d(s) = h(s)/σ, i.e. u(s) = h(s) / w with w = R σ (half the section's vertical extent).
// The strip integrals
//   V = ∫ A ds,   M_e = ∫ s A ds,   M_m = ∫ Q ds,   A_wp = −∂V/∂h0|_{h1 − h0 fixed} (waterplane area)
// give the wet volume, its centroid c + e M_e / V + m M_m / V, and the area of the water plane inside
// the strip. They are evaluated to round-off, with no strip-length discretisation: fully wet (u ≤ −1)
// and dry (u ≥ 1) pieces exactly, the piece with |u| < 1 from closed-form antiderivatives in u,
//   ∫ a du = Fa = u acos u − √(1−u²) + (1/3)(1−u²)^{3/2}
//   ∫ u a du = Ga = (u²/2) acos u + asin(u)/8 − u √(1−u²) (2u² + 1)/8
//   ∫ q du = Fq = (2/3) [ (u/8)(5 − 2u²) √(1−u²) + (3/8) asin u ]
//   ∫ √(1−u²) du = Fc = (u √(1−u²) + asin u) / 2
// (∫ ds = (1/κ) ∫ du with κ = du/ds), unless the piece spans less than kClosedFormMinSpanU in u.
// Then the antiderivative differences would cancel (relative error ~ eps/Δu for V, eps/Δu² for M_e),
// and a 16-point Gauss–Legendre rule is used instead: in s, or, when a kink u = ±1 lies within one
// span of the piece, in v with |u ∓ 1| = v², which makes the |1 ∓ u|^{1/2, 3/2} behaviour there smooth
// (accuracy measured in circular_segment_test, including that worst case).
#include <algorithm>
#include <array>
#include <cmath>

#include "engine/core/types.h"

namespace fps::engine {

// Normalised segment area a(u) and first moment q(u) (see above), u clamped to [−1, 1].
inline double SegmentAreaUnit(double u) {
  if (u <= -1.0) return kPi;
  if (u >= 1.0) return 0.0;
  return std::acos(u) - u * std::sqrt(1.0 - u * u);
}
inline double SegmentMomentUnit(double u) {
  if (u <= -1.0 || u >= 1.0) return 0.0;
  const double c2 = 1.0 - u * u;
  return (2.0 / 3.0) * c2 * std::sqrt(c2);
}

// Segment of a disc of radius R beyond the chord at signed distance d from the centre (ξ > d).
struct DiscSegment {
  double area_m2 = 0.0;
  double moment_m3 = 0.0;  // ∫ ξ dA, ξ from the centre along the chord's normal towards the segment
  double centroid_m() const { return area_m2 > 0.0 ? moment_m3 / area_m2 : 0.0; }
};
inline DiscSegment CutDisc(double radius_m, double d_m) {
  const double u = d_m / radius_m;
  return {radius_m * radius_m * SegmentAreaUnit(u), radius_m * radius_m * radius_m * SegmentMomentUnit(u)};
}

// Wet part of a disc (a cylinder's end cap, normal e) whose centre is h_m above a horizontal water
// plane; sigma = √(1 − e_z²). sigma = 0 (horizontal disc): all wet for h < 0, dry otherwise.
inline DiscSegment CutTiltedDisc(double radius_m, double sigma, double h_m) {
  const double w = radius_m * sigma;
  if (h_m <= -w) return {kPi * radius_m * radius_m, 0.0};
  if (h_m >= w) return {};
  return CutDisc(radius_m, h_m / sigma);  // |h| < w implies sigma > 0
}

// Antiderivatives in u on [−1, 1] (see the header comment); arguments must lie in [−1, 1].
namespace segment_detail {
inline double Fa(double u) {
  const double c2 = 1.0 - u * u, c = std::sqrt(c2);
  return u * std::acos(u) - c + c2 * c / 3.0;
}
inline double Ga(double u) {
  const double c = std::sqrt(1.0 - u * u);
  return 0.5 * u * u * std::acos(u) + std::asin(u) / 8.0 - u * c * (2.0 * u * u + 1.0) / 8.0;
}
inline double Fq(double u) {
  const double c = std::sqrt(1.0 - u * u);
  return (2.0 / 3.0) * (u * (5.0 - 2.0 * u * u) * c / 8.0 + 0.375 * std::asin(u));
}
inline double Fc(double u) {
  const double c = std::sqrt(1.0 - u * u);
  return 0.5 * (u * c + std::asin(u));
}

// n-point Gauss–Legendre rule on [−1, 1]: nodes are the roots of P_n, found by Newton from the
// Chebyshev-like start cos(π (i + 3/4)/(n + 1/2)); weights 2 / ((1 − x²) P_n'(x)²).
template <int N>
struct GaussLegendreRule {
  std::array<double, N> x{};
  std::array<double, N> w{};
  GaussLegendreRule() {
    for (int i = 0; i < N; ++i) {
      double z = std::cos(kPi * (i + 0.75) / (N + 0.5));
      double dp = 1.0;
      for (int it = 0; it < 100; ++it) {
        // Three-term recurrence (k+1) P_{k+1} = (2k+1) z P_k − k P_{k−1}.
        double p0 = 1.0, p1 = z;
        for (int k = 1; k < N; ++k) {
          const double p2 = ((2.0 * k + 1.0) * z * p1 - k * p0) / (k + 1.0);
          p0 = p1;
          p1 = p2;
        }
        dp = N * (z * p1 - p0) / (z * z - 1.0);
        const double dz = p1 / dp;
        z -= dz;
        if (std::abs(dz) < 1e-16) break;
      }
      // One more derivative at the converged root for the weight.
      double p0 = 1.0, p1 = z;
      for (int k = 1; k < N; ++k) {
        const double p2 = ((2.0 * k + 1.0) * z * p1 - k * p0) / (k + 1.0);
        p0 = p1;
        p1 = p2;
      }
      dp = N * (z * p1 - p0) / (z * z - 1.0);
      x[i] = z;
      w[i] = 2.0 / ((1.0 - z * z) * dp * dp);
    }
  }
};

inline constexpr int kStripGaussPoints = 16;
inline const GaussLegendreRule<kStripGaussPoints>& StripRule() {
  static const GaussLegendreRule<kStripGaussPoints> rule;  // built once, thread-safe static init
  return rule;
}
}  // namespace segment_detail

// Below this span in u the partially wet piece of a strip is integrated by the mapped Gauss–Legendre
// rule instead of the antiderivatives. At the switch the antiderivative error is ~ eps/Δu (V) and
// eps/Δu² ~ 1e-13 (M_e) of the strip's scale; the Gauss rule (mapped near a kink) is near round-off
// (measured in circular_segment_test, which scans a kink at and just outside the piece's end).
inline constexpr double kClosedFormMinSpanU = 5e-2;

struct StripCut {
  double volume_m3 = 0.0;           // V
  double axial_moment_m4 = 0.0;     // M_e = ∫ s A ds (s from the strip centre along e)
  double radial_moment_m4 = 0.0;    // M_m = ∫ Q ds (along m, the section's steepest-descent direction)
  double waterplane_area_m2 = 0.0;  // A_wp = dV/d(water level), the area of the cut inside the strip
};

// Wet part of a cylinder strip (radius R, length L, axis σ = √(1 − e_z²) from the vertical) whose axis
// is h0_m above the water plane at s = −L/2 and h1_m at s = +L/2. Exact for the flat plane (see the
// header comment). Neighbouring strips that share an end height share the cut there exactly: the
// pieces are bounded by the same u (or t) values, so volumes add up with no gap or overlap.
inline StripCut CutCylinderStrip(double radius_m, double length_m, double sigma, double h0_m,
                                 double h1_m) {
  using namespace segment_detail;
  StripCut out;
  const double R = radius_m, L = length_m, R2 = R * R;
  const double full_area = kPi * R2;
  // Orient so that h increases along t ∈ [0, 1] (s = (t − 1/2) L); a flip mirrors s, so only M_e
  // changes sign.
  const bool flip = h1_m < h0_m;
  const double h0 = flip ? h1_m : h0_m, h1 = flip ? h0_m : h1_m;
  const double dh = h1 - h0;  // >= 0
  const double w = R * sigma;

  auto add_full = [&](double t0, double t1) {  // fully wet sections over t ∈ [t0, t1]
    if (t1 <= t0) return;
    const double len = (t1 - t0) * L;
    out.volume_m3 += full_area * len;
    out.axial_moment_m4 += full_area * len * (0.5 * (t0 + t1) - 0.5) * L;
  };

  if (w == 0.0) {
    // Horizontal sections (vertical axis): each is all wet (h < 0) or dry; the cut is at t* = −h0/dh.
    if (h1 < 0.0) {
      add_full(0.0, 1.0);
    } else if (h0 < 0.0) {  // h0 < 0 <= h1, so dh > 0
      add_full(0.0, std::min(-h0 / dh, 1.0));
      out.waterplane_area_m2 = full_area * L / dh;  // dt*/dη = 1/dh; L/dh = 1/|e_z|
    }
    if (flip) out.axial_moment_m4 = -out.axial_moment_m4;
    return out;
  }

  const double u0 = h0 / w, u1 = h1 / w;
  // Fully wet for u <= −1: t ∈ [0, t_wet].
  double t_wet = 0.0;
  if (u1 <= -1.0) {
    t_wet = 1.0;
  } else if (u0 <= -1.0) {  // u0 <= −1 < u1: dh > 0
    t_wet = (-w - h0) / dh;
  }
  add_full(0.0, t_wet);

  // Partially wet for −1 < u < 1: u ∈ [ua, ub], t ∈ [ta, tb].
  // (dh = 0, a horizontal axis: one constant section over the whole strip, span 0 in u.)
  const double ua = std::max(u0, -1.0), ub = std::min(u1, 1.0);
  if (u0 < 1.0 && u1 > -1.0) {
    const double ta = (u0 <= -1.0) ? t_wet : 0.0;
    const double tb = (u1 >= 1.0) ? (w - h0) / dh : 1.0;
    // Span in u from the t-range (ta, tb are accurate; ub − ua of two rounded quotients is not when
    // the span is tiny, and the Gauss path places its nodes over exactly [ta, tb]).
    const double span_u = (tb - ta) * dh / w;
    if (span_u >= kClosedFormMinSpanU) {
      // dt = du / κ, κ = dh / w (> 0 here since span_u > 0). s = (ta − 1/2) L + (u − ua) L / κ.
      const double kappa = dh / w;
      const double dFa = Fa(ub) - Fa(ua);
      const double vol = R2 * L * dFa / kappa;
      out.volume_m3 += vol;
      out.radial_moment_m4 += R2 * R * L * (Fq(ub) - Fq(ua)) / kappa;
      out.axial_moment_m4 +=
          (ta - 0.5) * L * vol + R2 * L * L / (kappa * kappa) * ((Ga(ub) - Ga(ua)) - ua * dFa);
      // −∂A/∂h = (2 R² / w) √(1 − u²); ∫ ds = L dt = (L w / dh) du.
      out.waterplane_area_m2 += 2.0 * R2 * L / dh * (Fc(ub) - Fc(ua));
    } else {
      // Quadrature in v with u = ∓1 ± v² about the nearer kink when it lies within one span of the
      // piece (at its end or just outside): the integrands behave like √(1 ∓ u) (waterplane) and
      // (1 ∓ u)^{3/2} (area, moments) there, which are smooth in v. Otherwise the nearest
      // singularity is at least a piece length away and plain Gauss–Legendre in t converges fast.
      const auto& rule = StripRule();
      const double gap_lo = ua + 1.0, gap_hi = 1.0 - ub;  // distances in u to the kinks u = −1, +1
      auto add_node = [&](double t, double u, double wt) {
        const double area = R2 * SegmentAreaUnit(u);
        out.volume_m3 += wt * area;
        out.axial_moment_m4 += wt * (t - 0.5) * L * area;
        out.radial_moment_m4 += wt * R2 * R * SegmentMomentUnit(u);
        out.waterplane_area_m2 += wt * 2.0 * R2 / w * std::sqrt(std::max(0.0, 1.0 - u * u));
      };
      if (std::min(gap_lo, gap_hi) < span_u) {
        // x = distance from the kink in u, x = v²; t moves by dx/κ, κ = dh/w ≥ span_u/(tb − ta) > 0.
        const bool low = gap_lo <= gap_hi;
        const double gap = low ? gap_lo : gap_hi;
        const double kappa = dh / w;
        const double v0 = std::sqrt(gap), v1 = std::sqrt(gap + span_u);
        const double vm = 0.5 * (v0 + v1), vh = 0.5 * (v1 - v0);
        for (int k = 0; k < kStripGaussPoints; ++k) {
          const double v = vm + vh * rule.x[k];
          const double x = v * v;
          const double u = low ? -1.0 + x : 1.0 - x;
          const double t = low ? ta + (x - gap) / kappa : tb - (x - gap) / kappa;
          add_node(t, u, vh * rule.w[k] * 2.0 * v / kappa * L);
        }
      } else {
        const double mid = 0.5 * (ta + tb), half = 0.5 * (tb - ta);
        for (int k = 0; k < kStripGaussPoints; ++k) {
          const double t = mid + half * rule.x[k];
          add_node(t, std::clamp((h0 + dh * t) / w, -1.0, 1.0), half * rule.w[k] * L);
        }
      }
    }
  }
  if (flip) out.axial_moment_m4 = -out.axial_moment_m4;
  return out;
}

}  // namespace fps::engine
