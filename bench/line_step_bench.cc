// One line of ~140 truss elements (the deep-water taut mooring, 25 m elements with 5 m refinement):
// the cost of one Newton iteration (assemble residual + tangent, factorise, solve), of the residual
// alone, and of a whole dynamic run. Counters report ns per element.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <string>
#include <vector>

#include "engine/coupling/line_analysis.h"
#include "engine/environment/airy_kernels.h"
#include "engine/io/scenario_loader.h"
#include "engine/line/truss_element.h"

namespace {

using namespace fps::engine;
using fps::Vec3;

constexpr const char* kScenario = R"(
name: bench_taut
environment:
  depth_m: 1800
  current:
    - {depth_m: 0, speed_m_s: 1.23, direction_deg: 0}
    - {depth_m: 1800, speed_m_s: 0.0, direction_deg: 0}
  waves:
    components: [{height_m: 4.0, period_s: 12.0}]
line_types:
  - {name: chain, diameter_m: 0.21, submerged_weight_N_m: 2458.0, mass_per_length_kg_m: 288.0, EA_N: 1.1e9, Cdn: 2.4, Cdt: 1.15, Can: 1.0, Cat: 0.5}
  - {name: polyester, diameter_m: 0.222, submerged_weight_N_m: 83.3, mass_per_length_kg_m: 32.3, EA_N: 4.80712e8, Cdn: 1.2, Cdt: 0.008, Can: 1.0}
lines:
  - name: taut
    anchor: [-2280, 0, -1800]
    top: [0, 0, -20]
    segments:
      - {type: chain, length_m: 200, element_length_m: 25}
      - {type: polyester, length_m: 2500, element_length_m: 25}
      - {type: chain, length_m: 200, element_length_m: 25}
    top_refinement: {length_m: 100, element_length_m: 5}
    touchdown_refinement: {length_m: 50, element_length_m: 5}
    top_motion:
      sinusoids:
        - {dof: x, amplitude_m: 5.0, period_s: 100.0}
        - {dof: z, amplitude_m: 1.0, period_s: 12.0}
analysis:
  integrator: {type: hht, alpha: -0.1}
  dt_s: 0.01
  duration_s: 10
  ramp_s: 5
)";

struct Fixture {
  Scenario sc = LoadScenarioText(kScenario, "bench", ".");
  LineAnalysis an{sc};
  Fixture() {
    an.SolveStatics(0);
    an.StartDynamics(0);
  }
};

void BM_LineNewtonIteration(benchmark::State& state) {
  Fixture f;
  LineSolver& s = f.an.solver(0);
  const int n = s.num_dofs();
  Eigen::VectorXd d = s.FreeDofs(s.positions()), v = Eigen::VectorXd::Constant(n, 0.1),
                  a = Eigen::VectorXd::Constant(n, 0.01), I(n), G(n), r(n);
  s.UpdateFluid(1.0);
  const TangentWeights w{1e4, 1.0, 1.0, 100.0};
  for (auto _ : state) {
    s.Evaluate(d.data(), v.data(), a.data(), I.data(), G.data(), &w);
    r = -(I + G);
    s.Solve(r.data());
    benchmark::DoNotOptimize(r.data());
  }
  const int ne = s.model().num_elements();
  state.counters["elements"] = ne;
  state.counters["ns_per_element"] =
      benchmark::Counter(static_cast<double>(ne), benchmark::Counter::kIsIterationInvariantRate |
                                                       benchmark::Counter::kInvert);
}
BENCHMARK(BM_LineNewtonIteration);

void BM_LineResidualOnly(benchmark::State& state) {
  Fixture f;
  LineSolver& s = f.an.solver(0);
  const int n = s.num_dofs();
  Eigen::VectorXd d = s.FreeDofs(s.positions()), v = Eigen::VectorXd::Constant(n, 0.1),
                  a = Eigen::VectorXd::Constant(n, 0.01), I(n), G(n);
  s.UpdateFluid(1.0);
  for (auto _ : state) {
    s.Evaluate(d.data(), v.data(), a.data(), I.data(), G.data(), nullptr);
    benchmark::DoNotOptimize(G.data());
  }
  const int ne = s.model().num_elements();
  state.counters["ns_per_element"] =
      benchmark::Counter(static_cast<double>(ne), benchmark::Counter::kIsIterationInvariantRate |
                                                       benchmark::Counter::kInvert);
}
BENCHMARK(BM_LineResidualOnly);

void BM_LineFluidKinematics(benchmark::State& state) {
  Fixture f;
  LineSolver& s = f.an.solver(0);
  double t = 1.0;
  for (auto _ : state) {
    s.UpdateFluid(t);
    t += 0.01;
  }
  const int nn = s.model().num_nodes();
  state.counters["ns_per_node"] =
      benchmark::Counter(static_cast<double>(nn), benchmark::Counter::kIsIterationInvariantRate |
                                                       benchmark::Counter::kInvert);
}
BENCHMARK(BM_LineFluidKinematics);

