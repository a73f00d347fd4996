// One coupled time step (Δt = 0.01 s) of a hull on N deep-water taut legs (the paper's line: 200 m
// chain / 2500 m polyester / 200 m chain in 1800 m; 25 m elements, 5 m over the top 100 m and around
// the touchdown), N = 8, 16, 30, 63 spread evenly in azimuth, under current and a regular wave, for
// the three formulations, serial runner (one thread). Counters: ns per line element per step, Newton
// iterations per step. The paper's Table 4 ratio StC/WkC (0.60× at 8 lines ... 8.12× at 63) is what
// the StC-global / WkC and StC-condensed / WkC ratios of this benchmark compare with.
#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>

#include "engine/coupling/floating_system.h"

namespace {

using namespace fps;
using namespace fps::engine;

Scenario TautSpread(int n, CouplingKind kind) {
  Scenario sc;
  sc.name = "bench_spread";
  sc.environment.depth_m = 1800.0;
  sc.environment.current = {{0.0, 1.23, 0.0}, {1800.0, 0.0, 0.0}};
  sc.environment.waves = {{4.0, 12.0, 0.0, 0.0}};
  auto type = [&](const char* name, double d, double m, double w, double EA, double cdn, double cdt, double can,
                  double cat) {
    LineTypeSpec t;
    t.name = name;
    t.diameter_m = d;
    t.mass_per_length_kg_m = m;
    t.buoyancy_diameter_m = std::sqrt(4.0 * (m * 9.81 - w) / (1025.0 * 9.81 * kPi));
    t.EA_N = EA;
    t.Cdn = cdn;
    t.Cdt = cdt;
    t.Can = can;
    t.Cat = cat;
    return t;
  };
  sc.line_types = {type("chain", 0.21, 288.0, 2458.0, 1.1e9, 2.4, 1.15, 1.0, 0.5),
                   type("polyester", 0.222, 32.3, 83.3, 4.80712e8, 1.2, 0.008, 1.0, 0.0)};
  for (int i = 0; i < n; ++i) {
    const double a = 2.0 * kPi * (i + 0.5) / n;
    const Vec3 u(std::cos(a), std::sin(a), 0.0);
    LineSpec l;
    l.name = "leg" + std::to_string(i + 1);
    l.top = 40.0 * u + Vec3(0, 0, -20.0);
    l.anchor = (40.0 + 2280.0) * u + Vec3(0, 0, -1800.0);
    auto seg = [](const char* t, double L) {
      SegmentSpec s;
      s.type = t;
      s.length_m = L;
      s.element_length_m = 25.0;
      return s;
    };
    l.segments = {seg("chain", 200), seg("polyester", 2500), seg("chain", 200)};
    l.top_refinement = {100.0, 5.0};
    l.touchdown_refinement = {50.0, 5.0};
    l.top_motion.ramp = false;
    sc.lines.push_back(l);
  }
  HullSpec& h = sc.hull;
  h.present = true;
  h.mass_kg = 5.0e7;
  h.cg_m = Vec3(0, 0, -5.0);
  h.radii_of_gyration_m = Vec3(35, 35, 37);
  h.hydrostatics.present = true;
  h.hydrostatics.stiffness.diagonal() << 0, 0, 1025 * 9.81 * 1350.0, 5e9, 5e9, 0;
  h.hydrostatics.displaced_volume_m3 = 5.0e7 / 1025.0;
  h.hydrostatics.buoyancy_centre_m = Vec3(0, 0, -15);
  h.added_mass.diagonal() << 2e7, 2e7, 3e7, 4e10, 4e10, 5e10;
  h.damping.diagonal() << 2e5, 2e5, 5e5, 1e8, 1e8, 1e8;
  sc.analysis.dt_s = 0.01;
  sc.analysis.ramp_s = 0.0;
  sc.analysis.start = StartMode::kCatenary;  // timing runs start from the catenary, as the paper's
  sc.analysis.coupling.kind = kind;
  return sc;
}

void BM_CoupledStep(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const auto kind = static_cast<CouplingKind>(state.range(1));
  SerialRunner serial;
  FloatingSystem sys(TautSpread(n, kind), &serial);
  sys.StartDynamics();
  for (int k = 0; k < 20; ++k) sys.Step(0.01);  // past the start transient
  long elements = 0;
  for (int i = 0; i < sys.num_lines(); ++i) elements += sys.line(i).model().num_elements();
  long iterations = 0, steps = 0;
  for (auto _ : state) {
    const CoupledStepReport r = sys.Step(0.01);
    if (!r.ok) state.SkipWithError("step failed");
    iterations += r.newton_iterations;
    ++steps;
  }
  state.counters["elements"] = static_cast<double>(elements);
  state.counters["ns_per_element_step"] =
      benchmark::Counter(static_cast<double>(steps) * elements * 1e-9, benchmark::Counter::kIsRate |
                                                                           benchmark::Counter::kInvert);
  state.counters["newton_per_step"] = static_cast<double>(iterations) / std::max(1L, steps);
}

void Sizes(benchmark::internal::Benchmark* b) {
  for (int kind : {static_cast<int>(CouplingKind::kWkc), static_cast<int>(CouplingKind::kStcGlobal),
                   static_cast<int>(CouplingKind::kStcCondensed)})
    for (int n : {8, 16, 30, 63}) b->Args({n, kind});
  b->ArgNames({"lines", "coupling"})->Unit(benchmark::kMillisecond);
}
BENCHMARK(BM_CoupledStep)->Apply(Sizes);

}  // namespace
