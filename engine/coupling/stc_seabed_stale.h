#pragma once
// StrongCoupling's seabed refresh test over one truss line (StcOptions::seabed_tangent_refresh,
// strong_coupling.h), on its own so that a test can hold it against the plain form.
//
// Unknown node u = 0 .. nu-1 is line node j = u + 1, at d[3u..3u+3), v[3u..3u+3). K_u = the seabed
// contact's weighted 3×3 tangent there now (EvaluateSeabedNode with contact[j], band(j) and the
// weights w; zero off the seabed), kt[u] the one in the line's factorisation. The line is stale when
//   max_ab |K_u − kt[u]|_ab > (eta w.mass) mass[u]   for some u.
// Given: nonzero[u] = (kt[u] != 0), and kt[u] = 0 for every u >= end (the store keeps end = 1 + the
// last nonzero u). SeabedBlocksStale stops at the first stale node (the condensed solver refreshes
// the whole line); SeabedBlocksVisit hands every stale node and its block now to a visitor (the
// global solver updates those nodes' blocks in its factor).
//
// Why this form (session 21, docs/performance.md §30): the plain loop, node by node through the
// per-line vectors with Eigen's (K − kt).cwiseAbs().maxCoeff(), took 14 instructions for each of a
// line's ~92 nodes only to skip the ~75 suspended ones, and ~170 for each grounded one besides
// EvaluateSeabedNode: 5.0 % of all instructions of a 15 s StC-condensed case study (WkC has no such
// work). Here the nodes [0, end) that may hold a block are judged one by one, and the suspended
// nodes [end, nu), which can be stale only when below the seabed now, are scanned four z tests to a
// branch. The verdict is the same: "some entry over the limit" is "the max over the limit" for
// finite values in any order, the limit is the same product, and the order the nodes are visited in
// cannot change an "exists". (A NaN entry of K is not judged stale here, while the max form's
// answer depended on its position; the line's own evaluation reports the NaN residual anyway.)
#include <cmath>
#include <cstdint>

#include "engine/core/types.h"
#include "engine/line/line_model.h"
#include "engine/line/seabed_law.h"
#include "engine/line/truss_element.h"

