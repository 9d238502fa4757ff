// Identification of one 16,382-sample closed-loop experiment (inverse PRBS order 13, 20 ms
// output, G_nominal_eq25) as a whole and in its parts. Run on one core:
//   taskset -c 1 ./bench_identify
#include <benchmark/benchmark.h>

#include <exception>
#include <string>

#include <Eigen/Eigenvalues>

#include "vvt/ident/identify.hpp"
#include "vvt/ident/markov_estimation.hpp"
#include "vvt/ident/qmarkov_cover.hpp"
#include "vvt/ident/synthetic_experiment.hpp"
#include "vvt/linalg/hankel_products.hpp"

namespace {

using namespace vvt::ident;

SyntheticExperiment simulate(double output_period_s) {
  vvt::lti::TransferFunction plant{Eigen::Vector3d(0.0003, -0.06, 647.2),
                                   Eigen::Vector3d(1.0, 7.615, 20.67), 0.0};
  SyntheticExperimentOptions o;
  o.noise_std_deg = 0.2;
  o.seed = 2011;
  o.output_period_s = output_period_s;
  return simulate_prbs_experiment(plant, o);
}

const SyntheticExperiment& experiment() {
  static const SyntheticExperiment ex = simulate(0.0);  // every 4 ticks (20 ms)
  return ex;
}

// 900 rpm: a measurement every 33.3 ms, off the 5 ms tick grid (the general periodic path).
const SyntheticExperiment& off_grid_experiment() {
  static const SyntheticExperiment ex = simulate(1.0 / 30.0);
  return ex;
}

Eigen::VectorXd excitation() {
  return experiment().record.r.array() - 14.0;
}

// The method and the lag-product kernel this processor runs (avx2_fma or portable).
std::string label(IdentifyMethod method) {
  return std::string(to_string(method)) + " " +
         vvt::linalg::to_string(vvt::linalg::best_kernel_path());
}

void BM_IdentifyWhole(benchmark::State& state) {
  IdentifyOptions o;
  o.method = state.range(2) == 0 ? IdentifyMethod::direct : IdentifyMethod::indirect;
  o.markov_count = static_cast<int>(state.range(0));
  o.order = static_cast<int>(state.range(1));
  o.refine = IdentifyRefinement::none;  // the cover alone (BM_IdentifyRefined adds the refinement)
  // A case whose data do not support a stable model at this (q, order) is reported, not aborted.
  try {
    identify(experiment().record, o);
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
    return;
  }
  for (auto _ : state) benchmark::DoNotOptimize(identify(experiment().record, o));
  state.SetLabel(label(o.method));
}
BENCHMARK(BM_IdentifyWhole)
    ->ArgsProduct({{60, 90, 120}, {2, 4, 8}, {0, 1}})
    ->Unit(benchmark::kMillisecond);

// The default identification: cover + closed-loop output-error refinement (issue 14: < 20 ms
// CPU). Args: 0 = on grid (20 ms), 1 = off grid (900 rpm); uncertainty band off / on.
void BM_IdentifyRefined(benchmark::State& state) {
  const auto& rec = state.range(0) == 0 ? experiment().record : off_grid_experiment().record;
  IdentifyOptions o;
  o.order = 2;
  o.refine = IdentifyRefinement::oe;
  o.uncertainty = state.range(1) != 0;
  const IdentificationResult first = identify(rec, o);
  if (!first.refinement || !first.refinement->applied) {
    state.SkipWithError("the refinement did not converge");
    return;
  }
  for (auto _ : state) benchmark::DoNotOptimize(identify(rec, o));
  state.SetLabel(std::string(state.range(0) == 0 ? "20 ms" : "900 rpm") + ", " +
                 std::to_string(first.refinement->iterations) + " iterations, " +
                 std::to_string(first.refinement->evaluations) + " loop simulations");
}
BENCHMARK(BM_IdentifyRefined)->ArgsProduct({{0, 1}, {0, 1}})->Unit(benchmark::kMillisecond);

void BM_IdentifyOffGrid(benchmark::State& state) {
  IdentifyOptions o;
  o.method = state.range(0) == 0 ? IdentifyMethod::direct : IdentifyMethod::indirect;
  o.order = 2;
  o.refine = IdentifyRefinement::none;
  for (auto _ : state) benchmark::DoNotOptimize(identify(off_grid_experiment().record, o));
  state.SetLabel(label(o.method));
}
BENCHMARK(BM_IdentifyOffGrid)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// The lag-product kernel alone, on the shape of one polyphase component of the 20 ms experiment:
// 4,096 samples, 75 lags, 5 columns (y and the other side's four first lags).
void BM_HankelProductsKernel(benchmark::State& state) {
  const auto path =
      state.range(0) == 0 ? vvt::linalg::KernelPath::portable : vvt::linalg::KernelPath::avx2_fma;
  if (path == vvt::linalg::KernelPath::avx2_fma &&
      vvt::linalg::best_kernel_path() != vvt::linalg::KernelPath::avx2_fma) {
    state.SkipWithError("no AVX2 + FMA on this processor");
    return;
  }
  const Eigen::VectorXd v = Eigen::VectorXd::Random(4096 + 74);
  const Eigen::MatrixXd w = Eigen::MatrixXd::Random(4096, 5);
  Eigen::MatrixXd out = Eigen::MatrixXd::Zero(75, 5);
  for (auto _ : state) {
    vvt::linalg::add_hankel_products(v, w, out, path);
    benchmark::DoNotOptimize(out.data());
  }
  state.SetLabel(vvt::linalg::to_string(path));
}
BENCHMARK(BM_HankelProductsKernel)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

LeastSquaresOptions lag_options() {
  LeastSquaresOptions ls;
  ls.lags = 299;
  return ls;
}

void BM_CorrelationLeastSquares(benchmark::State& state) {
  const auto& rec = experiment().record;
  const OutputInstants in = place_on_grid(rec.y_time, rec.y, rec.input_period_s);
  const Eigen::VectorXd e = excitation();
  for (auto _ : state) benchmark::DoNotOptimize(least_squares_markov(e, in, lag_options()));
}
BENCHMARK(BM_CorrelationLeastSquares)->Unit(benchmark::kMillisecond);

void BM_CorrelationInstrumentalVariable(benchmark::State& state) {
  const auto& rec = experiment().record;
  const OutputInstants in = place_on_grid(rec.y_time, rec.y, rec.input_period_s);
  const Eigen::VectorXd e = excitation();
  for (auto _ : state) {
    benchmark::DoNotOptimize(instrumental_variable_markov(rec.u, e, in, lag_options()));
  }
}
BENCHMARK(BM_CorrelationInstrumentalVariable)->Unit(benchmark::kMillisecond);

Eigen::VectorXd markov_estimate() {
  const auto& rec = experiment().record;
  const OutputInstants in = place_on_grid(rec.y_time, rec.y, rec.input_period_s);
  return instrumental_variable_markov(rec.u, excitation(), in, lag_options()).h;
}

void BM_DataMatrix(benchmark::State& state) {
  const Eigen::VectorXd h = markov_estimate();
  const int q = static_cast<int>(state.range(0));
  for (auto _ : state) benchmark::DoNotOptimize(hankel_data_matrix(h, q));
}
BENCHMARK(BM_DataMatrix)->Arg(60)->Arg(120)->Unit(benchmark::kMicrosecond);

// Full decomposition with all eigenvectors: what the cover did before (reference figure).
void BM_Eigendecomposition(benchmark::State& state) {
  const Eigen::VectorXd h = markov_estimate();
  const Eigen::MatrixXd d = hankel_data_matrix(h, static_cast<int>(state.range(0)));
  for (auto _ : state) {
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(d);
    benchmark::DoNotOptimize(eig.eigenvalues());
  }
}
BENCHMARK(BM_Eigendecomposition)->Arg(60)->Arg(120)->Unit(benchmark::kMicrosecond);

// What the cover does now for the order-selection values: tridiagonalisation + eigenvalues only
// (the top-n eigenvectors by inverse iteration add O(q^2 n), see BM_Realization).
void BM_EigenvaluesOnly(benchmark::State& state) {
  const Eigen::VectorXd h = markov_estimate();
  const Eigen::MatrixXd d = hankel_data_matrix(h, static_cast<int>(state.range(0)));
  for (auto _ : state) {
    const Eigen::Tridiagonalization<Eigen::MatrixXd> tri(d);
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig;
    eig.computeFromTridiagonal(tri.diagonal(), tri.subDiagonal(), Eigen::EigenvaluesOnly);
    benchmark::DoNotOptimize(eig.eigenvalues());
  }
}
BENCHMARK(BM_EigenvaluesOnly)->Arg(60)->Arg(120)->Unit(benchmark::kMicrosecond);

void BM_Realization(benchmark::State& state) {
  // Whole cover: data matrix + eigendecomposition + [A B] solve + B refinement + stability check.
  const Eigen::VectorXd h = markov_estimate();
  CoverOptions o;
  o.q = static_cast<int>(state.range(0));
  o.order = static_cast<int>(state.range(1));
  o.strictly_proper = true;
  try {
    q_markov_cover_from_data_matrix(h, hankel_data_matrix(h, o.q), o);
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
    return;
  }
  for (auto _ : state) {
    benchmark::DoNotOptimize(q_markov_cover_from_data_matrix(h, hankel_data_matrix(h, o.q), o));
  }
}
BENCHMARK(BM_Realization)->ArgsProduct({{60, 120}, {2, 8}})->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
