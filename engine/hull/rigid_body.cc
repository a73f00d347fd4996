#include "engine/hull/rigid_body.h"

#include <cmath>

#include <Eigen/LU>

#include "engine/core/error.h"
#include "engine/core/rotations.h"

namespace fps::engine {

namespace {

[[noreturn]] void Fail(double t_s, double norm, const std::string& what) {
  NumericalFailure f;
  f.time_s = t_s;
  f.norm = norm;
  f.what = what;
  throw NumericalError(f);
}

[[noreturn]] void FailGimbal(double t_s, const Vec3& euler, const char* how) {
  std::ostringstream os;
  os << "rigid body: Euler-angle singularity (pitch ±90°): pitch = " << euler.y() / kDegToRad << " deg, "
     << how;
  Fail(t_s, euler.y() / kDegToRad, os.str());
}

// A step may jump over the singular band |cos α| <= kGimbalCosLimit without landing in it; cos α
// changing sign between the step's start and a stage (or the result) means the pitch crossed ±90°.
void DemandSameSideOfGimbalLock(double cos_alpha_start, const RigidBodyState& s, double t_s) {
  if (std::cos(s.euler.y()) * cos_alpha_start <= 0.0) FailGimbal(t_s, s.euler, "crossed within one RK4 step");
}

// s + h d, componentwise on the 12 states.
RigidBodyState Advance(const RigidBodyState& s, const RigidBodyDerivative& d, double h) {
  RigidBodyState r;
  r.position = s.position + h * d.position_dot;
  r.euler = s.euler + h * d.euler_dot;
  r.velocity = s.velocity + h * d.velocity_dot;
  r.omega = s.omega + h * d.omega_dot;
  return r;
}

}  // namespace

RigidBodyDerivative Derivative(const RigidBodyProperties& props, const RigidBodyState& s,
                               const HullLoads& loads, double t_s) {
  FPS_DEMAND(props.mass_kg > 0.0, "rigid body mass must be > 0, got " << props.mass_kg);
  if (NearGimbalLock(s.euler)) FailGimbal(t_s, s.euler, "|cos(pitch)| <= kGimbalCosLimit (1e-3)");
  const Mat3 A = GlobalToBody(s.euler);
  const Mat3 At = A.transpose();
  const Vec3 w_g = At * s.omega;
  const Mat3 I_g = At * props.inertia_body_kg_m2 * A;

  // [m I + A_tt, A_tr; A_rt, I_g + A_rr] [a_G; ω̇_g] = [F; M − ω_g × (I_g ω_g)]
  Mat6 M = loads.added_mass;
  M.topLeftCorner<3, 3>().diagonal().array() += props.mass_kg;
  M.bottomRightCorner<3, 3>() += I_g;
  Vec6 rhs;
  rhs.head<3>() = loads.force;
  rhs.tail<3>() = loads.moment - w_g.cross(I_g * w_g);

  // Symmetric diagonal scaling D M D with D = diag(1/√M_ii): the scaled matrix has a unit diagonal,
  // so its condition number measures near-singularity rather than the kg vs kg m² unit mismatch.
  Vec6 scale;
  for (int i = 0; i < 6; ++i) {
    const double d = M(i, i);
    if (!(d > 0.0) || !std::isfinite(d)) {
      std::ostringstream os;
      os << "rigid body: mass matrix diagonal entry " << i << " is " << d << " (must be finite and > 0)";
      Fail(t_s, d, os.str());
    }
    scale(i) = 1.0 / std::sqrt(d);
  }
  const Mat6 Ms = scale.asDiagonal() * M * scale.asDiagonal();
  const Eigen::PartialPivLU<Mat6> lu(Ms);
  const double rcond = lu.rcond();
  if (!(rcond >= kMinMassMatrixRcond)) {
    std::ostringstream os;
    os << "rigid body: singular 6x6 mass matrix (scaled reciprocal condition number " << rcond
       << " < " << kMinMassMatrixRcond << ")";
    Fail(t_s, rcond, os.str());
  }
  const Vec6 acc = scale.cwiseProduct(lu.solve(scale.cwiseProduct(rhs)));
  if (!acc.allFinite()) {
    std::ostringstream os;
    os << "rigid body: non-finite acceleration (loads |F| = " << loads.force.norm()
       << " N, |M| = " << loads.moment.norm() << " N m)";
    Fail(t_s, rhs.norm(), os.str());
  }

  RigidBodyDerivative d;
  d.position_dot = s.velocity;
  d.euler_dot = BodyOmegaToEulerRate(s.euler) * s.omega;
  d.velocity_dot = acc.head<3>();
  d.omega_dot = A * acc.tail<3>();
  return d;
}

RigidBodyState Rk4Step(const RigidBodyProperties& props, const RigidBodyState& s, double t_s,
                       double dt_s, RigidBodyLoads& loads) {
  const double h = dt_s, h2 = 0.5 * dt_s;
  const double cos_alpha = std::cos(s.euler.y());
  HullLoads L;
  loads.Evaluate(s, t_s, L);
  const RigidBodyDerivative k1 = Derivative(props, s, L, t_s);
  const RigidBodyState s2 = Advance(s, k1, h2);
  DemandSameSideOfGimbalLock(cos_alpha, s2, t_s + h2);
  loads.Evaluate(s2, t_s + h2, L);
  const RigidBodyDerivative k2 = Derivative(props, s2, L, t_s + h2);
  const RigidBodyState s3 = Advance(s, k2, h2);
  DemandSameSideOfGimbalLock(cos_alpha, s3, t_s + h2);
  loads.Evaluate(s3, t_s + h2, L);
  const RigidBodyDerivative k3 = Derivative(props, s3, L, t_s + h2);
  const RigidBodyState s4 = Advance(s, k3, h);
  DemandSameSideOfGimbalLock(cos_alpha, s4, t_s + h);
  loads.Evaluate(s4, t_s + h, L);
  const RigidBodyDerivative k4 = Derivative(props, s4, L, t_s + h);

  // s + dt/6 (k1 + 2 k2 + 2 k3 + k4)
  RigidBodyState out;
  const double c = h / 6.0;
  out.position = s.position + c * (k1.position_dot + 2.0 * k2.position_dot + 2.0 * k3.position_dot +
                                   k4.position_dot);
  out.euler = s.euler + c * (k1.euler_dot + 2.0 * k2.euler_dot + 2.0 * k3.euler_dot + k4.euler_dot);
  out.velocity = s.velocity + c * (k1.velocity_dot + 2.0 * k2.velocity_dot + 2.0 * k3.velocity_dot +
                                   k4.velocity_dot);
  out.omega = s.omega + c * (k1.omega_dot + 2.0 * k2.omega_dot + 2.0 * k3.omega_dot + k4.omega_dot);
  DemandSameSideOfGimbalLock(cos_alpha, out, t_s + h);
  return out;
}

Vec3 BodyPointPosition(const RigidBodyState& s, const Vec3& X_body) {
  return s.position + BodyToGlobal(s.euler) * X_body;
}

Vec3 BodyPointVelocity(const RigidBodyState& s, const Vec3& X_body) {
  const Mat3 At = BodyToGlobal(s.euler);
  return s.velocity + (At * s.omega).cross(At * X_body);
}

Vec3 BodyPointAcceleration(const RigidBodyState& s, const Vec3& a_G, const Vec3& omega_dot_body,
                           const Vec3& X_body) {
  const Mat3 At = BodyToGlobal(s.euler);
  const Vec3 r = At * X_body;
  const Vec3 w_g = At * s.omega;
  return a_G + (At * omega_dot_body).cross(r) + w_g.cross(w_g.cross(r));
}

Vec3 GlobalOmega(const RigidBodyState& s) { return BodyToGlobal(s.euler) * s.omega; }

double KineticEnergy(const RigidBodyProperties& props, const RigidBodyState& s) {
  return 0.5 * props.mass_kg * s.velocity.squaredNorm() +
         0.5 * s.omega.dot(props.inertia_body_kg_m2 * s.omega);
}

Vec3 AngularMomentumGlobal(const RigidBodyProperties& props, const RigidBodyState& s) {
  return BodyToGlobal(s.euler) * (props.inertia_body_kg_m2 * s.omega);
}

void AddForceAtPoint(const Vec3& x_G, const Vec3& point, const Vec3& force, HullLoads& out) {
  out.force += force;
  out.moment += (point - x_G).cross(force);
}

}  // namespace fps::engine
