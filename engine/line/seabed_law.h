#pragma once
// The seabed's normal contact law at one node (EvaluateSeabedNode, truss_element.h, documents it), as
// one inline formula for EvaluateSeabedNode and for StrongCoupling's friction-free seabed test
// (stc_seabed_stale.h), so that both get its values in the same operations: the same bits.
#include "engine/line/line_model.h"

namespace fps::engine {

struct SeabedNormal {
  double fn = 0.0;       // f_n = kA phi(p) - cA psi(p) v_z (before the no-suction clip)
  double dfn_dp = 0.0;   // d f_n / dp   = kA phi'(p) - cA psi'(p) v_z
  double dfn_dvz = 0.0;  // d f_n / dv_z = -cA psi(p)
};

// penetration p = z_b - z > 0; band_m >= 0 the touchdown smoothing band.
[[gnu::always_inline]] inline SeabedNormal SeabedNormalLaw(const SeabedModel& sb, double contact_m2,
                                                           double penetration, double vz, double band_m) {
  const double kA = sb.stiffness_Pa_per_m * contact_m2;
  const double cA = sb.damping_Pa_s_per_m * contact_m2;
  double phi = penetration, dphi = 1.0, psi = 1.0, dpsi = 0.0;
  if (penetration < band_m) {
    const double s = penetration / band_m;
    phi = band_m * s * s * (2.0 - s);
    dphi = s * (4.0 - 3.0 * s);
    psi = s * s * (3.0 - 2.0 * s);
    dpsi = 6.0 * s * (1.0 - s) / band_m;
  }
  SeabedNormal n;
  n.fn = kA * phi - cA * psi * vz;
  n.dfn_dp = kA * dphi - cA * dpsi * vz;
  n.dfn_dvz = -cA * psi;
  return n;
}

// The zz entry of the weighted node tangent, w_x dG_z/dz + w_v dG_z/dv_z with G_z = -f_n(z_b - z):
// as EvaluateSeabedNode adds it to a block (before any friction terms).
[[gnu::always_inline]] inline double SeabedNormalTangentZZ(const SeabedNormal& n, double force_x, double force_v) {
  return force_x * n.dfn_dp - force_v * n.dfn_dvz;
}

// A node's friction-free seabed terms at height z, vertical velocity vz: returns its block's zz
// entry as EvaluateSeabedNode forms it (0.0 + SeabedNormalTangentZZ where f_n > 0, else 0.0) and
// sets *fn to the normal force it subtracts from G_z (+0.0 where none).
[[gnu::always_inline]] inline double SeabedNodeZZ(const SeabedModel& sb, double contact_m2, double z, double vz,
                                                  double band_m, double wx, double wv, double* fn) {
  const double penetration = sb.z_m - z;
  double k = 0.0, f = 0.0;
  if (penetration > 0.0) {
    const SeabedNormal law = SeabedNormalLaw(sb, contact_m2, penetration, vz, band_m);
    if (law.fn > 0.0) {
      f = law.fn;
      k = 0.0 + SeabedNormalTangentZZ(law, wx, wv);
    }
  }
  *fn = f;
  return k;
}

// Over the unknown nodes u in [0, n) of a line (line node j = u + 1; contact_m2 and band_m indexed
// by j): k[u] and fn[u] as SeabedNodeZZ gives them for the height d[3u + 2] and vertical velocity
// v[3u + 2] (+0.0 both off the seabed, or NaN heights). The same bits on every instruction set
// (ActiveVectorIsa: AVX2 lanes, four nodes at a time, both branches of the touchdown band formed and
// blended, each lane in SeabedNodeZZ's operations; seabed_lanes.cc, tests/stc_seabed_stale_test.cc).
void SeabedNodesZZ(const SeabedModel& sb, const double* contact_m2, const double* band_m, const double* d,
                   const double* v, int n, double wx, double wv, double* k, double* fn);

}  // namespace fps::engine
