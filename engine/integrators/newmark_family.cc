#include "engine/integrators/newmark_family.h"

#include <cmath>
#include <limits>

#include "engine/core/error.h"

namespace fps::engine {

namespace {
// Backtracking halvings per Newton iteration (see Step): 2^-10 of a step is far below any useful
// correction, and a normal, quadratically converging iteration never backtracks at all.
constexpr int kMaxBacktracks = 10;
constexpr double kInf = std::numeric_limits<double>::infinity();
}  // namespace

NewmarkParams NewmarkParams::Newmark(double beta, double gamma) {
  NewmarkParams p;
  p.beta = beta;
  p.gamma = gamma;
  p.name = "newmark";
  return p;
}

NewmarkParams NewmarkParams::Hht(double alpha) {
  FPS_DEMAND(alpha <= 0.0 && alpha >= -1.0 / 3.0 - 1e-15, "HHT alpha " << alpha);
  NewmarkParams p;
  p.alpha_f = -alpha;
  p.gamma = 0.5 - alpha;
  p.beta = 0.25 * (1.0 - alpha) * (1.0 - alpha);
  p.name = "hht";
  return p;
}

NewmarkParams NewmarkParams::Wbz(double alpha_b) {
  FPS_DEMAND(alpha_b <= 0.0, "WBZ alpha " << alpha_b);
  NewmarkParams p;
  p.alpha_m = alpha_b;
  p.gamma = 0.5 - alpha_b;
  p.beta = 0.25 * (1.0 - alpha_b) * (1.0 - alpha_b);
  p.name = "wbz";
  return p;
}

NewmarkParams NewmarkParams::GeneralizedAlpha(double rho_inf) {
  FPS_DEMAND(rho_inf >= 0.0 && rho_inf <= 1.0, "rho_inf " << rho_inf);
  NewmarkParams p;
  p.alpha_m = (2.0 * rho_inf - 1.0) / (rho_inf + 1.0);
  p.alpha_f = rho_inf / (rho_inf + 1.0);
  p.gamma = 0.5 - p.alpha_m + p.alpha_f;
  const double q = 1.0 - p.alpha_m + p.alpha_f;
  p.beta = 0.25 * q * q;
  p.name = "generalized-alpha";
  return p;
}

NewmarkParams NewmarkParams::FromSpec(const IntegratorSpec& s) {
  switch (s.kind) {
    case IntegratorKind::kNewmark: return Newmark(s.beta, s.gamma);
    case IntegratorKind::kHht: return Hht(s.alpha);
    case IntegratorKind::kWbz: return Wbz(s.alpha);
    case IntegratorKind::kGeneralizedAlpha: return GeneralizedAlpha(s.rho_inf);
  }
  return {};
}

NewtonNorms NewmarkSystem::Norms(const Eigen::VectorXd& r, const Eigen::VectorXd* dx) {
  NewtonNorms n;
  n.residual_l2 = r.norm();
  Eigen::Index worst = 0;
  n.residual_max = r.size() ? r.cwiseAbs().maxCoeff(&worst) : 0.0;
  n.worst_dof = static_cast<int>(worst);
  if (dx != nullptr) n.increment_max = dx->size() ? dx->cwiseAbs().maxCoeff() : 0.0;
  return n;
}

const char* ToString(StepResult::Status s) {
  switch (s) {
    case StepResult::Status::kConverged: return "converged";
    case StepResult::Status::kNotConverged: return "Newton did not converge";
    case StepResult::Status::kSingular: return "singular tangent matrix";
    case StepResult::Status::kNonFinite: return "non-finite residual (NaN/Inf)";
  }
  return "?";
}

bool NewmarkIntegrator::Initialize(NewmarkSystem* system, const NewmarkParams& params,
                                   const NewtonSettings& newton, const Eigen::VectorXd& d0,
                                   const Eigen::VectorXd& v0, double t0) {
  sys_ = system;
  params_ = params;
  newton_ = newton;
  const int n = sys_->num_dofs();
  FPS_DEMAND(d0.size() == n && v0.size() == n, "state size " << d0.size() << " vs " << n);
  for (auto* vec : {&d_, &v_, &a_, &g_, &dn_, &vn_, &an_, &gn_, &abar_,
                    &inertia_, &force_, &r_, &step_})
    vec->setZero(n);
  history_.reserve(newton_.max_iterations + 1);
  tangent_valid_ = false;  // the factorisation is the mass matrix's
  d_ = d0;
  v_ = v0;
  t_ = t0;
  // Initial acceleration: M(d0) a0 = -G(d0, v0, t0). The tangent with only the mass weight is M.
  sys_->PrepareStep(t0, d_.data(), v_.data());
  TangentWeights w;
  w.mass = 1.0;
  abar_.setZero();
  if (!sys_->Evaluate(d_.data(), v_.data(), abar_.data(), inertia_.data(), force_.data(), &w))
    return false;
  g_ = force_;
  a_ = -force_;
  sys_->Solve(a_.data());
  sys_->AcceptStep();
  return sys_->AllFinite(a_);
}

StepResult NewmarkIntegrator::Step(double dt) {
  const double beta = params_.beta, gamma = params_.gamma;
  const double am = params_.alpha_m, af = params_.alpha_f;
  dn_ = d_;
  vn_ = v_;
  an_ = a_;
  gn_ = g_;
  const double t_new = t_ + dt;
  sys_->PrepareStep(t_new, dn_.data(), vn_.data());

  // Predictor: constant acceleration, a_{n+1} = a_n.
  d_ = dn_ + dt * vn_ + (0.5 * dt * dt) * an_;
  v_ = vn_ + dt * an_;
  a_ = an_;

  TangentWeights w;
  w.mass = (1.0 - am) / (beta * dt * dt);
  w.inertia_x = 1.0;
  w.force_x = 1.0 - af;
  w.force_v = (1.0 - af) * gamma / (beta * dt);
  const double da_dd = 1.0 / (beta * dt * dt);
  const double dv_dd = gamma / (beta * dt);

  StepResult res;
  history_.clear();
  double inc = 0.0, last_norm2 = 0.0;
  bool failed = false;
  // Iteration 0 needs a tangent, unless the one the last step ended with is kept (keep_tangent, same
  // dt: the weights above depend on dt only).
  const bool kept = newton_.keep_tangent && tangent_valid_ && tangent_dt_ == dt;
  for (int it = 0;; ++it) {
    abar_ = (1.0 - am) * a_ + am * an_;
    // Later iterations first evaluate the residual alone (about a quarter of the cost) and assemble
    // the tangent only if they have to iterate again. Modified Newton keeps the factorisation of
    // iteration 0.
    const bool assemble = it == 0 && !kept;
    if (assemble) {
      tangent_valid_ = false;
      ++factorisations_;
    }
    if (!sys_->Evaluate(d_.data(), v_.data(), abar_.data(), inertia_.data(), force_.data(),
                        assemble ? &w : nullptr)) {
      res.status = StepResult::Status::kSingular;
      res.iterations = it;
      break;
    }
    if (assemble) {
      tangent_valid_ = true;
      tangent_dt_ = dt;
    }
    bool backtracked = false;
    r_ = inertia_ + (1.0 - af) * force_ + af * gn_;
    // The norms of this residual and of the increment that led to it, in one call (one reduction
    // for a system split over processes).
    NewtonNorms norms = sys_->Norms(r_, it > 0 ? &step_ : nullptr);
    if (it > 0) inc = norms.increment_max;
    // Backtracking line search on the Newton increment (simple decrease of ||r||_2; Dennis &
    // Schnabel, Numerical Methods for Unconstrained Optimization, §6.3): when the full step raised
    // the residual, d, v and a move back along the same increment, halving it, until ||r||_2 falls
    // below its value before the step, at most kMaxBacktracks times (the last trial is kept). It
    // fires where the tangent misjudges a kink it has not seen: a line node linearised just above
    // the seabed has no contact stiffness, so the full step throws it deep into the seabed and the
    // next one back out — a 2-cycle that used to end in a step cut. Converging iterations never
    // trigger it, so smooth problems give the same bits as before.
    if (it > 0) {
      double lambda = 1.0;
      for (int bt = 0; bt < kMaxBacktracks && !(norms.residual_l2 < last_norm2); ++bt) {
        backtracked = true;
        lambda *= 0.5;  // from λ to λ/2: move back by (λ/2) × step
        d_ -= lambda * step_;
        a_ -= (lambda * da_dd) * step_;
        v_ -= (lambda * dv_dd) * step_;
        inc *= 0.5;
        abar_ = (1.0 - am) * a_ + am * an_;
        if (!sys_->Evaluate(d_.data(), v_.data(), abar_.data(), inertia_.data(), force_.data(), nullptr)) {
          failed = true;
          break;
        }
        r_ = inertia_ + (1.0 - af) * force_ + af * gn_;
        norms = sys_->Norms(r_, nullptr);
      }
      if (failed) {
        res.status = StepResult::Status::kSingular;
        res.iterations = it;
        break;
      }
    }
    const double norm2 = norms.residual_l2;
    const bool contracting =
        it > 0 && newton_.reuse_contraction > 0.0 && norm2 <= newton_.reuse_contraction * last_norm2;
    // θ = |r_k|_2 / |r_{k-1}|_2 (0 for an exact solution; +inf from a zero residual that grew).
    const double theta = it == 0 ? 0.0 : (norm2 == 0.0 ? 0.0 : (last_norm2 > 0.0 ? norm2 / last_norm2 : kInf));
    last_norm2 = norm2;
    const double rmax = norms.residual_max;
    const double fref = sys_->ReferenceForce();
    res.residual_norm = rmax / fref;
    res.worst_dof = norms.worst_dof;
    res.iterations = it;
    res.increment_norm = inc;
    history_.push_back(res.residual_norm);
    if (!std::isfinite(rmax)) {
      res.status = StepResult::Status::kNonFinite;
      break;
    }
    // The displacement part of the convergence test (NewtonSettings::convergence_test).
    // Where the estimate is not trusted the increment test decides, so the estimate never stops
    // later than the increment test: at the round-off floor θ ~ 1 and only the increment is small.
    double error_estimate = inc;
    if (newton_.convergence_test == NewtonSettings::ConvergenceTest::kContractionEstimate &&
        !backtracked && theta <= NewtonSettings::kMaxTrustedContraction)
      error_estimate = theta / (1.0 - theta) * inc;
    if (it > 0 && error_estimate <= newton_.displacement_tolerance &&
        res.residual_norm <= newton_.residual_tolerance) {
      res.status = StepResult::Status::kConverged;
      g_ = force_;
      t_ = t_new;
      sys_->AcceptStep();
      res.max_iterations = it;
      return res;
    }
    if (it == newton_.max_iterations) {
      res.status = StepResult::Status::kNotConverged;
      break;
    }
    if (it > 0 && !newton_.modified && !contracting) {
      tangent_valid_ = false;
      ++factorisations_;
      if (!sys_->Evaluate(d_.data(), v_.data(), abar_.data(), inertia_.data(), force_.data(), &w)) {
        res.status = StepResult::Status::kSingular;
        break;
      }
      tangent_valid_ = true;
      tangent_dt_ = dt;
    }
    r_ = -r_;
    sys_->Solve(r_.data());
    step_ = r_;  // its max-norm comes with the next residual's norms
    d_ += r_;
    a_ += da_dd * r_;
    v_ += dv_dd * r_;
  }
  res.max_iterations = res.iterations;
  tangent_valid_ = false;  // made at a state that did not converge (and a cut changes dt)
  // Failed: leave the start-of-step state in place.
  d_ = dn_;
  v_ = vn_;
  a_ = an_;
  g_ = gn_;
  return res;
}

StepResult NewmarkIntegrator::StepRecursive(double dt, int cuts_left) {
  // A failed step leaves the start-of-step state intact, so it can be retried as two half steps.
  StepResult r = Step(dt);
  if (r.ok() || cuts_left == 0) return r;
  StepResult total;
  total.iterations = r.iterations;
  for (int half = 0; half < 2; ++half) {
    StepResult h = StepRecursive(0.5 * dt, cuts_left - 1);
    total.iterations += h.iterations;
    total.max_iterations = std::max(total.max_iterations, h.max_iterations);
    total.cuts = std::max(total.cuts, h.cuts + 1);
    total.residual_norm = h.residual_norm;
    total.increment_norm = h.increment_norm;
    total.worst_dof = h.worst_dof;
    total.status = h.status;
    if (!h.ok()) return total;
  }
  return total;
}

StepResult NewmarkIntegrator::Advance(double dt) { return StepRecursive(dt, newton_.max_step_cuts); }

}  // namespace fps::engine
