#include "engine/line/frame_element.h"

#include <cmath>

#include <Eigen/Geometry>

#include "engine/core/rotations.h"

namespace fps::engine {
namespace {

// --- Forward-mode automatic differentiation ---------------------------------------------------------
// A value and its derivatives with respect to N independent variations: every arithmetic operation
// applies the chain rule to the derivative vector (fixed size: no allocation).
template <int N>
struct Dual {
  using Grad = Eigen::Matrix<double, N, 1>;
  double v = 0.0;
  Grad d = Grad::Zero();
  Dual() = default;
  Dual(double value) : v(value) {}  // NOLINT: constants promote implicitly
  Dual(double value, const Grad& grad) : v(value), d(grad) {}
};

template <int N> Dual<N> operator+(const Dual<N>& a, const Dual<N>& b) { return {a.v + b.v, a.d + b.d}; }
template <int N> Dual<N> operator-(const Dual<N>& a, const Dual<N>& b) { return {a.v - b.v, a.d - b.d}; }
template <int N> Dual<N> operator-(const Dual<N>& a) { return {-a.v, -a.d}; }
template <int N> Dual<N> operator*(const Dual<N>& a, const Dual<N>& b) {
  return {a.v * b.v, a.v * b.d + b.v * a.d};
}
template <int N> Dual<N> operator*(double s, const Dual<N>& a) { return {s * a.v, s * a.d}; }
template <int N> Dual<N> operator*(const Dual<N>& a, double s) { return {s * a.v, s * a.d}; }
template <int N> Dual<N> operator+(const Dual<N>& a, double s) { return {a.v + s, a.d}; }
template <int N> Dual<N> operator+(double s, const Dual<N>& a) { return {a.v + s, a.d}; }
template <int N> Dual<N> operator-(const Dual<N>& a, double s) { return {a.v - s, a.d}; }
template <int N> Dual<N> operator-(double s, const Dual<N>& a) { return {s - a.v, -a.d}; }
template <int N> Dual<N> operator/(const Dual<N>& a, const Dual<N>& b) {
  const double q = a.v / b.v;
  return {q, (a.d - q * b.d) / b.v};
}
template <int N> Dual<N> operator/(const Dual<N>& a, double s) { return {a.v / s, a.d / s}; }
template <int N> Dual<N> operator/(double s, const Dual<N>& b) {
  const double q = s / b.v;
  return {q, (-q / b.v) * b.d};
}
template <int N> Dual<N> sqrt(const Dual<N>& a) {
  const double s = std::sqrt(a.v);
  return {s, a.d / (2.0 * s)};
}
template <int N> Dual<N> sin(const Dual<N>& a) { return {std::sin(a.v), std::cos(a.v) * a.d}; }
template <int N> Dual<N> cos(const Dual<N>& a) { return {std::cos(a.v), -std::sin(a.v) * a.d}; }
template <int N> Dual<N> atan2(const Dual<N>& y, const Dual<N>& x) {
  const double r2 = x.v * x.v + y.v * y.v;
  return {std::atan2(y.v, x.v), (x.v * y.d - y.v * x.d) / r2};
}
inline double Val(double a) { return a; }
template <int N> double Val(const Dual<N>& a) { return a.v; }

// --- Small 3-vectors of any scalar ----------------------------------------------------------------
template <class T>
struct V3 {
  T c[3];
  T& operator[](int i) { return c[i]; }
  const T& operator[](int i) const { return c[i]; }
};
template <class T> V3<T> operator+(const V3<T>& a, const V3<T>& b) { return {{a[0] + b[0], a[1] + b[1], a[2] + b[2]}}; }
template <class T> V3<T> operator-(const V3<T>& a, const V3<T>& b) { return {{a[0] - b[0], a[1] - b[1], a[2] - b[2]}}; }
template <class T> V3<T> operator-(const V3<T>& a) { return {{-a[0], -a[1], -a[2]}}; }
template <class T, class S> V3<T> operator*(const S& s, const V3<T>& a) { return {{s * a[0], s * a[1], s * a[2]}}; }
template <class T> T Dot(const V3<T>& a, const V3<T>& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
template <class T> V3<T> Cross(const V3<T>& a, const V3<T>& b) {
  return {{a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]}};
}
template <class T> T Norm(const V3<T>& a) {
  using std::sqrt;
  return sqrt(Dot(a, a));
}

// c(a) = 1/|a|^2 - (1 + cos|a|)/(2 |a| sin|a|), the [a]x^2 coefficient of J^{-1}; near 0 its Taylor
// series 1/12 + t/720 + t^2/30240 (t = |a|^2), whose truncation error t^3/1209600 is < 1e-12 of 1/12
// for t < 1e-2, where the closed form has lost at most ~3 digits to cancellation (1/t = 100).
template <class T>
T JinvCoefficient(const T& t) {
  using std::cos;
  using std::sin;
  using std::sqrt;
  if (Val(t) < 1e-2) return 1.0 / 12.0 + t * (1.0 / 720.0 + t * (1.0 / 30240.0));
  const T th = sqrt(t);
  return 1.0 / t - (1.0 + cos(th)) / (2.0 * th * sin(th));
}

// J^{-T}(a) m = m + (a x m)/2 + c(a) a x (a x m)  ([a]x^2 is symmetric, [a]x antisymmetric).
template <class T>
V3<T> JinvTransposeTimes(const V3<T>& a, const V3<T>& m) {
  const T c = JinvCoefficient(Dot(a, a));
  const V3<T> axm = Cross(a, m);
  return m + 0.5 * axm + c * Cross(a, axm);
}

// log(R) for a rotation R(a, b) = r[b][a] (r[b] = column b) of angle below kFrameMaxLocalRotation_rad,
// via the unit quaternion (w, q): w = sqrt(1 + tr R)/2 = cos(|theta|/2),
// q = (R21 - R12, R02 - R20, R10 - R01)/(4w), theta = 2 atan2(|q|, w) q/|q|. Near theta = 0 the
// factor 2 atan(s/w)/s (s = |q|) is its series (2/w)(1 - u/3 + u^2/5 - u^3/7), u = s^2/w^2 < 1e-4
// (truncation u^4/9 < 1e-17), which keeps the derivatives finite at theta = 0.
template <class T>
bool LocalLog(const V3<T> r[3], V3<T>* theta) {
  using std::atan2;
  using std::sqrt;
  const T tr = r[0][0] + r[1][1] + r[2][2];
  const double w_min = std::cos(0.5 * kFrameMaxLocalRotation_rad);
  if (!(Val(tr) + 1.0 >= 4.0 * w_min * w_min)) return false;
  const T w = 0.5 * sqrt(1.0 + tr);
  const T inv4w = 1.0 / (4.0 * w);
  const V3<T> q{{(r[1][2] - r[2][1]) * inv4w, (r[2][0] - r[0][2]) * inv4w, (r[0][1] - r[1][0]) * inv4w}};
  const T s2 = Dot(q, q);
  const T u = s2 / (w * w);
  T factor;
  if (Val(u) < 1e-4) {
    factor = (2.0 / w) * (1.0 - u * (1.0 / 3.0 - u * (1.0 / 5.0 - u * (1.0 / 7.0))));
  } else {
    const T s = sqrt(s2);
    factor = 2.0 * atan2(s, w) / s;
  }
  *theta = factor * q;
  return true;
}

// The element's internal force (frame_element.h) for any scalar type. x_i, the triads' columns
// Q_i[j] and the velocity difference dv are the inputs; f[0..11] the output.
template <class T>
bool ElasticForce(const FrameElementProps& p, const V3<T>& x1, const V3<T>& x2, const V3<T> Q1[3],
                  const V3<T> Q2[3], const Vec3& dv, V3<T> f[4], FrameResult* loc) {
  const V3<T> d = x2 - x1;
  const T l = Norm(d);
  if (!(Val(l) > 0.0)) return false;
  const V3<T> e1 = (1.0 / l) * d;
  const V3<T> pm = 0.5 * (Q1[1] + Q2[1]);
  const V3<T> c = Cross(e1, pm);
  const T cn = Norm(c);
  // p within ~1e-6 rad of e1: the element frame's twist is undefined.
  if (!(Val(cn) > 1e-6 * Val(Norm(pm)))) return false;
  const V3<T> e3 = (1.0 / cn) * c;
  const V3<T> e2 = Cross(e3, e1);
  const V3<T> E[3] = {e1, e2, e3};

  // Local rotations: R_i(a, b) = e_a . Q_i[b]; stored column-wise r[b][a].
  V3<T> th[2];
  for (int i = 0; i < 2; ++i) {
    const V3<T>* Q = i == 0 ? Q1 : Q2;
    V3<T> r[3];
    for (int b = 0; b < 3; ++b)
      for (int a = 0; a < 3; ++a) r[b][a] = Dot(E[a], Q[b]);
    if (!LocalLog(r, &th[i])) return false;
  }

  const double inv_L0 = 1.0 / p.L0;
  const T N = p.EA * (l - p.L0) * inv_L0 + (p.c_axial * inv_L0) * (e1[0] * dv.x() + e1[1] * dv.y() + e1[2] * dv.z());
  const V3<T> m1{{p.GJ * inv_L0 * (th[0][0] - th[1][0]), p.EI2 * inv_L0 * (4.0 * th[0][1] + 2.0 * th[1][1]),
                  p.EI3 * inv_L0 * (4.0 * th[0][2] + 2.0 * th[1][2])}};
  const V3<T> m2{{p.GJ * inv_L0 * (th[1][0] - th[0][0]), p.EI2 * inv_L0 * (2.0 * th[0][1] + 4.0 * th[1][1]),
                  p.EI3 * inv_L0 * (2.0 * th[0][2] + 4.0 * th[1][2])}};
  const V3<T> j1 = JinvTransposeTimes(th[0], m1), j2 = JinvTransposeTimes(th[1], m2);
  const V3<T> mu1 = j1[0] * e1 + j1[1] * e2 + j1[2] * e3;
  const V3<T> mu2 = j2[0] * e1 + j2[1] * e2 + j2[2] * e3;
  const V3<T> M = mu1 + mu2;
  const T Me1 = Dot(M, e1);
  const T pe1 = Dot(pm, e1), pe2 = Dot(pm, e2);
  const T inv_l = 1.0 / l;
  f[2] = N * e1 + inv_l * Cross(e1, M) + (Me1 * pe1 / pe2 * inv_l) * e3;
  f[0] = -f[2];
  const T twist = Me1 / (2.0 * pe2);
  f[1] = mu1 - twist * Cross(Q1[1], e3);
  f[3] = mu2 - twist * Cross(Q2[1], e3);
  if (loc != nullptr) {
    loc->tension = Val(N);
    loc->strain = (Val(l) - p.L0) * inv_L0;
    for (int a = 0; a < 3; ++a) {
      for (int r = 0; r < 3; ++r) loc->E(r, a) = Val(E[a][r]);
      loc->theta1(a) = Val(th[0][a]);
      loc->theta2(a) = Val(th[1][a]);
      loc->m1(a) = Val(m1[a]);
      loc->m2(a) = Val(m2[a]);
    }
  }
  return true;
}

}  // namespace

bool EvaluateFrame(const FrameElementProps& p, const FrameKinematics& k, FrameResult* out,
                   FrameTangent* tangent) {
  const Vec3 dv = k.v2 - k.v1;
  if (tangent == nullptr) {
    V3<double> x1{{k.x1.x(), k.x1.y(), k.x1.z()}}, x2{{k.x2.x(), k.x2.y(), k.x2.z()}};
    V3<double> Q1[3], Q2[3];
    for (int j = 0; j < 3; ++j)
      for (int r = 0; r < 3; ++r) {
        Q1[j][r] = k.Q1(r, j);
        Q2[j][r] = k.Q2(r, j);
      }
    V3<double> f[4];
    if (!ElasticForce<double>(p, x1, x2, Q1, Q2, dv, f, out)) return false;
    for (int b = 0; b < 4; ++b)
      for (int r = 0; r < 3; ++r) out->f(3 * b + r) = f[b][r];
    return true;
  }

  // Seeds: variables 0-2 dx1, 3-5 dth1, 6-8 dx2, 9-11 dth2. A spin dth moves a triad column q to
  // q + dth x q, so d q / d dth_k = e_k x q.
  using D = Dual<12>;
  V3<D> x1, x2, Q1[3], Q2[3];
  for (int r = 0; r < 3; ++r) {
    x1[r] = D(k.x1(r));
    x1[r].d(r) = 1.0;
    x2[r] = D(k.x2(r));
    x2[r].d(6 + r) = 1.0;
  }
  for (int j = 0; j < 3; ++j) {
    const Vec3 q1 = k.Q1.col(j), q2 = k.Q2.col(j);
    for (int r = 0; r < 3; ++r) {
      Q1[j][r] = D(q1(r));
      Q2[j][r] = D(q2(r));
    }
    for (int kk = 0; kk < 3; ++kk) {
      const Vec3 a1 = Vec3::Unit(kk).cross(q1), a2 = Vec3::Unit(kk).cross(q2);
      for (int r = 0; r < 3; ++r) {
        Q1[j][r].d(3 + kk) = a1(r);
        Q2[j][r].d(9 + kk) = a2(r);
      }
    }
  }
  V3<D> f[4];
  if (!ElasticForce<D>(p, x1, x2, Q1, Q2, dv, f, out)) return false;
  for (int b = 0; b < 4; ++b)
    for (int r = 0; r < 3; ++r) {
      out->f(3 * b + r) = f[b][r].v;
      tangent->K.row(3 * b + r) = f[b][r].d.transpose();
    }
  // Axial damping: f = ... + N f_N, f_N = [-e1 0 e1 0], dN/dv2 = -dN/dv1 = (c/L0) e1^T.
  tangent->C.setZero();
  if (p.c_axial != 0.0) {
    const Vec3 e1 = out->E.col(0);
    const Mat3 ee = (p.c_axial / p.L0) * e1 * e1.transpose();
    tangent->C.block<3, 3>(0, 0) = ee;
    tangent->C.block<3, 3>(0, 3) = -ee;
    tangent->C.block<3, 3>(6, 0) = -ee;
    tangent->C.block<3, 3>(6, 3) = ee;
  }
  return true;
}

Mat3 RotationExp(const Vec3& a) {
  const double t = a.norm();
  if (t < 1e-12) return Mat3::Identity() + Skew(a);
  return Eigen::AngleAxisd(t, a / t).toRotationMatrix();
}

Vec3 RotationLog(const Mat3& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

Mat3 LeftJacobian(const Vec3& a) {
  const double t2 = a.squaredNorm();
  const Mat3 S = Skew(a);
  double c1, c2;  // (1 - cos t)/t^2, (t - sin t)/t^3; Taylor series below 1e-4 (error ~ t^6)
  if (t2 < 1e-4) {
    c1 = 0.5 - t2 / 24.0 + t2 * t2 / 720.0;
    c2 = 1.0 / 6.0 - t2 / 120.0 + t2 * t2 / 5040.0;
  } else {
    const double t = std::sqrt(t2);
    c1 = (1.0 - std::cos(t)) / t2;
    c2 = (t - std::sin(t)) / (t2 * t);
  }
  return Mat3::Identity() + c1 * S + c2 * S * S;
}

Mat3 LeftJacobianInverse(const Vec3& a) {
  const Mat3 S = Skew(a);
  return Mat3::Identity() - 0.5 * S + JinvCoefficient(a.squaredNorm()) * S * S;
}

}  // namespace fps::engine
