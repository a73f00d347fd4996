// LineSolver::Evaluate reading the nodes where they are and writing g, M a into force, inertia
// (docs/performance.md §26: no copies through x_, v_, abar_, g_, in_), against the element-by-element
// assembly with copies it replaced, written out here: EvaluateTruss per element on node arrays
// (anchor, the unknown nodes, the top), contributions added in element order into zeroed arrays, then
// EvaluateSeabedNode at every node below the seabed. Only copies moved, so the check is BIT-IDENTITY
// of every double of force, inertia, the tangent blocks, the tensions, top_g()/top_inertia(), the
// anchor and top forces after AcceptStep, and positions()/velocities() after AcceptStep (the state
// evaluated last). Line lengths cover every path of the block loop: the first block (staged: it
// touches the anchor), full blocks of unknown nodes only (read and written in place), a last full
// block ending at a prescribed top (staged), partial blocks (per element), for the weak-coupling
// layout, the top-coupled one and the connection spring (top node unknown). Nodes lie on both sides
// of the seabed (the anchor and the top included), so the seabed terms reach staged and in-place
// nodes. Every solver is first evaluated at another state, so a value left over would show.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "engine/coupling/floating_system.h"
#include "engine/coupling/line_analysis.h"
#include "engine/environment/airy_kernels.h"
#include "engine/line/line_builder.h"
#include "engine/line/line_solver.h"
#include "engine/line/top_motion.h"
#include "engine/line/truss_element.h"
#include "tests/support/line_cases.h"
#include "tests/support/moored_hull_case.h"

namespace fps::engine {
namespace {

constexpr double kRho = 1025.0, kG = 9.81;

bool SameBits(double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }
int Differing(const double* a, const double* b, int n) {
  int k = 0;
  for (int i = 0; i < n; ++i) k += SameBits(a[i], b[i]) ? 0 : 1;
  return k;
}
int Differing(const Vec3& a, const Vec3& b) { return Differing(a.data(), b.data(), 3); }
int Differing(const Mat3& a, const Mat3& b) { return Differing(a.data(), b.data(), 9); }

Vec3 Random(std::mt19937& rng, double scale) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  return scale * Vec3(u(rng), u(rng), u(rng));
}

ElementProps Chain(double L0) {
  const double d = 0.084, D = 1.8 * d, Ab = 2.0 * kPi * d * d / 4.0;
  ElementProps p;
  p.L0 = L0;
  p.EA = 6.0e8;
  p.c_axial = 0.02 * p.EA;
  p.mass = 140.0 * L0;
  p.wet_weight = (140.0 - kRho * Ab) * kG * L0;
  p.drag_n = 0.5 * kRho * 2.4 * D * L0;
  p.drag_t = 0.5 * kRho * 1.15 * D * L0;
  p.added_n = kRho * Ab * L0;
  p.added_t = 0.5 * kRho * Ab * L0;
  p.displaced = kRho * Ab * L0;
  p.contact = D * L0;
  return p;
}

class TestFluid final : public FluidField {
 public:
  void Kinematics(std::span<const Vec3> p, double t, FieldScale, std::span<Vec3> u, std::span<Vec3> a) const override {
    for (std::size_t i = 0; i < p.size(); ++i) {
      u[i] = Vec3(0.6 + 3e-4 * p[i].z(), 0.2 * std::sin(0.01 * p[i].x() + t), 0.1 * std::cos(0.02 * p[i].y()));
      a[i] = Vec3(0.2 * std::cos(0.01 * p[i].x() + t), 0.05, -0.03 * std::sin(0.005 * p[i].z()));
    }
  }
  double Elevation(double, double, double, FieldScale) const override { return 0.0; }
};

class MovingTop final : public TopMotionSource {
 public:
  MovingTop(const Vec3& x, const Vec3& v, const Vec3& a) : x_(x), v_(v), a_(a) {}
  void Evaluate(double, Vec3* x, Vec3* v, Vec3* a) const override {
    *x = x_;
    *v = v_;
    *a = a_;
  }

