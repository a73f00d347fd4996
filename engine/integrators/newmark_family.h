#pragma once
// The Newmark family of implicit integrators with Newton-Raphson, written once for any system that
// can load a residual and solve a correction (STYLE.md: Chrono's seam). The same driver advances one
// mooring line (weak coupling), an SDOF oscillator (tests), and later the coupled system.
//
// Update (Newmark 1959):
//   d_{n+1} = d_n + dt v_n + dt^2 [(1/2 - beta) a_n + beta a_{n+1}]
//   v_{n+1} = v_n + dt [(1 - gamma) a_n + gamma a_{n+1}]
// Equilibrium, in the generalized-alpha form that contains the whole family (Chung & Hulbert 1993,
// endpoint-weighted variant):
//   M(d_{n+1}) [(1-alpha_m) a_{n+1} + alpha_m a_n] + (1-alpha_f) G(d_{n+1}, v_{n+1}, t_{n+1})
//       + alpha_f G(d_n, v_n, t_n) = 0,
// with G = internal - external force. Members:
//   Newmark:            alpha_m = alpha_f = 0, free beta, gamma (trapezoidal: 1/4, 1/2)
//   HHT-alpha (Hilber, Hughes & Taylor 1977), alpha in [-1/3, 0]:
//                       alpha_m = 0, alpha_f = -alpha, gamma = 1/2 - alpha, beta = (1 - alpha)^2/4
//   WBZ-alpha (Wood, Bossak & Zienkiewicz 1980), alpha_B <= 0:
//                       alpha_m = alpha_B, alpha_f = 0, gamma = 1/2 - alpha_B, beta = (1 - alpha_B)^2/4
//   generalized-alpha (Chung & Hulbert 1993), rho_inf in [0, 1]:
//                       alpha_m = (2 rho - 1)/(rho + 1), alpha_f = rho/(rho + 1),
//                       gamma = 1/2 - alpha_m + alpha_f, beta = (1 - alpha_m + alpha_f)^2/4
#include <string>

#include <Eigen/Core>

#include "engine/io/scenario.h"
#include "engine/line/truss_element.h"

namespace fps::engine {

struct NewmarkParams {
  double beta = 0.25, gamma = 0.5, alpha_m = 0.0, alpha_f = 0.0;
  std::string name = "newmark";

