#include "engine/line/truss_element.h"

#include <bit>
#include <cmath>
#include <cstdint>

#include "engine/environment/airy_kernels.h"
#include "engine/line/seabed_law.h"

namespace fps::engine {
namespace {

}  // namespace

void EvaluateTruss(const ElementProps& p, const TrussKinematics& k, TrussResult* out,
                   const TangentWeights* w, TrussTangent* tangent, bool allow_compression) {
  const Vec3 dx = k.x2 - k.x1;
  const double l = dx.norm();
  const Vec3 e = dx / l;

  // --- Axial force: N = EA eps + c deps/dt, eps = (l - L0)/L0, deps/dt = e.(v2 - v1)/L0 ---------
  const Vec3 dv = k.v2 - k.v1;
  const double strain = (l - p.L0) / p.L0;
  const double strain_rate = e.dot(dv) / p.L0;
  double N = p.EA * strain + p.c_axial * strain_rate;
  const bool slack = !p.compression && !allow_compression && N < 0.0;
  if (slack) N = 0.0;

  // --- Morison: drag with the midpoint relative velocity, fluid inertia with the midpoint acceleration
  const Vec3 ur = 0.5 * (k.uf1 + k.uf2) - 0.5 * (k.v1 + k.v2);
  const double s = ur.dot(e);
  const Vec3 urn = ur - s * e;
  const double urn_norm = urn.norm();
  const Vec3 f_drag = p.drag_n * urn_norm * urn + p.drag_t * std::abs(s) * s * e;
  const Vec3 af = 0.5 * (k.af1 + k.af2);
  const double e_af = e.dot(af);
  const Vec3 f_fluid = p.displaced * af + p.added_n * (af - e_af * e) + p.added_t * e_af * e;

  // --- Residual contributions (G = internal - external) -------------------------------------------
  const Vec3 half_ext = 0.5 * (f_drag + f_fluid) - Vec3(0.0, 0.0, 0.5 * p.wet_weight);
  out->g1 = -N * e - half_ext;
  out->g2 = N * e - half_ext;
  const double e_a1 = e.dot(k.a1), e_a2 = e.dot(k.a2);
  out->i1 = 0.5 * (p.mass * k.a1 + p.added_n * (k.a1 - e_a1 * e) + p.added_t * e_a1 * e);
  out->i2 = 0.5 * (p.mass * k.a2 + p.added_n * (k.a2 - e_a2 * e) + p.added_t * e_a2 * e);
  out->tension = N;
  out->strain = strain;
  if (tangent == nullptr) return;

  // --- Tangent -------------------------------------------------------------------------------------
  // Every position dependence goes through dx = x2 - x1 (de/d(dx) = P/l); d(dx)/dx2 = I, d(dx)/dx1 = -I.
  // The blocks are written in closed form as combinations of e e^T, P, e u^T and w w^T (w = u_rn, which
  // is normal to e, so w^T P = w^T and w^T e = 0), which avoids every 3x3 matrix product.
  const double fx = w->force_x, fv = w->force_v, ix = w->inertia_x, m = w->mass;
  const Mat3 eeT = e * e.transpose();
  const Mat3 P = Mat3::Identity() - eeT;  // projector normal to the element

  // Axial: d(N e)/d(dx) = (EA/L0) e e^T + (N/l) P + (c/(L0 l)) e (P dv)^T ;  d(N e)/d(dv) = (c/L0) e e^T.
  Mat3 Kax = Mat3::Zero(), Cax = Mat3::Zero();
  if (!slack) {
    Kax = (p.EA / p.L0) * eeT + (N / l) * P;
    if (p.c_axial != 0.0) {
      Kax += (p.c_axial / (p.L0 * l)) * e * (P * dv).transpose();
      Cax = (p.c_axial / p.L0) * eeT;
    }
  }

  // Drag and fluid inertia, F = F(u_r, e):
  //   dF/du_r = drag_n (|w| P + w w^T/|w|) + 2 drag_t |s| e e^T
  //   dF/de P = e (c1 w + (added_t - added_n) P a_f)^T + c2 P + c3 w w^T, with
  //     c1 = -drag_n |w| + 2 drag_t |s|,  c2 = -drag_n s |w| + drag_t |s| s + (added_t - added_n)(e.a_f),
  //     c3 = -drag_n s / |w|   (from dF_n/de = -drag_n Q(w)(e u_r^T + s I), dF_t/de = drag_t(2|s| e u_r^T + |s| s I)).
  const double abs_s = std::abs(s);
  const double dadd = p.added_t - p.added_n;
  Mat3 dF_dur = (2.0 * p.drag_t * abs_s) * eeT;
  const double c1 = -p.drag_n * urn_norm + 2.0 * p.drag_t * abs_s;
  const double c2 = -p.drag_n * s * urn_norm + p.drag_t * abs_s * s + dadd * e_af;
  Vec3 u_e = c1 * urn + dadd * (af - e_af * e);
  Mat3 dFde_P = e * u_e.transpose() + c2 * P;
  if (urn_norm > 0.0) {
    const Mat3 wwT = (urn * urn.transpose()) / urn_norm;
    dF_dur += p.drag_n * (urn_norm * P + wwT);
    dFde_P -= (p.drag_n * s) * wwT;
  }
  // G_j = -F/2 on both nodes: dG_j/d(dx) = -(1/2) dF/de P/l ; dG_j/dv_i = +(1/4) dF/du_r.
  const Mat3 S = (-0.5 * fx / l) * dFde_P;
  const Mat3 V = (0.25 * fv) * dF_dur;

  // Inertia I_i = (1/2)[m a_i + added_n P a_i + added_t e e^T a_i]:
  //   dI_i/d(dx) = (1/2)(added_t - added_n)(e (P a_i)^T + (e.a_i) P)/l ,  dI_i/da_i = M_i.
  const double hi = 0.5 * ix * dadd / l;
  const Vec3 pa1 = k.a1 - e_a1 * e, pa2 = k.a2 - e_a2 * e;
  const Mat3 I1 = hi * (e * pa1.transpose() + e_a1 * P);
  const Mat3 I2 = hi * (e * pa2.transpose() + e_a2 * P);
  const Mat3 Mm = (0.5 * m) * (p.mass * Mat3::Identity() + p.added_n * P + p.added_t * eeT);

  // Node 1 residual: -N e + ext (+ inertia 1); node 2: +N e + ext (+ inertia 2).
  const Mat3 K = fx * Kax, C = fv * Cax;
  const Mat3 A1 = S - K + I1;  // d(res1)/d(dx)
  const Mat3 A2 = S + K + I2;  // d(res2)/d(dx)
  tangent->k[0][0] = -A1 + C + V + Mm;
  tangent->k[0][1] = A1 - C + V;
  tangent->k[1][0] = -A2 - C + V;
  tangent->k[1][1] = A2 + C + V + Mm;
}

void EvaluateSeabedNode(const SeabedModel& sb, double contact_m2, const Vec3& x, const Vec3& v,
                        Vec3* g, const TangentWeights* w, Mat3* tangent, double band_m) {
  if (!sb.enabled) return;
  const double penetration = sb.z_m - x.z();
  if (penetration <= 0.0) return;
  // Normal force (see the header), never pulling the line down (no suction):
  //   f_n = kA phi(p) + cA psi(p) (-v_z),  s = p / band:
  //   s < 1:  phi = band s^2 (2 - s), phi' = s (4 - 3 s);  psi = s^2 (3 - 2 s), dpsi/dp = 6 s (1 - s) / band
  //   s >= 1: phi = p, phi' = 1, psi = 1, dpsi/dp = 0 (the sharp law k p - c v_z of MoorDyn).
  // The law itself: seabed_law.h (one formula, shared with StrongCoupling's seabed test).
  const SeabedNormal law = SeabedNormalLaw(sb, contact_m2, penetration, v.z(), band_m);
  const double fn = law.fn;
  if (fn <= 0.0) return;
  (*g)(2) -= fn;
  // G_z = -f_n with p = z_b - z:  dG_z/dz = d f_n/dp = kA phi' - cA psi' v_z,  dG_z/dv_z = cA psi.
  const double dfn_dp = law.dfn_dp;
  const double dfn_dvz = law.dfn_dvz;
  if (tangent != nullptr) (*tangent)(2, 2) += SeabedNormalTangentZZ(law, w->force_x, w->force_v);
  if (sb.friction_coefficient <= 0.0) return;
  // Regularised Coulomb: F_t = -mu fn phi(|v_t|) v_t/|v_t|, phi = tanh(|v_t|/v_reg).
  const double vx = v.x(), vy = v.y();
  const double vt = std::hypot(vx, vy);
  if (vt == 0.0) return;
  const double vreg = sb.friction_velocity_m_s;
  const double th = std::tanh(vt / vreg);
  const double mu = sb.friction_coefficient;
  const double ux = vx / vt, uy = vy / vt;
  (*g)(0) += mu * fn * th * ux;
  (*g)(1) += mu * fn * th * uy;
  if (tangent == nullptr) return;
  // d/dv_t of (th * u): (dth/dvt) u u^T + (th/vt)(I - u u^T);  dth/dvt = (1 - th^2)/vreg.
  const double a = (1.0 - th * th) / vreg, b = th / vt;
  Eigen::Matrix2d D;
  D << a * ux * ux + b * (1 - ux * ux), (a - b) * ux * uy, (a - b) * ux * uy,
      a * uy * uy + b * (1 - uy * uy);
  const double fv = w->force_v, fx = w->force_x;
  tangent->block<2, 2>(0, 0) += fv * mu * fn * D;
  // Through f_n: d f_n/dz = -d f_n/dp, d f_n/dv_z as above.
  (*tangent)(0, 2) += mu * th * ux * (fx * -dfn_dp + fv * dfn_dvz);
  (*tangent)(1, 2) += mu * th * uy * (fx * -dfn_dp + fv * dfn_dvz);
}

// ---- EvaluateTrussBlock --------------------------------------------------------------------------
// EvaluateTruss above, rewritten per lane with the reductions spelled out in the order Eigen 3.4
// evaluates them for Vector3d in this build (SSE2 packets of two; FPS_NATIVE may change Eigen's
// choice, and the test would then show it): a.dot(b) and squaredNorm (a0 b0 + a1 b1) + a2 b2; a
// Matrix3d times Vector3d, rows 0 and 1 (P_i0 v0 + P_i1 v1) + P_i2 v2 but row 2
// P_20 v0 + (P_21 v1 + P_22 v2) (measured on 10^5 random products: no other order matches). Every
// Eigen expression of EvaluateTruss reduced to its per-entry operations in their order (scalar
// factors left to right, then the vector), and each branch an exact select of the value the branch
// would produce. The lanes are independent, so the loops vectorise; tests/truss_kernel_test.cc
// checks the bits against EvaluateTruss on every instruction set this machine has.
namespace {

constexpr int kL = kTrussLanes;

[[gnu::always_inline]] inline double Dot3(double a0, double a1, double a2, double b0, double b1, double b2) {
  return (a0 * b0 + a1 * b1) + a2 * b2;
}
[[gnu::always_inline]] inline double Abs(double x) { return __builtin_fabs(x); }
// mask ? a : b for a mask of all bits or none, in integer operations: the bits of a or of b exactly,
// and branch-free for the baseline and AVX2 variants too (whose compare-and-blend of doubles GCC
// does not if-convert in this loop).
[[gnu::always_inline]] inline double Select(std::uint64_t mask, double a, double b) {
  const std::uint64_t bits = (std::bit_cast<std::uint64_t>(a) & mask) | (std::bit_cast<std::uint64_t>(b) & ~mask);
  return std::bit_cast<double>(bits);
}

// What the tangent needs per lane, from the residual pass (one array per quantity, lane-indexed).
struct TangentScratch {
  double e[3][kL], urn[3][kL], Pdv[3][kL], u_e[3][kL], pa1[3][kL], pa2[3][kL];
  std::uint64_t slack[kL], damping[kL], has_w[kL];  // all bits set where true, else 0 (for Select)
  double kax_e[kL], kax_p[kL], kax_c[kL], cax_e[kL], dfdur_e[kL], c2[kL], urn_norm[kL], drag_n[kL],
      drag_n_s[kL], s_scale[kL], hi[kL], e_a1[kL], e_a2[kL], mass[kL], added_n[kL], added_t[kL];
};

// sqrt of every lane of x, in place, vectorised at the width of the variant it is inlined into
// (correctly rounded in every width: the bits of std::sqrt). CMakeLists.txt compiles this file with
// -fno-math-errno, without which std::sqrt is a libm call per lane that GCC does not vectorise (and
// no per-function option turns errno off in GCC 12); before, two lanes at a time by the SSE2
// instruction.
[[gnu::always_inline]] inline void SqrtLanes(double* x) {
  for (int l = 0; l < kL; ++l) x[l] = std::sqrt(x[l]);
}

// Per-lane values handed between the residual pass's loops (split where a square root is taken):
// the third loop reads the unit vector, the axial relative velocity and its normal part the second
// computed, instead of computing them again (the same operations, once: the same bits, three
// divisions and 19 other operations fewer per element).
struct ResidualScratch {
  double len[kL], urn_norm[kL];
  double e[3][kL], s[kL], urn[3][kL];
};

// The residual pass: TrussResult per lane, and (kTangent) the tangent's per-lane quantities.
template <bool kTangent>
[[gnu::always_inline]] inline void ResidualPass(const TrussBlockStepInputs* __restrict in, TrussBlock* __restrict b,
                                               TangentScratch* __restrict t,
                                               double fx, double ix) {
  ResidualScratch r;
  for (int l = 0; l < kL; ++l) {
    const double dx0 = b->x2[0][l] - b->x1[0][l], dx1 = b->x2[1][l] - b->x1[1][l], dx2 = b->x2[2][l] - b->x1[2][l];
    r.len[l] = Dot3(dx0, dx1, dx2, dx0, dx1, dx2);
  }
  SqrtLanes(r.len);
  for (int l = 0; l < kL; ++l) {
    const double dx0 = b->x2[0][l] - b->x1[0][l], dx1 = b->x2[1][l] - b->x1[1][l], dx2 = b->x2[2][l] - b->x1[2][l];
    const double len = r.len[l];
    const double e0 = dx0 / len, e1 = dx1 / len, e2 = dx2 / len;
    const double ur0 = in->ufm[0][l] - 0.5 * (b->v1[0][l] + b->v2[0][l]);
    const double ur1 = in->ufm[1][l] - 0.5 * (b->v1[1][l] + b->v2[1][l]);
    const double ur2 = in->ufm[2][l] - 0.5 * (b->v1[2][l] + b->v2[2][l]);
    const double s = Dot3(ur0, ur1, ur2, e0, e1, e2);
    const double urn0 = ur0 - s * e0, urn1 = ur1 - s * e1, urn2 = ur2 - s * e2;
    r.urn_norm[l] = Dot3(urn0, urn1, urn2, urn0, urn1, urn2);
    r.e[0][l] = e0, r.e[1][l] = e1, r.e[2][l] = e2;
    r.s[l] = s;
    r.urn[0][l] = urn0, r.urn[1][l] = urn1, r.urn[2][l] = urn2;
  }
  SqrtLanes(r.urn_norm);
  for (int l = 0; l < kL; ++l) {
    const double len = r.len[l];
    const double e0 = r.e[0][l], e1 = r.e[1][l], e2 = r.e[2][l];
    const double L0 = in->L0[l];
    // N = EA eps + c deps/dt
    const double dv0 = b->v2[0][l] - b->v1[0][l], dv1 = b->v2[1][l] - b->v1[1][l], dv2 = b->v2[2][l] - b->v1[2][l];
    const double strain = (len - L0) / L0;
    const double strain_rate = Dot3(e0, e1, e2, dv0, dv1, dv2) / L0;
    const double N_raw = in->EA[l] * strain + in->c_axial[l] * strain_rate;
    const bool slack = (in->cable[l] != 0.0) & (N_raw < 0.0);
    const double N = slack ? 0.0 : N_raw;
    // Morison: u_r's axial part s and normal part u_rn from the loop above
    const double s = r.s[l];
    const double urn0 = r.urn[0][l], urn1 = r.urn[1][l], urn2 = r.urn[2][l];
    const double urn_norm = r.urn_norm[l];
    const double drag_n = in->drag_n[l], drag_t = in->drag_t[l];
    const double dnu = drag_n * urn_norm;
    const double dts = drag_t * Abs(s) * s;
    const double fd0 = dnu * urn0 + dts * e0, fd1 = dnu * urn1 + dts * e1, fd2 = dnu * urn2 + dts * e2;
    const double af0 = in->afm[0][l], af1 = in->afm[1][l],
                 af2 = in->afm[2][l];
    const double e_af = Dot3(e0, e1, e2, af0, af1, af2);
    const double disp = in->displaced[l], added_n = in->added_n[l], added_t = in->added_t[l];
    const double at_eaf = added_t * e_af;
    const double ff0 = disp * af0 + added_n * (af0 - e_af * e0) + at_eaf * e0;
    const double ff1 = disp * af1 + added_n * (af1 - e_af * e1) + at_eaf * e1;
    const double ff2 = disp * af2 + added_n * (af2 - e_af * e2) + at_eaf * e2;
    // Residual
    const double h0 = 0.5 * (fd0 + ff0) - 0.0, h1 = 0.5 * (fd1 + ff1) - 0.0,
                 h2 = 0.5 * (fd2 + ff2) - 0.5 * in->wet_weight[l];
    const double mN = -N;
    b->g1[0][l] = mN * e0 - h0;
    b->g1[1][l] = mN * e1 - h1;
    b->g1[2][l] = mN * e2 - h2;
    b->g2[0][l] = N * e0 - h0;
    b->g2[1][l] = N * e1 - h1;
    b->g2[2][l] = N * e2 - h2;
    const double a10 = b->a1[0][l], a11 = b->a1[1][l], a12 = b->a1[2][l];
    const double a20 = b->a2[0][l], a21 = b->a2[1][l], a22 = b->a2[2][l];
    const double e_a1 = Dot3(e0, e1, e2, a10, a11, a12), e_a2 = Dot3(e0, e1, e2, a20, a21, a22);
    const double mass = in->mass[l];
    const double at1 = added_t * e_a1, at2 = added_t * e_a2;
    b->i1[0][l] = 0.5 * (mass * a10 + added_n * (a10 - e_a1 * e0) + at1 * e0);
    b->i1[1][l] = 0.5 * (mass * a11 + added_n * (a11 - e_a1 * e1) + at1 * e1);
    b->i1[2][l] = 0.5 * (mass * a12 + added_n * (a12 - e_a1 * e2) + at1 * e2);
    b->i2[0][l] = 0.5 * (mass * a20 + added_n * (a20 - e_a2 * e0) + at2 * e0);
    b->i2[1][l] = 0.5 * (mass * a21 + added_n * (a21 - e_a2 * e1) + at2 * e1);
    b->i2[2][l] = 0.5 * (mass * a22 + added_n * (a22 - e_a2 * e2) + at2 * e2);
    b->tension[l] = N;
    b->strain[l] = strain;
    if constexpr (kTangent) {
      const double c_axial = in->c_axial[l];
      // P = I - e e^T; Eigen's Matrix3d * Vector3d with SSE2 packets: rows 0-1 as one packet, summed
      // over the columns in order; row 2 by the scalar unrolled reduction, last two terms first.
      const double P00 = 1.0 - e0 * e0, P01 = 0.0 - e0 * e1, P02 = 0.0 - e0 * e2;
      const double P10 = 0.0 - e1 * e0, P11 = 1.0 - e1 * e1, P12 = 0.0 - e1 * e2;
      const double P20 = 0.0 - e2 * e0, P21 = 0.0 - e2 * e1, P22 = 1.0 - e2 * e2;
      t->Pdv[0][l] = (P00 * dv0 + P01 * dv1) + P02 * dv2;
      t->Pdv[1][l] = (P10 * dv0 + P11 * dv1) + P12 * dv2;
      t->Pdv[2][l] = P20 * dv0 + (P21 * dv1 + P22 * dv2);
      t->e[0][l] = e0;
      t->e[1][l] = e1;
      t->e[2][l] = e2;
      t->urn[0][l] = urn0;
      t->urn[1][l] = urn1;
      t->urn[2][l] = urn2;
      t->slack[l] = slack ? ~std::uint64_t{0} : 0;
      t->damping[l] = (!slack) & (c_axial != 0.0) ? ~std::uint64_t{0} : 0;
      t->has_w[l] = urn_norm > 0.0 ? ~std::uint64_t{0} : 0;
      t->kax_e[l] = in->EA[l] / L0;
      t->kax_p[l] = N / len;
      t->kax_c[l] = c_axial / (L0 * len);
      t->cax_e[l] = c_axial / L0;
      const double abs_s = Abs(s);
      const double dadd = added_t - added_n;
      t->dfdur_e[l] = 2.0 * drag_t * abs_s;
      const double c1 = -drag_n * urn_norm + 2.0 * drag_t * abs_s;
      t->c2[l] = -drag_n * s * urn_norm + drag_t * abs_s * s + dadd * e_af;
      t->u_e[0][l] = c1 * urn0 + dadd * (af0 - e_af * e0);
      t->u_e[1][l] = c1 * urn1 + dadd * (af1 - e_af * e1);
      t->u_e[2][l] = c1 * urn2 + dadd * (af2 - e_af * e2);
      t->urn_norm[l] = urn_norm;
      t->drag_n[l] = drag_n;
      t->drag_n_s[l] = drag_n * s;
      t->s_scale[l] = -0.5 * fx / len;
      t->hi[l] = 0.5 * ix * dadd / len;
      t->pa1[0][l] = a10 - e_a1 * e0;
      t->pa1[1][l] = a11 - e_a1 * e1;
      t->pa1[2][l] = a12 - e_a1 * e2;
      t->pa2[0][l] = a20 - e_a2 * e0;
      t->pa2[1][l] = a21 - e_a2 * e1;
      t->pa2[2][l] = a22 - e_a2 * e2;
      t->e_a1[l] = e_a1;
      t->e_a2[l] = e_a2;
      t->mass[l] = mass;
      t->added_n[l] = added_n;
      t->added_t[l] = added_t;
    }
  }
}

// Entry (i, j) of the four tangent blocks on every lane (see EvaluateTruss for the closed form).
template <int i, int j>
[[gnu::always_inline]] inline void TangentEntry(TrussBlock* __restrict b,
                                                                               const TangentScratch* __restrict t,
                                                                               double fx, double fv, double m) {
  constexpr int q = i + 3 * j;
  constexpr double kI = i == j ? 1.0 : 0.0;
  const double v_scale = 0.25 * fv;
  const double m_scale = 0.5 * m;
  for (int l = 0; l < kL; ++l) {
    const double Eij = t->e[i][l] * t->e[j][l];
    const double Pij = kI - Eij;
    // Kax = (EA/L0) E + (N/l) P [+ (c/(L0 l)) e (P dv)^T],  Cax = (c/L0) E; both 0 when slack.
    const double kax_el = t->kax_e[l] * Eij + t->kax_p[l] * Pij;
    const double kax_d = kax_el + (t->kax_c[l] * t->e[i][l]) * t->Pdv[j][l];
    const std::uint64_t damping = t->damping[l];
    const double kax = Select(t->slack[l], 0.0, Select(damping, kax_d, kax_el));
    const double cax_d = t->cax_e[l] * Eij;
    const double cax = Select(damping, cax_d, 0.0);
    // dF/du_r and dF/de P, the w w^T terms where |w| > 0. (Every candidate is computed before the
    // selects, so that they need no speculation of arithmetic: the loop if-converts to blends.)
    const double urn_norm = t->urn_norm[l];
    const double ww = (t->urn[i][l] * t->urn[j][l]) / urn_norm;
    const double dfdur0 = t->dfdur_e[l] * Eij;
    const double dfde0 = t->e[i][l] * t->u_e[j][l] + t->c2[l] * Pij;
    const double dfdur_w = dfdur0 + t->drag_n[l] * (urn_norm * Pij + ww);
    const double dfde_w = dfde0 - t->drag_n_s[l] * ww;
    const double dfdur = Select(t->has_w[l], dfdur_w, dfdur0);
    const double dfde = Select(t->has_w[l], dfde_w, dfde0);
    const double S = t->s_scale[l] * dfde;
    const double V = v_scale * dfdur;
    const double I1 = t->hi[l] * (t->e[i][l] * t->pa1[j][l] + t->e_a1[l] * Pij);
    const double I2 = t->hi[l] * (t->e[i][l] * t->pa2[j][l] + t->e_a2[l] * Pij);
    const double M = m_scale * (t->mass[l] * kI + t->added_n[l] * Pij + t->added_t[l] * Eij);
    const double K = fx * kax, C = fv * cax;
    const double A1 = S - K + I1;
    const double A2 = S + K + I2;
    b->k00[q][l] = -A1 + C + V + M;
    b->k01[q][l] = A1 - C + V;
    b->k10[q][l] = -A2 - C + V;
    b->k11[q][l] = A2 + C + V + M;
  }
}

template <bool kTangent>
[[gnu::always_inline]] inline void BlockBody(const TrussBlockStepInputs* in, TrussBlock* b,
                                             const TangentWeights* w) {
  if constexpr (!kTangent) {
    ResidualPass<false>(in, b, nullptr, 0.0, 0.0);
  } else {
    TangentScratch t;
    const double fx = w->force_x, fv = w->force_v, ix = w->inertia_x, m = w->mass;
    ResidualPass<true>(in, b, &t, fx, ix);
    TangentEntry<0, 0>(b, &t, fx, fv, m);
    TangentEntry<1, 0>(b, &t, fx, fv, m);
    TangentEntry<2, 0>(b, &t, fx, fv, m);
    TangentEntry<0, 1>(b, &t, fx, fv, m);
    TangentEntry<1, 1>(b, &t, fx, fv, m);
    TangentEntry<2, 1>(b, &t, fx, fv, m);
    TangentEntry<0, 2>(b, &t, fx, fv, m);
    TangentEntry<1, 2>(b, &t, fx, fv, m);
    TangentEntry<2, 2>(b, &t, fx, fv, m);
  }
}

// One array's lanes: n1[c][l] = P[3 l + c], n2[c][l] = P[3 (l + 1) + c] (P at node e0).
inline void PackNodeLanes(const double* __restrict P, TrussLanes<3>& n1, TrussLanes<3>& n2) {
  for (int l = 0; l < kTrussLanes; ++l)
    for (int c = 0; c < 3; ++c) {
      n1[c][l] = P[3 * l + c];
      n2[c][l] = P[3 * l + 3 + c];
    }
}
inline void PackBody(const double* X, const double* V, const double* A, int e0, TrussBlock* b) {
  PackNodeLanes(X + 3 * e0, b->x1, b->x2);
  PackNodeLanes(V + 3 * e0, b->v1, b->v2);
  PackNodeLanes(A + 3 * e0, b->a1, b->a2);
}
void PackBaseline(const double* X, const double* V, const double* A, int e0, TrussBlock* b) {
  PackBody(X, V, A, e0, b);
}
// One array's nodes from the lanes' end values n1 (first node) and n2 (second), P at node e0.
inline void ScatterNodeLanes(const TrussLanes<3>& n1, const TrussLanes<3>& n2, bool first, double* __restrict P) {
  for (int c = 0; c < 3; ++c) P[c] = first ? 0.0 + n1[c][0] : P[c] + n1[c][0];
  for (int l = 1; l < kTrussLanes; ++l)
    for (int c = 0; c < 3; ++c) P[3 * l + c] = (0.0 + n2[c][l - 1]) + n1[c][l];
  for (int c = 0; c < 3; ++c) P[3 * kTrussLanes + c] = 0.0 + n2[c][kTrussLanes - 1];
}
inline void ScatterBody(const TrussBlock* b, int e0, bool first, double* G, double* In) {
  ScatterNodeLanes(b->g1, b->g2, first, G + 3 * e0);
  ScatterNodeLanes(b->i1, b->i2, first, In + 3 * e0);
}
void ScatterBaseline(const TrussBlock* b, int e0, bool first, double* G, double* In) {
  ScatterBody(b, e0, first, G, In);
}

void BlockBaseline(const TrussBlockStepInputs* in, TrussBlock* b, const TangentWeights* w) {
  if (w != nullptr)
    BlockBody<true>(in, b, w);
  else
    BlockBody<false>(in, b, w);
}
#if defined(__x86_64__) && defined(__GNUC__)
#define FPS_TRUSS_X86_VARIANTS 1
[[gnu::target("avx2")]] void BlockAvx2(const TrussBlockStepInputs* in, TrussBlock* b, const TangentWeights* w) {
  if (w != nullptr)
    BlockBody<true>(in, b, w);
  else
    BlockBody<false>(in, b, w);
}
[[gnu::target("avx2")]] void PackAvx2(const double* X, const double* V, const double* A, int e0, TrussBlock* b) {
  PackBody(X, V, A, e0, b);
}
[[gnu::target("avx512f")]] void PackAvx512(const double* X, const double* V, const double* A, int e0, TrussBlock* b) {
  PackBody(X, V, A, e0, b);
}
[[gnu::target("avx2")]] void ScatterAvx2(const TrussBlock* b, int e0, bool first, double* G, double* In) {
  ScatterBody(b, e0, first, G, In);
}
[[gnu::target("avx512f")]] void ScatterAvx512(const TrussBlock* b, int e0, bool first, double* G, double* In) {
  ScatterBody(b, e0, first, G, In);
}
[[gnu::target("avx512f")]] void BlockAvx512(const TrussBlockStepInputs* in, TrussBlock* b, const TangentWeights* w) {
  if (w != nullptr)
    BlockBody<true>(in, b, w);
  else
    BlockBody<false>(in, b, w);
}
#endif

}  // namespace

void EvaluateTrussBlock(const TrussBlockStepInputs* inputs, TrussBlock* block, const TangentWeights* w) {
#ifdef FPS_TRUSS_X86_VARIANTS
  switch (ActiveVectorIsa()) {
    case VectorIsa::kAvx512: return BlockAvx512(inputs, block, w);
    case VectorIsa::kAvx2: return BlockAvx2(inputs, block, w);
    case VectorIsa::kBaseline: break;
  }
#endif
  BlockBaseline(inputs, block, w);
}

void EvaluateTrussBlock(TrussBlock* block, const TangentWeights* w) { EvaluateTrussBlock(block, block, w); }

void PackTrussBlockNodes(const double* X, const double* V, const double* A, int e0, TrussBlock* block) {
#ifdef FPS_TRUSS_X86_VARIANTS
  switch (ActiveVectorIsa()) {
    case VectorIsa::kAvx512: return PackAvx512(X, V, A, e0, block);
    case VectorIsa::kAvx2: return PackAvx2(X, V, A, e0, block);
    case VectorIsa::kBaseline: break;
  }
#endif
  PackBaseline(X, V, A, e0, block);
}

void ScatterTrussBlockNodes(const TrussBlock* block, int e0, bool first, double* G, double* In) {
#ifdef FPS_TRUSS_X86_VARIANTS
  switch (ActiveVectorIsa()) {
    case VectorIsa::kAvx512: return ScatterAvx512(block, e0, first, G, In);
    case VectorIsa::kAvx2: return ScatterAvx2(block, e0, first, G, In);
    case VectorIsa::kBaseline: break;
  }
#endif
  ScatterBaseline(block, e0, first, G, In);
}

}  // namespace fps::engine
