// FrameLineSolver (engine/line/frame_line.h) against independent references: the large-deflection
// elastica (cantilever), Euler-Bernoulli and string-plus-beam natural frequencies, the truss
// LineSolver (EI -> 0 and truss-only lines), the touchdown boundary layer of a riser with bending
// stiffness, central differences of the assembled residual, and no allocation in the time loop.
#include "engine/line/frame_line.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <vector>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include "engine/coupling/line_analysis.h"
#include "engine/core/error.h"
#include "engine/io/scenario_loader.h"
#include "engine/line/line_builder.h"
#include "engine/line/line_solver.h"
#include "tests/support/allocation_counter.h"
#include "tests/support/finite_difference.h"
#include "tests/support/line_cases.h"

namespace fps::engine {
namespace {

class FixedTop final : public TopMotionSource {
 public:
  explicit FixedTop(const Vec3& x) : x_(x) {}
  void Evaluate(double, Vec3* x, Vec3* v, Vec3* a) const override {
    *x = x_;
    v->setZero();
    a->setZero();
  }

 private:
  Vec3 x_;
};

class SinusoidTop final : public TopMotionSource {
 public:
  SinusoidTop(const Vec3& x, const Vec3& amp, double period_s) : x_(x), amp_(amp), w_(2 * kPi / period_s) {}
  void Evaluate(double t, Vec3* x, Vec3* v, Vec3* a) const override {
    *x = x_ + std::sin(w_ * t) * amp_;
    *v = w_ * std::cos(w_ * t) * amp_;
    *a = -w_ * w_ * std::sin(w_ * t) * amp_;
  }

 private:
  Vec3 x_, amp_;
  double w_;
};

// A straight weightless beam along x in still water (no drag, no added mass, no seabed): n frame
// elements of total length L, optionally followed by one truss element of length L_tail.
struct BeamSpec {
  int n = 20;
  double L = 1.0, EA = 1e8, EI = 1.0, GJ = 1.0, mass_kg_m = 1.0, r2_m2 = 1e-8;
  double tail_m = 0.0, tail_EA = 0.0;
};

FrameLineModel StraightBeam(const BeamSpec& b) {
  LineModel m;
  m.name = "beam";
  m.seabed.enabled = false;
  m.anchor = Vec3::Zero();
  const int ne = b.n + (b.tail_m > 0 ? 1 : 0);
  for (int i = 0; i <= b.n; ++i) m.s0_m.push_back(b.L * i / b.n);
  if (b.tail_m > 0) m.s0_m.push_back(b.L + b.tail_m);
  m.elements.resize(ne);
  for (int e = 0; e < ne; ++e) {
    ElementProps& p = m.elements[e];
    p.L0 = m.s0_m[e + 1] - m.s0_m[e];
    p.EA = e < b.n ? b.EA : b.tail_EA;
    p.mass = b.mass_kg_m * p.L0;
    p.compression = true;
  }
  m.node_contact_m2.assign(ne + 1, 0.0);
  m.node_weight_N.assign(ne + 1, 0.0);
  m.node_segment.assign(ne + 1, 0);
  FrameLineModel f = FrameModelFromLine(m, b.EI, b.GJ, b.r2_m2);
  if (b.tail_m > 0) f.kind.back() = ElementKind::kTruss;
  return f;
}

std::vector<Vec3> StraightPositions(const FrameLineModel& f, double stretch = 1.0) {
  std::vector<Vec3> x;
  for (double s : f.line.s0_m) x.emplace_back(stretch * s, 0.0, 0.0);
  return x;
}

// --- Elastica reference: cantilever of length 1, clamped at s = 0 along x, transverse dead load k at
// the tip (k = P L^2 / EI), axially extensible with a = P/EA (Reissner's extensible, shear-rigid
// elastica; a = 0 is Euler's). phi(s) = downward rotation, s the unstretched arclength; the tip load's
// tangential component stretches the beam, eps = a sin(phi) (in units of P/EA), and EI phi' = M with
// dM/ds = -P x':  phi'' = -k (1 + a sin(phi)) cos(phi), phi(0) = 0, phi'(1) = 0;
// x' = (1 + a sin(phi)) cos(phi), z' = -(1 + a sin(phi)) sin(phi). Shooting on phi'(0) by bisection,
// classical RK4 with 4000 steps (error ~1e-13, far below the FE errors measured).
struct ElasticaTip {
  double w, u, phi;  // tip deflection / L, tip shortening / L, tip rotation
};

ElasticaTip Elastica(double k, double a = 0.0) {
  auto integrate = [k, a](double kappa0, ElasticaTip* tip) {
    const int n = 4000;
    const double h = 1.0 / n;
    // y = (phi, phi', x, z)
    Eigen::Vector4d y(0.0, kappa0, 0.0, 0.0);
    auto f = [k, a](const Eigen::Vector4d& s) {
      const double st = 1.0 + a * std::sin(s(0));
      return Eigen::Vector4d(s(1), -k * st * std::cos(s(0)), st * std::cos(s(0)), -st * std::sin(s(0)));
    };
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector4d k1 = f(y), k2 = f(y + 0.5 * h * k1), k3 = f(y + 0.5 * h * k2), k4 = f(y + h * k3);
      y += h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4);
    }
    if (tip) *tip = {-y(3), 1.0 - y(2), y(0)};
    return y(1);  // phi'(1)
  };
  double lo = 0.0, hi = k * (1.0 + a);  // phi'(1) < 0 at kappa0 = 0, > 0 at k (1 + a)
  for (int it = 0; it < 200; ++it) {
    const double mid = 0.5 * (lo + hi);
    (integrate(mid, nullptr) < 0.0 ? lo : hi) = mid;
  }
  ElasticaTip tip;
  integrate(0.5 * (lo + hi), &tip);
  return tip;
}

// Mattiasson (1981, Int. J. Numer. Meth. Engng 17, 145-153), Table 1, tip deflection w/L and
// shortening u/L of the elastica, to 5 digits: our shooting reference must reproduce them.
constexpr double kMattiassonTableTol = 2e-5;  // half a unit of the 5th printed digit, plus margin

