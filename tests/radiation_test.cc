#include "engine/hull/radiation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "engine/hull/wamit_files.h"

namespace fps::engine {
namespace {

const std::string kData = std::string(FPS_SOURCE_DIR) + "/tests/data/wamit/";
constexpr WamitScaling kOc4{1.0, 1025.0, 9.81};
const double kSqrtPi = std::sqrt(kPi);

// ---- Closed forms -------------------------------------------------------------------------------
// B(ω) = b0 exp(-(ω/ω0)²)  ->  K(t) = (2/π) b0 ω0 (√π/2) exp(-(ω0 t/2)²)
// B(ω) = b0 (ω/ω0)² exp(-(ω/ω0)²)  ->  K(t) = (2/π) b0 ω0 (√π/4) (1 - (ω0 t)²/2) exp(-(ω0 t/2)²)
// (from ∫₀^∞ e^{-x²} cos(sx) dx = (√π/2) e^{-s²/4} and minus its second derivative in s).
double GaussB(double w, double b0, double w0) { return b0 * std::exp(-(w / w0) * (w / w0)); }
double GaussK(double t, double b0, double w0) {
  return (2.0 / kPi) * b0 * w0 * (kSqrtPi / 2.0) * std::exp(-(w0 * t / 2.0) * (w0 * t / 2.0));
}
double Gauss2B(double w, double b0, double w0) { return (w / w0) * (w / w0) * GaussB(w, b0, w0); }
double Gauss2K(double t, double b0, double w0) {
  const double s = w0 * t;
  return (2.0 / kPi) * b0 * w0 * (kSqrtPi / 4.0) * (1.0 - 0.5 * s * s) * std::exp(-0.25 * s * s);
}

// Dawson's integral F(x) = e^{-x²} ∫₀^x e^{y²} dy by composite Simpson (smooth integrand; 4000
// intervals for x <= 4 give ~1e-14 relative), used for the Gaussian kernel's added mass:
// ∫₀^∞ e^{-a²τ²} sin(ωτ) dτ = F(ω/2a)/a, so with K = b0 ω0/√π e^{-(ω0 τ/2)²} the Kramers-Kronig
// relation gives A(ω) - A∞ = -(1/ω) ∫ K sin ωτ dτ = -(2 b0 / (√π ω)) F(ω/ω0).
double Dawson(double x) {
  const int n = 4000;
  const double h = x / n;
  double s = 0.0;
  for (int i = 0; i <= n; ++i) {
    const double y = i * h;
    const double f = std::exp(y * y - x * x);
    s += (i == 0 || i == n) ? f : (i % 2 ? 4.0 * f : 2.0 * f);
  }
  return s * h / 3.0;
}

struct Table {
  std::vector<double> w;
  std::vector<Mat6> b;
};

// A damping table sampled from a scalar function, put on entries (0,0), (2,2) (x2) and (0,4) (x-0.3)
// so coupling terms go through the same code.
template <class Fn>
Table Sample(Fn&& fn, double w_first, double dw, double w_last) {
  Table t;
  const int n = static_cast<int>(std::lround((w_last - w_first) / dw));
  for (int i = 0; i <= n; ++i) {
    const double w = w_first + i * dw;
    Mat6 m = Mat6::Zero();
    m(0, 0) = fn(w);
    m(2, 2) = 2.0 * fn(w);
    m(0, 4) = m(4, 0) = -0.3 * fn(w);
    t.w.push_back(w);
    t.b.push_back(m);
  }
  return t;
}

// Max over t in [0, t_max] of |K(t) - K_exact(t)| / K_exact(0), on entry (0, 0) and (2, 2)/2.
template <class Exact>
double MaxKernelError(const Table& t, Exact&& exact, double t_max) {
  double err = 0.0;
  for (double tt = 0.0; tt <= t_max; tt += 0.05) {
    const Mat6 k = RetardationAt(t.w, t.b, tt);
    err = std::max(err, std::abs(k(0, 0) - exact(tt)));
    err = std::max(err, std::abs(0.5 * k(2, 2) - exact(tt)));
    err = std::max(err, std::abs(k(4, 0) / -0.3 - exact(tt)));
  }
  return err / std::abs(exact(0.0));
}

// ---------------------------------------------------------------------------------------------

// B linear in ω is integrated exactly: a box B = b0 on [0, Ω] (one linear piece) has
// K(t) = (2/π) b0 sin(Ωt)/t, and B = b0 ω on [0, Ω] has K = (2/π) b0 [Ω sin Ωt / t + (cos Ωt - 1)/t²].
TEST(Retardation, PiecewiseLinearDampingIsIntegratedExactly) {
  // Round-off of a sum of a few O(1) terms, divided by t² at the smallest t used (0.1 s): 1e-12.
  constexpr double kExactTol = 1e-12;
  const double b0 = 3.0, W = 2.5;
  const std::vector<double> w = {0.0, 0.7, 1.3, W};
  std::vector<Mat6> box(4, b0 * Mat6::Identity()), ramp;
  for (double wi : w) ramp.push_back(b0 * wi * Mat6::Identity());
  for (double t : {0.0, 0.1, 1.0, 7.3, 40.0}) {
    const double kbox = t == 0 ? (2 / kPi) * b0 * W : (2 / kPi) * b0 * std::sin(W * t) / t;
    const double kramp = t == 0 ? (2 / kPi) * b0 * W * W / 2
                                : (2 / kPi) * b0 * (W * std::sin(W * t) / t + (std::cos(W * t) - 1) / (t * t));
    EXPECT_NEAR(RetardationAt(w, box, t)(3, 3), kbox, kExactTol * b0 * W) << t;
    EXPECT_NEAR(RetardationAt(w, ramp, t)(1, 1), kramp, kExactTol * b0 * W * W) << t;
    // The same ramp without its ω = 0 row: B(0) = 0 is prepended, so the kernel is unchanged.
    std::vector<double> w1(w.begin() + 1, w.end());
    std::vector<Mat6> r1(ramp.begin() + 1, ramp.end());
    EXPECT_NEAR(RetardationAt(w1, r1, t)(1, 1), kramp, kExactTol * b0 * W * W) << t;
  }
}

// Gaussian damping: K against the closed form, and the error's dependence on table spacing.
// The interpolation error of linear B is ~ Δω² |B''| / 12 integrated, so it must fall 4x per halving.
TEST(Retardation, GaussianDampingConvergesSecondOrderInTableSpacing) {
  const double b0 = 2.0e6, w0 = 0.8;
  // Tables to Ω = 6 ω0 (B(Ω)/b0 = e^-36: cut-off negligible). t up to 30 s stays below the table's
  // echo time 2π/Δω (>= 63 s for Δω <= 0.1), where the interpolation error's periodicity resonates.
  const double w_last = 6.0 * w0, t_max = 30.0;
  std::vector<double> err_g, err_g2;
  for (double dw : {0.1, 0.05, 0.025}) {
    const Table tg = Sample([&](double w) { return GaussB(w, b0, w0); }, 0.0, dw, w_last);
    err_g.push_back(MaxKernelError(tg, [&](double t) { return GaussK(t, b0, w0); }, t_max));
    // ω²-Gaussian starting at Δω (B(0) = 0 prepended by the kernel routine).
    const Table t2 = Sample([&](double w) { return Gauss2B(w, b0, w0); }, dw, dw, w_last);
    err_g2.push_back(MaxKernelError(t2, [&](double t) { return Gauss2K(t, b0, w0); }, t_max));
  }
  for (std::size_t i = 0; i < err_g.size(); ++i)
    std::printf("  dw = %.3f: max|K - K_exact|/K(0): gaussian %.3e, w^2-gaussian %.3e\n",
                0.1 / (1 << i), err_g[i], err_g2[i]);
  // Coarsest table Δω = 0.1 (ω0/8): Δω²/12 |B''|/b0 ~ 1e-3 · 2/ω0² -> a few 1e-3 of K(0).
  constexpr double kCoarseTol = 5e-3;
  EXPECT_LT(err_g[0], kCoarseTol);
  EXPECT_LT(err_g2[0], kCoarseTol);
  // Observed order log2(e(Δω)/e(Δω/2)) must be 2 within 0.15 (asymptotic regime reached at ω0/8).
  constexpr double kOrderTol = 0.15;
  for (std::size_t i = 0; i + 1 < err_g.size(); ++i) {
    EXPECT_NEAR(std::log2(err_g[i] / err_g[i + 1]), 2.0, kOrderTol);
    EXPECT_NEAR(std::log2(err_g2[i] / err_g2[i + 1]), 2.0, kOrderTol);
  }
}

// ---------------------------------------------------------------------------------------------
// Real data: OC4 K(t) and A∞ reproduce the file's A(ω) through Kramers-Kronig,
// A(ω) = A∞ - (1/ω) ∫₀^∞ K(t) sin ωt dt  (truncated at T_c). Nothing in the kernel sees A(ω): this
// is the causality relation between the BEM's damping and added mass.

// Measured 0.35 % (surge), 0.40 % (heave), 0.03 % (pitch) at worst over 0.05-4.9 rad/s (largest near
// the top of the table, where B's cut at 4.98 rad/s matters); the bound leaves room for the tail of K
// beyond T_c (K(T_c)/K(0) = 1.6e-3, 4.6e-3, 8e-4) and the BEM's own A/B consistency. A lost factor
// (2/π, ρ ω) or a sign would be off by tens of percent.
constexpr double kKramersKronigTol = 5e-3;
// Below 0.05 rad/s the 60 s truncation is shorter than the period itself (heave 0.9 % at 0.01).
constexpr double kKramersKronigLowestOmega = 0.05;

TEST(Retardation, Oc4KramersKronigReproducesAddedMass) {
  const RadiationTable t = ReadWamit1(kData + "marin_semi.1", kOc4);
  const double dt = 0.01;
  const RetardationKernel k = ComputeRetardationKernel(t, dt);  // default T_c = 60 s
  ASSERT_EQ(k.k.size(), 6001u);
  EXPECT_DOUBLE_EQ(k.truncation_s(), kDefaultRetardationTruncation_s);
  // K(0) = (2/π) ∫ B dω must be positive for the diagonal (B_ii >= 0: radiated power).
  for (int i = 0; i < 6; ++i) EXPECT_GT(k.k[0](i, i), 0.0) << i;
  for (int i : {0, 2, 4}) {
    double tail = 0.0;
    for (std::size_t n = k.k.size() - 100; n < k.k.size(); ++n)
      tail = std::max(tail, std::abs(k.k[n](i, i)));
    std::printf("  max |K%d%d| over the last second before T_c / K(0) = %.2e\n", i + 1, i + 1,
                tail / k.k[0](i, i));
  }
  // Trapezoid of K sin ωt on the 0.01 s grid: (ω dt)²/12 < 2e-4 relative at 4.9 rad/s.
  for (int i : {0, 2, 4}) {
    double worst = 0.0, worst_w = 0.0;
    for (std::size_t iw = 0; iw < t.omega_rad_s.size(); ++iw) {
      const double w = t.omega_rad_s[iw];
      if (w < kKramersKronigLowestOmega || w > 4.9) continue;
      double s = 0.0;
      for (std::size_t n = 0; n < k.k.size(); ++n) {
        const double wt = (n == 0 || n + 1 == k.k.size()) ? 0.5 : 1.0;
        s += wt * k.k[n](i, i) * std::sin(w * static_cast<double>(n) * dt);
      }
      const double a_kk = t.added_mass_infinite(i, i) - s * dt / w;
      const double rel = std::abs(a_kk - t.added_mass[iw](i, i)) / std::abs(t.added_mass[iw](i, i));
      EXPECT_LT(rel, kKramersKronigTol) << "A" << i + 1 << i + 1 << " at " << w << " rad/s";
      if (rel > worst) {
        worst = rel;
        worst_w = w;
      }
    }
    std::printf("  A%d%d: max |A_KK - A_file| / A_file over %.2f..4.9 rad/s = %.2e (at %.2f rad/s)\n",
                i + 1, i + 1, kKramersKronigLowestOmega, worst, worst_w);
  }
}

// ---------------------------------------------------------------------------------------------
// Convolution in steady state: ẋ_O = V sin ωt (started from rest at t = 0, so after T_c the memory
// holds only the sinusoid) gives F_rad = -A(ω) ẍ - B(ω) ẋ, the frequency-domain radiation force.
// Driven like an RK4 integrator would: Add at stages t_m + c dt, c = 0, ½, 1, with the exact
// velocity of that instant, then AcceptStep at t_{m+1}.

struct SteadyStateResult {
  double max_rel_error = 0.0;  // max over samples and checked DOFs of |F - F_exact| / amplitude_i
};

// expected(a, b): -A ẍ - B ẋ for given ẍ, ẋ vectors (6-DOF).
template <class Expected>
SteadyStateResult RunSteadyState(RadiationMemory& mem, const Vec6& V, double w, double dt,
                                 double t_settle, Expected&& expected, std::initializer_list<int> dofs) {
  auto state_at = [&](double t) {
    RigidBodyState s;
    const Vec6 v = V * std::sin(w * t);
    s.velocity = v.head<3>();
    s.omega = v.tail<3>();  // zero Euler angles: body = global components
    return s;
  };
  mem.AcceptStep(state_at(0.0), 0.0);
  const auto n_settle = static_cast<long>(std::lround(t_settle / dt));
  const auto n_total = n_settle + static_cast<long>(std::lround(2.0 * kPi / w / dt));
  // Amplitude of each DOF of the exact force over a period: |A ω V + i B V|.
  Vec6 amplitude = Vec6::Zero();
  for (int k = 0; k < 64; ++k) {
    const double t = 2.0 * kPi / w * k / 64.0;
    amplitude = amplitude.cwiseMax(expected(V * w * std::cos(w * t), V * std::sin(w * t)).cwiseAbs());
  }
  SteadyStateResult r;
  for (long m = 0; m < n_total; ++m) {
    const double tm = static_cast<double>(m) * dt;
    if (m >= n_settle) {
      for (double c : {0.0, 0.5, 1.0}) {
        const double t = tm + c * dt;
        HullLoads out;
        LoadContext ctx;
        ctx.t_s = t;
        mem.Add(state_at(t), ctx, out);
        const Vec6 acc = V * w * std::cos(w * t);
        Vec6 f;
        f << out.force, out.moment;
        f -= out.added_mass * acc;  // total radiation load, acceleration part included
        const Vec6 fe = expected(acc, V * std::sin(w * t));
        for (int i : dofs) r.max_rel_error = std::max(r.max_rel_error, std::abs(f(i) - fe(i)) / amplitude(i));
      }
    }
    mem.AcceptStep(state_at(tm + dt), tm + dt);
  }
  return r;
}

// Gaussian B(ω) = b0 e^{-(ω/ω0)²}: K in closed form is put straight into the kernel (testing the
// convolution alone); B(ω) is exact and A(ω) - A∞ = -(2 b0/(√π ω)) F(ω/ω0) (Dawson's integral).
TEST(RadiationMemory, GaussianKernelSteadyStateMatchesFrequencyDomainSecondOrder) {
  const double b0 = 2.0e6, w0 = 0.8, a_inf = 5.0e6;
  const double t_c = 15.0;  // K(15)/K(0) = e^-36: nothing truncated
  std::vector<double> errors;
  for (double w : {0.5, 1.2}) {
    errors.clear();
    for (double dt : {0.04, 0.02}) {
      RetardationKernel k;
      k.dt_s = dt;
      const auto n = static_cast<std::size_t>(std::lround(t_c / dt));
      for (std::size_t i = 0; i <= n; ++i) {
        Mat6 m = Mat6::Zero();
        const double kv = GaussK(static_cast<double>(i) * dt, b0, w0);
        m(0, 0) = kv;
        m(4, 4) = 3.0 * kv;
        m(0, 4) = m(4, 0) = -0.5 * kv;
        k.k.push_back(m);
      }
      Mat6 A_inf = Mat6::Zero(), A_w = Mat6::Zero(), B_w = Mat6::Zero();
      const double da = -2.0 * b0 / (kSqrtPi * w) * Dawson(w / w0), bw = GaussB(w, b0, w0);
      const Mat6 pattern = [] {
        Mat6 p = Mat6::Zero();
        p(0, 0) = 1.0;
        p(4, 4) = 3.0;
        p(0, 4) = p(4, 0) = -0.5;
        return p;
      }();
      A_inf = a_inf * pattern;
      A_w = A_inf + da * pattern;
      B_w = bw * pattern;
      RadiationMemory mem(k, A_inf, Vec3::Zero());
      const Vec6 V = (Vec6() << 0.3, 0.0, 0.0, 0.0, 0.02, 0.0).finished();
      const auto r = RunSteadyState(
          mem, V, w, dt, t_c + 1.0, [&](const Vec6& acc, const Vec6& vel) -> Vec6 { return -A_w * acc - B_w * vel; },
          {0, 4});
      errors.push_back(r.max_rel_error);
    }
    std::printf("  w = %.1f: max |F - F_fd| / |F| = %.2e (dt 0.04), %.2e (dt 0.02), order %.2f\n", w,
                errors[0], errors[1], std::log2(errors[0] / errors[1]));
    // Trapezoid in τ plus linear interpolation of the history at c = ½, both O((ω dt)²): measured
    // 2.1e-5 at dt = 0.02 (ω dt <= 0.024), order 2.00; halving dt must quarter it.
    constexpr double kSteadyStateTol = 1e-4;
    constexpr double kMinOrder = 1.8;
    EXPECT_LT(errors[1], kSteadyStateTol);
    EXPECT_GT(std::log2(errors[0] / errors[1]), kMinOrder);
  }
}

// OC4 table: kernel from B(ω), A∞ from the file; the steady state must reproduce the file's own
// A(ω), B(ω), which the time-domain model never sees (Kramers-Kronig and the cosine transform in
// one), for a 6-DOF motion with couplings. LinearRadiation(A(ω), B(ω)) is the frequency-domain model
// itself and must give the expected force exactly.
TEST(RadiationMemory, Oc4SteadyStateMatchesFileCoefficients) {
  const RadiationTable t = ReadWamit1(kData + "marin_semi.1", kOc4);
  const double dt = 0.02;
  const RetardationKernel k = ComputeRetardationKernel(t, dt);
  for (double w_target : {0.6, 1.3}) {
    std::size_t iw = 0;
    while (t.omega_rad_s[iw] < w_target - 1e-3) ++iw;
    const double w = t.omega_rad_s[iw];
    const Mat6 A = t.added_mass[iw], B = t.damping[iw];
    RadiationMemory mem(k, t.added_mass_infinite, Vec3::Zero());
    const Vec6 V = (Vec6() << 0.4, 0.0, 0.25, 0.0, 0.01, 0.0).finished();
    auto expected = [&](const Vec6& acc, const Vec6& vel) -> Vec6 { return -A * acc - B * vel; };
    const auto r = RunSteadyState(mem, V, w, dt, kDefaultRetardationTruncation_s + 1.0, expected, {0, 2, 4});
    std::printf("  OC4 w = %.2f: max |F - (-A xdd - B xd)| / |F| = %.2e (surge, heave, pitch)\n", w,
                r.max_rel_error);
    // KK agreement (<= 0.4 %) plus the cosine transform of the truncated K vs B, plus the
    // O((ω dt)²) ~ 1e-4 discretisation; measured 0.06 % (0.6 rad/s) and 0.12 % (1.3 rad/s).
    constexpr double kOc4SteadyStateTol = 5e-3;
    EXPECT_LT(r.max_rel_error, kOc4SteadyStateTol);

    LinearRadiation lin(A, B, Vec3::Zero());
    RigidBodyState s;
    s.velocity = V.head<3>();
    s.omega = V.tail<3>();
    HullLoads out;
    lin.Add(s, LoadContext{}, out);
    Vec6 f;
    f << out.force, out.moment;
    const Vec6 acc = 0.7 * V;
    f -= out.added_mass * acc;
    EXPECT_LE((f - expected(acc, V)).norm(), 1e-12 * expected(acc, V).norm());
  }
}

TEST(RadiationMemory, DemandsAcceptedStepsOnTheGrid) {
  RetardationKernel k;
  k.dt_s = 0.1;
  k.k.assign(11, Mat6::Identity());
  RadiationMemory mem(k, Mat6::Zero(), Vec3::Zero(), 5.0);
  RigidBodyState s;
  mem.AcceptStep(s, 5.0);  // initial state: allowed
  mem.AcceptStep(s, 5.1);
  EXPECT_THROW(mem.AcceptStep(s, 5.25), std::logic_error);  // not a step of dt
  LoadContext ctx;
  ctx.t_s = 5.05;
  HullLoads out;
  EXPECT_THROW(mem.Add(s, ctx, out), std::logic_error);  // before the last accepted time
  ctx.t_s = 5.3;
  EXPECT_THROW(mem.Add(s, ctx, out), std::logic_error);  // beyond the current step
}

// A step cut by an implicit integrator accepts sub-steps inside [t_m, t_m + dt]: they leave the
// history on the whole-step grid, so the whole step then lands exactly as without the cut.
TEST(RadiationMemory, SubStepAcceptanceKeepsTheWholeStepHistory) {
  RetardationKernel k;
  k.dt_s = 0.5;
  for (int n = 0; n <= 4; ++n) k.k.push_back((1.0 + n) * Mat6::Identity());
  RadiationMemory cut(k, Mat6::Zero(), Vec3::Zero()), whole(k, Mat6::Zero(), Vec3::Zero());
  RigidBodyState s;
  cut.AcceptStep(s, 0.0);
  whole.AcceptStep(s, 0.0);
  s.velocity = Vec3(1.0, 0.0, 0.0);
  cut.AcceptStep(s, 0.5);
  whole.AcceptStep(s, 0.5);
  const Vec6 u = (Vec6() << 0.3, -0.2, 0.1, 0.01, 0.02, -0.03).finished();
  RigidBodyState mid = s;
  mid.velocity = Vec3(7.0, 8.0, 9.0);  // a sub-step state that must not enter the history
  cut.AcceptStep(mid, 0.625);
  cut.AcceptStep(mid, 0.75);
  for (double t : {0.75, 0.875, 1.0}) EXPECT_EQ(cut.MemoryLoad(u, t), whole.MemoryLoad(u, t)) << t;
  s.velocity = Vec3(0.0, 2.0, 0.0);
  cut.AcceptStep(s, 1.0);
  whole.AcceptStep(s, 1.0);
  for (double t : {1.0, 1.25, 1.5}) EXPECT_EQ(cut.MemoryLoad(u, t), whole.MemoryLoad(u, t)) << t;
  EXPECT_THROW(cut.AcceptStep(s, 1.75), std::logic_error);  // beyond the next whole step
}

// What a stage sees, on a hand-made kernel K_n = (1 + n) I, dt = 0.5 (class comment of
// RadiationMemory): I = dt [½ K_0 u_0 + c P + (1 - c) Q], P = Σ w_n K_n h_{n-1}, Q = Σ w_n K_n h_n.
TEST(RadiationMemory, StageInterpolationOfTheHistory) {
  constexpr double kRoundOff = 1e-15;
  RetardationKernel k;
  k.dt_s = 0.5;
  for (int n = 0; n <= 4; ++n) k.k.push_back((1.0 + n) * Mat6::Identity());
  RadiationMemory mem(k, Mat6::Zero(), Vec3::Zero());
  RigidBodyState s;
  mem.AcceptStep(s, 0.0);
  s.velocity = Vec3(1.0, 0.0, 0.0);
  mem.AcceptStep(s, 0.5);  // h_0 = e_x, h_n = 0 for n >= 1 (at rest before)
  const Vec6 zero = Vec6::Zero();
  const Vec6 e = (Vec6() << 1, 0, 0, 0, 0, 0).finished();
  // P = K_1 h_0 = 2 e, Q = 0: a stage at c sees the accepted sample at lag dt with weight c.
  for (double c : {0.0, 0.5, 1.0})
    EXPECT_NEAR(mem.MemoryLoad(zero, 0.5 + c * 0.5)(0), -0.5 * (c * 2.0), kRoundOff) << c;
  // The trial velocity itself enters at τ = 0 with weight dt K_0 / 2.
  EXPECT_NEAR(mem.MemoryLoad(e, 0.5)(0), -0.5 * 0.5 * 1.0, kRoundOff);
  // One more accepted step at rest: h_1 = e, so P = K_2 e = 3 e and Q = K_1 e = 2 e.
  s.velocity.setZero();
  mem.AcceptStep(s, 1.0);
  for (double c : {0.0, 0.5, 1.0})
    EXPECT_NEAR(mem.MemoryLoad(zero, 1.0 + c * 0.5)(0), -0.5 * (c * 3.0 + (1.0 - c) * 2.0), kRoundOff) << c;
  // Re-accepting the same time replaces h_0 (the initial-state resync), not a push.
  s.velocity = Vec3(2.0, 0.0, 0.0);
  mem.AcceptStep(s, 1.0);
  EXPECT_NEAR(mem.MemoryLoad(zero, 1.5)(0), -0.5 * (2.0 * 2.0 + 3.0), kRoundOff);
}

// A kernel of lags 0..n_last with entries f(i, j, n), the port-starboard cross terms exact zeros
// unless coupled.
template <class F>
RetardationKernel TestKernel(double dt, int n_last, bool coupled, F f) {
  RetardationKernel k;
  k.dt_s = dt;
  for (int n = 0; n <= n_last; ++n) {
    Mat6 m = Mat6::Zero();
    for (int i = 0; i < 6; ++i)
      for (int j = 0; j < 6; ++j)
        if (i % 2 == j % 2 || coupled) m(i, j) = f(i, j, n);
    k.k.push_back(m);
  }
  return k;
}

// The memory load against the trapezoid sum written out directly from the velocities the test fed in
// (class comment: -dt [½ K_0 u_0 + Σ_{n=1}^{N} w_n K_n u_n], u_n = c h_{n-1} + (1 - c) h_n), for a
// port-starboard decoupled kernel (the sums skip the cross products) and a fully coupled one (the
// dense sums): the two paths must both be the convolution. The case-study hull's kernel (WAMIT file
// of Jacob et al.'s semisub, cross terms written as exact zeros) takes the decoupled path.
TEST(RadiationMemory, DecoupledAndDenseSumsAreTheConvolution) {
  // Round-off of ~40 products summed: relative to the sum of magnitudes.
  constexpr double kRoundOff = 1e-14;
  const double dt = 0.25;
  const int n_last = 7;
  for (bool coupled : {false, true}) {
    const RetardationKernel k = TestKernel(dt, n_last, coupled, [](int i, int j, int n) {
      return std::sin(1.0 + 0.7 * i + 1.3 * j + 0.37 * n) / (1.0 + n);
    });
    RadiationMemory mem(k, Mat6::Zero(), Vec3::Zero());
    EXPECT_EQ(mem.decoupled(), !coupled);
    std::vector<Vec6> h;  // h[m] = velocity accepted at t = m dt (at rest before t = 0)
    RigidBodyState s;
    for (int m = 0; m <= 12; ++m) {
      Vec6 x;
      for (int i = 0; i < 6; ++i) x(i) = std::cos(0.3 * m + 0.9 * i) + 0.1 * i;
      s.velocity = x.head<3>();
      s.omega = x.tail<3>();
      mem.AcceptStep(s, m * dt);
      h.push_back(x);
    }
    const int last = 12;
    auto hist = [&](int lag) { return last - lag >= 0 ? h[last - lag] : Vec6::Zero().eval(); };
    const Vec6 u0 = (Vec6() << 0.2, -0.1, 0.3, 0.05, -0.02, 0.01).finished();
    for (double c : {0.0, 0.5, 1.0}) {
      Vec6 sum = 0.5 * (k.k[0] * u0);
      Vec6 mag = 0.5 * (k.k[0].cwiseAbs() * u0.cwiseAbs());
      for (int n = 1; n <= n_last; ++n) {
        const double w = n == n_last ? 0.5 : 1.0;
        const Vec6 un = c * hist(n - 1) + (1.0 - c) * hist(n);
        sum += w * (k.k[n] * un);
        mag += w * (k.k[n].cwiseAbs() * un.cwiseAbs());
      }
      const Vec6 expected = -dt * sum;
      const Vec6 got = mem.MemoryLoad(u0, last * dt + c * dt);
      for (int i = 0; i < 6; ++i)
        EXPECT_NEAR(got(i), expected(i), kRoundOff * dt * mag(i)) << "coupled " << coupled << " c " << c << " i " << i;
    }
  }
  const RadiationTable t = ReadWamit1(kData + "semisub_jacob2012.1", kOc4);
  EXPECT_TRUE(RadiationMemory(ComputeRetardationKernel(t, 0.01), t.added_mass_infinite, Vec3::Zero()).decoupled());
}

// AcceptStep in parts (HullLoadModel::BeginAccept, the pipelined coupling's concurrent accept):
// BeginAccept, the blocks in any order (here backwards), EndAccept give exactly AcceptStep's memory,
// for a decoupled and a coupled kernel longer than the blocks, over a start, whole steps and a
// sub-step; and the blocked sums are still the convolution (against the sum written out in long
// double, to the round-off of ~50 terms relative to the sum of magnitudes).
TEST(RadiationMemory, AcceptInPartsIsAcceptStepAndTheConvolution) {
  constexpr double kRoundOff = 1e-14;
  const double dt = 0.1;
  const int n_last = 53;  // 8 blocks of 6-7 lags
  for (bool coupled : {false, true}) {
    const RetardationKernel k = TestKernel(dt, n_last, coupled, [](int i, int j, int n) {
      return std::cos(0.4 + 1.1 * i - 0.6 * j + 0.21 * n) / (1.0 + 0.3 * n);
    });
    RadiationMemory whole(k, Mat6::Zero(), Vec3::Zero()), parts(k, Mat6::Zero(), Vec3::Zero());
    std::vector<Vec6> h;
    RigidBodyState s;
    const Vec6 u0 = (Vec6() << 0.3, -0.2, 0.1, 0.04, -0.03, 0.02).finished();
    for (int m = 0; m <= 80; ++m) {
      Vec6 x;
      for (int i = 0; i < 6; ++i) x(i) = std::sin(0.17 * m + 0.8 * i) + 0.05 * i;
      s.velocity = x.head<3>();
      s.omega = x.tail<3>();
      whole.AcceptStep(s, m * dt);
      parts.BeginAccept(s, m * dt);
      ASSERT_EQ(parts.AcceptParts(), RadiationMemory::kSumBlocks);
      for (int b = parts.AcceptParts() - 1; b >= 0; --b) parts.AcceptPart(b);
      parts.EndAccept();
      h.push_back(x);
      for (double c : {0.0, 0.5, 1.0}) {
        const Vec6 a = whole.MemoryLoad(u0, m * dt + c * dt), b = parts.MemoryLoad(u0, m * dt + c * dt);
        for (int i = 0; i < 6; ++i) ASSERT_EQ(a(i), b(i)) << "coupled " << coupled << " step " << m << " c " << c;
      }
      if (m == 40) {  // a sub-step of a cut step: no parts, and nothing changes
        RigidBodyState t = s;
        t.velocity *= 3.0;
        parts.BeginAccept(t, m * dt + 0.5 * dt);
        EXPECT_EQ(parts.AcceptParts(), 0);
        parts.EndAccept();
        whole.AcceptStep(t, m * dt + 0.5 * dt);
      }
    }
    const int last = 80;
    auto hist = [&](int lag) { return last - lag >= 0 ? h[last - lag] : Vec6::Zero().eval(); };
    for (double c : {0.0, 0.5, 1.0}) {
      long double sum[6] = {}, mag[6] = {};
      for (int i = 0; i < 6; ++i)
        for (int j = 0; j < 6; ++j) {
          sum[i] += 0.5L * k.k[0](i, j) * u0(j);
          mag[i] += 0.5L * std::abs(k.k[0](i, j) * u0(j));
        }
      for (int n = 1; n <= n_last; ++n) {
        const long double w = n == n_last ? 0.5L : 1.0L;
        for (int i = 0; i < 6; ++i)
          for (int j = 0; j < 6; ++j) {
            const long double un = static_cast<long double>(c) * hist(n - 1)(j) + (1.0L - c) * hist(n)(j);
            sum[i] += w * k.k[n](i, j) * un;
            mag[i] += w * std::abs(static_cast<long double>(k.k[n](i, j)) * un);
          }
      }
      const Vec6 got = parts.MemoryLoad(u0, last * dt + c * dt);
      for (int i = 0; i < 6; ++i)
        EXPECT_NEAR(got(i), static_cast<double>(-dt * sum[i]), kRoundOff * dt * static_cast<double>(mag[i]))
            << "coupled " << coupled << " c " << c << " i " << i;
    }
  }
}

}  // namespace
}  // namespace fps::engine
