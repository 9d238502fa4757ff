// Speed of the simulated bench: a whole 82 s PRBS identification experiment (paper settings, order
// 13, 1500 rpm) must run >= 1000x faster than real time (< 82 ms), and one control-loop tick with a
// 4th-order controller must cost < 1 us.
#include <benchmark/benchmark.h>

#include "vvt/control/occ_design.hpp"
#include "vvt/lti/discretize.hpp"
#include "vvt/lti/transfer_function.hpp"
#include "vvt/sim/control_loop.hpp"
#include "vvt/sim/experiment_runner.hpp"
#include "vvt/sim/phaser_model.hpp"

namespace {

void BM_PrbsExperiment82s(benchmark::State& state) {
  vvt::sim::ExperimentPlan plan;
  plan.kind = vvt::sim::PrbsIdPlan{.settle_s = 0.0};  // 16382 ticks = 81.91 s of bench time
  vvt::sim::SimulationSetup setup;
  for (auto _ : state) {
    auto result = vvt::sim::run_experiment(plan, setup);
    benchmark::DoNotOptimize(result.record.y.data());
  }
  state.counters["bench_s"] = 81.91;
  state.counters["x_realtime"] = benchmark::Counter(81.91 * static_cast<double>(state.iterations()),
                                                    benchmark::Counter::kIsRate);
}
BENCHMARK(BM_PrbsExperiment82s)->Unit(benchmark::kMillisecond);

void BM_PhaserFineStep(benchmark::State& state) {
  vvt::sim::PhaserModel phaser({}, {}, 1, 14.0);
  phaser.set_command(2.55);
  for (auto _ : state) benchmark::DoNotOptimize(phaser.step());
}
BENCHMARK(BM_PhaserFineStep);

// The paper's Eq. 30 controller (4th order incl. the integrator), Tustin at 5 ms.
void BM_ControlLoopTick4thOrder(benchmark::State& state) {
  vvt::lti::TransferFunction k;
  k.num = Eigen::Vector3d(239.958, 2753.36, 11098.3);
  k.den = Eigen::VectorXd(5);
  k.den << 1.0, 51.2583, 1305.36, 19661.7, 0.0;
  const auto discrete =
      vvt::lti::c2d(vvt::lti::to_state_space(k), 0.005, vvt::lti::Discretization::tustin);
  vvt::sim::ControlLoopOptions options;
  options.saturation_limit_s = 1e6;
  vvt::sim::ControlLoop loop(discrete, options);
  double y = 10.0;
  for (auto _ : state) {
    const double u = loop.tick(14.0, y);
    benchmark::DoNotOptimize(u);
    y = 14.0 + 0.01 * (u - 2.5);
  }
  state.counters["order"] = static_cast<double>(discrete.order());
}
BENCHMARK(BM_ControlLoopTick4thOrder);

}  // namespace

BENCHMARK_MAIN();