TEST(FrameLine, ElasticaReferenceReproducesMattiasson) {
  const struct { double k, w, u; } table[] = {{1.0, 0.30172, 0.05643}, {2.0, 0.49346, 0.16064},
                                             {5.0, 0.71379, 0.38763}, {10.0, 0.81061, 0.55500}};
  for (const auto& r : table) {
    const ElasticaTip t = Elastica(r.k);
    std::printf("elastica k=%4.1f  w/L=%.6f (Mattiasson %.5f)  u/L=%.6f (%.5f)  phi=%.6f\n", r.k, t.w, r.w,
                t.u, r.u, t.phi);
    EXPECT_NEAR(t.w, r.w, kMattiassonTableTol) << "k=" << r.k;
    EXPECT_NEAR(t.u, r.u, kMattiassonTableTol) << "k=" << r.k;
  }
}

// Runs the cantilever (clamped anchor, the tip joined to the fixed top by a truss of negligible EA,
// so that the tip is free) through load levels k = 0.5, 1, ..., k_max; returns tip (w, u) per k.
// Axial stiffness of the cantilever: EA L^2/EI = 1e5 (a slenderness L/r ~ 316, a riser's order); the
// reference includes the axial stretch it causes (P/EA <= 1e-4).
constexpr double kCantileverEA_N = 1e5;

std::vector<ElasticaTip> CantileverFe(int n, const std::vector<double>& ks) {
  BeamSpec b;
  b.n = n;
  b.EA = kCantileverEA_N;
  b.tail_m = 1.0;
  b.tail_EA = 1e-10;  // tail force <= 1e-10 N against tip loads >= 1 N
  FrameLineModel f = StraightBeam(b);
  f.anchor_end = EndCondition::kClamped;
  f.top_end = EndCondition::kPinned;
  StillWater water;
  FixedTop top(Vec3(2.0, 0.0, 0.0));
  FrameLineSolver s(f, &water, &top, {});
  s.SetPositions(StraightPositions(f));
  StaticsSpec spec;
  spec.tolerance = 1e-11;
  spec.max_iterations = 100;
  std::vector<ElasticaTip> out;
  double k = 0.0;
  for (double target : ks) {
    while (k < target - 1e-12) {
      k = std::min(target, k + 0.5);
      s.SetNodalLoad(n, Vec3(0.0, 0.0, -k * b.EI / (b.L * b.L)), Vec3::Zero());
      const LineStaticsResult r = s.SolveStatics(spec);
      EXPECT_TRUE(r.converged) << "n=" << n << " k=" << k << ": " << r.message;

    }
    const Vec3 tip = s.positions()[n];
    const Mat3& Q = s.triads()[n];
    out.push_back({-tip.z(), 1.0 - tip.x(), std::atan2(-Q(2, 0), Q(0, 0))});
  }
  return out;
}

// Fine mesh within 0.5 % of the elastica (the issue's criterion) and second-order convergence: the
// corotational Hermite element converges as h^2 in the tip deflection; a measured order below 1.7
// (from 8 -> 16 -> 32 elements) would mean an inconsistent tangent-free force (e.g. a missing J^{-T}).
constexpr double kCantileverFineRelTol = 5e-3;
constexpr double kMinConvergenceOrder = 1.7;

TEST(FrameLine, CantileverLargeDeflectionMatchesElastica) {
  const std::vector<double> ks = {1.0, 2.0, 5.0, 10.0};
  std::vector<ElasticaTip> ref;
  for (double k : ks) ref.push_back(Elastica(k, k / kCantileverEA_N));
  const int meshes[] = {8, 16, 32};
  std::vector<std::vector<ElasticaTip>> fe;
  for (int n : meshes) fe.push_back(CantileverFe(n, ks));
  for (std::size_t i = 0; i < ks.size(); ++i) {
    double err[3];
    for (int m = 0; m < 3; ++m) {
      err[m] = std::abs(fe[m][i].w - ref[i].w) / ref[i].w;
      std::printf("cantilever k=%4.1f n=%2d  w/L=%.6f (elastica %.6f, rel err %.2e)  u/L=%.6f (%.6f)  phi=%.5f (%.5f)\n",
                  ks[i], meshes[m], fe[m][i].w, ref[i].w, err[m], fe[m][i].u, ref[i].u, fe[m][i].phi, ref[i].phi);
    }
    EXPECT_LT(err[2], kCantileverFineRelTol) << "k=" << ks[i];
    EXPECT_LT(std::abs(fe[2][i].u - ref[i].u) / ref[i].u, kCantileverFineRelTol) << "k=" << ks[i];
    EXPECT_LT(std::abs(fe[2][i].phi - ref[i].phi) / ref[i].phi, kCantileverFineRelTol) << "k=" << ks[i];
    const double order = std::log2(err[1] / err[2]);
    std::printf("  observed order (16->32) %.2f\n", order);
    EXPECT_GT(order, kMinConvergenceOrder) << "k=" << ks[i];
  }
}

// Small deflection: the Hermite element is exact for a tip-loaded cantilever (cubic deflection), so
// one load step of k = 1e-4 gives PL^3/3EI to the geometric nonlinearity, relative O(k^2) ~ 1e-8.
constexpr double kSmallDeflectionRelTol = 1e-6;

TEST(FrameLine, CantileverSmallDeflectionIsEulerBernoulli) {
  for (int n : {2, 4}) {
    BeamSpec b;
    b.n = n;
    b.tail_m = 1.0;
    b.tail_EA = 1e-16;
    b.EA = kCantileverEA_N;
    FrameLineModel f = StraightBeam(b);
    StillWater water;
    FixedTop top(Vec3(2.0, 0.0, 0.0));
    FrameLineSolver s(f, &water, &top, {});
    s.SetPositions(StraightPositions(f));
    const double P = 1e-4;
    s.SetNodalLoad(n, Vec3(0.0, P, 0.0), Vec3::Zero());  // in the x-y plane: bending about e3
    StaticsSpec spec;
    spec.tolerance = 1e-12;
    ASSERT_TRUE(s.SolveStatics(spec).converged);
    const double w = s.positions()[n].y(), w_ref = P / (3.0 * b.EI);
    std::printf("small deflection n=%d: w=%.9e, PL^3/3EI=%.9e\n", n, w, w_ref);
    EXPECT_NEAR(w / w_ref, 1.0, kSmallDeflectionRelTol);
    // Root reaction: the anchor supports P and P L.
    EXPECT_NEAR(s.anchor_force().y() / P, 1.0, kSmallDeflectionRelTol);
  }
}