  static NewmarkParams Newmark(double beta, double gamma);
  static NewmarkParams Hht(double alpha);
  static NewmarkParams Wbz(double alpha_b);
  static NewmarkParams GeneralizedAlpha(double rho_inf);
  static NewmarkParams FromSpec(const IntegratorSpec& spec);
};

// Newton's norms of one iteration (see NewmarkIntegrator::Step): of the residual r its 2-norm (line
// search, tangent reuse), its max-norm and the DOF of its largest entry (convergence test, reports);
// of the increment Δx that led to r its max-norm (convergence test; 0 when there was none).
struct NewtonNorms {
  double residual_l2 = 0.0, residual_max = 0.0, increment_max = 0.0;
  int worst_dof = 0;
};

// Newton's norms of r[0..n) and (when dx is not null) dx[0..n), the default NewmarkSystem::Norms:
//   residual_l2 = sqrt(sum_k r_k^2), the sum in a fixed order that does not depend on the instruction
//     set: four partial sums s_l = sum_{j} r_{4j+l}^2 over the complete groups of four (each in index
//     order), then t_0 = s_0 + s_2, t_1 = s_1 + s_3, a remaining pair added as t_0 += r_m^2,
//     t_1 += r_{m+1}^2, sum = t_0 + t_1, and a last odd entry added to it. (This is the order of
//     Eigen 3.4's norm() on an aligned VectorXd with 2-wide SSE2 packets, the previous default, so
//     the baseline build gives the same bits as before; written out, it also holds for other ISAs.)
//   residual_max = max_k |r_k| and worst_dof its first index on ties; a NaN anywhere makes
//     residual_l2 and residual_max NaN and worst_dof the first NaN's index (0 for n = 0);
//   increment_max = max_k |dx_k| (NaN when any dx_k is NaN; 0 when dx is null or n = 0).
// One vectorised pass over r and dx (four lanes of partial sums and maxima), then a scan of the
// lane(s) holding the maximum for its first index.
NewtonNorms ArrayNorms(const double* r, const double* dx, int n);
// ArrayNorms with the sum of squares itself (residual_l2 = sqrt(squares)): for systems that add the
// squares of several segments (StrongCoupling::Norms, per line).
struct SquaredNorms {
  double squares = 0.0;
  NewtonNorms norms;
};
SquaredNorms ArraySquaredNorms(const double* r, const double* dx, int n);

// A Newton iterate of NewmarkIntegrator::Step as NewmarkSystem::Refine sees it (arrays of length
// num_dofs()): the state d, v, a, abar = (1 - alpha_m) a + alpha_m a_n, Evaluate's inertia =
// M(d) abar and force = G(d, v, t) at it, whose residual is r = inertia + (1 - alpha_f) force +
// alpha_f g_n, and the increment that led to it from the last iterate. A correction x of some DOFs
// keeps them on the Newmark update as Step's own does, and joins the increment:
//   d += x,  a += da_dd x,  v += dv_dd x,  abar = (1 - alpha_m) a + alpha_m a_n,  increment += x
// (da_dd = 1/(beta dt^2), dv_dd = gamma/(beta dt)).
struct NewmarkIterate {
  double* d = nullptr;
  double* v = nullptr;
  double* a = nullptr;
  double* abar = nullptr;
  double* inertia = nullptr;
  double* force = nullptr;
  double* increment = nullptr;
  const double* an = nullptr;  // a_n
  const double* gn = nullptr;  // G(d_n, v_n, t_n)
  double da_dd = 0.0, dv_dd = 0.0, alpha_m = 0.0, alpha_f = 0.0;
  double residual_tolerance = 0.0;  // Step's residual test, relative to ReferenceForce()
};

// What NewmarkSystem::Refine did to the iterate.
enum class RefineStatus { kUnchanged, kRefined, kFailed };

// What the driver needs from a system with n unknown DOFs d (and prescribed boundary motion it
// handles itself). All arrays have length num_dofs().
class NewmarkSystem {
 public:
  virtual ~NewmarkSystem() = default;
  virtual int num_dofs() const = 0;
  // Called once before the Newton loop of a step to t_new (prescribed motion, frozen fluid kinematics
  // at the last converged state), and once by Initialize with the initial time.
  virtual void PrepareStep(double t_new, const double* d_last, const double* v_last) = 0;
  // At the trial state: inertia = M(d) abar, force = G(d, v, t). If w != nullptr, also assemble the
  // tangent with those weights and factorise it; return false if the factorisation failed.
  virtual bool Evaluate(const double* d, const double* v, const double* abar, double* inertia,
                        double* force, const TangentWeights* w) = 0;
  // Solves J x = rhs in place with the last factorisation.
  virtual void Solve(double* rhs) = 0;
  // Force scale for the relative residual test, valid after Evaluate.
  virtual double ReferenceForce() const = 0;
  // Called after a step converged (the last Evaluate was at the converged state).
  virtual void AcceptStep() {}
  // Newton's norms of r and (when not null) dx. Default: over the arrays (ArrayNorms: first index
  // on ties, NaN propagated). A system split over processes reduces them over all of its
  // parts, so that every part takes the same decisions (StrongCoupling with an StcReduction).
  virtual NewtonNorms Norms(const Eigen::VectorXd& r, const Eigen::VectorXd* dx);
  // Whether every entry of x is finite (on every part of a split system).
  virtual bool AllFinite(const Eigen::VectorXd& x) { return x.allFinite(); }
  // Optional partitioned refinement of an iterate (default: none). Step calls it at an iteration
  // k >= 1 that failed the convergence test, before it iterates again: the system may correct some
  // of its DOFs on its own (StrongCoupling's nested line iterations), keeping them on the Newmark
  // update and adding its corrections to the increment (NewmarkIterate), and leaving in inertia and
  // force what Evaluate would give at the new iterate (the same values to round-off; a
  // factorisation it changes must stay usable by Solve). kRefined: the refined iterate is the
  // iteration's iterate; Step takes the same convergence test on it (its residual, its increment
  // from the last iterate, θ from its residual). kFailed: an evaluation or factorisation failed
  // (the step fails as a singular one).
  virtual RefineStatus Refine(const NewmarkIterate& iterate) {
    (void)iterate;
    return RefineStatus::kUnchanged;
  }
};

struct NewtonSettings {
  int max_iterations = 25;
  double displacement_tolerance = 1e-6;  // max-norm of the last increment
  double residual_tolerance = 1e-6;      // max-norm of the residual / ReferenceForce()
  bool modified = false;                 // factorise once per step, reuse in later iterations
  // Adaptive reuse (full Newton otherwise): an iteration that is not converged keeps the last
  // factorisation when its residual 2-norm fell to at most this fraction of the previous one (the
  // old tangent still contracts fast), and refreshes it otherwise. 0 = always refresh.
  double reuse_contraction = 0.0;
  int max_step_cuts = 6;
  // Keep the factorisation across steps (needs reuse_contraction > 0): a step's first iteration
  // solves with the tangent the previous step ended with, when it was made for the same step size
  // (the tangent weights depend on dt only), instead of assembling and factorising a new one; the
  // contraction test above then refreshes it in the first iteration that does not contract.
  bool keep_tangent = false;
  // The convergence test, at iteration k >= 1 (r_k the residual after the increment δ_{k-1}):
  //   kIncrement:           |δ_{k-1}|_max <= displacement_tolerance and |r_k|_max / F_ref <= residual_tolerance;
  //   kContractionEstimate: the same residual test, and the estimated error of d_k,
  //                         θ/(1 - θ) |δ_{k-1}|_max <= displacement_tolerance with θ = |r_k|_2 / |r_{k-1}|_2,
  //                         trusted for θ <= kMaxTrustedContraction and an iteration without
  //                         backtracking (otherwise the increment test decides, so this test never
  //                         stops later than kIncrement: at the round-off floor θ ~ 1). For an iteration contracting by θ the remaining error is at most
  //                         θ/(1 - θ) times the last increment (the a-posteriori bound of a contraction
  //                         mapping), so the state is accepted one iteration earlier than kIncrement
  //                         accepts it, with the same bound on its error.
  using ConvergenceTest = NewtonConvergenceTest;
  ConvergenceTest convergence_test = ConvergenceTest::kIncrement;
  // The largest contraction for which the estimate is trusted: at θ = 1/2 the bound equals the increment.
  static constexpr double kMaxTrustedContraction = 0.5;
  // The predictor, the state Newton starts from: a predicted acceleration a* and d, v from the
  // Newmark update with it,
  //   d* = d_n + dt v_n + dt^2 [(1/2 - beta) a_n + beta a*],  v* = v_n + dt [(1 - gamma) a_n + gamma a*],
  //   kConstantAcceleration:  a* = a_n (d* = d_n + dt v_n + dt^2/2 a_n); error of d* O(dt^3);
  //   kLinearAcceleration:    a* = 2 a_n - a_{n-1}; O(dt^4);
  //   kQuadraticAcceleration: a* = 3 (a_n - a_{n-1}) + a_{n-2}; O(dt^5),
  // (the converged d_{n+1} - d* = beta dt^2 (a_{n+1} - a*), and a_{n+1} - a* is the first, second or
  // third difference of a smooth sequence). The extrapolations use the previous converged steps only
  // when they had this step's dt (the same values compared exactly) and none failed since; otherwise
  // the highest order those steps allow (the first step and the first after a step cut or a change
  // of dt: constant acceleration). Linear extrapolation equals adding the last step's total Newton
  // correction to the constant-acceleration predictor, which is beta dt^2 (a_n - a_{n-1}).
  using Predictor = NewtonPredictor;
  Predictor predictor = Predictor::kConstantAcceleration;
};

struct StepResult {
  enum class Status { kConverged, kNotConverged, kSingular, kNonFinite };
  Status status = Status::kConverged;
  int iterations = 0;          // Newton corrections in the step (summed over sub-steps when cut)
  int max_iterations = 0;      // largest count in one (sub)step
  int cuts = 0;                // how many times the step was halved
  double residual_norm = 0.0;  // relative residual at exit
  double increment_norm = 0.0; // last increment max-norm
  int worst_dof = -1;          // DOF of the largest residual at exit
  bool ok() const { return status == Status::kConverged; }
};

const char* ToString(StepResult::Status s);

class NewmarkIntegrator {
 public:
  // Allocates all work arrays; computes a_0 from M(d_0) a_0 = -G(d_0, v_0, t_0).
  // Returns false if the mass matrix could not be factorised.
  bool Initialize(NewmarkSystem* system, const NewmarkParams& params, const NewtonSettings& newton,
                  const Eigen::VectorXd& d0, const Eigen::VectorXd& v0, double t0);