// The element kernel alone, with its tangent, side by side in one run, over the line's 140 elements
// at its static shape, v = 0.1 m/s, a = 0.01 m/s^2, the sea at t = 1 s: arg 0 EvaluateTruss one
// element at a time (what LineSolver::Evaluate called before issue 7's kernel work), arg 1
// EvaluateTrussBlock, kTrussLanes elements at a time, packing included (the same bits).
void BM_TrussElement(benchmark::State& state) {
  const bool block = state.range(0) != 0;
  Fixture f;
  LineSolver& s = f.an.solver(0);
  const std::vector<Vec3>& x = s.positions();
  const int nn = static_cast<int>(x.size());
  std::vector<Vec3> uf(nn), af(nn), v(nn, Vec3::Constant(0.1)), a(nn, Vec3::Constant(0.01));
  f.an.fluid().Kinematics(x, 1.0, FieldScale{}, uf, af);
  std::vector<TrussKinematics> k;
  for (int e = 0; e + 1 < nn; ++e)
    k.push_back({x[e], x[e + 1], v[e], v[e + 1], a[e], a[e + 1], uf[e], uf[e + 1], af[e], af[e + 1]});
  const std::vector<ElementProps>& props = s.model().elements;
  const TangentWeights w{1e4, 1.0, 1.0, 100.0};
  const int ne = static_cast<int>(k.size());
  TrussResult r;
  TrussTangent t;
  TrussBlock b;
  for (auto _ : state) {
    if (!block) {
      for (int e = 0; e < ne; ++e) {
        EvaluateTruss(props[e], k[e], &r, &w, &t);
        benchmark::DoNotOptimize(&t);
        benchmark::DoNotOptimize(&r);
      }
      continue;
    }
    for (int e0 = 0; e0 < ne; e0 += kTrussLanes) {
      for (int l = 0; l < kTrussLanes; ++l) {
        const int e = std::min(e0 + l, ne - 1);
        const ElementProps& p = props[e];
        b.L0[l] = p.L0;
        b.EA[l] = p.EA;
        b.c_axial[l] = p.c_axial;
        b.mass[l] = p.mass;
        b.wet_weight[l] = p.wet_weight;
        b.drag_n[l] = p.drag_n;
        b.drag_t[l] = p.drag_t;
        b.added_n[l] = p.added_n;
        b.added_t[l] = p.added_t;
        b.displaced[l] = p.displaced;
        b.cable[l] = p.compression ? 0.0 : 1.0;
        for (int c = 0; c < 3; ++c) {
          b.x1[c][l] = k[e].x1(c);
          b.x2[c][l] = k[e].x2(c);
          b.v1[c][l] = k[e].v1(c);
          b.v2[c][l] = k[e].v2(c);
          b.a1[c][l] = k[e].a1(c);
          b.a2[c][l] = k[e].a2(c);
          b.ufm[c][l] = 0.5 * (k[e].uf1(c) + k[e].uf2(c));
          b.afm[c][l] = 0.5 * (k[e].af1(c) + k[e].af2(c));
        }
      }
      EvaluateTrussBlock(&b, &w);
      benchmark::DoNotOptimize(&b);
    }
  }
  state.SetLabel(block ? std::string("EvaluateTrussBlock, ") + VectorIsaName(ActiveVectorIsa())
                       : std::string("EvaluateTruss per element"));
  state.counters["ns_per_element"] =
      benchmark::Counter(static_cast<double>(ne), benchmark::Counter::kIsIterationInvariantRate |
                                                      benchmark::Counter::kInvert);
}
BENCHMARK(BM_TrussElement)->Arg(0)->Arg(1);

// A whole dynamic run: 10 s at dt = 0.01 s (1000 steps), statics included in setup only.
void BM_LineDynamicRun(benchmark::State& state) {
  long steps = 0, iterations = 0;
  int ne = 0;
  for (auto _ : state) {
    state.PauseTiming();
    Fixture f;
    state.ResumeTiming();
    for (int k = 0; k < 1000; ++k) {
      const StepResult r = f.an.StepLine(0, 0.01);
      iterations += r.iterations;
    }
    steps += 1000;
    ne = f.an.solver(0).model().num_elements();
  }
  state.counters["newton_per_step"] = static_cast<double>(iterations) / static_cast<double>(steps);
  state.counters["ns_per_element_step"] =
      benchmark::Counter(static_cast<double>(ne) * 1000, benchmark::Counter::kIsIterationInvariantRate |
                                                              benchmark::Counter::kInvert);
}
BENCHMARK(BM_LineDynamicRun)->Unit(benchmark::kMillisecond);

}  // namespace