// --- Natural frequencies of a pinned-pinned (simply supported) beam, with and without tension -------
// Dense generalized eigenproblem of the assembled K (force weight) and M (mass weight) restricted to
// the x-z plane DOFs (u_z and the rotation about y of every non-dummy node): in the straight state the
// planes, the axial and the torsional motions decouple exactly.
std::vector<double> PlaneFrequencies(FrameLineSolver& s) {
  const int nd = s.num_dofs();
  Eigen::VectorXd d = s.FreeDofs(), z = Eigen::VectorXd::Zero(nd), in(nd), g(nd);
  auto dense = [&](const TangentWeights& w) {
    // The factorisation may fail (a pinned-pinned line's twist is a zero-stiffness mode); only the
    // assembled blocks are used.
    s.Evaluate(d.data(), z.data(), z.data(), in.data(), g.data(), &w);
    const auto& J = s.tangent();
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(nd, nd);
    for (int b = 0; b < J.size(); ++b) {
      A.block<6, 6>(6 * b, 6 * b) = J.diag[b];
      if (b + 1 < J.size()) {
        A.block<6, 6>(6 * b, 6 * b + 6) = J.upper[b];
        A.block<6, 6>(6 * b + 6, 6 * b) = J.lower[b];
      }
    }
    return A;
  };
  TangentWeights wk, wm;
  wk.force_x = 1.0;
  wm.mass = 1.0;
  const Eigen::MatrixXd K = dense(wk), M = dense(wm);
  std::vector<int> idx;
  const int nn = s.model().num_nodes();
  for (int b = 0; b < s.num_blocks(); ++b) {
    const int j = s.first_block_node() + b;
    if (j != 0 && j != nn - 1) idx.push_back(6 * b + 2);
    idx.push_back(6 * b + 4);
  }
  const int m = static_cast<int>(idx.size());
  Eigen::MatrixXd Ks(m, m), Ms(m, m);
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < m; ++j) {
      Ks(i, j) = K(idx[i], idx[j]);
      Ms(i, j) = M(idx[i], idx[j]);
    }
  Ks = 0.5 * (Ks + Ks.transpose()).eval();
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(Ks, Ms);
  std::vector<double> w;
  for (int i = 0; i < m; ++i) w.push_back(std::sqrt(std::max(0.0, es.eigenvalues()(i))));
  return w;
}

// Rayleigh beam (Euler-Bernoulli plus rotary inertia m r^2, the lumped rotary inertia's continuum
// limit), simply supported: omega_n^2 = EI q^4 / (m (1 + r^2 q^2)), q = n pi / L; with tension T the
// string term adds: omega_n^2 = (EI q^4 + T q^2) / (m (1 + r^2 q^2)). r = 5 cm: rotary inertia
// lowers mode 3 by 0.1 %, so it is checked too.
double RayleighBeamOmega(int n, double L, double EI, double m, double r2, double T = 0.0) {
  const double q = n * kPi / L;
  return std::sqrt((EI * std::pow(q, 4) + T * q * q) / (m * (1.0 + r2 * q * q)));
}

// Lumped mass with Hermite stiffness. Measured at 40 elements: |error| < 3e-5 (bending only) and
// < 8e-4 (tensioned, where the string part converges as h^2); 0.5 % is the issue's criterion. The
// bending error converges as ~h^4 (mode 3, 20 -> 40 elements); at least 1.7 is asserted.
constexpr double kFrequencyRelTol = 5e-3;
constexpr double kBeamR2_m2 = 2.5e-3;

TEST(FrameLine, SimplySupportedBeamFrequencies) {
  BeamSpec b;
  b.L = 10.0;
  b.EI = 1e4;
  b.mass_kg_m = 10.0;
  b.EA = 1e9;
  b.r2_m2 = kBeamR2_m2;
  double prev_err = 0.0;
  for (int n : {20, 40}) {
    b.n = n;
    FrameLineModel f = StraightBeam(b);
    f.anchor_end = f.top_end = EndCondition::kPinned;
    StillWater water;
    FixedTop top(Vec3(b.L, 0, 0));
    FrameLineSolver s(f, &water, &top, {});
    s.SetPositions(StraightPositions(f));
    const std::vector<double> w = PlaneFrequencies(s);
    double err3 = 0.0;
    for (int mode = 1; mode <= 3; ++mode) {
      const double ref = RayleighBeamOmega(mode, b.L, b.EI, b.mass_kg_m, b.r2_m2);
      const double err = w[mode - 1] / ref - 1.0;
      std::printf("simply supported n=%d mode %d: omega=%.6f, closed form %.6f (Euler-Bernoulli %.6f), rel err %.2e\n",
                  n, mode, w[mode - 1], ref, RayleighBeamOmega(mode, b.L, b.EI, b.mass_kg_m, 0.0), err);
      if (n == 40) {
        EXPECT_LT(std::abs(err), kFrequencyRelTol) << "mode " << mode;
      }
      if (mode == 3) err3 = std::abs(err);
    }
    if (n == 40) {
      std::printf("  mode-3 convergence order %.2f\n", std::log2(prev_err / err3));
      EXPECT_GT(std::log2(prev_err / err3), kMinConvergenceOrder);
    }
    prev_err = err3;
  }
}

