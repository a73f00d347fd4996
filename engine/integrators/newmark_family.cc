#include "engine/integrators/newmark_family.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "engine/core/error.h"
#include "engine/environment/airy_kernels.h"

namespace fps::engine {

namespace {
// Backtracking halvings per Newton iteration (see Step): 2^-10 of a step is far below any useful
// correction, and a normal, quadratically converging iteration never backtracks at all.
constexpr int kMaxBacktracks = 10;
constexpr double kInf = std::numeric_limits<double>::infinity();

// Step's vector loops over the DOFs. The arrays are distinct buffers (__restrict: without it the
// compiler does not vectorise loops over this many arrays); per entry, the operations and their
// order are those of the Eigen expressions they replaced (same bits). Each loop is an always-inline
// body compiled three times, for baseline x86-64 (SSE2: 2 doubles a vector), AVX2 (4) and AVX-512F
// (8), and Step calls the variant of the instruction set the Airy and truss kernels use
// (ActiveVectorIsa). Every entry is computed on its own (no sums across entries), each lane
// operation is one IEEE operation, and the build has -ffp-contract=off, so the vector width changes
// the instruction count, not the bits (docs/performance.md §26: the 30 s case study's
// timeseries.csv is byte-identical; tests/newmark_isa_test.cc compares the variants).
#define FPS_NEWMARK_BODY [[gnu::always_inline]] inline

// Constant acceleration: d = d_n + dt v_n + (dt^2/2) a_n, v = v_n + dt a_n, a = a_n,
// abar = (1 - alpha_m) a + alpha_m a_n.
FPS_NEWMARK_BODY void PredictConstantAccelerationBody(int n, double dt, double half_dt2, double cam, double am,
                                                      const double* __restrict dn, const double* __restrict vn,
                                                      const double* __restrict an, double* __restrict d,
                                                      double* __restrict v, double* __restrict a,
                                                      double* __restrict abar) {
  for (int i = 0; i < n; ++i) {
    d[i] = dn[i] + dt * vn[i] + half_dt2 * an[i];
    v[i] = vn[i] + dt * an[i];
    a[i] = an[i];
    abar[i] = cam * an[i] + am * an[i];  // a = a_n
  }
}

// Extrapolated a* (2 a_n - a_{n-1}, or 3 (a_n - a_{n-1}) + a_{n-2} when a2 != nullptr), and the
// Newmark update with it: d = d_n + dt v_n + ((1/2 - beta) dt^2 a_n + beta dt^2 a*),
// v = v_n + ((1 - gamma) dt a_n + gamma dt a*), abar = (1 - alpha_m) a* + alpha_m a_n.
// (Two loops, not one with the choice inside: each vectorises without relying on unswitching.)
FPS_NEWMARK_BODY void PredictExtrapolatedBody(int n, double dt, double dd_n, double dd_p, double dv_n,
                                              double dv_p, double cam, double am, const double* __restrict dn,
                                              const double* __restrict vn, const double* __restrict an,
                                              const double* __restrict a1, const double* __restrict a2,
                                              double* __restrict d, double* __restrict v, double* __restrict a,
                                              double* __restrict abar) {
  if (a2 != nullptr) {
    for (int i = 0; i < n; ++i) {
      const double ap = 3.0 * (an[i] - a1[i]) + a2[i];
      d[i] = dn[i] + dt * vn[i] + (dd_n * an[i] + dd_p * ap);
      v[i] = vn[i] + (dv_n * an[i] + dv_p * ap);
      a[i] = ap;
      abar[i] = cam * ap + am * an[i];
    }
  } else {
    for (int i = 0; i < n; ++i) {
      const double ap = 2.0 * an[i] - a1[i];
      d[i] = dn[i] + dt * vn[i] + (dd_n * an[i] + dd_p * ap);
      v[i] = vn[i] + (dv_n * an[i] + dv_p * ap);
      a[i] = ap;
      abar[i] = cam * ap + am * an[i];
    }
  }
}

// rhs = -r = -(M abar + (1 - alpha_f) G + alpha_f G_n).
FPS_NEWMARK_BODY void NegatedResidualBody(int n, double caf, double af, const double* __restrict inertia,
                                          const double* __restrict force, const double* __restrict gn,
                                          double* __restrict rhs) {
  for (int i = 0; i < n; ++i) rhs[i] = -(inertia[i] + caf * force[i] + af * gn[i]);
}

// The Newton correction: d += x, a += ca x, v += cv x; abar = (1 - alpha_m) a + alpha_m a_n.
FPS_NEWMARK_BODY void CorrectBody(int n, double ca, double cv, double cam, double am, const double* __restrict x,
                                  const double* __restrict an, double* __restrict d, double* __restrict v,
                                  double* __restrict a, double* __restrict abar) {
  for (int i = 0; i < n; ++i) {
    d[i] += x[i];
    a[i] += ca * x[i];
    v[i] += cv * x[i];
    abar[i] = cam * a[i] + am * an[i];
  }
}

// A line-search step back along the increment s: d -= cd s, a -= ca s, v -= cv s; abar as above.
FPS_NEWMARK_BODY void BackTrackBody(int n, double cd, double ca, double cv, double cam, double am,
                                    const double* __restrict s, const double* __restrict an, double* __restrict d,
                                    double* __restrict v, double* __restrict a, double* __restrict abar) {
  for (int i = 0; i < n; ++i) {
    d[i] -= cd * s[i];
    a[i] -= ca * s[i];
    v[i] -= cv * s[i];
    abar[i] = cam * a[i] + am * an[i];
  }
}

// One instruction set's compilation of the five loops.
struct StepLoops {
  void (*predict_constant)(int, double, double, double, double, const double*, const double*, const double*,
                           double*, double*, double*, double*);
  void (*predict_extrapolated)(int, double, double, double, double, double, double, double, const double*,
                               const double*, const double*, const double*, const double*, double*, double*,
                               double*, double*);
  void (*negated_residual)(int, double, double, const double*, const double*, const double*, double*);
  void (*correct)(int, double, double, double, double, const double*, const double*, double*, double*, double*,
                  double*);
  void (*back_track)(int, double, double, double, double, double, const double*, const double*, double*,
                     double*, double*, double*);
};

// The variants: the same bodies under a target attribute (NAME##Loops::... forwards each argument).
#define FPS_NEWMARK_VARIANT(NAME, TARGET)                                                                     \
  struct NAME##Loops {                                                                                        \
    TARGET static void PredictConstant(int n, double dt, double h, double cam, double am, const double* dn,   \
                                       const double* vn, const double* an, double* d, double* v, double* a,   \
                                       double* abar) {                                                        \
      PredictConstantAccelerationBody(n, dt, h, cam, am, dn, vn, an, d, v, a, abar);                          \
    }                                                                                                         \
    TARGET static void PredictExtrapolated(int n, double dt, double dd_n, double dd_p, double dv_n,           \
                                           double dv_p, double cam, double am, const double* dn,              \
                                           const double* vn, const double* an, const double* a1,              \
                                           const double* a2, double* d, double* v, double* a, double* abar) { \
      PredictExtrapolatedBody(n, dt, dd_n, dd_p, dv_n, dv_p, cam, am, dn, vn, an, a1, a2, d, v, a, abar);     \
    }                                                                                                         \
    TARGET static void NegatedResidual(int n, double caf, double af, const double* in, const double* f,      \
                                       const double* gn, double* rhs) {                                       \
      NegatedResidualBody(n, caf, af, in, f, gn, rhs);                                                        \
    }                                                                                                         \
    TARGET static void Correct(int n, double ca, double cv, double cam, double am, const double* x,          \
                               const double* an, double* d, double* v, double* a, double* abar) {             \
      CorrectBody(n, ca, cv, cam, am, x, an, d, v, a, abar);                                                  \
    }                                                                                                         \
    TARGET static void BackTrack(int n, double cd, double ca, double cv, double cam, double am,              \
                                 const double* s, const double* an, double* d, double* v, double* a,          \
                                 double* abar) {                                                              \
      BackTrackBody(n, cd, ca, cv, cam, am, s, an, d, v, a, abar);                                            \
    }                                                                                                         \
    static constexpr StepLoops kLoops = {&PredictConstant, &PredictExtrapolated, &NegatedResidual, &Correct,  \
                                         &BackTrack};                                                         \
  };

FPS_NEWMARK_VARIANT(Baseline, )
#if defined(__x86_64__) && defined(__GNUC__)
#define FPS_NEWMARK_X86_VARIANTS 1
FPS_NEWMARK_VARIANT(Avx2, [[gnu::target("avx2")]])
FPS_NEWMARK_VARIANT(Avx512, [[gnu::target("avx512f")]])
#endif
#undef FPS_NEWMARK_VARIANT

const StepLoops& LoopsFor(VectorIsa isa) {
#ifdef FPS_NEWMARK_X86_VARIANTS
  switch (isa) {
    case VectorIsa::kAvx512: return Avx512Loops::kLoops;
    case VectorIsa::kAvx2: return Avx2Loops::kLoops;
    case VectorIsa::kBaseline: break;
  }
#else
  (void)isa;
#endif
  return BaselineLoops::kLoops;
}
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

namespace {

// ArrayNorms' pass over the complete groups of four [0, n4), per lane l = j mod 4 (lanes 0, 1 in one
// 2-wide vector, 2, 3 in another: GCC vector extensions, i.e. one SSE2 register each, which every
// x86-64 has; each lane operation is one IEEE operation, so the bits do not depend on how the
// compiler maps them): the partial sum of squares sq[l], the largest |r| mx[l], and with kIncrement
// the largest |dx| mi[l] and the sum of |dx| ds[l] (only to detect a NaN: a sum of terms >= 0 is NaN
// exactly when a term is). The maxima are selects a > m ? a : m (maxpd), which drop a NaN; the sums
// of squares and of |dx| catch it.
using Pair = double __attribute__((vector_size(2 * sizeof(double))));
using PairMask = long long __attribute__((vector_size(2 * sizeof(double))));
static_assert(sizeof(long long) == sizeof(double));
constexpr long long kMagnitudeBits = 0x7fffffffffffffffLL;  // all but the sign bit

// One pair of lanes at r (and dx); the state is passed by reference (a vector passed by value is
// what GCC's -Wpsabi warns about).
template <bool kIncrement>
[[gnu::always_inline]] inline void NormPair(const double* r, const double* dx, Pair& sq, Pair& mx,
                                            Pair& mi, Pair& ds) {
  Pair x;
  std::memcpy(&x, r, sizeof x);
  const Pair a = (Pair)((PairMask)x & kMagnitudeBits);
  sq += x * x;
  mx = a > mx ? a : mx;
  if constexpr (kIncrement) {
    Pair y;
    std::memcpy(&y, dx, sizeof y);
    const Pair e = (Pair)((PairMask)y & kMagnitudeBits);
    mi = e > mi ? e : mi;
    ds += e;
  }
}

template <bool kIncrement>
void NormLanes(const double* __restrict r, const double* __restrict dx, int n4, double* __restrict sq_out,
               double* __restrict mx_out, double* __restrict mi_out, double* __restrict ds_out) {
  Pair sq0 = {0.0, 0.0}, sq1 = {0.0, 0.0}, mx0 = {0.0, 0.0}, mx1 = {0.0, 0.0};
  Pair mi0 = {0.0, 0.0}, mi1 = {0.0, 0.0}, ds0 = {0.0, 0.0}, ds1 = {0.0, 0.0};
  for (int j0 = 0; j0 < n4; j0 += 4) {
    NormPair<kIncrement>(r + j0, kIncrement ? dx + j0 : nullptr, sq0, mx0, mi0, ds0);
    NormPair<kIncrement>(r + j0 + 2, kIncrement ? dx + j0 + 2 : nullptr, sq1, mx1, mi1, ds1);
  }
  for (int l = 0; l < 2; ++l) {
    sq_out[l] = sq0[l], sq_out[l + 2] = sq1[l];
    mx_out[l] = mx0[l], mx_out[l + 2] = mx1[l];
    mi_out[l] = mi0[l], mi_out[l + 2] = mi1[l];
    ds_out[l] = ds0[l], ds_out[l + 2] = ds1[l];
  }
}

#ifdef FPS_NEWMARK_X86_VARIANTS
// NormLanes with the four lanes in one AVX2 register (lane l = entry j0 + l, as sq0/sq1 above hold
// lanes 0, 1 and 2, 3): per lane the same IEEE operations in the same order, so the same bits, in
// half the instructions. Used for AVX2 and AVX-512F (a 512-bit register would be eight lanes, another
// summation order).
using Quad = double __attribute__((vector_size(4 * sizeof(double))));
using QuadMask = long long __attribute__((vector_size(4 * sizeof(double))));
template <bool kIncrement>
[[gnu::target("avx2")]] void NormLanesAvx2(const double* __restrict r, const double* __restrict dx, int n4,
                                           double* __restrict sq_out, double* __restrict mx_out,
                                           double* __restrict mi_out, double* __restrict ds_out) {
  Quad sq = {0.0, 0.0, 0.0, 0.0}, mx = sq, mi = sq, ds = sq;
  for (int j0 = 0; j0 < n4; j0 += 4) {
    Quad x;
    std::memcpy(&x, r + j0, sizeof x);
    const Quad a = (Quad)((QuadMask)x & kMagnitudeBits);
    sq += x * x;
    mx = a > mx ? a : mx;
    if constexpr (kIncrement) {
      Quad y;
      std::memcpy(&y, dx + j0, sizeof y);
      const Quad e = (Quad)((QuadMask)y & kMagnitudeBits);
      mi = e > mi ? e : mi;
      ds += e;
    }
  }
  for (int l = 0; l < 4; ++l) sq_out[l] = sq[l], mx_out[l] = mx[l], mi_out[l] = mi[l], ds_out[l] = ds[l];
}
#endif

// The lanes of ArraySquaredNorms, by the instruction set the other kernels use.
template <bool kIncrement>
void NormLanesFor(VectorIsa isa, const double* r, const double* dx, int n4, double* sq, double* mx, double* mi,
                  double* ds) {
#ifdef FPS_NEWMARK_X86_VARIANTS
  if (isa != VectorIsa::kBaseline) return NormLanesAvx2<kIncrement>(r, dx, n4, sq, mx, mi, ds);
#else
  (void)isa;
#endif
  NormLanes<kIncrement>(r, dx, n4, sq, mx, mi, ds);
}

}  // namespace

NewtonNorms ArrayNorms(const double* r, const double* dx, int n) { return ArraySquaredNorms(r, dx, n).norms; }

SquaredNorms ArraySquaredNorms(const double* r, const double* dx, int n) {
  SquaredNorms result;
  NewtonNorms& out = result.norms;
  if (n == 0) return result;  // all zero
  const int n4 = n - n % 4;
  double sq[4], mx[4], mi[4], ds[4];
  const VectorIsa isa = ActiveVectorIsa();
  if (dx != nullptr)
    NormLanesFor<true>(isa, r, dx, n4, sq, mx, mi, ds);
  else
    NormLanesFor<false>(isa, r, dx, n4, sq, mx, mi, ds);
  // The sum of squares in the order of the header (Eigen's SSE2 order).
  double t0 = sq[0] + sq[2], t1 = sq[1] + sq[3];
  int k = n4;
  if (n - n4 >= 2) {
    t0 += r[k] * r[k];
    t1 += r[k + 1] * r[k + 1];
    k += 2;
  }
  double ss = t0 + t1;
  if (k < n) ss += r[k] * r[k];
  result.squares = ss;
  out.residual_l2 = std::sqrt(ss);
  // A NaN entry, and only a NaN entry, makes the sum of squares NaN (its terms are >= 0 or +inf):
  // then the max-norm is NaN, so that a NaN residual always reaches Step's non-finite test (it could
  // otherwise pass the convergence test), and the worst DOF is the first NaN (rare: a plain scan).
  if (std::isnan(ss)) {
    int j = 0;
    while (!std::isnan(r[j])) ++j;
    out.residual_max = ss;
    out.worst_dof = j;
  } else {
    // The max-norm (exact in any order), then its first index: only entries equal to it qualify.
    double m = std::max(std::max(mx[0], mx[1]), std::max(mx[2], mx[3]));
    for (int j = n4; j < n; ++j) m = std::max(m, std::abs(r[j]));
    out.residual_max = m;
    // Its first index: the first entry equal to m in each lane whose maximum is m (usually one; a
    // quarter of the entries each), the smallest of those; the tail only if no lane has m.
    int worst = n;
    for (int l = 0; l < 4; ++l) {
      if (mx[l] != m) continue;
      for (int j = l; j < n4 && j < worst; j += 4) {
        if (std::abs(r[j]) == m) {
          worst = j;
          break;
        }
      }
    }
    for (int j = n4; j < n && worst == n; ++j)
      if (std::abs(r[j]) == m) worst = j;
    out.worst_dof = worst;
  }
  if (dx != nullptr) {
    double m = std::max(std::max(mi[0], mi[1]), std::max(mi[2], mi[3]));
    double sum = (ds[0] + ds[1]) + (ds[2] + ds[3]);
    for (int j = n4; j < n; ++j) {
      m = std::max(m, std::abs(dx[j]));
      sum += std::abs(dx[j]);
    }
    out.increment_max = std::isnan(sum) ? sum : m;
  }
  return result;
}

NewtonNorms NewmarkSystem::Norms(const Eigen::VectorXd& r, const Eigen::VectorXd* dx) {
  FPS_DEMAND(dx == nullptr || dx->size() == r.size(), "r " << r.size() << " dx " << dx->size());
  return ArrayNorms(r.data(), dx != nullptr ? dx->data() : nullptr, static_cast<int>(r.size()));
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
  const bool extrapolates = newton_.predictor != NewtonSettings::Predictor::kConstantAcceleration;
  a_prev_.setZero(extrapolates ? n : 0);
  a_prev2_.setZero(newton_.predictor == NewtonSettings::Predictor::kQuadraticAcceleration ? n : 0);
  history_steps_ = 0;
  history_dt_ = 0.0;
  predictor_order_ = 0;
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
  // The vector work is fused into a few explicit loops (one per stage below), each doing per entry
  // exactly the floating-point operations, in the same order, of the Eigen expressions it replaced
  // (the build uses -ffp-contract=off), so the result has the same bits; the norms stay the
  // system's (NewmarkSystem::Norms: ArrayNorms' 2-norm sums in a fixed order that is part of the
  // result). The start-of-step state is kept by
  // swapping buffers (O(1), no allocation) instead of copying: dn_ ... gn_ hold d_n ... G_n during
  // the step, and a failed step swaps them back.
  const double beta = params_.beta, gamma = params_.gamma;
  const double am = params_.alpha_m, af = params_.alpha_f;
  const double cam = 1.0 - am, caf = 1.0 - af;
  d_.swap(dn_);
  v_.swap(vn_);
  a_.swap(an_);
  g_.swap(gn_);
  const double t_new = t_ + dt;
  sys_->PrepareStep(t_new, dn_.data(), vn_.data());

  const int n = static_cast<int>(d_.size());
  double* const d = d_.data();
  double* const v = v_.data();
  double* const a = a_.data();
  double* const abar = abar_.data();
  const double* const dn = dn_.data();
  const double* const vn = vn_.data();
  const double* const an = an_.data();
  const double* const gn = gn_.data();
  const double* const inertia = inertia_.data();
  const double* const force = force_.data();
  const StepLoops& loops = LoopsFor(ActiveVectorIsa());

  // Predictor (NewtonSettings::predictor), with abar = (1 - alpha_m) a + alpha_m a_n of iteration 0.
  if (dt != history_dt_) history_steps_ = 0;  // extrapolate only over steps of this size
  const int wanted = newton_.predictor == NewtonSettings::Predictor::kQuadraticAcceleration ? 2
                     : newton_.predictor == NewtonSettings::Predictor::kLinearAcceleration  ? 1
                                                                                            : 0;
  predictor_order_ = std::min(wanted, history_steps_);
  if (predictor_order_ == 0) {
    loops.predict_constant(n, dt, 0.5 * dt * dt, cam, am, dn, vn, an, d, v, a, abar);
  } else {
    loops.predict_extrapolated(n, dt, (0.5 - beta) * dt * dt, beta * dt * dt, (1.0 - gamma) * dt, gamma * dt,
                        cam, am, dn, vn, an, a_prev_.data(),
                        predictor_order_ == 2 ? a_prev2_.data() : nullptr, d, v, a, abar);
  }

  TangentWeights w;
  w.mass = (1.0 - am) / (beta * dt * dt);
  w.inertia_x = 1.0;
  w.force_x = 1.0 - af;
  w.force_v = (1.0 - af) * gamma / (beta * dt);
  const double da_dd = 1.0 / (beta * dt * dt);
  const double dv_dd = gamma / (beta * dt);

  // The residual, stored negated as the right-hand side of the correction J dx = -r:
  //   r = M abar + (1 - alpha_f) G(d, v) + alpha_f G_n.
  // Every norm of -r equals that of r (squares and magnitudes do not see the sign).
  auto negated_residual = [&] { loops.negated_residual(n, caf, af, inertia, force, gn, r_.data()); };

  StepResult res;
  history_.clear();
  double inc = 0.0, last_norm2 = 0.0;
  bool failed = false;
  // Iteration 0 needs a tangent, unless the one the last step ended with is kept (keep_tangent, same
  // dt: the weights above depend on dt only).
  const bool kept = newton_.keep_tangent && tangent_valid_ && tangent_dt_ == dt;
  for (int it = 0;; ++it) {
    // abar_ is up to date with a_ here (predictor, correction and backtracking loops).
    // Later iterations first evaluate the residual alone (about a quarter of the cost) and assemble
    // the tangent only if they have to iterate again. Modified Newton keeps the factorisation of
    // iteration 0.
    const bool assemble = it == 0 && !kept;
    if (assemble) {
      tangent_valid_ = false;
      ++factorisations_;
    }
    if (!sys_->Evaluate(d, v, abar, inertia_.data(), force_.data(), assemble ? &w : nullptr)) {
      res.status = StepResult::Status::kSingular;
      res.iterations = it;
      break;
    }
    if (assemble) {
      tangent_valid_ = true;
      tangent_dt_ = dt;
    }
    bool backtracked = false;
    negated_residual();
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
      const double* const s = step_.data();
      for (int bt = 0; bt < kMaxBacktracks && !(norms.residual_l2 < last_norm2); ++bt) {
        backtracked = true;
        lambda *= 0.5;  // from λ to λ/2: move back by (λ/2) × step
        loops.back_track(n, lambda, lambda * da_dd, lambda * dv_dd, cam, am, s, an, d, v, a, abar);
        inc *= 0.5;
        if (!sys_->Evaluate(d, v, abar, inertia_.data(), force_.data(), nullptr)) {
          failed = true;
          break;
        }
        negated_residual();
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
    const double prev_norm2 = last_norm2;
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
    // The system's own refinement of an iterate that failed the test (NewmarkSystem::Refine): the
    // refined iterate is then this iteration's iterate, and the test is taken again on it, the same
    // test: its residual, the increment that led to it from the last iterate (the correction plus
    // the system's own moves, which Refine adds to step_) and θ from its residual. The
    // tangent-reuse decision (contracting, above) stays that of the whole-system correction.
    bool refined = false;
    if (it > 0 && !(error_estimate <= newton_.displacement_tolerance &&
                    res.residual_norm <= newton_.residual_tolerance)) {
      NewmarkIterate iterate;
      iterate.d = d;
      iterate.v = v;
      iterate.a = a;
      iterate.abar = abar;
      iterate.inertia = inertia_.data();
      iterate.force = force_.data();
      iterate.increment = step_.data();
      iterate.an = an;
      iterate.gn = gn;
      iterate.da_dd = da_dd;
      iterate.dv_dd = dv_dd;
      iterate.alpha_m = am;
      iterate.alpha_f = af;
      iterate.residual_tolerance = newton_.residual_tolerance;
      const RefineStatus refine = sys_->Refine(iterate);
      if (refine == RefineStatus::kFailed) {
        res.status = StepResult::Status::kSingular;
        break;
      }
      if (refine == RefineStatus::kRefined) {
        refined = true;
        ++refinements_;
        negated_residual();
        norms = sys_->Norms(r_, &step_);
        inc = norms.increment_max;
        const double n2 = norms.residual_l2;
        const double th = n2 == 0.0 ? 0.0 : (prev_norm2 > 0.0 ? n2 / prev_norm2 : kInf);
        last_norm2 = n2;
        res.residual_norm = norms.residual_max / sys_->ReferenceForce();
        res.worst_dof = norms.worst_dof;
        res.increment_norm = inc;
        history_.back() = res.residual_norm;
        if (!std::isfinite(norms.residual_max)) {
          res.status = StepResult::Status::kNonFinite;
          break;
        }
        error_estimate = inc;
        if (newton_.convergence_test == NewtonSettings::ConvergenceTest::kContractionEstimate &&
            !backtracked && th <= NewtonSettings::kMaxTrustedContraction)
          error_estimate = th / (1.0 - th) * inc;
      }
    }
    if (it > 0 && error_estimate <= newton_.displacement_tolerance &&
        res.residual_norm <= newton_.residual_tolerance) {
      if (refined) ++refined_convergences_;
      res.status = StepResult::Status::kConverged;
      g_.swap(force_);  // g_ = G(d_{n+1}, v_{n+1}, t_{n+1}); force_ is rewritten before any use
      t_ = t_new;
      if (wanted > 0) {
        // a_n becomes a_{n-1} of the next step (and a_{n-1} its a_{n-2}).
        if (history_dt_ != dt) history_steps_ = 0;
        history_dt_ = dt;
        if (wanted == 2) a_prev2_.swap(a_prev_);
        a_prev_.swap(an_);  // an_ is rewritten at the start of the next step
        history_steps_ = std::min(history_steps_ + 1, wanted);
      }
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
      if (!sys_->Evaluate(d, v, abar, inertia_.data(), force_.data(), &w)) {
        res.status = StepResult::Status::kSingular;
        break;
      }
      tangent_valid_ = true;
      tangent_dt_ = dt;
    }
    sys_->Solve(r_.data());  // r_ = dx = -J^-1 r
    // The correction d += dx, a += dx / (beta dt^2), v += gamma dx / (beta dt), and abar of the next
    // iteration. The increment is kept for the line search and its max-norm (step_ = dx: a swap,
    // r_ is rewritten by the next residual).
    loops.correct(n, da_dd, dv_dd, cam, am, r_.data(), an, d, v, a, abar);
    r_.swap(step_);
  }
  res.max_iterations = res.iterations;
  tangent_valid_ = false;  // made at a state that did not converge (and a cut changes dt)
  history_steps_ = 0;      // the retry (a cut) starts from constant acceleration
  // Failed: put the start-of-step state back in place.
  d_.swap(dn_);
  v_.swap(vn_);
  a_.swap(an_);
  g_.swap(gn_);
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