  // Advances by dt, halving the step up to newton.max_step_cuts times when Newton fails.
  // On failure the state is left at the last converged (sub)step time.
  StepResult Advance(double dt);

  // One step without cutting (exposed for tests of the bare scheme).
  StepResult Step(double dt);

  // Residual max-norms of every Newton iteration of the last Step (for convergence-rate tests).
  const std::vector<double>& residual_history() const { return history_; }
  // Tangent assemblies + factorisations so far (Step's Evaluate calls with weights), for tests and
  // reports of NewtonSettings::keep_tangent.
  long long factorisations() const { return factorisations_; }
  // Iterations so far in which the system refined the iterate (NewmarkSystem::Refine), and of those
  // the ones that then passed the convergence test.
  long long refinements() const { return refinements_; }
  long long refined_convergences() const { return refined_convergences_; }
  // The extrapolation order the last Step's predictor used: 0 = constant acceleration, 1 = linear,
  // 2 = quadratic (NewtonSettings::predictor; lower after a fall-back).
  int predictor_order() const { return predictor_order_; }

  double time() const { return t_; }
  const Eigen::VectorXd& d() const { return d_; }
  const Eigen::VectorXd& v() const { return v_; }
  const Eigen::VectorXd& a() const { return a_; }
  const NewmarkParams& params() const { return params_; }

 private:
  StepResult StepRecursive(double dt, int cuts_left);

  NewmarkSystem* sys_ = nullptr;
  NewmarkParams params_;
  NewtonSettings newton_;
  double t_ = 0.0;
  Eigen::VectorXd d_, v_, a_, g_;          // converged state at t_ (g_ = G(d_, v_, t_))
  Eigen::VectorXd dn_, vn_, an_, gn_;      // state at the start of the step (for the alpha terms)
  Eigen::VectorXd abar_, inertia_, force_, r_;
  Eigen::VectorXd step_;                   // the last Newton increment (for the line search)
  std::vector<double> history_;
  // The system's last factorisation was made by Step for a step of tangent_dt_ (keep_tangent).
  bool tangent_valid_ = false;
  double tangent_dt_ = 0.0;
  long long factorisations_ = 0;
  long long refinements_ = 0, refined_convergences_ = 0;
  // Predictor history (NewtonSettings::predictor): a_{n-1}, a_{n-2} of the last history_steps_
  // converged steps, all of size history_dt_.
  Eigen::VectorXd a_prev_, a_prev2_;
  int history_steps_ = 0;
  double history_dt_ = 0.0;
  int predictor_order_ = 0;
};

}  // namespace fps::engine