// String plus beam, T set so that the string term is 4x the beam term of mode 1 (L and m stretched).
// The tension stiffening comes entirely from the corotational geometry (the local element is
// linear), so this checks the geometric stiffness.
TEST(FrameLine, TensionedBeamFrequencies) {
  BeamSpec b;
  b.L = 10.0;
  b.EI = 1e4;
  b.mass_kg_m = 10.0;
  b.EA = 1e9;
  b.n = 40;
  b.r2_m2 = kBeamR2_m2;
  const double T = 4.0 * kPi * kPi * b.EI / (b.L * b.L);
  const double eps = T / b.EA;
  FrameLineModel f = StraightBeam(b);
  f.anchor_end = f.top_end = EndCondition::kPinned;
  StillWater water;
  const double Ls = b.L * (1.0 + eps), ms = b.mass_kg_m / (1.0 + eps);
  FixedTop top(Vec3(Ls, 0, 0));
  FrameLineSolver s(f, &water, &top, {});
  s.SetPositions(StraightPositions(f, 1.0 + eps));
  StaticsSpec spec;
  ASSERT_TRUE(s.SolveStatics(spec).converged);
  EXPECT_NEAR(s.tensions()[0] / T, 1.0, 1e-9);
  const std::vector<double> w = PlaneFrequencies(s);
  for (int mode = 1; mode <= 3; ++mode) {
    const double ref = RayleighBeamOmega(mode, Ls, b.EI, ms, b.r2_m2 / (1.0 + eps), T);
    const double err = w[mode - 1] / ref - 1.0;
    std::printf("tensioned beam mode %d: omega=%.6f, string+beam %.6f, rel err %.2e\n", mode, w[mode - 1], ref, err);
    EXPECT_LT(std::abs(err), kFrequencyRelTol) << "mode " << mode;
  }
}

// Free vibration in the time domain (Newmark trapezoidal, 200 steps per period: period error
// (w dt)^2/12 = 8e-5): the half-sine initial shape swings with the first natural period. Exercises the
// incremental-rotation update; the measured period must match the closed form within 0.5 %. The time
// loop must not allocate.
TEST(FrameLine, FreeVibrationPeriodAndNoAllocation) {
  BeamSpec b;
  b.L = 10.0;
  b.EI = 1e4;
  b.mass_kg_m = 10.0;
  b.EA = 1e6;  // axial stretch of the bent shape, EA (pi A / 2L)^2 ~ 0.025 N, is negligible
  b.n = 40;
  b.r2_m2 = kBeamR2_m2;
  FrameLineModel f = StraightBeam(b);
  f.anchor_end = f.top_end = EndCondition::kPinned;
  StillWater water;
  FixedTop top(Vec3(b.L, 0, 0));
  FrameLineSolver s(f, &water, &top, {});
  std::vector<Vec3> x = StraightPositions(f);
  const double A = 1e-4 * b.L;
  for (auto& p : x) p.z() = A * std::sin(kPi * p.x() / b.L);
  s.SetPositions(x);
  const double w1 = RayleighBeamOmega(1, b.L, b.EI, b.mass_kg_m, b.r2_m2), T1 = 2 * kPi / w1;
  const double dt = T1 / 200.0;
  NewtonSettings ns;
  ns.displacement_tolerance = 1e-10;  // of the 1e-3 m amplitude
  ASSERT_TRUE(s.StartDynamics(NewmarkParams::Newmark(0.25, 0.5), ns, 0.0));
  const int mid = b.n / 2;
  double z_prev = s.positions()[mid].z(), t_prev = 0.0;
  std::vector<double> crossings;
  crossings.reserve(16);
  int iterations = 0;
  g_allocations = 0;
  g_counting = true;
  for (int i = 0; i < 500; ++i) {
    const StepResult r = s.Advance(dt);
    if (!r.ok()) {
      ADD_FAILURE() << "step " << i << ": " << ToString(r.status) << ", residual " << r.residual_norm;
      break;
    }
    iterations += r.iterations;
    const double z = s.positions()[mid].z(), t = s.time();
    if (z_prev > 0.0 && z <= 0.0) crossings.push_back(t_prev + (t - t_prev) * z_prev / (z_prev - z));
    z_prev = z;
    t_prev = t;
  }
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 0);
  ASSERT_GE(crossings.size(), 2u);
  const double period = (crossings.back() - crossings.front()) / (crossings.size() - 1);
  std::printf("free vibration: period %.6f s, closed form %.6f s, rel err %.2e (%d Newton iterations in 500 steps)\n",
              period, T1, period / T1 - 1, iterations);
  EXPECT_LT(std::abs(period / T1 - 1.0), kFrequencyRelTol);
  EXPECT_NEAR(s.time(), 500 * dt, 1e-9);
}

// Tangent of the assembled system (with rotation increments psi != 0, so the J(psi) column factor
// matters) against central differences of the force vector in the Newmark DOFs.
constexpr double kLineTangentRelTol = 1e-6;
int s_dummy_variant = 0;