namespace fps::engine {

// band(j): the touchdown smoothing band of line node j (LineSolver::seabed_band_m).
// on_stale(u, K_u): called for each stale node in the order visited, with its block now (zero off the
// seabed); true stops the scan. The result: some node was stale.
// Inlined into its caller: as a function of its own it cost 15 % more instructions (1.09 G against
// 0.95 G over the 15 s case study, docs §30).
template <class Band, class OnStale>
[[gnu::always_inline]] inline bool SeabedBlocksVisit(const SeabedModel& sb, const double* contact, Band&& band, int nu,
                                                     const double* d, const double* v, const TangentWeights& w,
                                                     double eta, const double* mass, const Mat3* kt,
                                                     const std::uint8_t* nonzero, int end, OnStale&& on_stale) {
  if (!sb.enabled) return false;
  const double z_b = sb.z_m;
  const double eta_wm = eta * w.mass;
  Vec3 g;
  Mat3 K;
  bool any = false;
  // Judges node u and leaves its block now in K.
  auto node_stale = [&](int u, bool below) {
    const double limit = eta_wm * mass[u];
    const double* const b = kt[u].data();
    bool over = false;
    K.setZero();
    if (!below) {  // K = 0: |0 − kt| = |kt|
      for (int k = 0; k < 9; ++k) over |= std::abs(b[k]) > limit;
      return over;
    }
    const int j = u + 1;
    g.setZero();
    EvaluateSeabedNode(sb, contact[j], Eigen::Map<const Vec3>(d + 3 * u), Eigen::Map<const Vec3>(v + 3 * u), &g, &w,
                       &K, band(j));
    const double* const a = K.data();
    for (int k = 0; k < 9; ++k) over |= std::abs(a[k] - b[k]) > limit;
    return over;
  };
  auto stale = [&](int u, bool below) {
    if (!node_stale(u, below)) return false;
    any = true;
    return static_cast<bool>(on_stale(u, static_cast<const Mat3&>(K)));
  };
  for (int u = 0; u < end; ++u) {
    const bool below = d[3 * u + 2] < z_b;
    // Off the seabed now and without a block: |K − kt| = 0, not stale (no K formed).
    if (!below && !nonzero[u]) continue;
    if (stale(u, below)) return true;
  }
  int u = end;
  for (; u + 4 <= nu; u += 4) {
    const double* const z = d + 3 * u + 2;
    if (!((z[0] < z_b) | (z[3] < z_b) | (z[6] < z_b) | (z[9] < z_b))) continue;
    for (int k = u; k < u + 4; ++k)
      if (d[3 * k + 2] < z_b && stale(k, true)) return true;
  }
  for (; u < nu; ++u)
    if (d[3 * u + 2] < z_b && stale(u, true)) return true;
  return any;
}

// The verdict alone: stops at the first stale node.
template <class Band>
[[gnu::always_inline]] inline bool SeabedBlocksStale(const SeabedModel& sb, const double* contact, Band&& band, int nu,
                                                     const double* d, const double* v, const TangentWeights& w,
                                                     double eta, const double* mass, const Mat3* kt,
                                                     const std::uint8_t* nonzero, int end) {
  return SeabedBlocksVisit(sb, contact, band, nu, d, v, w, eta, mass, kt, nonzero, end,
                           [](int, const Mat3&) { return true; });
}

// The verdict for a friction-free seabed (sb.friction_coefficient <= 0), the same as
// SeabedBlocksStale's, and each node's normal force besides. There every block is zero but for its
// zz entry (EvaluateSeabedNode: 0.0 + SeabedNormalTangentZZ where f_n > 0), so the stored blocks are
// their zz entries kzz[u] (the rest of kt[u] is zero) and |K_u − kt[u]| is over the limit exactly
// where |K_u,zz − kzz[u]| is. K_u,zz is formed here in EvaluateSeabedNode's operations (seabed_law.h),
// without its call, its 3-vector g and its 3×3 K. When the result is false (not stale), fn[u] holds,
// for every u below the seabed (d_z < z_b), the normal force EvaluateSeabedNode subtracts from that
// node's G_z there (+0.0 where it adds none: p <= 0 or f_n <= 0; g − (+0.0) is g, bit for bit), for
// LineSolver::EvaluateWithSeabedNormals. Why (session 28, docs/performance.md §43): the general form
// took ~200 instructions a grounded node (EvaluateSeabedNode's call, its zeroed g and K, nine
// differences) and the line's Evaluate then formed the same f_n again: 6.9 % of all instructions of a
// 30 s StC-condensed case study.

// SeabedNormalsVisit: every stale node u is handed to on_stale(u, K_zz now), which returns true to
// stop; fn is complete when no call stops the scan. SeabedNormalsStale stops at the first.
// band: per line node j (LineSolver::seabed_bands_m). k_now: scratch of nu doubles.
// The nodes [0, end) that may hold a block are formed first, four to a vector (SeabedNodesZZ,
// seabed_law.h: SeabedNodeZZ's bits), then judged in order: |K_zz − kzz[u]| over the limit, which
// off the seabed (K_zz = +0.0) is |kzz[u]| over it, zero where no block is stored (session 29,
// docs/performance.md §44: the test's own instructions 723 M → see there, over 30 s of the case
// study). The suspended nodes [end, nu) are scanned four z tests to a branch as before.
template <class OnStale>
[[gnu::always_inline]] inline bool SeabedNormalsVisit(const SeabedModel& sb, const double* contact, const double* band,
                                                      int nu, const double* d, const double* v,
                                                      const TangentWeights& w, double eta, const double* mass,
                                                      const double* kzz, int end, double* fn, double* k_now,
                                                      OnStale&& on_stale) {
  if (!sb.enabled) return false;
  const double z_b = sb.z_m;
  const double eta_wm = eta * w.mass;
  const double wx = w.force_x, wv = w.force_v;
  bool any = false;
  const int scan_end = end;  // on_stale may grow the caller's end: the scan's split stays
  SeabedNodesZZ(sb, contact, band, d, v, scan_end, wx, wv, k_now, fn);
  for (int u = 0; u < scan_end; ++u) {
    if (!(std::abs(k_now[u] - kzz[u]) > eta_wm * mass[u])) continue;
    any = true;
    if (on_stale(u, k_now[u])) return true;
  }
  // Node u, below the seabed: its f_n into fn[u]; stale when |K_zz − kzz[u]| (kzz[u] = 0 here) is
  // over the limit; true: stop.
  auto below = [&](int u) __attribute__((always_inline)) {
    const double k = SeabedNodeZZ(sb, contact[u + 1], d[3 * u + 2], v[3 * u + 2], band[u + 1], wx, wv, fn + u);
    if (!(std::abs(k - kzz[u]) > eta_wm * mass[u])) return false;
    any = true;
    return static_cast<bool>(on_stale(u, k));
  };
  int u = scan_end;
  for (; u + 4 <= nu; u += 4) {
    const double* const z = d + 3 * u + 2;
    if (!((z[0] < z_b) | (z[3] < z_b) | (z[6] < z_b) | (z[9] < z_b))) continue;
    for (int k = u; k < u + 4; ++k)
      if (d[3 * k + 2] < z_b && below(k)) return true;
  }
  for (; u < nu; ++u)
    if (d[3 * u + 2] < z_b && below(u)) return true;
  return any;
}

[[gnu::always_inline]] inline bool SeabedNormalsStale(const SeabedModel& sb, const double* contact, const double* band,
                                                      int nu, const double* d, const double* v,
                                                      const TangentWeights& w, double eta, const double* mass,
                                                      const double* kzz, int end, double* fn, double* k_now) {
  return SeabedNormalsVisit(sb, contact, band, nu, d, v, w, eta, mass, kzz, end, fn, k_now,
                            [](int, double) { return true; });
}

}  // namespace fps::engine
