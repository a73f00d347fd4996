#pragma once
// Nonlinear two-node truss element with Morison loads: the per-element kernel every line driver calls.
//
// Sign convention (the one the Newmark driver expects): every node obeys
//     I(x, a) + G(x, v, t) = 0          (free nodes)
// where I = M(x) a is the inertia (structural + normal/axial added mass, lumped half per node) and
// G = internal resisting force - external force (weight, Morison drag, fluid inertia). A prescribed
// node's reaction (the force the support applies to the line) is I + G at that node.
#include "engine/core/types.h"
#include "engine/line/line_model.h"

namespace fps::engine {

// Everything the element reads: node positions, velocities, the acceleration the inertia term uses
// (for the generalized-alpha family, a blend of a_n and a_{n+1}), and the undisturbed fluid velocity and
// acceleration at both nodes (frozen within a step; see LineSolver).
struct TrussKinematics {
  Vec3 x1, x2, v1, v2, a1, a2, uf1, uf2, af1, af2;
};

// Coefficients of the Newton tangent J = mass*M + inertia_x*d(M a)/dx + force_x*dG/dx + force_v*dG/dv.
// Newmark with alpha_m/alpha_f: mass = (1-alpha_m)/(beta dt^2), inertia_x = 1, force_x = 1-alpha_f,
// force_v = (1-alpha_f) gamma/(beta dt). Statics: force_x = 1, the rest 0.
struct TangentWeights {
  double mass = 0.0;
  double inertia_x = 0.0;
  double force_x = 0.0;
  double force_v = 0.0;
};

struct TrussResult {
  Vec3 g1, g2;      // G on node 1, node 2
  Vec3 i1, i2;      // M(x) a on node 1, node 2
  double tension;   // effective tension N (after the no-compression clip)
  double strain;    // engineering strain (l - L0)/L0
};

// 3x3 blocks of the element tangent: k[r][c] = d(residual at node r)/d(x at node c), r, c in {0, 1}.
struct TrussTangent {
  Mat3 k[2][2];
};

// kTrussLanes elements side by side (structure of arrays: lane l of every array is element l of the
// block), for EvaluateTrussBlock. LineSolver packs its elements into blocks of this many.
inline constexpr int kTrussLanes = 8;
template <int N>
using TrussLanes = double[N][kTrussLanes];
// The block's inputs that do not change within a time step: the element properties (cable = 1 where
// the no-compression clip applies: !compression and not allow_compression, else 0) and the frozen
// fluid kinematics, of which the element reads only the midpoint values ufm = 0.5 * (uf1 + uf2) and
// afm = 0.5 * (af1 + af2) (computed so, in these operations: EvaluateTruss's bits). LineSolver keeps
// one per block of its line, packed when they change, and passes it beside its TrussBlock.
struct alignas(64) TrussBlockStepInputs {
  double L0[kTrussLanes], EA[kTrussLanes], c_axial[kTrussLanes], mass[kTrussLanes], wet_weight[kTrussLanes],
      drag_n[kTrussLanes], drag_t[kTrussLanes], added_n[kTrussLanes], added_t[kTrussLanes],
      displaced[kTrussLanes], cable[kTrussLanes];
  TrussLanes<3> ufm, afm;
};
struct alignas(64) TrussBlock : TrussBlockStepInputs {
  template <int N>
  using Lanes = TrussLanes<N>;
  // Inputs: TrussBlockStepInputs and the rest of TrussKinematics, component k of a vector in row k.
  Lanes<3> x1, x2, v1, v2, a1, a2;
  // Outputs: TrussResult, and the tangent blocks k00, k01, k10, k11 (entry (i, j) in row i + 3 j).
  Lanes<3> g1, g2, i1, i2;
  double tension[kTrussLanes], strain[kTrussLanes];
  Lanes<9> k00, k01, k10, k11;
};

// EvaluateTruss on every lane of the block (w == nullptr: the residual outputs only), vectorised
// across the lanes. Each lane goes through exactly the IEEE operations of EvaluateTruss on its
// element, in the same order (-ffp-contract=off: no fused multiply-adds), so every lane's outputs
// are EvaluateTruss's bits, for every instruction set it is compiled for (baseline, AVX2, AVX-512F:
// the one the Airy kernels use, airy_kernels.h ActiveVectorIsa; tests/truss_kernel_test.cc).
// Lanes hold any finite element (fill unused ones with a copy of a used one). No allocation.
void EvaluateTrussBlock(TrussBlock* block, const TangentWeights* w);
// The same with the step inputs read from `inputs` instead of the block's own (its
// TrussBlockStepInputs part is then not read): how LineSolver evaluates, without copying them.
void EvaluateTrussBlock(const TrussBlockStepInputs* inputs, TrussBlock* block, const TangentWeights* w);
// The node kinematics of a full block from node-major arrays (node j's vector at [3 j, 3 j + 3)):
// lane l is the element from node e0 + l to e0 + l + 1, x1[c][l] = X[3 (e0 + l) + c],
// x2[c][l] = X[3 (e0 + l + 1) + c], and likewise v from V, a from A (reads nodes e0 .. e0 + 8).
// Plain copies (no arithmetic), compiled for the instruction set EvaluateTrussBlock uses.
void PackTrussBlockNodes(const double* X, const double* V, const double* A, int e0, TrussBlock* block);
// A full block's nodal residual and inertia added into node-major arrays in element order, as one
// element at a time would: nodes e0 + 1 .. e0 + 7 get (0.0 + g2 of the element before) + g1 of
// their own, node e0 + 8 gets 0.0 + g2 of the last lane, node e0 gets += g1 of the first lane (or
// 0.0 + g1 when first: e0 = 0, nothing written before). Likewise the inertia (i1, i2) into In.
void ScatterTrussBlockNodes(const TrussBlock* block, int e0, bool first, double* G, double* In);

// Evaluates the element's contributions; when tangent != nullptr also its weighted tangent.
// Drag and fluid inertia use the element-midpoint relative kinematics (mean of the node values),
// split into normal and axial parts with the element's current unit vector e:
//   u_r = (uf1+uf2)/2 - (v1+v2)/2,  s = u_r.e,  u_rn = u_r - s e,
//   F_drag = drag_n |u_rn| u_rn + drag_t |s| s e,
//   F_fluid_inertia = displaced a_f + added_n (I - e e^T) a_f + added_t e e^T a_f,  a_f = (af1+af2)/2,
// each shared half and half between the nodes. The tangent is exact (central differences agree) for
// frozen fluid kinematics; the spatial gradient of the wave field is not linearised.
// allow_compression = true ignores the cable clip (statics iterates through states where coarse
// chords of a curved catenary are shorter than their stretched arcs; see LineSolver::SolveStatics).
void EvaluateTruss(const ElementProps& p, const TrussKinematics& k, TrussResult* out,
                   const TangentWeights* w, TrussTangent* tangent, bool allow_compression = false);

// Seabed contact at one node (flat seabed z_b): penalty normal force with damping, no suction, and
// regularised Coulomb friction on the horizontal velocity. Adds to g (G convention) and, when
// tangent != nullptr, to the weighted 3x3 node tangent (exact: central differences agree).
// Normal force at penetration p = z_b - z > 0, with kA = k * contact, cA = c * contact:
//   f_n = max(0, kA phi(p) - cA psi(p) v_z)
// band_m = 0 is the sharp penalty law of MoorDyn, phi = p, psi = 1: its damping force jumps from 0 to
// -cA v_z the moment a sinking node touches down, a discontinuous residual on which Newton can
// cycle for ever between "in contact" and "not in contact" (measured: every StC step cut of
// scenarios/verification/moored_hull_decay.yaml was such a 2-cycle at the touchdown node). band_m > 0
// blends both terms in over 0 <= p < band_m with cubic Hermite polynomials (s = p / band_m):
//   phi = band_m s^2 (2 - s)   (phi(0) = phi'(0) = 0; phi = band_m, phi' = 1 at s = 1),
//   psi = s^2 (3 - 2 s)        (psi(0) = psi'(0) = 0; psi = 1, psi' = 0 at s = 1),
// so f_n is C1 in p at touchdown for any v_z and exactly the sharp law for p >= band_m.
// LineSolver uses band_m = SeabedModel::smoothing_fraction times the node's resting penetration.
void EvaluateSeabedNode(const SeabedModel& sb, double contact_m2, const Vec3& x, const Vec3& v,
                        Vec3* g, const TangentWeights* w, Mat3* tangent, double band_m = 0.0);

}  // namespace fps::engine
