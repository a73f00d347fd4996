#pragma once
// Two-node 3D frame (beam) element for large displacements and rotations: the elastic kernel of
// FrameLineSolver. 6 DOFs per node: position x_i and a node triad Q_i (rotation matrix whose columns
// are the section's material axes: t = tangent, n, b; a naturally straight beam is stress free when
// Q_1 = Q_2 = the element frame E).
//
// Formulation: the corotational beam of Crisfield (1990) in the consistent form of Battini & Pacoste
// (2002, Comput. Methods Appl. Mech. Engrg. 191, 1755-1789): a rigid element frame E = [e1 e2 e3]
// follows the element, the deformation relative to it is small and is resisted by the linear
// Euler-Bernoulli beam (cubic Hermite bending, linear axial and torsion). Chosen over a geometrically
// exact (Simo-Reissner) element because it needs no shear stiffness (risers and umbilicals give only
// EA, EI, GJ; a shear penalty would add a stiff, useless mode), it is exact for the linear cantilever
// with one element, and it keeps the truss element's chord for the Morison loads.
//
//   element frame:  e1 = (x2 - x1)/l,  p = (Q1 n0 + Q2 n0)/2 (mean of the nodes' second axes),
//                   e3 = e1 x p / |e1 x p|,  e2 = e3 x e1
//   local rotation: R_i = E^T Q_i,  theta_i = log(R_i) (rotation vector, local components)
//   axial:          u = l - L0,  N = EA u / L0 + c_axial e1.(v2 - v1) / L0
//   local moments:  m_1 = [GJ (th1x - th2x), EI2 (4 th1y + 2 th2y), EI3 (4 th1z + 2 th2z)] / L0
//                   m_2 = [GJ (th2x - th1x), EI2 (2 th1y + 4 th2y), EI3 (2 th1z + 4 th2z)] / L0
// (EI2 bends about e2, EI3 about e3). The strain energy is U = N-part + (1/2) theta^T K_b theta; its
// variation with respect to the spatial variations dx_i and spins dth_i (Q_i -> exp([dth_i]x) Q_i) is
//   dU = f . [dx1 dth1 dx2 dth2]
// with, M = mu_1 + mu_2, mu_i = E J^{-T}(theta_i) m_i (J the left Jacobian of exp, theta_i local),
// eta = (p.e1)/(p.e2):
//   f_x2 = N e1 + (e1 x M)/l + (M.e1) eta e3 / l,   f_x1 = -f_x2
//   f_th_i = mu_i - (M.e1) (p_i x e3) / (2 p.e2)
// (the last terms are the element frame's spin: its twist follows p, its bending follows e1). f is the
// internal resisting force (G convention of truss_element.h: G = internal - external).
//
// Tangent: K = df/d[x1 th1 x2 th2] with respect to the same spatial variations, computed by forward-
// mode automatic differentiation of the force expressions above (12 directional derivatives carried
// through the arithmetic in one pass: exact to round-off, no step size, no truncation error); the
// tests compare it with central differences. K is not symmetric away from equilibrium (spins are not
// coordinates), so the line is factorised by block LU.
#include "engine/core/types.h"

namespace fps::engine {

struct FrameElementProps {
  double L0 = 0.0;       // unstretched length [m]
  double EA = 0.0;       // axial stiffness [N]
  double c_axial = 0.0;  // axial damping [N s]
  double EI2 = 0.0;      // bending stiffness about e2 [N m^2]
  double EI3 = 0.0;      // bending stiffness about e3 [N m^2]
  double GJ = 0.0;       // torsional stiffness [N m^2]
};

struct FrameKinematics {
  Vec3 x1, x2;  // node positions
  Mat3 Q1, Q2;  // node triads (columns: material axes in global components)
  Vec3 v1, v2;  // node velocities (axial damping only)
};

struct FrameResult {
  Eigen::Matrix<double, 12, 1> f = Eigen::Matrix<double, 12, 1>::Zero();  // [f_x1 f_th1 f_x2 f_th2] (N, N m)
  double tension = 0.0;            // N (effective tension; no cable clip: a frame takes compression)
  double strain = 0.0;             // (l - L0)/L0
  Mat3 E = Mat3::Identity();       // element frame, columns e1 e2 e3
  Vec3 theta1 = Vec3::Zero(), theta2 = Vec3::Zero();  // local rotations of the node triads rel. to E [rad]
  Vec3 m1 = Vec3::Zero(), m2 = Vec3::Zero();  // local end moments (see the header), local comps [N m]
};

// d f / d[x1 th1 x2 th2] (spatial variations) and d f / d[v1 v2].
struct FrameTangent {
  Eigen::Matrix<double, 12, 12> K;
  Eigen::Matrix<double, 12, 6> C;
};

// Largest rotation of a node triad relative to its element frame that the element accepts [rad]:
// beyond it log(R) loses accuracy and the element's small-deformation assumption is void (the mesh
// is too coarse for the curvature, or a Newton iterate went astray). ~127 degrees.
inline constexpr double kFrameMaxLocalRotation_rad = 2.2;

// Evaluates the element; when tangent != nullptr also its exact tangent. Returns false when the
// element is degenerate (zero length, p parallel to e1) or a local rotation exceeds
// kFrameMaxLocalRotation_rad; out is then unusable.
bool EvaluateFrame(const FrameElementProps& p, const FrameKinematics& k, FrameResult* out,
                   FrameTangent* tangent);

// --- Finite rotations (spatial/left convention, rotation vectors in radians) -------------------------
// Rodrigues: exp([a]x).
Mat3 RotationExp(const Vec3& a);
// Principal logarithm (|result| <= pi) of a rotation matrix.
Vec3 RotationLog(const Mat3& R);
// Left Jacobian of exp, exp([a + d]x) = exp([J(a) d]x) exp([a]x) + O(d^2):
//   J(a) = I + (1 - cos|a|)/|a|^2 [a]x + (|a| - sin|a|)/|a|^3 [a]x^2
Mat3 LeftJacobian(const Vec3& a);
// Its inverse: J^{-1}(a) = I - [a]x/2 + (1/|a|^2 - (1 + cos|a|)/(2|a| sin|a|)) [a]x^2.
Mat3 LeftJacobianInverse(const Vec3& a);

}  // namespace fps::engine
