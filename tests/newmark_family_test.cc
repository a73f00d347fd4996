#include "engine/integrators/newmark_family.h"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstdio>
#include <vector>

#include <Eigen/Dense>

#include "tests/support/sdof_oscillator.h"

namespace fps::engine {
namespace {

using test::SdofClosedForm;
using test::SdofOscillator;
using test::SdofParams;

// --- The family, one tag type per member ----------------------------------------------------------
struct Trapezoidal {
  static NewmarkParams Params() { return NewmarkParams::Newmark(0.25, 0.5); }
  static constexpr const char* kName = "Newmark trapezoidal";
};
struct HhtM005 {
  static NewmarkParams Params() { return NewmarkParams::Hht(-0.05); }
  static constexpr const char* kName = "HHT alpha=-0.05";
};
struct HhtM01 {
  static NewmarkParams Params() { return NewmarkParams::Hht(-0.1); }
  static constexpr const char* kName = "HHT alpha=-0.1";
};
struct HhtM03 {
  static NewmarkParams Params() { return NewmarkParams::Hht(-0.3); }
  static constexpr const char* kName = "HHT alpha=-0.3";
};
struct WbzM01 {
  static NewmarkParams Params() { return NewmarkParams::Wbz(-0.1); }
  static constexpr const char* kName = "WBZ alpha_B=-0.1";
};
struct GenAlpha05 {
  static NewmarkParams Params() { return NewmarkParams::GeneralizedAlpha(0.5); }
  static constexpr const char* kName = "gen-alpha rho=0.5";
};
struct GenAlpha08 {
  static NewmarkParams Params() { return NewmarkParams::GeneralizedAlpha(0.8); }
  static constexpr const char* kName = "gen-alpha rho=0.8";
};

// --- Spectral analysis of the scheme (undamped SDOF, omega dt = W) --------------------------------
//
// The amplification matrix A maps (d, dt v, dt^2 a)_n to step n+1 (Hilber, Hughes & Taylor 1977 §3;
// Chung & Hulbert 1993 eq. (13) for the generalized-alpha family). It follows from the three
// defining equations with m = 1, k = W^2 / dt^2 (scaled variables, dt = 1):
//   (1 - alpha_m) a1 + alpha_m a0 + W^2 [(1 - alpha_f) d1 + alpha_f d0] = 0
//   d1 = d0 + v0 + (1/2 - beta) a0 + beta a1
//   v1 = v0 + (1 - gamma) a0 + gamma a1
// i.e. L x1 = R x0, A = L^-1 R. The principal roots are lambda = exp(W_bar (-xi_bar +- i)), so
// W_bar = arg(lambda), xi_bar = -ln|lambda| / W_bar and T_bar/T = W / W_bar.
struct Spectral {
  double rho = 0.0;        // |lambda|: amplitude ratio per step
  double omega_bar = 0.0;  // arg(lambda): phase advance per step (rad)
  double xi_bar = 0.0;     // algorithmic damping ratio
  double period_ratio = 0.0;  // T_bar / T
};

Spectral ExactSpectral(const NewmarkParams& p, double W) {
  const double am = p.alpha_m, af = p.alpha_f, b = p.beta, g = p.gamma, W2 = W * W;
  Eigen::Matrix3d L, R;
  L << W2 * (1.0 - af), 0.0, 1.0 - am,  //
      1.0, 0.0, -b,                      //
      0.0, 1.0, -g;
  R << -W2 * af, 0.0, -am,   //
      1.0, 1.0, 0.5 - b,    //
      0.0, 1.0, 1.0 - g;
  const Eigen::Matrix3d A = L.inverse() * R;
  const Eigen::EigenSolver<Eigen::Matrix3d> es(A, false);
  std::complex<double> lam(0.0, -1.0);
  for (int i = 0; i < 3; ++i)
    if (es.eigenvalues()(i).imag() > lam.imag()) lam = es.eigenvalues()(i);
  Spectral s;
  s.rho = std::abs(lam);
  s.omega_bar = std::arg(lam);
  s.xi_bar = -std::log(s.rho) / s.omega_bar;
  s.period_ratio = W / s.omega_bar;
  return s;
}

// Leading-order series of the exact roots for the second-order members (gamma = 1/2 - alpha_m +
// alpha_f, beta = (1 - alpha_m + alpha_f)^2 / 4), expanded in W:
//   xi_bar      = (alpha_f - alpha_m)(1 - alpha_f - alpha_m)^2 W^3 / 8 + O(W^5)
//   T_bar/T - 1 = [1/12 + (alpha_f - alpha_m)/4 - 3 alpha_f^2/8 + alpha_m^2/8 + alpha_f alpha_m/4] W^2
//                 + O(W^4)
// Special cases: trapezoidal xi_bar = 0, T_bar/T - 1 = W^2/12 (Hughes 2000, §9.3); HHT (alpha_m = 0,
// alpha_f = -alpha) xi_bar = -alpha (1 + alpha)^2 W^3 / 8, T_bar/T - 1 = (1/12 - alpha/4 -
// 3 alpha^2/8) W^2. The dissipation of these second-order schemes is O(W^3): the first-order form
// xi_bar = (gamma - 1/2) W / 2 belongs to Newmark with gamma > 1/2, and the sometimes-quoted
// "HHT xi_bar ~ -alpha W/2" is not what the exact roots give (see LeadingOrderFormulasAreTheLimit).
// These coefficients were obtained here by expanding the characteristic polynomial; the test checks
// them against the exact roots at small W rather than taking them on trust.
Spectral LeadingOrder(const NewmarkParams& p, double W) {
  const double am = p.alpha_m, af = p.alpha_f;
  Spectral s;
  s.xi_bar = (af - am) * (1.0 - af - am) * (1.0 - af - am) * W * W * W / 8.0;
  s.period_ratio = 1.0 + (1.0 / 12.0 + (af - am) / 4.0 - 3.0 * af * af / 8.0 + am * am / 8.0 +
                          af * am / 4.0) * W * W;
  return s;
}

// --- Measuring the integrated response ------------------------------------------------------------

// Linear prediction (Prony): after the spurious root has decayed, d_n = C rho^n cos(W_bar n + phi)
// exactly, so d_{n+1} = p d_n - q d_{n-1} with p = 2 rho cos W_bar, q = rho^2; p, q by least squares.
Spectral MeasureProny(const std::vector<double>& d, size_t skip, double W) {
  Eigen::Matrix2d NtN = Eigen::Matrix2d::Zero();
  Eigen::Vector2d Nty = Eigen::Vector2d::Zero();
  for (size_t n = skip + 1; n + 1 < d.size(); ++n) {
    const Eigen::Vector2d row(d[n], -d[n - 1]);
    NtN += row * row.transpose();
    Nty += row * d[n + 1];
  }
  const Eigen::Vector2d pq = NtN.ldlt().solve(Nty);
  Spectral s;
  s.rho = std::sqrt(pq(1));
  s.omega_bar = std::acos(pq(0) / (2.0 * s.rho));
  s.xi_bar = -std::log(s.rho) / s.omega_bar;
  s.period_ratio = W / s.omega_bar;
  return s;
}

// Slope of the least-squares line through (x_i, y_i).
double FitSlope(const std::vector<double>& x, const std::vector<double>& y) {
  const double n = static_cast<double>(x.size());
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (size_t i = 0; i < x.size(); ++i) {
    sx += x[i];
    sy += y[i];
    sxx += x[i] * x[i];
    sxy += x[i] * y[i];
  }
  return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

// From zero crossings (linear interpolation between samples) and peaks (parabola through the three
// samples around each sampled maximum): period = 2 x slope of crossing time vs crossing index;
// ln(peak) = ln C - xi_bar omega_bar t, so xi_bar = -slope(ln peak vs t) / omega_bar.
struct CycleMeasurement {
  double period_ratio = 0.0;
  double xi_bar = 0.0;
  double decay_per_cycle = 0.0;  // log decrement ln(peak_k / peak_{k+1}) = 2 pi xi_bar
  int crossings = 0, peaks = 0;
};

CycleMeasurement MeasureCycles(const std::vector<double>& d, size_t skip, double dt, double T) {
  std::vector<double> idx, tc, tp, lp;
  for (size_t n = skip; n + 1 < d.size(); ++n) {
    if ((d[n] < 0.0) != (d[n + 1] < 0.0)) {
      idx.push_back(static_cast<double>(idx.size()));
      tc.push_back(dt * (static_cast<double>(n) + d[n] / (d[n] - d[n + 1])));
    }
    if (n > skip && d[n] > d[n - 1] && d[n] >= d[n + 1]) {
      // Parabola through (-1, d[n-1]), (0, d[n]), (1, d[n+1]): vertex offset and height.
      const double c2 = 0.5 * (d[n + 1] + d[n - 1]) - d[n], c1 = 0.5 * (d[n + 1] - d[n - 1]);
      const double off = -c1 / (2.0 * c2);
      tp.push_back(dt * (static_cast<double>(n) + off));
      lp.push_back(std::log(d[n] + c1 * off + c2 * off * off));
    }
  }
  CycleMeasurement m;
  const double period = 2.0 * FitSlope(idx, tc);
  m.period_ratio = period / T;
  m.xi_bar = -FitSlope(tp, lp) * period / (2.0 * kPi);
  m.decay_per_cycle = 2.0 * kPi * m.xi_bar;
  m.crossings = static_cast<int>(tc.size());
  m.peaks = static_cast<int>(tp.size());
  return m;
}

// A moored-body-like oscillator: 1e4 kg on 4e5 N/m, T ~ 1 s.
SdofParams Oscillator() {
  SdofParams p;
  p.mass_kg = 1.0e4;
  p.stiffness_N_m = 4.0e5;
  p.reference_force_N = p.stiffness_N_m * 1.0;  // amplitude ~ 1 m
  return p;
}

NewtonSettings TightNewton() {
  NewtonSettings s;
  s.residual_tolerance = 1e-12;
  s.displacement_tolerance = 1e-12;
  return s;
}

// Integrates with the real driver and returns d_n for n = 0..steps.
std::vector<double> Integrate(const NewmarkParams& scheme, const SdofParams& p, double u0, double v0,
                              double dt, int steps, const NewtonSettings& newton = TightNewton()) {
  SdofOscillator sys(p);
  NewmarkIntegrator integ;
  EXPECT_TRUE(integ.Initialize(&sys, scheme, newton, Eigen::VectorXd::Constant(1, u0),
                               Eigen::VectorXd::Constant(1, v0), 0.0));
  std::vector<double> d{u0};
  d.reserve(steps + 1);
  for (int n = 0; n < steps; ++n) {
    const StepResult r = integ.Step(dt);
    EXPECT_TRUE(r.ok()) << ToString(r.status) << " at step " << n;
    if (!r.ok()) break;
    d.push_back(integ.d()(0));
  }
  return d;
}

// --- Tolerances -----------------------------------------------------------------------------------
// Prony on ~25k samples of an exact damped sinusoid: the fitted recurrence is exact to round-off of
// d (1e-16 relative) accumulated over the 3-term recurrence and the normal equations; 1e-10 on rho
// and on the phase per step is far below the smallest effect measured (1 - rho = xi_bar W ~ 7e-8 for
// generalized-alpha rho_inf = 0.8 at W = 0.1, checked to ~0.15 % there) and far above round-off.
constexpr double kPronyTol = 1e-10;
// Zero crossings by linear interpolation: each crossing time is off by at most ~W^3/24 rad of phase,
// an error that oscillates with the sampling phase and averages out of the fitted slope over
// >= 800 crossings to ~1e-7 of the period; 1e-6 is 100x below the smallest period effect compared
// (W^2/12 - 0.088 W^2 ~ 5e-5 between schemes at W = 0.1).
constexpr double kCrossingPeriodRelTol = 1e-6;
// Peak heights by parabolic interpolation carry a bounded, phase-dependent bias ~W^4/100; in the
// fitted log-slope over 400 cycles it leaves an error in xi_bar of a few 1e-9. Allow 2e-8 absolute
// plus 1 % of the value (the smallest xi_bar here is 7e-7).
constexpr double kPeakXiAbsTol = 2e-8;
constexpr double kPeakXiRelTol = 1e-2;
// Leading-order formulas vs exact roots: the neglected terms are O(W^2) relative to the leading
// term, with coefficients < 1 for these members (measured from the exact roots: <= 0.6).
constexpr double kLeadingOrderCoefficient = 1.0;
// Second-order accuracy: fitted slopes within [1.9, 2.1] over four halvings.
constexpr double kMinOrder = 1.9, kMaxOrder = 2.1;

constexpr int kCyclesMeasured = 400;
constexpr size_t kSkipSteps = 200;  // |spurious root| <= 0.5: 0.5^200 is far below round-off

template <class S>
class NewmarkFamilyTest : public ::testing::Test {};
using Schemes = ::testing::Types<Trapezoidal, HhtM005, HhtM01, HhtM03, WbzM01, GenAlpha05, GenAlpha08>;
TYPED_TEST_SUITE(NewmarkFamilyTest, Schemes);

// (1) Period elongation and algorithmic damping of undamped free vibration.
TYPED_TEST(NewmarkFamilyTest, PeriodErrorAndDecayMatchTheAmplificationMatrix) {
  const NewmarkParams scheme = TypeParam::Params();
  const SdofParams p = Oscillator();
  const double w = p.natural_frequency_rad_s(), T = 2.0 * kPi / w;
  for (double W : {0.1, 0.3}) {
    const double dt = W / w;
    const int steps = static_cast<int>(kCyclesMeasured * 2.0 * kPi / W) + static_cast<int>(kSkipSteps);
    const std::vector<double> d = Integrate(scheme, p, 1.0, 0.0, dt, steps);
    ASSERT_EQ(static_cast<int>(d.size()), steps + 1);
    const Spectral exact = ExactSpectral(scheme, W);
    const Spectral lead = LeadingOrder(scheme, W);
    const Spectral prony = MeasureProny(d, kSkipSteps, W);
    const CycleMeasurement cyc = MeasureCycles(d, kSkipSteps, dt, T);
    std::printf("%-20s W=%.1f T_bar/T-1: exact %.6e crossings %.6e prony %.6e leading %.6e | "
                "xi_bar: exact %.4e peaks %.4e prony %.4e leading %.4e | decay/cycle %.3e\n",
                TypeParam::kName, W, exact.period_ratio - 1, cyc.period_ratio - 1,
                prony.period_ratio - 1, lead.period_ratio - 1, exact.xi_bar, cyc.xi_bar,
                prony.xi_bar, lead.xi_bar, cyc.decay_per_cycle);
    EXPECT_NEAR(prony.rho, exact.rho, kPronyTol) << W;
    EXPECT_NEAR(prony.omega_bar, exact.omega_bar, kPronyTol) << W;
    EXPECT_NEAR(cyc.period_ratio, exact.period_ratio, kCrossingPeriodRelTol) << W;
    EXPECT_NEAR(cyc.xi_bar, exact.xi_bar, kPeakXiAbsTol + kPeakXiRelTol * exact.xi_bar) << W;
    // And the published-style leading-order forms, to their order.
    const double rel = kLeadingOrderCoefficient * W * W;
    EXPECT_NEAR(cyc.period_ratio - 1.0, lead.period_ratio - 1.0,
                rel * (lead.period_ratio - 1.0) + kCrossingPeriodRelTol) << W;
    EXPECT_NEAR(cyc.xi_bar, lead.xi_bar, rel * lead.xi_bar + kPeakXiAbsTol) << W;
    if (scheme.alpha_m == 0.0 && scheme.alpha_f == 0.0) {
      // Trapezoidal rule: |lambda| = 1 exactly, W_bar = 2 atan(W/2).
      EXPECT_NEAR(exact.rho, 1.0, 1e-14);
      EXPECT_NEAR(exact.omega_bar, 2.0 * std::atan(0.5 * W), 1e-14);
      EXPECT_LE(std::abs(cyc.xi_bar), kPeakXiAbsTol);
    } else {
      EXPECT_GT(cyc.xi_bar, 0.0) << "a dissipative member must decay";
    }
  }
}

// The leading-order series are the W -> 0 limit of the exact roots (checks the formulas above).
TYPED_TEST(NewmarkFamilyTest, LeadingOrderFormulasAreTheLimitOfTheExactRoots) {
  const NewmarkParams scheme = TypeParam::Params();
  // At W = 0.01 the O(W^2) relative corrections are ~1e-4; xi_bar ~ 1e-8 is then still well above
  // the ~1e-13 round-off of -ln|lambda|/W_bar.
  const double W = 0.01, rel = 2e-4;
  const Spectral exact = ExactSpectral(scheme, W), lead = LeadingOrder(scheme, W);
  EXPECT_NEAR(exact.period_ratio - 1.0, lead.period_ratio - 1.0, rel * (lead.period_ratio - 1.0));
  EXPECT_NEAR(exact.xi_bar, lead.xi_bar, rel * lead.xi_bar + 1e-12);
}

// Error at t_end against the closed form for dt, dt/2, dt/4, dt/8; slope of the log-log fit.
template <class Scheme>
double MeasuredOrder(const SdofParams& p, double u0, double v0, double t_end, int base_steps,
                     const char* what) {
  std::vector<double> log_dt, log_err;
  const double w = p.natural_frequency_rad_s();
  const test::SdofMotion exact = SdofClosedForm(p, u0, v0, t_end);
  for (int level = 0; level < 4; ++level) {
    const int steps = base_steps << level;
    const double dt = t_end / steps;
    SdofOscillator sys(p);
    NewmarkIntegrator integ;
    EXPECT_TRUE(integ.Initialize(&sys, Scheme::Params(), TightNewton(),
                                 Eigen::VectorXd::Constant(1, u0), Eigen::VectorXd::Constant(1, v0), 0.0));
    for (int n = 0; n < steps; ++n) EXPECT_TRUE(integ.Step(dt).ok());
    // Phase-plane distance: does not vanish by accident when u or v happens to cross zero.
    const double err = std::hypot(integ.d()(0) - exact.u, (integ.v()(0) - exact.v) / w);
    log_dt.push_back(std::log(dt));
    log_err.push_back(std::log(err));
    std::printf("%-20s %-12s dt = %.5f s  error = %.4e\n", Scheme::kName, what, dt, err);
  }
  const double slope = FitSlope(log_dt, log_err);
  std::printf("%-20s %-12s fitted order %.4f\n", Scheme::kName, what, slope);
  return slope;
}

// (2) Second order on free vibration: t_end = 2T, dt = T/20 ... T/160 (W = 0.31 ... 0.04).
TYPED_TEST(NewmarkFamilyTest, FreeVibrationConvergesAtSecondOrder) {
  const SdofParams p = Oscillator();
  const double T = 2.0 * kPi / p.natural_frequency_rad_s();
  const double order = MeasuredOrder<TypeParam>(p, 1.0, 0.5 * p.natural_frequency_rad_s(), 2.0 * T,
                                                40, "free");
  EXPECT_GE(order, kMinOrder);
  EXPECT_LE(order, kMaxOrder);
}

// (2b) Damped and forced: zeta = 5 %, F sin(w_f t) off resonance.
TYPED_TEST(NewmarkFamilyTest, ForcedDampedResponseConvergesAtSecondOrder) {
  SdofParams p = Oscillator();
  const double w = p.natural_frequency_rad_s(), T = 2.0 * kPi / w;
  p.damping_N_s_m = 2.0 * 0.05 * std::sqrt(p.stiffness_N_m * p.mass_kg);
  p.force_amplitude_N = 2.0e5;
  p.force_frequency_rad_s = 0.6 * w;
  const double order = MeasuredOrder<TypeParam>(p, 0.2, 0.0, 2.0 * T, 40, "forced");
  EXPECT_GE(order, kMinOrder);
  EXPECT_LE(order, kMaxOrder);
}

// --- Nonlinear: hardening spring ------------------------------------------------------------------
// m = 1e4 kg, k = 4e5 N/m, k3 = 4e6 N/m^3 at u0 = 1 m: the spring is 11x stiffer than linear, and a
// step of 0.05 s (W ~ 0.5 on the tangent frequency) needs several Newton corrections.
SdofParams Hardening() {
  SdofParams p = Oscillator();
  p.cubic_stiffness_N_m3 = 4.0e6;
  p.reference_force_N = p.stiffness_N_m + p.cubic_stiffness_N_m3;  // spring force at 1 m
  return p;
}
constexpr double kHardeningStep_s = 0.05;
// Residuals below this are round-off (eps x the ~1e2 ratio of inertia to reference force, x ulps).
constexpr double kResidualRoundoff = 1e-12;

NewtonSettings ToRoundoff(bool modified) {
  NewtonSettings s;
  s.modified = modified;
  s.max_iterations = 200;
  s.residual_tolerance = 1e-13;
  s.displacement_tolerance = 1e-13;
  return s;
}

// (3) Full Newton converges quadratically: r_{k+1} <= C r_k^2 with the constant of the scalar
// problem, C = |R''| F_ref / (2 R'^2), R' = J, R'' = (1 - alpha_f) 6 k3 d (relative residuals).
TYPED_TEST(NewmarkFamilyTest, NewtonConvergesQuadraticallyOnAHardeningSpring) {
  const NewmarkParams scheme = TypeParam::Params();
  const SdofParams p = Hardening();
  SdofOscillator sys(p);
  NewmarkIntegrator integ;
  ASSERT_TRUE(integ.Initialize(&sys, scheme, ToRoundoff(false), Eigen::VectorXd::Constant(1, 1.0),
                               Eigen::VectorXd::Zero(1), 0.0));
  const StepResult r = integ.Step(kHardeningStep_s);
  ASSERT_TRUE(r.ok()) << ToString(r.status);
  const std::vector<double> h = integ.residual_history();
  const double d = integ.d()(0), dt = kHardeningStep_s;
  const double J = (1.0 - scheme.alpha_m) * p.mass_kg / (scheme.beta * dt * dt) +
                   (1.0 - scheme.alpha_f) * (p.stiffness_N_m + 3.0 * p.cubic_stiffness_N_m3 * d * d);
  const double C = (1.0 - scheme.alpha_f) * 6.0 * p.cubic_stiffness_N_m3 * std::abs(d) *
                   p.reference_force_N / (2.0 * J * J);
  std::printf("%-20s full Newton: %d iterations, C = %.3e, residuals:", TypeParam::kName,
              r.iterations, C);
  for (double x : h) std::printf(" %.2e", x);
  std::printf("\n");
  int quadratic_pairs = 0;
  for (size_t k = 0; k + 1 < h.size(); ++k) {
    if (h[k + 1] < kResidualRoundoff) continue;
    // Factor 2: the iterates are not yet at the solution where C is evaluated.
    EXPECT_LE(h[k + 1], 2.0 * C * h[k] * h[k]) << "iteration " << k;
    ++quadratic_pairs;
  }
  EXPECT_GE(quadratic_pairs, 2) << "the step must be nonlinear enough to show the rate";
  EXPECT_LT(h.back(), kResidualRoundoff);
}

// (3b) Modified Newton (one factorisation per step) converges too, linearly with the contraction
// factor |1 - J(d*) / J(d_0)| of the frozen tangent, in more iterations.
TYPED_TEST(NewmarkFamilyTest, ModifiedNewtonConvergesLinearly) {
  const NewmarkParams scheme = TypeParam::Params();
  const SdofParams p = Hardening();
  int iterations[2] = {0, 0};
  for (bool modified : {false, true}) {
    SdofOscillator sys(p);
    NewmarkIntegrator integ;
    ASSERT_TRUE(integ.Initialize(&sys, scheme, ToRoundoff(modified),
                                 Eigen::VectorXd::Constant(1, 1.0), Eigen::VectorXd::Zero(1), 0.0));
    const int fact0 = sys.factorisations();
    const double dt = kHardeningStep_s;
    const Eigen::VectorXd d0 = integ.d(), v0 = integ.v(), a0 = integ.a();
    const StepResult r = integ.Step(dt);
    ASSERT_TRUE(r.ok()) << ToString(r.status);
    iterations[modified] = r.iterations;
    if (!modified) continue;
    EXPECT_EQ(sys.factorisations() - fact0, 1) << "modified Newton factorises once per step";
    auto tangent = [&](double d) {
      return (1.0 - scheme.alpha_m) * p.mass_kg / (scheme.beta * dt * dt) +
             (1.0 - scheme.alpha_f) * (p.stiffness_N_m + 3.0 * p.cubic_stiffness_N_m3 * d * d);
    };
    const double d_pred = d0(0) + dt * v0(0) + 0.5 * dt * dt * a0(0);
    const double c = std::abs(1.0 - tangent(integ.d()(0)) / tangent(d_pred));
    const std::vector<double>& h = integ.residual_history();
    std::printf("%-20s modified Newton: %d iterations (full: %d), contraction theory %.4f, last "
                "ratios:", TypeParam::kName, r.iterations, iterations[0], c);
    int checked = 0;
    for (size_t k = h.size() / 2; k + 1 < h.size(); ++k) {
      if (h[k + 1] < kResidualRoundoff) continue;
      const double ratio = h[k + 1] / h[k];
      std::printf(" %.4f", ratio);
      // Asymptotically the ratio is c; before that the secant slope differs by O(error).
      EXPECT_NEAR(ratio, c, 0.1 * c) << "iteration " << k;
      ++checked;
    }
    std::printf("\n");
    EXPECT_GE(checked, 3);
    EXPECT_LT(c, 1.0);
  }
  EXPECT_GT(iterations[1], iterations[0]);
}

// (3c) The contraction-estimate convergence test (NewtonSettings::kContractionEstimate) accepts a
// state whose error it bounds by θ/(1-θ) |δ|: from 60 states along a hardening-spring trajectory
// (0.05 s steps, amplitudes up to 1 m), one step with the engineering tolerances (1e-6 m, 1e-6
// relative residual) lands within displacement_tolerance of the same step converged to round-off,
// as with the increment test, and in fewer iterations in all: the increment test needs one more
// correction to see that the last one was small.
TYPED_TEST(NewmarkFamilyTest, ContractionEstimateBoundsTheErrorInFewerIterations) {
  const NewmarkParams scheme = TypeParam::Params();
  const SdofParams p = Hardening();
  const double dt = kHardeningStep_s;
  NewtonSettings increment;  // the defaults: 1e-6 m, 1e-6 relative residual
  NewtonSettings estimate = increment;
  estimate.convergence_test = NewtonSettings::ConvergenceTest::kContractionEstimate;
  // The reference trajectory, converged to round-off.
  SdofOscillator ref_sys(p);
  NewmarkIntegrator ref;
  ASSERT_TRUE(ref.Initialize(&ref_sys, scheme, ToRoundoff(false), Eigen::VectorXd::Constant(1, 1.0),
                             Eigen::VectorXd::Zero(1), 0.0));
  int iterations[2] = {0, 0};
  double worst[2] = {0.0, 0.0};
  constexpr int kStates = 60;
  for (int n = 0; n < kStates; ++n) {
    const Eigen::VectorXd d0 = ref.d(), v0 = ref.v();
    const double t0 = ref.time();
    // The round-off step from this state, started as the two below are (Initialize's a_0).
    SdofOscillator exact_sys(p);
    NewmarkIntegrator exact;
    ASSERT_TRUE(exact.Initialize(&exact_sys, scheme, ToRoundoff(false), d0, v0, t0));
    ASSERT_TRUE(exact.Step(dt).ok());
    for (int k = 0; k < 2; ++k) {
      SdofOscillator sys(p);
      NewmarkIntegrator integ;
      ASSERT_TRUE(integ.Initialize(&sys, scheme, k == 0 ? increment : estimate, d0, v0, t0));
      const StepResult r = integ.Step(dt);
      ASSERT_TRUE(r.ok()) << "state " << n << " " << ToString(r.status);
      worst[k] = std::max(worst[k], std::abs(integ.d()(0) - exact.d()(0)));
      iterations[k] += r.iterations;
    }
    ASSERT_TRUE(ref.Step(dt).ok());
  }
  std::printf("%-20s %d states: iterations increment %d, estimate %d; worst |d - d*| %.2e, %.2e m\n",
              TypeParam::kName, kStates, iterations[0], iterations[1], worst[0], worst[1]);
  for (double w : worst) EXPECT_LE(w, increment.displacement_tolerance);
  EXPECT_LT(iterations[1], iterations[0]);
}

// (3d) A tangent kept across steps (NewtonSettings::keep_tangent, with the contraction-estimate
// test): on a forced, damped hardening spring at 0.01 s, 400 steps, the factorisation is renewed only
// when an iteration stops contracting tenfold, far less often than once per step. Each step stops
// within the 1e-6 m tolerance of its root, not 1e-13 as full Newton's extra iteration gives, so the
// trajectories drift apart by the accumulated tolerance; that drift must stay far below the time
// step's own error (the same run at dt/2): at most kNewtonShareOfStepError of it. At 0.05 s, where
// the spring's tangent changes by up to 11x over a cycle, the kept tangent is renewed, and every step
// still converges. A step of another size renews it at once.
TYPED_TEST(NewmarkFamilyTest, KeptTangentFactorisesRarelyAndStaysFarWithinTheStepError) {
  const NewmarkParams scheme = TypeParam::Params();
  SdofParams p = Hardening();
  const double w = p.natural_frequency_rad_s();
  p.damping_N_s_m = 2.0 * 0.05 * std::sqrt(p.stiffness_N_m * p.mass_kg);
  p.force_amplitude_N = 2.0e5;
  p.force_frequency_rad_s = 0.6 * w;
  constexpr double kDt = 0.01;
  constexpr int kSteps = 400;
  NewtonSettings full;  // increment test, new tangent every step
  NewtonSettings kept = full;
  kept.keep_tangent = true;
  kept.reuse_contraction = 0.1;
  kept.convergence_test = NewtonSettings::ConvergenceTest::kContractionEstimate;
  const Eigen::VectorXd d0 = Eigen::VectorXd::Constant(1, 0.5), v0 = Eigen::VectorXd::Zero(1);
  SdofOscillator sa(p), sb(p), sh(p);
  NewmarkIntegrator a, b, half;
  ASSERT_TRUE(a.Initialize(&sa, scheme, full, d0, v0, 0.0));
  ASSERT_TRUE(b.Initialize(&sb, scheme, kept, d0, v0, 0.0));
  ASSERT_TRUE(half.Initialize(&sh, scheme, ToRoundoff(false), d0, v0, 0.0));
  double newton_drift = 0.0, step_error = 0.0;
  int it_a = 0, it_b = 0;
  for (int n = 0; n < kSteps; ++n) {
    const StepResult ra = a.Step(kDt), rb = b.Step(kDt);
    ASSERT_TRUE(ra.ok() && rb.ok()) << "step " << n;
    ASSERT_TRUE(half.Step(0.5 * kDt).ok() && half.Step(0.5 * kDt).ok());
    it_a += ra.iterations;
    it_b += rb.iterations;
    newton_drift = std::max(newton_drift, std::abs(a.d()(0) - b.d()(0)));
    step_error = std::max(step_error, std::abs(a.d()(0) - half.d()(0)));
  }
  std::printf("%-20s kept tangent: %lld factorisations in %d steps (full Newton %lld); iterations %d "
              "vs %d; max |d diff| %.2e m, time-step error (dt vs dt/2) %.2e m\n", TypeParam::kName,
              b.factorisations(), kSteps, a.factorisations(), it_b, it_a, newton_drift, step_error);
  // 5 %: the Newton tolerance may add at most a twentieth to the error the time step already makes.
  constexpr double kNewtonShareOfStepError = 0.05;
  EXPECT_LE(newton_drift, kNewtonShareOfStepError * step_error);
  EXPECT_GE(a.factorisations(), kSteps);
  EXPECT_LE(b.factorisations(), kSteps / 4);
  const long long before = b.factorisations();
  ASSERT_TRUE(b.Step(0.5 * kDt).ok());
  EXPECT_GT(b.factorisations(), before) << "a tangent made for another dt must not be kept";

  // The large step on the strongly nonlinear spring: renewals happen (never more than full Newton
  // factorises), and every step converges.
  SdofOscillator sc(Hardening()), sf(Hardening());
  NewmarkIntegrator c, f;
  ASSERT_TRUE(c.Initialize(&sc, scheme, kept, Eigen::VectorXd::Constant(1, 1.0), v0, 0.0));
  ASSERT_TRUE(f.Initialize(&sf, scheme, full, Eigen::VectorXd::Constant(1, 1.0), v0, 0.0));
  constexpr int kLargeSteps = 100;
  for (int n = 0; n < kLargeSteps; ++n) {
    ASSERT_TRUE(c.Step(kHardeningStep_s).ok()) << "step " << n;
    ASSERT_TRUE(f.Step(kHardeningStep_s).ok()) << "step " << n;
  }
  std::printf("%-20s kept tangent at dt = %.2f s: %lld factorisations in %d steps (full Newton %lld)\n",
              TypeParam::kName, kHardeningStep_s, c.factorisations(), kLargeSteps, f.factorisations());
  EXPECT_GE(c.factorisations(), 2) << "the hardening spring's tangent must be renewed";
  EXPECT_LT(c.factorisations(), f.factorisations());
}

// (4) Step cutting: with a single Newton correction allowed the large step cannot converge.
TYPED_TEST(NewmarkFamilyTest, StepThatCannotConvergeIsCutOrFailsCleanly) {
  const NewmarkParams scheme = TypeParam::Params();
  const SdofParams p = Hardening();
  NewtonSettings one;
  one.max_iterations = 1;
  one.max_step_cuts = 0;
  {
    SdofOscillator sys(p);
    NewmarkIntegrator integ;
    ASSERT_TRUE(integ.Initialize(&sys, scheme, one, Eigen::VectorXd::Constant(1, 1.0),
                                 Eigen::VectorXd::Zero(1), 0.0));
    const Eigen::VectorXd d0 = integ.d(), v0 = integ.v(), a0 = integ.a();
    const StepResult r = integ.Advance(kHardeningStep_s);
    EXPECT_EQ(r.status, StepResult::Status::kNotConverged);
    EXPECT_EQ(r.cuts, 0);
    EXPECT_EQ(integ.time(), 0.0);
    EXPECT_EQ(integ.d(), d0);
    EXPECT_EQ(integ.v(), v0);
    EXPECT_EQ(integ.a(), a0);
  }
  // With cuts allowed the step is halved until one correction is enough (near the start, where the
  // predictor is worst, more often than later). Each attempt, failed or accepted, costs exactly one
  // correction, and the attempts form a binary tree whose leaves are the accepted sub-steps:
  // iterations = 2 leaves - 1.
  one.max_step_cuts = 10;
  SdofOscillator sys(p);
  NewmarkIntegrator integ;
  ASSERT_TRUE(integ.Initialize(&sys, scheme, one, Eigen::VectorXd::Constant(1, 1.0),
                               Eigen::VectorXd::Zero(1), 0.0));
  const StepResult r = integ.Advance(kHardeningStep_s);
  ASSERT_TRUE(r.ok()) << ToString(r.status) << " after " << r.cuts << " cuts";
  EXPECT_GT(r.cuts, 0);
  EXPECT_EQ(r.iterations % 2, 1);
  const int leaves = (r.iterations + 1) / 2;
  EXPECT_LE(leaves, 1 << r.cuts);
  EXPECT_NEAR(integ.time(), kHardeningStep_s, 1e-15);
  // Against fully converged uniform runs at the finest and next-finest sub-step: each accepted
  // sub-step stops within displacement_tolerance of its converged value, and sub-steps of mixed
  // sizes between dt/2^cuts and dt/2^(cuts-1) differ from the finest run by at most about the
  // difference of the two uniform runs.
  const int fine = 1 << r.cuts;
  const double d_fine = Integrate(scheme, p, 1.0, 0.0, kHardeningStep_s / fine, fine).back();
  const double d_half = Integrate(scheme, p, 1.0, 0.0, 2.0 * kHardeningStep_s / fine, fine / 2).back();
  std::printf("%-20s step cutting: %d cuts, %d sub-steps, d = %.9f vs uniform dt/%d %.9f, dt/%d %.9f\n",
              TypeParam::kName, r.cuts, leaves, integ.d()(0), fine, d_fine, fine / 2, d_half);
  EXPECT_NEAR(integ.d()(0), d_fine,
              leaves * one.displacement_tolerance + std::abs(d_fine - d_half));
}

// --- The Newton predictor (NewtonSettings::predictor) ---------------------------------------------

// Records the state each step's Newton iteration starts from: the d of the first Evaluate after
// PrepareStep (an observation of the driver from outside, through the system seam).
class PredictionRecorder : public SdofOscillator {
 public:
  using SdofOscillator::SdofOscillator;
  void PrepareStep(double t_new, const double* d_last, const double* v_last) override {
    SdofOscillator::PrepareStep(t_new, d_last, v_last);
    fresh_ = true;
  }
  bool Evaluate(const double* d, const double* v, const double* abar, double* inertia, double* force,
                const TangentWeights* w) override {
    if (fresh_) predicted_ = d[0];
    fresh_ = false;
    if (fail_next_) {
      fail_next_ = false;
      return false;
    }
    return SdofOscillator::Evaluate(d, v, abar, inertia, force, w);
  }
  double predicted() const { return predicted_; }
  // The next Evaluate reports a failed factorisation (a failed step, for the fall-back tests).
  void FailNextEvaluate() { fail_next_ = true; }

 private:
  bool fresh_ = false, fail_next_ = false;
  double predicted_ = 0.0;
};

using Predictor = NewtonSettings::Predictor;
constexpr Predictor kPredictors[] = {Predictor::kConstantAcceleration, Predictor::kLinearAcceleration,
                                     Predictor::kQuadraticAcceleration};
const char* PredictorName(Predictor p) {
  return p == Predictor::kConstantAcceleration ? "constant" : p == Predictor::kLinearAcceleration ? "linear" : "quadratic";
}

// The damped, forced linear oscillator of (2b): a smooth exact solution.
SdofParams ForcedDamped() {
  SdofParams p = Oscillator();
  const double w = p.natural_frequency_rad_s();
  p.damping_N_s_m = 2.0 * 0.05 * std::sqrt(p.stiffness_N_m * p.mass_kg);
  p.force_amplitude_N = 2.0e5;
  p.force_frequency_rad_s = 0.6 * w;
  return p;
}

// Predictor error order: the converged d_{n+1} - d* = beta dt^2 (a_{n+1} - a*), with a_{n+1} - a* the
// first, second or third difference of the smooth sequence a_n, O(dt), O(dt^2), O(dt^3): orders 3, 4,
// 5 of max |d* - d_{n+1}| over t in [T, 2T] (late enough for the spurious root, |lambda| <= 0.5, to
// have decayed by 0.5^20 even at the coarsest step) for dt = T/20 ... T/160, fully converged Newton.
// The fitted slope over three halvings from W = 0.31: the next term of the difference is O(W^2)
// relative to the leading one (central differences of a smooth sequence), a few per cent of it at
// the coarsest step, which moves the slope by ~0.03 (measured 0.015-0.025 for every scheme); 0.1
// is well below the whole order that a wrong history (or a lost term) would cost.
constexpr double kPredictorOrderTolerance = 0.1;
// The converged trajectories of the three predictors on the linear oscillator: Newton's one
// correction lands on the same root to round-off (1e-16 relative on ~1 m, over <= 320 steps).
constexpr double kSameRootRoundoff_m = 1e-12;

TYPED_TEST(NewmarkFamilyTest, PredictorErrorHasOrderThreeFourFive) {
  const NewmarkParams scheme = TypeParam::Params();
  const SdofParams p = ForcedDamped();
  const double T = 2.0 * kPi / p.natural_frequency_rad_s();
  constexpr int kBaseSteps = 20;  // per period
  double order[3];
  std::vector<std::vector<double>> converged(3);
  for (int k = 0; k < 3; ++k) {
    std::vector<double> log_dt, log_err;
    NewtonSettings newton = ToRoundoff(false);
    newton.predictor = kPredictors[k];
    for (int level = 0; level < 4; ++level) {
      const int per_period = kBaseSteps << level;
      const double dt = T / per_period;
      PredictionRecorder sys(p);
      NewmarkIntegrator integ;
      ASSERT_TRUE(integ.Initialize(&sys, scheme, newton, Eigen::VectorXd::Constant(1, 0.2),
                                   Eigen::VectorXd::Zero(1), 0.0));
      double err = 0.0;
      for (int n = 0; n < 2 * per_period; ++n) {
        ASSERT_TRUE(integ.Step(dt).ok()) << "step " << n;
        if (n + 1 >= per_period) err = std::max(err, std::abs(sys.predicted() - integ.d()(0)));
        if (level == 3) converged[k].push_back(integ.d()(0));
      }
      EXPECT_EQ(integ.predictor_order(), k);
      log_dt.push_back(std::log(dt));
      log_err.push_back(std::log(err));
      std::printf("%-20s predictor %-9s dt = T/%-3d max |d* - d| = %.3e m\n", TypeParam::kName,
                  PredictorName(kPredictors[k]), per_period, err);
    }
    order[k] = FitSlope(log_dt, log_err);
  }
  std::printf("%-20s predictor error orders: constant %.3f, linear %.3f, quadratic %.3f\n",
              TypeParam::kName, order[0], order[1], order[2]);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(order[k], 3.0 + k, kPredictorOrderTolerance) << k;
  double diff = 0.0;
  for (int k = 1; k < 3; ++k)
    for (size_t n = 0; n < converged[0].size(); ++n)
      diff = std::max(diff, std::abs(converged[k][n] - converged[0][n]));
  std::printf("%-20s fully converged trajectories, max |d - d_constant| = %.2e m\n", TypeParam::kName, diff);
  EXPECT_LE(diff, kSameRootRoundoff_m);
}

// With the engineering tolerances (1e-6 m, contraction-estimate test, as the case study) on the
// forced, damped hardening spring at 0.01 s, the extrapolating predictors start closer to the root, so
// the steps take no more Newton corrections in all than from constant acceleration, and every
// trajectory stays within the Newton tolerance's share of the time step's own error of the
// constant-acceleration one (as (3d): kNewtonShareOfStepError, against the same run at dt/2).
TYPED_TEST(NewmarkFamilyTest, ExtrapolatingPredictorsConvergeToTheSameTrajectory) {
  const NewmarkParams scheme = TypeParam::Params();
  SdofParams p = Hardening();
  const double w = p.natural_frequency_rad_s();
  p.damping_N_s_m = 2.0 * 0.05 * std::sqrt(p.stiffness_N_m * p.mass_kg);
  p.force_amplitude_N = 2.0e5;
  p.force_frequency_rad_s = 0.6 * w;
  constexpr double kDt = 0.01;
  constexpr int kSteps = 400;
  constexpr double kNewtonShareOfStepError = 0.05;  // as in (3d)
  const Eigen::VectorXd d0 = Eigen::VectorXd::Constant(1, 0.5), v0 = Eigen::VectorXd::Zero(1);
  for (bool keep : {false, true}) {
    NewtonSettings base;
    base.convergence_test = NewtonSettings::ConvergenceTest::kContractionEstimate;
    base.reuse_contraction = 0.1;
    base.keep_tangent = keep;
    SdofOscillator s[3] = {SdofOscillator(p), SdofOscillator(p), SdofOscillator(p)};
    SdofOscillator sh(p);
    NewmarkIntegrator integ[3], half;
    for (int k = 0; k < 3; ++k) {
      NewtonSettings nk = base;
      nk.predictor = kPredictors[k];
      ASSERT_TRUE(integ[k].Initialize(&s[k], scheme, nk, d0, v0, 0.0));
    }
    ASSERT_TRUE(half.Initialize(&sh, scheme, ToRoundoff(false), d0, v0, 0.0));
    int iterations[3] = {0, 0, 0};
    double drift[3] = {0.0, 0.0, 0.0}, step_error = 0.0;
    for (int n = 0; n < kSteps; ++n) {
      for (int k = 0; k < 3; ++k) {
        const StepResult r = integ[k].Step(kDt);
        ASSERT_TRUE(r.ok()) << "step " << n << " predictor " << k;
        iterations[k] += r.iterations;
        drift[k] = std::max(drift[k], std::abs(integ[k].d()(0) - integ[0].d()(0)));
      }
      ASSERT_TRUE(half.Step(0.5 * kDt).ok() && half.Step(0.5 * kDt).ok());
      step_error = std::max(step_error, std::abs(integ[0].d()(0) - half.d()(0)));
    }
    std::printf("%-20s keep_tangent %d: iterations constant %d linear %d quadratic %d; max |d - "
                "d_constant| %.2e %.2e m; time-step error %.2e m; factorisations %lld %lld %lld\n",
                TypeParam::kName, keep, iterations[0], iterations[1], iterations[2], drift[1], drift[2],
                step_error, integ[0].factorisations(), integ[1].factorisations(), integ[2].factorisations());
    for (int k = 1; k < 3; ++k) {
      EXPECT_LE(drift[k], kNewtonShareOfStepError * step_error) << k;
      EXPECT_LE(iterations[k], iterations[0]) << k;
    }
  }
}

// The extrapolation uses only converged steps of the same size: constant acceleration on the first
// step, after a change of dt and after a failed step; then linear, then quadratic. The recorded
// starting state is the formula's, computed here from the converged states (same operations).
TYPED_TEST(NewmarkFamilyTest, PredictorFallsBackToConstantAcceleration) {
  const NewmarkParams scheme = TypeParam::Params();
  const SdofParams p = ForcedDamped();
  NewtonSettings newton = ToRoundoff(false);
  newton.predictor = Predictor::kQuadraticAcceleration;
  PredictionRecorder sys(p);
  NewmarkIntegrator integ;
  ASSERT_TRUE(integ.Initialize(&sys, scheme, newton, Eigen::VectorXd::Constant(1, 0.2),
                               Eigen::VectorXd::Zero(1), 0.0));
  const double dt = 0.02, b = scheme.beta;
  std::vector<double> a_hist;  // converged accelerations, same dt, newest last
  auto step = [&](double h, int expected_order) {
    const double dn = integ.d()(0), vn = integ.v()(0), an = integ.a()(0);
    double expected_d = dn + h * vn + 0.5 * h * h * an;
    if (expected_order > 0) {
      const size_t m = a_hist.size();
      const double ap = expected_order == 1 ? 2.0 * an - a_hist[m - 2]
                                            : 3.0 * (an - a_hist[m - 2]) + a_hist[m - 3];
      expected_d = dn + h * vn + ((0.5 - b) * h * h * an + b * h * h * ap);
    }
    ASSERT_TRUE(integ.Step(h).ok());
    EXPECT_EQ(integ.predictor_order(), expected_order);
    EXPECT_EQ(sys.predicted(), expected_d) << "order " << expected_order;
    a_hist.push_back(integ.a()(0));
  };
  a_hist.push_back(integ.a()(0));
  step(dt, 0);
  step(dt, 1);
  step(dt, 2);
  step(dt, 2);
  a_hist = {integ.a()(0)};
  step(0.5 * dt, 0);  // another dt
  step(0.5 * dt, 1);
  a_hist = {integ.a()(0)};
  step(dt, 0);  // back to dt: the history at dt/2 does not count
  step(dt, 1);
  // A failed step (the system reports a singular tangent once) leaves the state in place; the retry
  // with the same dt starts from constant acceleration.
  sys.FailNextEvaluate();
  EXPECT_EQ(integ.Step(dt).status, StepResult::Status::kSingular);
  a_hist = {integ.a()(0)};
  step(dt, 0);
  step(dt, 1);
  // A step cut: the two halves are steps of dt/2 (constant acceleration, then linear over the first
  // half), and the next full step starts from constant acceleration again.
  sys.FailNextEvaluate();
  const StepResult cut = integ.Advance(dt);
  ASSERT_TRUE(cut.ok());
  EXPECT_EQ(cut.cuts, 1);
  EXPECT_EQ(integ.predictor_order(), 1);
  a_hist = {integ.a()(0)};
  step(dt, 0);
  step(dt, 1);
}
}  // namespace
}  // namespace fps::engine
