// The vectorised truss kernel (truss_element.h: EvaluateTrussBlock, kTrussLanes elements at a time,
// and the assembly loop of LineSolver::Evaluate that uses it) against the straightforward per-element
// evaluation EvaluateTruss (one Eigen expression per equation). Every lane goes through the same
// IEEE operations as EvaluateTruss in the same order, so the check is BIT-IDENTITY, not a tolerance:
// every double of the residual, inertia, tension, strain and the four tangent blocks must have the
// same 64 bits (±0, and the slack and zero-normal-flow branches, included), for every instruction set
// the kernel is compiled for and this machine runs. The physics of those numbers (finite differences,
// closed forms) is tested on EvaluateTruss in truss_element_test.cc.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <tuple>
#include <vector>

#include "engine/environment/airy_kernels.h"
#include "engine/line/line_solver.h"
#include "engine/line/truss_element.h"

namespace fps::engine {
namespace {

constexpr double kRho = 1025.0, kG = 9.81;

// 50 m of 84 mm chain with axial damping, and 50 m of polyester without; both with every Morison
// coefficient non-zero (added_t too), so that every term of the tangent is exercised.
ElementProps ChainElement() {
  const double L0 = 50.0, d = 0.084, D = 1.8 * d, Ab = 2.0 * kPi * d * d / 4.0;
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

ElementProps PolyesterElement() {
  const double L0 = 25.0, D = 0.222, Ab = kPi * D * D / 4.0;
  ElementProps p;
  p.L0 = L0;
  p.EA = 4.8e8;
  p.mass = 32.3 * L0;
  p.wet_weight = 83.3 * L0;
  p.drag_n = 0.5 * kRho * 1.2 * D * L0;
  p.drag_t = 0.5 * kRho * 0.008 * kPi * D * L0;
  p.added_n = kRho * Ab * L0;
  p.displaced = kRho * Ab * L0;
  p.contact = D * L0;
  return p;
}

bool SameBits(double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }

// Number of doubles whose bits differ (0 = identical).
int DifferingBits(const Mat3& a, const Mat3& b) {
  int n = 0;
  for (int k = 0; k < 9; ++k) n += SameBits(a.data()[k], b.data()[k]) ? 0 : 1;
  return n;
}
int DifferingBits(const Vec3& a, const Vec3& b) {
  int n = 0;
  for (int k = 0; k < 3; ++k) n += SameBits(a(k), b(k)) ? 0 : 1;
  return n;
}

// The instruction sets to check: every one this machine runs (the process-wide choice of
// airy_kernels.h, restored afterwards).
std::vector<VectorIsa> Isas() {
  std::vector<VectorIsa> v;
  for (VectorIsa isa : {VectorIsa::kBaseline, VectorIsa::kAvx2, VectorIsa::kAvx512})
    if (VectorIsaSupported(isa)) v.push_back(isa);
  return v;
}

struct IsaGuard {
  VectorIsa saved = ActiveVectorIsa();
  ~IsaGuard() { SetVectorIsa(saved); }
};

struct ElementCase {
  ElementProps p;
  TrussKinematics k;
  bool allow_compression = false;
};

// Packs up to kTrussLanes cases into a block (unused lanes repeat the first case), evaluates it with
// and without weights on the active instruction set, and counts the doubles whose bits differ from
// EvaluateTruss on each case.
int CompareBlock(const std::vector<ElementCase>& cases, const TangentWeights& w) {
  int diff = 0;
  for (const bool with_tangent : {false, true}) {
    TrussBlock b;
    for (int l = 0; l < kTrussLanes; ++l) {
      const ElementCase& c = cases[l < static_cast<int>(cases.size()) ? l : 0];
      b.L0[l] = c.p.L0;
      b.EA[l] = c.p.EA;
      b.c_axial[l] = c.p.c_axial;
      b.mass[l] = c.p.mass;
      b.wet_weight[l] = c.p.wet_weight;
      b.drag_n[l] = c.p.drag_n;
      b.drag_t[l] = c.p.drag_t;
      b.added_n[l] = c.p.added_n;
      b.added_t[l] = c.p.added_t;
      b.displaced[l] = c.p.displaced;
      b.cable[l] = !c.p.compression && !c.allow_compression ? 1.0 : 0.0;
      for (int d = 0; d < 3; ++d) {
        b.x1[d][l] = c.k.x1(d);
        b.x2[d][l] = c.k.x2(d);
        b.v1[d][l] = c.k.v1(d);
        b.v2[d][l] = c.k.v2(d);
        b.a1[d][l] = c.k.a1(d);
        b.a2[d][l] = c.k.a2(d);
        b.ufm[d][l] = 0.5 * (c.k.uf1(d) + c.k.uf2(d));
        b.afm[d][l] = 0.5 * (c.k.af1(d) + c.k.af2(d));
      }
    }
    EvaluateTrussBlock(&b, with_tangent ? &w : nullptr);
    for (std::size_t l = 0; l < cases.size(); ++l) {
      const ElementCase& c = cases[l];
      TrussResult r;
      TrussTangent t;
      EvaluateTruss(c.p, c.k, &r, with_tangent ? &w : nullptr, with_tangent ? &t : nullptr, c.allow_compression);
      for (int d = 0; d < 3; ++d)
        diff += (SameBits(b.g1[d][l], r.g1(d)) ? 0 : 1) + (SameBits(b.g2[d][l], r.g2(d)) ? 0 : 1) +
                (SameBits(b.i1[d][l], r.i1(d)) ? 0 : 1) + (SameBits(b.i2[d][l], r.i2(d)) ? 0 : 1);
      diff += (SameBits(b.tension[l], r.tension) ? 0 : 1) + (SameBits(b.strain[l], r.strain) ? 0 : 1);
      if (!with_tangent) continue;
      for (int q = 0; q < 9; ++q)
        diff += (SameBits(b.k00[q][l], t.k[0][0].data()[q]) ? 0 : 1) + (SameBits(b.k01[q][l], t.k[0][1].data()[q]) ? 0 : 1) +
                (SameBits(b.k10[q][l], t.k[1][0].data()[q]) ? 0 : 1) + (SameBits(b.k11[q][l], t.k[1][1].data()[q]) ? 0 : 1);
    }
  }
  return diff;
}

Vec3 Random(std::mt19937& rng, double scale) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  return scale * Vec3(u(rng), u(rng), u(rng));
}

// A random state: stretched or (strain < 0) compressed, any orientation, node and fluid kinematics
// of ocean magnitudes.
TrussKinematics RandomState(std::mt19937& rng, double L0) {
  std::uniform_real_distribution<double> strain(-0.02, 0.03);
  TrussKinematics k;
  k.x1 = Vec3(-400.0, 120.0, -900.0) + Random(rng, 300.0);
  k.x2 = k.x1 + L0 * (1.0 + strain(rng)) * Random(rng, 1.0).normalized();
  k.v1 = Random(rng, 2.0);
  k.v2 = Random(rng, 2.0);
  k.a1 = Random(rng, 2.0);
  k.a2 = Random(rng, 2.0);
  k.uf1 = Random(rng, 1.5);
  k.uf2 = Random(rng, 1.5);
  k.af1 = Random(rng, 1.0);
  k.af2 = Random(rng, 1.0);
  return k;
}

TangentWeights RandomWeights(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  TangentWeights w;
  w.mass = 1e4 * u(rng);
  w.inertia_x = u(rng);
  w.force_x = u(rng);
  w.force_v = 100.0 * u(rng);
  return w;
}

// 4000 random states per material x {cable, compression member} x {clip on, off}, 8 to a block with
// the materials and flags mixed across lanes, on every instruction set: every output bit-identical.
// (About a third of the draws are compressed, so the slack branch is covered.)
TEST(TrussKernel, RandomStatesGiveEvaluateTrussBits) {
  constexpr int kStates = 4000;
  IsaGuard guard;
  int checked_isas = 0;
  for (VectorIsa isa : Isas()) {
    ASSERT_TRUE(SetVectorIsa(isa));
    ++checked_isas;
    std::mt19937 rng(20261213);
    int diff = 0, evaluations = 0, slack = 0;
    std::vector<ElementCase> block;
    TangentWeights w = RandomWeights(rng);
    auto flush = [&] {
      if (block.empty()) return;
      diff += CompareBlock(block, w);
      block.clear();
      w = RandomWeights(rng);
    };
    for (int n = 0; n < kStates; ++n) {
      for (const ElementProps& base : {ChainElement(), PolyesterElement()}) {
        for (const bool compression : {false, true}) {
          ElementCase c;
          c.p = base;
          c.p.compression = compression;
          c.k = RandomState(rng, c.p.L0);
          for (const bool allow : {false, true}) {
            c.allow_compression = allow;
            block.push_back(c);
            ++evaluations;
            TrussResult r;
            EvaluateTruss(c.p, c.k, &r, nullptr, nullptr, allow);
            slack += (!compression && !allow && r.tension == 0.0) ? 1 : 0;
            if (static_cast<int>(block.size()) == kTrussLanes) flush();
          }
        }
      }
    }
    flush();
    EXPECT_EQ(diff, 0) << VectorIsaName(isa) << ": doubles differing from EvaluateTruss over " << evaluations
                       << " elements";
    EXPECT_GT(slack, evaluations / 20) << "the slack branch must be exercised";
  }
  EXPECT_GE(checked_isas, 1);
}

// Degenerate geometry where signed zeros and the skipped branches show: axis-aligned elements
// (e has exact zeros), relative flow along the element (u_rn = 0 exactly: no w w^T term), no
// relative flow at all (s = 0), a slack cable, zero weights, an element with no damping or added
// mass; one case per block (the other lanes repeat it), on every instruction set.
TEST(TrussKernel, DegenerateStatesGiveEvaluateTrussBits) {
  IsaGuard guard;
  const Vec3 axes[] = {Vec3::UnitX(), Vec3::UnitY(), Vec3::UnitZ(), -Vec3::UnitX(), -Vec3::UnitZ(),
                       Vec3(1.0, 1.0, 0.0).normalized()};
  TangentWeights weights[3];
  weights[1].force_x = 1.0;  // statics
  weights[2] = {3.7e4, 1.0, 0.9, 181.0};
  ElementProps bare = PolyesterElement();
  bare.added_n = bare.added_t = bare.displaced = bare.drag_t = 0.0;
  for (VectorIsa isa : Isas()) {
    ASSERT_TRUE(SetVectorIsa(isa));
    int diff = 0, cases = 0;
    for (const ElementProps& p : {ChainElement(), PolyesterElement(), bare}) {
      for (const Vec3& e : axes) {
        for (const double strain : {0.01, 0.0, -0.01}) {
          for (int flow = 0; flow < 3; ++flow) {
            ElementCase c;
            c.p = p;
            TrussKinematics& k = c.k;
            k.x1 = Vec3(10.0, 0.0, -50.0);
            k.x2 = k.x1 + p.L0 * (1.0 + strain) * e;
            k.v1 = k.v2 = k.a1 = k.a2 = k.uf1 = k.uf2 = k.af1 = k.af2 = Vec3::Zero();
            if (flow == 1) {  // relative flow along the element only
              k.uf1 = k.uf2 = 0.7 * e;
              k.af1 = 0.2 * e;
              k.a2 = -0.1 * e;
            } else if (flow == 2) {  // a general state on the same geometry
              k.v1 = Vec3(0.3, -0.2, 0.1);
              k.uf1 = Vec3(1.1, 0.0, 0.0);
              k.uf2 = Vec3(0.9, 0.2, 0.0);
              k.af1 = Vec3(0.0, 0.0, 0.4);
              k.a1 = Vec3(0.05, 0.0, -0.02);
            }
            for (const TangentWeights& w : weights) {
              for (const bool allow : {false, true}) {
                c.allow_compression = allow;
                diff += CompareBlock({c}, w);
                ++cases;
              }
            }
          }
        }
      }
    }
    EXPECT_EQ(diff, 0) << VectorIsaName(isa) << ": doubles differing from EvaluateTruss over " << cases << " cases";
  }
}

// --- The assembly loop: LineSolver::Evaluate against EvaluateTruss assembled one element at a time ---

// Waves-and-current-like field, smooth and non-zero everywhere (no Airy machinery needed here).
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

// A 21-element line (two full blocks and a partial one): chain, polyester, chain, nodes scattered
// around a straight chord (some elements compressed: slack cables), random velocities and
// accelerations; the assembled residual, inertia and tangent against the element-by-element loop
// LineSolver::Evaluate had before (EvaluateTruss per element, blocks added in element order into
// zeroed arrays). Evaluate writes every node and block without zeroing them first, so each solver
// is first evaluated at another state: a value left over from it would show. Both the weak-coupling
// layout (free nodes only) and the strong-coupling one (the top node as the last block row).
void CheckLineAssembly(bool top_coupled) {
  IsaGuard guard;
  LineModel model;
  model.name = "kernel";
  model.anchor = Vec3(-500.0, 0.0, -600.0);
  model.seabed.enabled = false;  // the seabed terms did not change; this compares the element loop
  const int ne = 21;
  for (int e = 0; e < ne; ++e) model.elements.push_back(e < 3 || e >= 17 ? ChainElement() : PolyesterElement());
  double s = 0.0;
  model.s0_m.push_back(0.0);
  for (const ElementProps& p : model.elements) model.s0_m.push_back(s += p.L0);
  model.node_contact_m2.assign(ne + 1, 0.0);
  model.node_weight_N.assign(ne + 1, 1e4);
  model.node_segment.assign(ne + 1, 0);
  std::mt19937 rng(7);
  std::vector<Vec3> x(ne + 1);
  const Vec3 dir = Vec3(0.8, 0.1, 0.59).normalized();
  for (int j = 0; j <= ne; ++j) x[j] = model.anchor + 1.01 * model.s0_m[j] * dir + (j == 0 ? Vec3::Zero() : Random(rng, 3.0));
  TestFluid fluid;
  FixedTop top(x.back());
  LineSolver solver(model, &fluid, &top, LoadSchedule{});
  if (top_coupled) solver.EnableTopCoupling(LineSolver::TangentMode::kLu);
  solver.SetPositions(x);
  const double t = 3.0;
  solver.UpdateFluid(t);
  const int n = solver.num_dofs();
  Eigen::VectorXd d = solver.FreeDofs(x), v(n), a(n), inertia(n), force(n);
  for (int i = 0; i < n; ++i) {
    v(i) = Random(rng, 1.0)(0);
    a(i) = Random(rng, 0.5)(1);
  }
  const Vec3 top_v = Random(rng, 1.0), top_a = Random(rng, 0.5);
  if (top_coupled) solver.SetTopKinematics(x.back(), top_v, top_a);
  const TangentWeights w{2.5e4, 1.0, 0.9, 120.0};

  // The reference: the old loop, element by element with copies, blocks added in the same order.
  std::vector<Vec3> xs = x, vs(ne + 1, Vec3::Zero()), as(ne + 1, Vec3::Zero()), uf(ne + 1), af(ne + 1);
  for (int i = 0; i < ne - 1; ++i) {
    vs[i + 1] = v.segment<3>(3 * i);
    as[i + 1] = a.segment<3>(3 * i);
  }
  if (top_coupled) {
    vs[ne] = top_v;
    as[ne] = top_a;
  }
  fluid.Kinematics(x, t, FieldScale{}, uf, af);
  std::vector<Vec3> g(ne + 1, Vec3::Zero()), in(ne + 1, Vec3::Zero());
  const int nb = top_coupled ? ne : ne - 1;
  std::vector<Mat3> diag(nb, Mat3::Zero()), upper(nb - 1, Mat3::Zero()), lower(nb - 1, Mat3::Zero());
  int slack = 0;
  std::vector<double> tension(ne);
  for (int e = 0; e < ne; ++e) {
    const TrussKinematics k{xs[e], xs[e + 1], vs[e], vs[e + 1], as[e], as[e + 1], uf[e], uf[e + 1], af[e], af[e + 1]};
    TrussResult r;
    TrussTangent tan;
    EvaluateTruss(model.elements[e], k, &r, &w, &tan);
    slack += r.tension == 0.0 ? 1 : 0;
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
  for (VectorIsa isa : Isas()) {
    ASSERT_TRUE(SetVectorIsa(isa));
    // The fluid re-packed on this variant (LineSolver::PackFluid has an AVX2 path); the solver's
    // positions are x again here (the last Evaluate was at d).
    solver.UpdateFluid(t);
    // Another state first (positions moved, other rates), with and without the tangent.
    Eigen::VectorXd d_other = d, v_other = 2.0 * v, a_other = -a;
    for (int i = 0; i < n; ++i) d_other(i) += Random(rng, 0.5)(2);
    ASSERT_TRUE(solver.Evaluate(d_other.data(), v_other.data(), a_other.data(), inertia.data(), force.data(), &w));
    ASSERT_TRUE(solver.Evaluate(d_other.data(), v.data(), a.data(), inertia.data(), force.data(), nullptr));
    ASSERT_TRUE(solver.Evaluate(d.data(), v.data(), a.data(), inertia.data(), force.data(), &w));
    int diff = 0;
    for (int i = 0; i < nb; ++i) diff += DifferingBits(solver.tangent().diag[i], diag[i]);
    for (int i = 0; i < ne - 1; ++i) {
      diff += DifferingBits(Vec3(force.segment<3>(3 * i)), g[i + 1]);
      diff += DifferingBits(Vec3(inertia.segment<3>(3 * i)), in[i + 1]);
    }
    if (top_coupled) diff += DifferingBits(solver.top_g(), g[ne]) + DifferingBits(solver.top_inertia(), in[ne]);
    for (int i = 0; i + 1 < nb; ++i)
      diff += DifferingBits(solver.tangent().upper[i], upper[i]) + DifferingBits(solver.tangent().lower[i], lower[i]);
    for (int e = 0; e < ne; ++e) diff += SameBits(solver.tensions()[e], tension[e]) ? 0 : 1;
    EXPECT_EQ(diff, 0) << VectorIsaName(isa) << (top_coupled ? ", top coupled" : "")
                       << ": doubles of the assembled residual, inertia, tangent and tensions differing";
    // The residual alone (w = nullptr: the vectorised scatter of full blocks), after another state.
    ASSERT_TRUE(solver.Evaluate(d_other.data(), v_other.data(), a_other.data(), inertia.data(), force.data(), &w));
    ASSERT_TRUE(solver.Evaluate(d.data(), v.data(), a.data(), inertia.data(), force.data(), nullptr));
    int diff_r = 0;
    for (int i = 0; i < ne - 1; ++i) {
      diff_r += DifferingBits(Vec3(force.segment<3>(3 * i)), g[i + 1]);
      diff_r += DifferingBits(Vec3(inertia.segment<3>(3 * i)), in[i + 1]);
    }
    if (top_coupled) diff_r += DifferingBits(solver.top_g(), g[ne]) + DifferingBits(solver.top_inertia(), in[ne]);
    for (int e = 0; e < ne; ++e) diff_r += SameBits(solver.tensions()[e], tension[e]) ? 0 : 1;
    EXPECT_EQ(diff_r, 0) << VectorIsaName(isa) << (top_coupled ? ", top coupled" : "")
                         << ": doubles of the residual-only assembly differing";
  }
  EXPECT_GT(slack, 0) << "the scattered nodes should leave some cable element slack";
}

// The block's gather and scatter (PackTrussBlockNodes, ScatterTrussBlockNodes, vectorised by the
// compiler per instruction set) against their definitions in truss_element.h, written out here, on
// every instruction set: random doubles with signed zeros among them (0.0 + x and x + y keep or lose a
// -0.0 by IEEE rules the vector code must reproduce), both `first` cases, at offsets e0 = 0 and 5.
TEST(TrussKernel, BlockGatherAndScatterAreTheirDefinitionsOnEveryInstructionSet) {
  IsaGuard guard;
  std::mt19937_64 rng(20261214);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  auto value = [&] {
    const std::uint64_t r = rng() % 8;
    return r == 0 ? 0.0 : (r == 1 ? -0.0 : u(rng));
  };
  constexpr int kNodes = 5 + kTrussLanes + 1;
  for (VectorIsa isa : Isas()) {
    ASSERT_TRUE(SetVectorIsa(isa));
    int differing = 0, checked = 0;
    for (int trial = 0; trial < 200; ++trial) {
      std::vector<double> X(3 * kNodes), V(3 * kNodes), A(3 * kNodes), G(3 * kNodes), In(3 * kNodes);
      for (auto* a : {&X, &V, &A, &G, &In})
        for (double& x : *a) x = value();
      const int e0 = trial % 2 == 0 ? 0 : 5;
      const bool first = trial % 4 < 2;
      TrussBlock b;
      PackTrussBlockNodes(X.data(), V.data(), A.data(), e0, &b);
      for (int l = 0; l < kTrussLanes; ++l)
        for (int c = 0; c < 3; ++c) {
          const int n1 = 3 * (e0 + l) + c, n2 = 3 * (e0 + l + 1) + c;
          differing += !SameBits(b.x1[c][l], X[n1]) + !SameBits(b.x2[c][l], X[n2]);
          differing += !SameBits(b.v1[c][l], V[n1]) + !SameBits(b.v2[c][l], V[n2]);
          differing += !SameBits(b.a1[c][l], A[n1]) + !SameBits(b.a2[c][l], A[n2]);
          checked += 6;
        }
      for (int l = 0; l < kTrussLanes; ++l)
        for (int c = 0; c < 3; ++c) b.g1[c][l] = value(), b.g2[c][l] = value(), b.i1[c][l] = value(), b.i2[c][l] = value();
      std::vector<double> G_ref = G, In_ref = In;
      for (auto [out, n1, n2] : {std::tuple{&G_ref, &b.g1, &b.g2}, std::tuple{&In_ref, &b.i1, &b.i2}}) {
        double* P = out->data() + 3 * e0;
        for (int c = 0; c < 3; ++c) P[c] = first ? 0.0 + (*n1)[c][0] : P[c] + (*n1)[c][0];
        for (int l = 1; l < kTrussLanes; ++l)
          for (int c = 0; c < 3; ++c) P[3 * l + c] = (0.0 + (*n2)[c][l - 1]) + (*n1)[c][l];
        for (int c = 0; c < 3; ++c) P[3 * kTrussLanes + c] = 0.0 + (*n2)[c][kTrussLanes - 1];
      }
      ScatterTrussBlockNodes(&b, e0, first, G.data(), In.data());
      for (int i = 0; i < 3 * kNodes; ++i) differing += !SameBits(G[i], G_ref[i]) + !SameBits(In[i], In_ref[i]);
      checked += 6 * kNodes;
    }
    EXPECT_EQ(differing, 0) << VectorIsaName(isa) << ": " << differing << " of " << checked << " doubles";
  }
}

TEST(TrussKernel, LineAssemblyGivesTheElementByElementBits) { CheckLineAssembly(false); }
TEST(TrussKernel, CoupledLineAssemblyGivesTheElementByElementBits) { CheckLineAssembly(true); }

}  // namespace
}  // namespace fps::engine