 private:
  Vec3 x_, v_, a_;
};

enum class Layout { kWeak, kTopCoupled, kTopSpring };
const char* Name(Layout l) {
  return l == Layout::kWeak ? "weak" : (l == Layout::kTopCoupled ? "top coupled" : "top spring");
}

struct Counts {
  int differing = 0;
  int seabed_nodes = 0;  // nodes below the seabed in the checked state
};

// ne 6 m chain elements from an anchor just below the seabed at -100 m.
LineModel SeabedChain(const char* name, int ne, double friction) {
  LineModel model;
  model.name = name;
  model.anchor = Vec3(-300.0, 0.0, -100.05);  // below the seabed at -100
  model.seabed.enabled = true;
  model.seabed.friction_coefficient = friction;
  for (int e = 0; e < ne; ++e) model.elements.push_back(Chain(6.0));
  double s = 0.0;
  model.s0_m.push_back(0.0);
  for (const ElementProps& p : model.elements) model.s0_m.push_back(s += p.L0);
  model.node_contact_m2.assign(ne + 1, 0.0);
  model.node_weight_N.assign(ne + 1, 0.0);
  for (int e = 0; e < ne; ++e) {
    for (int k = 0; k < 2; ++k) {
      model.node_contact_m2[e + k] += 0.5 * model.elements[e].contact;
      model.node_weight_N[e + k] += 0.5 * model.elements[e].wet_weight;
    }
  }
  model.node_segment.assign(ne + 1, 0);
  return model;
}

Counts CheckLine(int ne, Layout layout, VectorIsa isa) {
  const LineModel model = SeabedChain("inplace", ne, 0.5);  // the friction terms too
  std::mt19937 rng(11 + ne);
  // Along the seabed, every node within ±0.3 m of it (about half of them in contact, the top too).
  std::vector<Vec3> x(ne + 1);
  for (int j = 0; j <= ne; ++j)
    x[j] = model.anchor + Vec3(1.005 * model.s0_m[j], 0.0, 0.05) + (j == 0 ? Vec3::Zero() : Random(rng, 0.3));
  const Vec3 top_v = Random(rng, 1.0), top_a = Random(rng, 0.5);
  TestFluid fluid;
  MovingTop top(x.back(), top_v, top_a);
  LineSolver solver(model, &fluid, &top, LoadSchedule{});
  constexpr double kSpring = 3.0e7;
  if (layout == Layout::kTopCoupled) solver.EnableTopCoupling(LineSolver::TangentMode::kLu);
  if (layout == Layout::kTopSpring) solver.EnableTopSpring(LineSolver::TangentMode::kLu, kSpring);
  solver.SetPositions(x);
  const double t = 2.0;
  solver.PrepareStep(t, solver.FreeDofs(x).data(), solver.FreeDofs(std::vector<Vec3>(ne + 1, Vec3::Zero())).data());
  solver.UpdateFluid(t);  // the fluid at x (PrepareStep evaluated it at the same x)
  const Vec3 fairlead = x.back() + Vec3(0.02, -0.01, 0.03);  // the spring's hull end (kTopSpring)
  if (layout == Layout::kTopCoupled) solver.SetTopKinematics(x.back(), top_v, top_a);
  if (layout == Layout::kTopSpring) solver.SetTopKinematics(fairlead, Vec3::Zero(), Vec3::Zero());
  const bool top_unknown = layout == Layout::kTopSpring;
  const int nu = top_unknown ? ne : ne - 1;
  const int n = 3 * nu;
  EXPECT_EQ(solver.num_dofs(), n);
  Eigen::VectorXd d(n), v(n), a(n), inertia(n), force(n);
  for (int i = 0; i < nu; ++i) d.segment<3>(3 * i) = x[i + 1];
  for (int i = 0; i < n; ++i) {
    v(i) = Random(rng, 0.5)(0);
    a(i) = Random(rng, 0.5)(1);
  }
  const TangentWeights w{2.5e4, 1.0, 0.9, 120.0};

  // The reference: node arrays as the old Evaluate filled them, element by element, then the seabed.
  std::vector<Vec3> xs(ne + 1), vs(ne + 1, Vec3::Zero()), as(ne + 1, Vec3::Zero()), uf(ne + 1), af(ne + 1);
  xs[0] = model.anchor;
  for (int i = 0; i < nu; ++i) {
    xs[i + 1] = d.segment<3>(3 * i);
    vs[i + 1] = v.segment<3>(3 * i);
    as[i + 1] = a.segment<3>(3 * i);
  }
  if (!top_unknown) {
    xs[ne] = x.back();
    vs[ne] = top_v;
    as[ne] = top_a;
  }
  fluid.Kinematics(x, t, FieldScale{}, uf, af);
  std::vector<Vec3> g(ne + 1, Vec3::Zero()), in(ne + 1, Vec3::Zero());
  const int nb = layout == Layout::kWeak ? ne - 1 : ne;
  std::vector<Mat3> diag(nb, Mat3::Zero()), upper(nb - 1, Mat3::Zero()), lower(nb - 1, Mat3::Zero());
  std::vector<double> tension(ne);
  for (int e = 0; e < ne; ++e) {
    const TrussKinematics k{xs[e], xs[e + 1], vs[e], vs[e + 1], as[e], as[e + 1], uf[e], uf[e + 1], af[e], af[e + 1]};
    TrussResult r;
    TrussTangent tan;
    EvaluateTruss(model.elements[e], k, &r, &w, &tan);
    tension[e] = r.tension;
    g[e] += r.g1;
    g[e + 1] += r.g2;
    in[e] += r.i1;
    in[e + 1] += r.i2;
    const int bi = e - 1, bj = e;
    if (bi >= 0) diag[bi] += tan.k[0][0];
    if (bj < nb) diag[bj] += tan.k[1][1];
    if (bi >= 0 && bj < nb) {
      upper[bi] += tan.k[0][1];
      lower[bi] += tan.k[1][0];
    }
  }
  Counts out;
  const std::vector<double> band = [&] {
    std::vector<double> b(ne + 1);
    for (int j = 0; j <= ne; ++j) b[j] = solver.seabed_band_m(j);
    return b;
  }();
  for (int j = 0; j <= ne; ++j) {
    if (xs[j].z() >= model.seabed.z_m) continue;
    ++out.seabed_nodes;
    Mat3 kt = Mat3::Zero();
    EvaluateSeabedNode(model.seabed, model.node_contact_m2[j], xs[j], vs[j], &g[j], &w, &kt, band[j]);
    if (j >= 1 && j - 1 < nb) diag[j - 1] += kt;
  }
  // The residual-only seabed terms are the same expressions without the tangent.
  std::vector<Vec3> g_res(ne + 1, Vec3::Zero());
  for (int e = 0; e < ne; ++e) {
    const TrussKinematics k{xs[e], xs[e + 1], vs[e], vs[e + 1], as[e], as[e + 1], uf[e], uf[e + 1], af[e], af[e + 1]};
    TrussResult r;
    EvaluateTruss(model.elements[e], k, &r, nullptr, nullptr);
    g_res[e] += r.g1;
    g_res[e + 1] += r.g2;
  }
  for (int j = 0; j <= ne; ++j)
    if (xs[j].z() < model.seabed.z_m)
      EvaluateSeabedNode(model.seabed, model.node_contact_m2[j], xs[j], vs[j], &g_res[j], nullptr, nullptr, band[j]);
  const Vec3 connection = kSpring * (xs[ne] - fairlead);

  auto compare = [&](const std::vector<Vec3>& gref, bool with_tangent) {
    int k = 0;
    for (int i = 0; i < nu; ++i) {
      Vec3 fi = gref[i + 1];
      if (top_unknown && i == nu - 1) fi += connection;
      k += Differing(Vec3(force.segment<3>(3 * i)), fi) + Differing(Vec3(inertia.segment<3>(3 * i)), in[i + 1]);
    }
    for (int e = 0; e < ne; ++e) k += SameBits(solver.tensions()[e], tension[e]) ? 0 : 1;
    if (layout != Layout::kWeak) k += Differing(solver.top_g(), gref[ne]) + Differing(solver.top_inertia(), in[ne]);
    if (with_tangent) {
      for (int i = 0; i < nb; ++i) {
        Mat3 di = diag[i];
        if (top_unknown && i == nb - 1) di.diagonal().array() += w.force_x * kSpring;
        k += Differing(solver.tangent().diag[i], di);
      }
      for (int i = 0; i + 1 < nb; ++i)
        k += Differing(solver.tangent().upper[i], upper[i]) + Differing(solver.tangent().lower[i], lower[i]);
    }
    return k;
  };

  EXPECT_TRUE(SetVectorIsa(isa));
  solver.UpdateFluid(t);  // re-packed on this variant
  Eigen::VectorXd d_other = d, v_other = 2.0 * v, a_other = -a;
  for (int i = 0; i < n; ++i) d_other(i) += Random(rng, 0.2)(2);
  // With the tangent (per element into the blocks; the residual through the per-element path).
  solver.Evaluate(d_other.data(), v_other.data(), a_other.data(), inertia.data(), force.data(), nullptr);
  solver.Evaluate(d.data(), v.data(), a.data(), inertia.data(), force.data(), &w);  // (factorisation may fail: not checked)
  out.differing += compare(g, true);
  // The residual alone (full blocks through the vectorised scatter, in place or staged).
  solver.Evaluate(d_other.data(), v_other.data(), a_other.data(), inertia.data(), force.data(), &w);
  solver.Evaluate(d.data(), v.data(), a.data(), inertia.data(), force.data(), nullptr);
  out.differing += compare(g_res, false);
  // AcceptStep: the forces on the supports, and the state of the last Evaluate as positions().
  solver.AcceptStep();
  out.differing += Differing(solver.anchor_force(), Vec3(-(in[0] + g_res[0])));
  if (layout == Layout::kWeak) out.differing += Differing(solver.top_force(), Vec3(-(in[ne] + g_res[ne])));
  if (layout == Layout::kTopSpring) out.differing += Differing(solver.top_force(), connection);
  for (int j = 0; j <= ne; ++j)
    out.differing += Differing(solver.positions()[j], xs[j]) + Differing(solver.velocities()[j], vs[j]);
  return out;
}

TEST(LineEvaluateInPlace, EveryBlockPathGivesTheCopyingAssemblysBits) {
  const VectorIsa saved = ActiveVectorIsa();
  int seabed = 0, cases = 0;
  // 8, 16, 24: the last full block ends at the top; 9, 17, 25: a one-element partial block; 21, 30: longer.
  for (int ne : {2, 7, 8, 9, 16, 17, 21, 24, 25, 30})
    for (Layout layout : {Layout::kWeak, Layout::kTopCoupled, Layout::kTopSpring})
      for (VectorIsa isa : {VectorIsa::kBaseline, VectorIsa::kAvx2, VectorIsa::kAvx512}) {
        if (!VectorIsaSupported(isa)) continue;
        const Counts c = CheckLine(ne, layout, isa);
        EXPECT_EQ(c.differing, 0) << "ne=" << ne << " " << Name(layout) << " " << VectorIsaName(isa);
        seabed += c.seabed_nodes;
        ++cases;
      }
  SetVectorIsa(saved);
  EXPECT_GT(cases, 0);
  EXPECT_GT(seabed, 2 * cases) << "the seabed terms should be exercised";
}

// EvaluateWithSeabedNormals (StrongCoupling's friction-free seabed test hands a line the normal
// forces it formed) against Evaluate's residual: every double of force, inertia, the tensions and
// top_g()/top_inertia() the same, for the three layouts and line lengths through every block path,
// nodes on both sides of a friction-free seabed (some pushed up, some rising too fast to be: f_n <= 0,
// given as +0.0). The forces are EvaluateSeabedNode's own from G_z = 0: f_n = -G_z (+0.0 for none).
// Given one wrong by an ulp, the forces differ (the check can fail).
int CheckSeabedNormals(int ne, Layout layout, bool spoil, int* pushed) {
  const LineModel model = SeabedChain("normals", ne, 0.0);
  std::mt19937 rng(29 + ne);
  std::vector<Vec3> x(ne + 1);
  for (int j = 0; j <= ne; ++j)
    x[j] = model.anchor + Vec3(1.005 * model.s0_m[j], 0.0, 0.05) + (j == 0 ? Vec3::Zero() : Random(rng, 0.3));
  TestFluid fluid;
  MovingTop top(x.back(), Random(rng, 1.0), Random(rng, 0.5));
  LineSolver solver(model, &fluid, &top, LoadSchedule{});
  if (layout == Layout::kTopCoupled) solver.EnableTopCoupling(LineSolver::TangentMode::kLu);
  if (layout == Layout::kTopSpring) solver.EnableTopSpring(LineSolver::TangentMode::kLu, 3.0e7);
  solver.SetPositions(x);
  const double t = 2.0;
  solver.PrepareStep(t, solver.FreeDofs(x).data(), solver.FreeDofs(std::vector<Vec3>(ne + 1, Vec3::Zero())).data());
  if (layout == Layout::kTopCoupled) solver.SetTopKinematics(x.back(), Vec3(0.1, 0.0, -0.2), Vec3::Zero());
  if (layout == Layout::kTopSpring) solver.SetTopKinematics(x.back() + Vec3(0.02, -0.01, 0.03), Vec3::Zero(), Vec3::Zero());
  const int n = solver.num_dofs(), nu = n / 3;
  Eigen::VectorXd d(n), v(n), a(n);
  for (int u = 0; u < nu; ++u) d.segment<3>(3 * u) = x[u + 1];
  for (int i = 0; i < n; ++i) {
    v(i) = Random(rng, 0.5)(0);  // v_z up to 0.5 m/s: some rising nodes' f_n <= 0
    a(i) = Random(rng, 0.5)(1);
  }
  std::vector<double> fn(nu, std::nan(""));
  for (int u = 0; u < nu; ++u) {
    if (!(d(3 * u + 2) < model.seabed.z_m)) continue;
    Vec3 g = Vec3::Zero();
    EvaluateSeabedNode(model.seabed, model.node_contact_m2[u + 1], Vec3(d.segment<3>(3 * u)),
                       Vec3(v.segment<3>(3 * u)), &g, nullptr, nullptr, solver.seabed_band_m(u + 1));
    fn[u] = g(2) == 0.0 ? 0.0 : -g(2);
    if (fn[u] > 0.0) ++*pushed;
  }
  if (spoil)
    for (double& f : fn)
      if (f > 0.0) {
        f = std::nextafter(f, 0.0);
        break;
      }
  Eigen::VectorXd in0(n), f0(n), in1(n), f1(n);
  solver.Evaluate(d.data(), v.data(), a.data(), in0.data(), f0.data(), nullptr);
  const std::vector<double> tension0 = solver.tensions();
  const Vec3 tg0 = solver.top_g(), ti0 = solver.top_inertia();
  // Another state first: nothing left over may show.
  Eigen::VectorXd d2 = d, v2 = -v;
  for (int i = 0; i < n; ++i) d2(i) += Random(rng, 0.2)(2);
  solver.Evaluate(d2.data(), v2.data(), a.data(), in1.data(), f1.data(), nullptr);
  solver.EvaluateWithSeabedNormals(d.data(), v.data(), a.data(), in1.data(), f1.data(), fn.data());
  int k = Differing(f0.data(), f1.data(), n) + Differing(in0.data(), in1.data(), n);
  for (int e = 0; e < ne; ++e) k += SameBits(solver.tensions()[e], tension0[e]) ? 0 : 1;
  if (layout != Layout::kWeak) k += Differing(solver.top_g(), tg0) + Differing(solver.top_inertia(), ti0);
  return k;
}

TEST(LineEvaluateInPlace, GivenSeabedNormalsGiveEvaluatesBits) {
  int pushed = 0, cases = 0;
  for (int ne : {2, 7, 8, 9, 16, 17, 21, 24, 25, 30})
    for (Layout layout : {Layout::kWeak, Layout::kTopCoupled, Layout::kTopSpring}) {
      EXPECT_EQ(CheckSeabedNormals(ne, layout, false, &pushed), 0) << "ne=" << ne << " " << Name(layout);
      ++cases;
    }
  EXPECT_GT(pushed, 3 * cases) << "the seabed terms should be exercised";
  int spoiled_pushed = 0;
  EXPECT_GT(CheckSeabedNormals(30, Layout::kTopCoupled, true, &spoiled_pushed), 0) << "an ulp off should show";
}

// PrepareStep's copies of d_last, v_last into the node arrays are skipped when they are the state
// AcceptStep copied there from the solver's own integrator (§26). That relies on x_, v_ staying that
// state through a failed step and its retries (Evaluate does not write them), so the check is a run
// WITH step cuts: the deep-water taut leg (143 free nodes) heaving 2 m / 12 s in a current whose
// velocity and acceleration depend on position (so a stale x_ at PrepareStep changes the fluid and the
// bits), Newton capped at 2 iterations so that some steps are cut; against the same solver copying
// always (SetCopyStateInPrepareStep(true), the previous behaviour). Every double of positions(),
// velocities(), tensions(), top_force(), anchor_force() after every step, and each step's result, must
// be the same.
struct HeaveRig {
  BuiltLine built;
  TestFluid fluid;
  TopMotion top;
  std::unique_ptr<LineSolver> solver;
};

std::unique_ptr<HeaveRig> MakeHeaveRig(bool copy_always, const Scenario& sc) {
  auto r = std::make_unique<HeaveRig>();
  const LineSpec& ls = sc.lines.at(0);
  r->built = BuildLine(sc, ls);
  r->top = TopMotion(ls.top_motion, ls.top, sc.analysis.ramp_s);
  r->solver = std::make_unique<LineSolver>(r->built.model, &r->fluid, &r->top, LoadSchedule{});
  r->solver->SetCopyStateInPrepareStep(copy_always);
  r->solver->SetPositions(r->built.x0);
  return r;
}

TEST(LineEvaluateInPlace, PrepareStepWithoutCopiesGivesTheCopyingBitsThroughStepCuts) {
  Scenario sc = test::DeepWaterTautScenario(20.0);
  sc.analysis.ramp_s = 4.0;
  SinusoidSpec heave;
  heave.dof = MotionDof::kZ;
  heave.amplitude_m = 2.0;
  heave.period_s = 12.0;
  sc.lines[0].top_motion.sinusoids = {heave};
  sc.lines[0].top_motion.ramp = true;
  auto skip = MakeHeaveRig(false, sc), copy = MakeHeaveRig(true, sc);
  NewtonSettings newton = NewtonFromSpec(sc.analysis.newton);
  newton.keep_tangent = true;
  newton.reuse_contraction = 0.1;
  newton.predictor = NewtonSettings::Predictor::kQuadraticAcceleration;
  newton.max_iterations = 2;  // some steps fail and are cut (retried from the start-of-step state)
  newton.max_step_cuts = 6;
  for (HeaveRig* r : {skip.get(), copy.get()}) {
    const LineStaticsResult st = r->solver->SolveStatics(sc.analysis.statics);
    ASSERT_TRUE(st.converged) << st.message;
    ASSERT_TRUE(r->solver->StartDynamics(NewmarkParams::Hht(-0.1), newton, 0.0));
  }
  int cut_steps = 0, differing = 0;
  for (int k = 0; k < 200; ++k) {
    const StepResult a = skip->solver->Advance(0.05);
    const StepResult b = copy->solver->Advance(0.05);
    ASSERT_EQ(a.ok(), b.ok()) << "step " << k;
    ASSERT_TRUE(a.ok()) << "step " << k << ": " << ToString(a.status);
    EXPECT_EQ(a.iterations, b.iterations) << "step " << k;
    EXPECT_EQ(a.cuts, b.cuts) << "step " << k;
    cut_steps += a.cuts > 0 ? 1 : 0;
    const LineSolver &p = *skip->solver, &q = *copy->solver;
    for (std::size_t j = 0; j < p.positions().size(); ++j)
      differing += Differing(p.positions()[j], q.positions()[j]) + Differing(p.velocities()[j], q.velocities()[j]);
    differing += Differing(p.tensions().data(), q.tensions().data(), static_cast<int>(p.tensions().size()));
    differing += Differing(p.top_force(), q.top_force()) + Differing(p.anchor_force(), q.anchor_force());
  }
  EXPECT_EQ(differing, 0);
  EXPECT_GT(cut_steps, 5) << "the run should retry steps after cuts";
  std::printf("200 steps, %d with cuts, %d doubles differing\n", cut_steps, differing);
}

// The same inside strong coupling (LineSolver::AcceptStepKeepingState): StrongCoupling's lines skip
// PrepareStep's copies because NewmarkIntegrator leaves the converged arrays unchanged until the next
// step passes them back, also through a failed step and its retries. The four-chain semisub in a
// 4 m, 14 s swell (waves: the fluid at a node depends on its position), condensed StC with the nested
// line iterations, Newton capped at 2 iterations so that some steps are cut; against the same system
// whose lines copy always. Every double of the hull's state and of every line's positions,
// velocities and top force after every step must be the same.
TEST(LineEvaluateInPlace, StrongCouplingKeptStateGivesTheCopyingBitsThroughStepCuts) {
  Scenario sc = test::MooredSemisubScenario(CouplingKind::kStcCondensed, 0.05, 25.0, 4.0, 14.0, 5.0);
  sc.analysis.newton.max_iterations = 2;  // some steps fail and are cut
  sc.analysis.newton.max_step_cuts = 6;
  SerialRunner serial;
  FloatingSystem skip(sc, &serial), copy(sc, &serial);
  for (int i = 0; i < copy.num_lines(); ++i) copy.line(i).SetCopyStateInPrepareStep(true);
  for (FloatingSystem* f : {&skip, &copy}) {
    ASSERT_TRUE(f->SolveStatics().converged);
    f->StartDynamics();
  }
  int cut_steps = 0, differing = 0;
  for (int k = 0; k < 200; ++k) {
    const CoupledStepReport a = skip.Step(0.05), b = copy.Step(0.05);
    ASSERT_TRUE(a.ok && b.ok) << "step " << k;
    EXPECT_EQ(a.newton_iterations, b.newton_iterations) << "step " << k;
    cut_steps += a.result.cuts > 0 ? 1 : 0;
    const RigidBodyState p = skip.hull_state(), q = copy.hull_state();
    differing += Differing(p.position, q.position) + Differing(p.euler, q.euler) + Differing(p.velocity, q.velocity);
    for (int i = 0; i < skip.num_lines(); ++i) {
      const LineSolver &x = skip.line(i), &y = copy.line(i);
      for (std::size_t j = 0; j < x.positions().size(); ++j)
        differing += Differing(x.positions()[j], y.positions()[j]) + Differing(x.velocities()[j], y.velocities()[j]);
      differing += Differing(x.top_force(), y.top_force());
    }
  }
  EXPECT_EQ(differing, 0);
  EXPECT_GT(cut_steps, 5) << "the run should retry steps after cuts";
  std::printf("StC, 200 steps, %d with cuts, %d doubles differing\n", cut_steps, differing);
}

}  // namespace
}  // namespace fps::engine