TEST(FrameLine, AssembledTangentMatchesCentralDifferences) {
 for (int variant = 0; variant < 2; ++variant) {
  BeamSpec b;
  if (variant == 1) { b.tail_m = 1.0; b.tail_EA = 1.0; }
  b.n = 4;
  b.L = 2.0;
  b.EI = 50.0;
  b.GJ = 40.0;
  b.EA = 1e4;
  FrameLineModel f = StraightBeam(b);
  f.anchor_end = variant == 0 ? EndCondition::kPinned : EndCondition::kClamped;
  f.top_end = EndCondition::kPinned;
  f.top_spring_Nm_rad = 30.0;
  StillWater water;
  FixedTop top(Vec3(2.1, 0.1, -0.2));
  s_dummy_variant = variant;
  FrameLineSolver s(f, &water, &top, {});
  std::vector<Vec3> x = StraightPositions(f);
  for (std::size_t i = 0; i < x.size(); ++i) x[i] += Vec3(0.02 * i, 0.1 * std::sin(1.3 * i), -0.05 * i * i);
  x.back() = Vec3(2.1, 0.1, -0.2);
  s.SetPositions(x);
  const int nd = s.num_dofs();
  Eigen::VectorXd d0 = s.FreeDofs(), v0 = Eigen::VectorXd::Zero(nd), a0 = Eigen::VectorXd::Zero(nd);
  s.PrepareStep(0.0, d0.data(), v0.data());
  // Trial state: rotations and positions moved away from the step's base.
  Eigen::VectorXd d = d0;
  for (int i = 0; i < nd; ++i) d(i) += 0.05 * std::sin(0.7 * i + 0.3);
  Eigen::VectorXd in(nd), g(nd);
  TangentWeights w;
  w.force_x = 1.0;
  ASSERT_TRUE(s.Evaluate(d.data(), v0.data(), a0.data(), in.data(), g.data(), &w));
  const auto& J = s.tangent();
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(nd, nd);
  for (int bb = 0; bb < J.size(); ++bb) {
    A.block<6, 6>(6 * bb, 6 * bb) = J.diag[bb];
    if (bb + 1 < J.size()) {
      A.block<6, 6>(6 * bb, 6 * bb + 6) = J.upper[bb];
      A.block<6, 6>(6 * bb + 6, 6 * bb) = J.lower[bb];
    }
  }
  auto force = [&](const Eigen::VectorXd& q) {
    Eigen::VectorXd i2(nd), g2(nd);
    EXPECT_TRUE(s.Evaluate(q.data(), v0.data(), a0.data(), i2.data(), g2.data(), nullptr));
    return g2;
  };
  const Eigen::MatrixXd Afd = test::CentralJacobian(force, d, test::CentralStep(1.0));
  const double err = (A - Afd).cwiseAbs().maxCoeff() / A.cwiseAbs().maxCoeff();
  std::printf("assembled tangent vs central differences (variant %d): max rel err %.2e\n", variant, err);
  EXPECT_LT(err, kLineTangentRelTol);
  if (err > kLineTangentRelTol) std::cout << "A\n" << A << "\nFD\n" << Afd << "\n";
 }
}

// --- Against the truss solver -----------------------------------------------------------------------
// A line made only of truss elements run through FrameLineSolver is the truss LineSolver (same
// kernels): statics agree to the statics tolerance.
constexpr double kSameKernelPositionTol_m = 1e-7;

TEST(FrameLine, TrussOnlyLineMatchesLineSolver) {
  const Scenario sc = test::GroundedChainScenario(20.0);
  const BuiltLine bl = BuildLine(sc, sc.lines[0]);
  StillWater water;
  FixedTop top(sc.lines[0].top);
  LineSolver truss(bl.model, &water, &top, {});
  truss.SetPositions(bl.x0);
  ASSERT_TRUE(truss.SolveStatics(sc.analysis.statics).converged);
  FrameLineModel f = FrameModelFromLine(bl.model, 0.0, 0.0, 0.0);
  f.kind.assign(f.kind.size(), ElementKind::kTruss);
  FrameLineSolver fs(f, &water, &top, {});
  fs.SetPositions(bl.x0);
  ASSERT_TRUE(fs.SolveStatics(sc.analysis.statics).converged);
  double dx = 0.0;
  for (int j = 0; j < bl.model.num_nodes(); ++j) dx = std::max(dx, (fs.positions()[j] - truss.positions()[j]).norm());
  std::printf("truss-only frame line vs LineSolver: max position difference %.2e m, top force %.6e vs %.6e N\n", dx,
              fs.top_force().norm(), truss.top_force().norm());
  EXPECT_LT(dx, kSameKernelPositionTol_m);
  EXPECT_NEAR(fs.top_force().norm() / truss.top_force().norm(), 1.0, 1e-9);
}

// EI -> 0: a chain catenary with a tiny bending stiffness (bending length sqrt(EI/H) ~ 1 cm, far below
// the 20 m elements) equals the truss solution; the difference shrinks with EI. Moments ~ EI kappa ~
// 1e-1 N m shift nodes by ~ (M/L0)/(w) ~ 1e-5 m relative to weights ~ 2.6e4 N per node.
constexpr double kTinyBendingPositionTol_m = 1e-3;
constexpr double kTinyBendingTensionRelTol = 1e-5;

TEST(FrameLine, CatenaryWithVanishingBendingStiffnessMatchesTruss) {
  const Scenario sc = test::GroundedChainScenario(20.0);
  const BuiltLine bl = BuildLine(sc, sc.lines[0]);
  StillWater water;
  FixedTop top(sc.lines[0].top);
  LineSolver truss(bl.model, &water, &top, {});
  truss.SetPositions(bl.x0);
  ASSERT_TRUE(truss.SolveStatics(sc.analysis.statics).converged);
  double prev = 1e300;
  for (double EI : {1e4, 1e2, 1.0}) {
    FrameLineModel f = FrameModelFromLine(bl.model, EI, EI, std::pow(0.15, 2) / 16.0);
    FrameLineSolver fs(f, &water, &top, {});
    fs.SetPositions(bl.x0);
    const LineStaticsResult r = fs.SolveStatics(sc.analysis.statics);
    ASSERT_TRUE(r.converged) << "EI=" << EI << ": " << r.message;
    double dx = 0.0;
    for (int j = 0; j < bl.model.num_nodes(); ++j) dx = std::max(dx, (fs.positions()[j] - truss.positions()[j]).norm());
    const double dT = std::abs(fs.top_force().norm() / truss.top_force().norm() - 1.0);
    std::printf("EI=%.0e N m^2: max position difference to truss %.3e m, top tension rel diff %.3e\n", EI, dx, dT);
    EXPECT_LT(dx, prev);
    prev = dx;
    if (EI == 1.0) {
      EXPECT_LT(dx, kTinyBendingPositionTol_m);
      EXPECT_LT(dT, kTinyBendingTensionRelTol);
    }
  }
}

