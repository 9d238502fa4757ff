// OCC design speed: the paper's example (all three variants, full design incl. Tustin) and random
// stable 2nd- and 8th-order plants (single variant), one core. Target < 1 ms per design.

#include <benchmark/benchmark.h>

#include "paper_plants.hpp"
#include "random_systems.hpp"
#include "vvt/control/occ_design.hpp"
#include "vvt/linalg/lyapunov.hpp"

namespace {

using namespace vvt::control;

OccDesignSpec spec(OccVariant v, double ybar) {
  OccDesignSpec s;
  s.variant = v;
  s.ybar = ybar;
  return s;
}

void run(benchmark::State& state, const vvt::lti::StateSpace& g, const OccDesignSpec& s) {
  std::size_t iterations = 0;
  for (auto _ : state) {
    Controller c = design_occ_controller(g, s);
    iterations = c.design.iterations.size();
    benchmark::DoNotOptimize(c);
  }
  state.counters["occ_iterations"] = static_cast<double>(iterations);
}

void BM_PaperSingleEq29(benchmark::State& st) {
  run(st, vvt::testing::paper_eq27_plant(), spec(OccVariant::single, 50.0));
}
void BM_PaperIntegratorEq30(benchmark::State& st) {
  run(st, vvt::testing::paper_eq27_plant(), spec(OccVariant::integrator, 10.0));
}
void BM_PaperDualInputEq31(benchmark::State& st) {
  OccDesignSpec s = spec(OccVariant::dual_input, 200.0);
  s.r = Eigen::Vector2d(1.0, 20.0);
  run(st, vvt::testing::paper_eq27_plant(), s);
}

// Random plants: Ybar halfway between the open-loop output variance and the cheap-control limit
// (the variance of a fixed-Q design with a very large weight), so the constraint is active and
// feasible by construction. (Half the open-loop variance, used before, is below that limit for
// the 2nd-order plant that random_stable_plant draws since it uses PortableRandom.)
void BM_RandomPlant(benchmark::State& st) {
  const int n = static_cast<int>(st.range(0));
  const auto g = vvt::test::random_stable_plant(n, 7u + static_cast<unsigned>(n));
  const double open_loop =
      (g.c * vvt::linalg::solve_continuous_lyapunov(g.a, g.b * g.b.transpose()).x *
       g.c.transpose())(0, 0);
  OccDesignSpec cheap;
  cheap.q = 1e6;
  const double limit = design_occ_controller(g, cheap).design.y(0, 0);
  run(st, g, spec(OccVariant::single, 0.5 * (open_loop + limit)));
}

}  // namespace

BENCHMARK(BM_PaperSingleEq29)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PaperIntegratorEq30)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PaperDualInputEq31)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_RandomPlant)->Arg(2)->Arg(8)->Unit(benchmark::kMicrosecond);

BENCHMARK_MAIN();