// Dynamics with EI -> 0: top surge/heave oscillation, 10 s, HHT. The frame line's top force and node
// positions approach the truss line's in proportion to EI (measured: EI = 1 N m^2: 1.0e-4 of the peak
// force, 8.6e-5 m; EI = 0.01: 1.0e-6, 8.7e-7 m). The difference is largest at touchdown, where
// lift-off timing is sensitive, and the chain's EA/L0 = 3e7 N/m turns 1e-5 m into ~1e2 N. Asserted:
// the EI = 0.01 line within 1e-5 of the force and 1e-5 m, and the difference shrinking with EI at
// least 30-fold over the 100-fold decrease (linear would be 100).
constexpr double kTinyBendingDynamicForceRelTol = 1e-5;
constexpr double kTinyBendingDynamicPositionTol_m = 1e-5;
constexpr double kMinDifferenceReduction = 30.0;

TEST(FrameLine, DynamicsWithVanishingBendingStiffnessMatchesTruss) {
  Scenario sc = test::GroundedChainScenario(20.0);
  const BuiltLine bl = BuildLine(sc, sc.lines[0]);
  StillWater water;
  SinusoidTop top(sc.lines[0].top, Vec3(1.0, 0.0, 0.5), 8.0);
  // Both lines may take compression: the frame element does (a beam), so the truss must too, or the
  // comparison measures the cable clip of elements that go slack near touchdown.
  LineModel lm = bl.model;
  for (auto& e : lm.elements) e.compression = true;
  const NewmarkParams p = NewmarkParams::Hht(-0.1);
  NewtonSettings ns;
  // Tight Newton tolerances: at the default 1e-6 m the tension of a 20 m chain element (EA/L0 = 3e7
  // N/m) is only converged to ~30 N, which would dominate the comparison.
  ns.displacement_tolerance = 1e-10;
  ns.residual_tolerance = 1e-10;
  double rel_force[2], dx_max[2];
  const double EIs[2] = {1.0, 0.01};
  for (int k = 0; k < 2; ++k) {
    LineSolver truss(lm, &water, &top, {});
    truss.SetPositions(bl.x0);
    ASSERT_TRUE(truss.SolveStatics(sc.analysis.statics).converged);
    FrameLineModel f = FrameModelFromLine(lm, EIs[k], EIs[k], std::pow(0.15, 2) / 16.0);
    FrameLineSolver fs(f, &water, &top, {});
    fs.SetPositions(bl.x0);
    ASSERT_TRUE(fs.SolveStatics(sc.analysis.statics).converged);
    ASSERT_TRUE(truss.StartDynamics(p, ns, 0.0));
    ASSERT_TRUE(fs.StartDynamics(p, ns, 0.0));
    double worst = 0.0, tmax = 0.0, dx = 0.0;
    for (int i = 0; i < 200; ++i) {
      ASSERT_TRUE(truss.Advance(0.05).ok());
      const StepResult r = fs.Advance(0.05);
      ASSERT_TRUE(r.ok()) << "t=" << fs.time() << " residual " << r.residual_norm;
      worst = std::max(worst, (fs.top_force() - truss.top_force()).norm());
      tmax = std::max(tmax, truss.top_force().norm());
      for (int j = 0; j < lm.num_nodes(); ++j) dx = std::max(dx, (fs.positions()[j] - truss.positions()[j]).norm());
    }
    rel_force[k] = worst / tmax;
    dx_max[k] = dx;
    std::printf("dynamics EI=%.2g: max |top force difference| %.3e N of max %.3e N (rel %.2e), max position "
                "difference %.2e m\n", EIs[k], worst, tmax, rel_force[k], dx);
  }
  EXPECT_LT(rel_force[1], kTinyBendingDynamicForceRelTol);
  EXPECT_LT(dx_max[1], kTinyBendingDynamicPositionTol_m);
  EXPECT_GT(rel_force[0] / rel_force[1], kMinDifferenceReduction);
  EXPECT_GT(dx_max[0] / dx_max[1], kMinDifferenceReduction);
}

// --- Touchdown boundary layer ------------------------------------------------------------------------
// With EI > 0 the curvature at touchdown rises from 0 on the seabed to the catenary's w/H over the
// bending length lambda = sqrt(EI/H) (Pesce, Aranha & Martins 1998, J. Offshore Mech. Arct. Eng. 120;
// Aranha et al. 1997): to first order in epsilon = lambda w/H,
//   kappa(s) = kappa_c(s - s_c) (1 - exp(-(s - s_t)/lambda)),  s_t = s_c - lambda,
// with kappa_c(sigma) = (w/H)/(1 + (w sigma/H)^2) the cable curvature (sigma >= 0 from the cable's
// touchdown s_c; w/H on the seabed side). Its maximum is compared with the FE peak. epsilon = 0.05 here,
// so the first-order estimate is good to ~epsilon^2 ~ 0.3 %; the FE curvature (1 m elements against
// lambda ~ 5 m, the seabed a stiff penalty) adds ~1 %. 3 % separates that from a wrong EI (peak
// ratio ~ w/H vs 0) or a missing boundary layer (a kink would exceed w/H).
constexpr double kTouchdownCurvatureRelTol = 3e-2;

TEST(FrameLine, TouchdownCurvatureMatchesBoundaryLayerEstimate) {
  Scenario sc = test::GroundedChainScenario(20.0);
  sc.lines[0].touchdown_refinement = {80.0, 1.0};
  sc.environment.seabed.stiffness_Pa_per_m = 1e8;  // near-rigid seabed: foundation length << lambda
  const BuiltLine bl = BuildLine(sc, sc.lines[0]);
  StillWater water;
  FixedTop top(sc.lines[0].top);
  LineSolver truss(bl.model, &water, &top, {});
  truss.SetPositions(bl.x0);
  ASSERT_TRUE(truss.SolveStatics(sc.analysis.statics).converged);
  const double H = std::hypot(truss.top_force().x(), truss.top_force().y());
  const double w = test::GroundedChainCase::kWetWeight_N_m;
  const double eps = 0.05, lambda = eps * H / w, EI = lambda * lambda * H;
  FrameLineModel f = FrameModelFromLine(bl.model, EI, EI, std::pow(0.15, 2) / 16.0);
  FrameLineSolver fs(f, &water, &top, {});
  fs.SetPositions(bl.x0);
  const LineStaticsResult r = fs.SolveStatics(sc.analysis.statics);
  ASSERT_TRUE(r.converged) << r.message;
  const double Hf = std::hypot(fs.top_force().x(), fs.top_force().y());
  // FE peak curvature and touchdown points (last node on the seabed, by arclength).
  const auto& m = bl.model;
  double kmax = 0.0, s_c = 0.0, s_t = 0.0;
  for (int j = 0; j < m.num_nodes(); ++j) {
    kmax = std::max(kmax, fs.curvatures()[j].norm());
    if (truss.positions()[j].z() < m.seabed.z_m) s_c = m.s0_m[j];
    if (fs.positions()[j].z() < m.seabed.z_m) s_t = m.s0_m[j];
  }
  const double lam = std::sqrt(EI / Hf);
  double kest = 0.0;
  for (double s = 0.0; s < 20 * lam; s += 1e-3 * lam) {
    const double sigma = std::max(0.0, s - lam);
    kest = std::max(kest, (w / Hf) / (1.0 + std::pow(w * sigma / Hf, 2)) * (1.0 - std::exp(-s / lam)));
  }
  std::printf("touchdown: H=%.4e N, EI=%.4e N m^2, lambda=%.3f m; FE peak curvature %.5e 1/m, boundary-layer "
              "estimate %.5e (rel %.2e), w/H %.5e; TDP shift %.2f m (lambda %.2f m)\n",
              Hf, EI, lam, kmax, kest, kmax / kest - 1.0, w / Hf, s_c - s_t, lam);
  EXPECT_NEAR(kmax / kest, 1.0, kTouchdownCurvatureRelTol);
  // The touchdown point moves towards the anchor by lambda (the same estimate); the FE one is read off
  // the 1 m mesh (last node below the seabed), so +-1.5 m.
  EXPECT_NEAR(s_c - s_t, lam, 1.5);
}

// --- Scenario integration ----------------------------------------------------------------------------
// scenarios/verification/frame_riser.yaml is the touchdown case above, loaded from YAML: LineAnalysis
// must pick the frame solver and reproduce the code-built line's statics to round-off, run dynamics,
// and fill the profile envelopes.
TEST(FrameLine, RiserScenarioRunsThroughLineAnalysis) {
  const Scenario sc = LoadScenarioFile(std::string(FPS_SOURCE_DIR) + "/scenarios/verification/frame_riser.yaml");
  ASSERT_EQ(sc.line_types.size(), 1u);
  EXPECT_EQ(sc.line_types[0].element, LineElementKind::kFrame);
  EXPECT_TRUE(sc.line_types[0].compression);
  LineAnalysis an(sc);
  ASSERT_TRUE(an.is_frame(0));
  const LineStaticsReport rep = an.SolveStatics(0);
  ASSERT_TRUE(rep.result.converged) << rep.result.message;
  LineProfile prof;
  an.SampleProfile(0, &prof);
  const double kmax = *std::max_element(prof.curvature_1_m.begin(), prof.curvature_1_m.end());
  std::printf("frame_riser.yaml statics: H=%.5e N, peak curvature %.5e 1/m, peak moment %.4e N m\n", rep.H_N, kmax,
              *std::max_element(prof.moment_Nm.begin(), prof.moment_Nm.end()));
  // The same line built in code (TouchdownCurvatureMatchesBoundaryLayerEstimate) peaks at 1.062e-2 1/m;
  // the YAML's GJ and clamps differ from the code-built line only in torsion, which the planar
  // riser does not load: 1e-3.
  EXPECT_NEAR(kmax / 1.06207e-2, 1.0, 1e-3);
  EXPECT_NEAR(rep.H_N / 1.1700e5, 1.0, 1e-3);
  ASSERT_TRUE(an.StartDynamics(0));
  for (int i = 0; i < 40; ++i) {
    const StepResult r = an.StepLine(0, sc.analysis.dt_s);
    ASSERT_TRUE(r.ok()) << "t=" << an.line_time(0) << ": " << ToString(r.status);
    if (i % 10 == 9) an.UpdateEnvelopes();
  }
  const LineEnvelope& env = an.envelope(0);
  EXPECT_EQ(env.samples, 4);
  for (std::size_t j = 0; j < env.s_m.size(); ++j) {
    EXPECT_LE(env.tension_min_N[j], env.tension_max_N[j]);
    EXPECT_GE(env.curvature_max_1_m[j], 0.0);
  }
  EXPECT_GT(*std::max_element(env.moment_max_Nm.begin(), env.moment_max_Nm.end()), 0.0);
  EXPECT_NEAR(an.line_time(0), 40 * sc.analysis.dt_s, 1e-9);
}

// A mixed line: chain (truss) from the anchor, the top 100 m a frame segment (BuildFrameLine assigns
// element kinds per segment). With a tiny EI (1 N m^2) its statics equal the all-truss line's to the
// EI -> 0 level above (1e-6 m); curvature is reported on the frame nodes only.
TEST(FrameLine, MixedTrussFrameLineFromScenario) {
  Scenario sc = test::GroundedChainScenario(10.0);
  LineTypeSpec frame = sc.line_types[0];
  frame.name = "chain_frame";
  frame.element = LineElementKind::kFrame;
  frame.EI_Nm2 = 1.0;
  frame.GJ_Nm2 = 1.0;
  frame.compression = true;
  sc.line_types.push_back(frame);
  LineSpec& l = sc.lines[0];
  l.segments[0].length_m = 700.0;
  SegmentSpec top = l.segments[0];
  top.type = "chain_frame";
  top.length_m = 100.0;
  l.segments.push_back(top);
  ASSERT_TRUE(LineHasFrames(sc, l));
  const BuiltLine bl = BuildLine(sc, l);
  const FrameLineModel f = BuildFrameLine(sc, l, bl);
  int frames = 0;
  for (auto k : f.kind) frames += k == ElementKind::kFrame;
  EXPECT_EQ(frames, 10);
  EXPECT_EQ(f.kind.front(), ElementKind::kTruss);
  EXPECT_EQ(f.kind.back(), ElementKind::kFrame);
  StillWater water;
  FixedTop topm(l.top);
  LineModel lm = bl.model;
  for (auto& e : lm.elements) e.compression = true;  // as the frame segment
  LineSolver truss(lm, &water, &topm, {});
  truss.SetPositions(bl.x0);
  ASSERT_TRUE(truss.SolveStatics(sc.analysis.statics).converged);
  FrameLineSolver fs(f, &water, &topm, {});
  fs.SetPositions(bl.x0);
  const LineStaticsResult r = fs.SolveStatics(sc.analysis.statics);
  ASSERT_TRUE(r.converged) << r.message;
  double dx = 0.0;
  for (int j = 0; j < lm.num_nodes(); ++j) dx = std::max(dx, (fs.positions()[j] - truss.positions()[j]).norm());
  std::printf("mixed truss/frame line: max position difference to the truss line %.2e m\n", dx);
  EXPECT_LT(dx, 1e-6);
  EXPECT_EQ(fs.curvatures()[5].norm(), 0.0);                  // a chain node
  EXPECT_GT(fs.curvatures()[lm.num_nodes() - 3].norm(), 0.0);  // a frame node
}

// The coupling API: a clamped top follows its support's rotation (TopRotationSource) and returns the
// reaction moment. A straight beam clamped at both ends whose top support turns by phi about y is the
// textbook fixed-fixed beam with an end rotation: moments 4EI phi/L at the turned end, 2EI phi/L at
// the other, end shear 6EI phi/L^2 (slope-deflection). phi = 1e-5 rad keeps the geometric
// nonlinearity at ~phi^2 relative; the Hermite element is exact for this (cubic) deflection, so 1e-6.
class FixedRotation final : public TopRotationSource {
 public:
  explicit FixedRotation(const Mat3& R) : R_(R) {}
  void Evaluate(double, Mat3* R, Vec3* w, Vec3* a) const override {
    *R = R_;
    w->setZero();
    a->setZero();
  }

 private:
  Mat3 R_;
};

constexpr double kSlopeDeflectionRelTol = 1e-6;

TEST(FrameLine, ClampedTopFollowsSupportRotationAndReturnsMoment) {
  BeamSpec b;
  b.n = 8;
  b.L = 4.0;
  b.EI = 2.0e3;
  b.EA = 1e7;
  FrameLineModel f = StraightBeam(b);
  f.anchor_end = f.top_end = EndCondition::kClamped;
  StillWater water;
  FixedTop top(Vec3(b.L, 0, 0));
  const double phi = 1e-5;
  FixedRotation rot(RotationExp(Vec3(0.0, phi, 0.0)));
  FrameLineSolver s(f, &water, &top, {}, &rot);
  s.SetPositions(StraightPositions(f));
  StaticsSpec spec;
  spec.tolerance = 1e-12;
  ASSERT_TRUE(s.SolveStatics(spec).converged);
  const double Mt = 4.0 * b.EI * phi / b.L, Ma = 2.0 * b.EI * phi / b.L, V = 6.0 * b.EI * phi / (b.L * b.L);
  std::printf("support rotation: top moment %.6e (4EI phi/L %.6e), anchor moment %.6e (2EI phi/L %.6e), "
              "top shear %.6e (6EI phi/L^2 %.6e)\n",
              s.top_moment().y(), Mt, s.anchor_moment().y(), Ma, s.top_force().z(), V);
  // The line resists the turn: it pushes back on the support, -4EI phi/L, and drags the anchor along,
  // -2EI phi/L (carry-over factor 1/2).
  EXPECT_NEAR(s.top_moment().y() / -Mt, 1.0, kSlopeDeflectionRelTol);
  EXPECT_NEAR(s.anchor_moment().y() / -Ma, 1.0, kSlopeDeflectionRelTol);
  EXPECT_NEAR(std::abs(s.top_force().z()) / V, 1.0, kSlopeDeflectionRelTol);
  // Equilibrium of the reactions about the anchor.
  const Vec3 m = s.top_moment() + s.anchor_moment() + Vec3(b.L, 0, 0).cross(s.top_force());
  EXPECT_LT(m.norm(), 1e-9 * Mt);
  // The top triad is the support's rotation applied to the start triad.
  EXPECT_LT((s.triads().back() - RotationExp(Vec3(0.0, phi, 0.0))).norm(), 1e-15);
}

// The loader validates the frame keys with paths, all problems at once.
TEST(FrameLine, LoaderRejectsBadFrameKeys) {
  const std::string yaml = R"(
name: bad
environment: {depth_m: 100}
line_types:
  - {name: riser, element: frame, diameter_m: 0.2, mass_per_length_kg_m: 100, EA_N: 1e9}
  - {name: chain, diameter_m: 0.1, mass_per_length_kg_m: 100, EA_N: 1e9, EI_Nm2: 5}
lines:
  - name: a
    anchor: [0, 0, -100]
    top: [300, 0, -10]
    top_end: clamped
    top_rotational_stiffness_Nm_rad: 1e5
    segments: [{type: riser, length_m: 350, element_length_m: 10}]
  - name: b
    anchor: [0, 50, -100]
    top: [300, 50, -10]
    anchor_end: clamped
    segments: [{type: chain, length_m: 350, element_length_m: 10}]
)";
  try {
    LoadScenarioText(yaml, "bad.yaml", "");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    std::string all;
    for (const auto& p : e.problems()) all += p.ToString() + "\n";
    std::printf("%s", all.c_str());
    EXPECT_NE(all.find("line_types[0]: a frame line type needs EI_Nm2"), std::string::npos) << all;
    EXPECT_NE(all.find("line_types[1].EI_Nm2: only for element: frame"), std::string::npos) << all;
    EXPECT_NE(all.find("lines[0].top_rotational_stiffness_Nm_rad: a rotational spring needs top_end: pinned"),
              std::string::npos) << all;
    EXPECT_NE(all.find("lines[1].anchor_end: only for lines with a frame segment"), std::string::npos) << all;
  }
}

}  // namespace
}  // namespace fps::engine
