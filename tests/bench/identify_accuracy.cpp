// Issue 14's accuracy target, measured: the max relative frequency-response error over 0.1-5 Hz
// of the identified plant on the seeded plant set (tests/support/phaser_plant_set.hpp), every
// plant at every rate ratio 2-8, q-Markov Cover only and with the output-error refinement, and the
// refinement's cost. Prints one line per cell and the distributions. With each refined cell also
// what the data allow: diagnostics.accuracy, the 95 % band's relative half-width over 0.1-5 Hz
// that the fit's own covariance predicts; a cell whose band is wider than 3 % cannot be held to
// 3 % by an estimator of that efficiency, only by more data (PERIODS).
//   ./identify_accuracy [PLANTS=21] [METHOD=direct|indirect] [AR ORDER=20] [AR PASSES=2]
//                       [PERIODS=1]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <vector>

#include "phaser_plant_set.hpp"
#include "vvt/ident/identify.hpp"

namespace {

void print_distribution(const char* name, std::vector<double> v) {
  std::sort(v.begin(), v.end());
  auto at = [&](double q) { return v[static_cast<std::size_t>(q * (v.size() - 1) + 0.5)]; };
  const auto over = std::count_if(v.begin(), v.end(), [](double e) { return e > 0.03; });
  std::printf("%-22s n %zu  median %.2f %%  p90 %.2f %%  max %.2f %%  > 3 %%: %ld\n", name,
              v.size(), 100 * at(0.5), 100 * at(0.9), 100 * v.back(), static_cast<long>(over));
}

}  // namespace

int main(int argc, char** argv) {
  using namespace vvt;
  const int plants = argc > 1 ? std::atoi(argv[1]) : test::kRangePlants;
  const auto method =
      argc > 2 ? ident::identify_method_from_string(argv[2]) : ident::IdentifyMethod::direct;
  const int periods = argc > 5 ? std::atoi(argv[5]) : 1;
  std::vector<double> before, after, iterations, widths;
  int missed = 0, missed_wide = 0, narrow = 0, narrow_missed = 0;
  double cpu_total = 0.0;
  int mag_in = 0, phase_in = 0, band_points = 0;
  int cells = 0;
  for (int i = 0; i < plants; ++i) {
    const test::RangePlant p = test::range_plant(i);
    const lti::StateSpace truth = lti::to_state_space(p.tf);
    for (int ratio = 2; ratio <= 8; ++ratio) {
      ident::SyntheticExperimentOptions so =
          test::range_experiment(ratio, test::range_seed(i, ratio));
      so.prbs.periods = periods;
      const auto ex = ident::simulate_prbs_experiment(truth, so);
      ident::IdentifyOptions o;
      o.method = method;
      o.order = 2;
      o.refine = ident::IdentifyRefinement::none;
      double e0 = -1.0, e1 = -1.0;
      std::string note, band_note;
      try {
        e0 = test::max_relative_error_band(ident::identify(ex.record, o).open_loop_continuous,
                                           truth);
      } catch (const std::exception& e) {
        note = std::string("cover: ") + e.what() + "; ";
      }
      try {
        o.refine = ident::IdentifyRefinement::oe;
        o.uncertainty = true;
        if (argc > 3) o.refinement.noise_model_order = std::atoi(argv[3]);
        if (argc > 4) o.refinement.noise_model_passes = std::atoi(argv[4]);
        const auto c0 = std::clock();
        const auto r = ident::identify(ex.record, o);
        cpu_total += static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
        ++cells;
        e1 = test::max_relative_error_band(r.open_loop_continuous, truth);
        const double width =
            r.diagnostics.accuracy ? r.diagnostics.accuracy->max_relative_half_width : -1.0;
        if (r.uncertainty) {
          const test::BandCoverage c = test::band_coverage(r.uncertainty->bode, truth);
          mag_in += c.magnitude_inside;
          phase_in += c.phase_inside;
          band_points += c.points;
          widths.push_back(width);
          if (e1 > 0.03) {
            ++missed;
            if (width > 0.03) ++missed_wide;
          }
          if (width <= 0.03) {
            ++narrow;
            if (e1 > 0.03) ++narrow_missed;
          }
          char cov[96];
          std::snprintf(cov, sizeof cov, " band %d/%d half-width %.2f %%", c.magnitude_inside,
                        c.phase_inside, 100 * width);
          band_note = cov;
        }
        if (r.refinement) {
          iterations.push_back(r.refinement->iterations);
          char buf[160];
          std::snprintf(buf, sizeof buf, "%s it %d cost %.4f -> %.4f cond %.1f",
                        ident::to_string(r.refinement->status), r.refinement->iterations,
                        r.refinement->initial_cost, r.refinement->final_cost,
                        r.refinement->jacobian_condition);
          note += buf;
        }
      } catch (const std::exception& e) {
        note += e.what();
      }
      if (e0 >= 0.0) before.push_back(e0);
      if (e1 >= 0.0) after.push_back(e1);
      std::printf("%-52s N %d  cover %6.2f %%  oe %6.2f %%  %s\n", p.label.c_str(), ratio, 100 * e0,
                  100 * e1, (note + band_note).c_str());
    }
  }
  std::printf("PRBS periods %d\n", periods);
  print_distribution("q-Markov Cover", before);
  print_distribution("with oe refinement", after);
  std::sort(iterations.begin(), iterations.end());
  if (!iterations.empty())
    std::printf("iterations median %.0f max %.0f; mean CPU per identify (oe) %.2f ms\n",
                iterations[iterations.size() / 2], iterations.back(),
                cells ? 1e3 * cpu_total / cells : 0.0);
  if (band_points > 0)
    std::printf("95 %% band coverage (0.1-20 Hz, %d points): magnitude %.1f %%, phase %.1f %%\n",
                band_points, 100.0 * mag_in / band_points, 100.0 * phase_in / band_points);
  if (!widths.empty()) {
    print_distribution("95 % band half-width", widths);
    std::printf(
        "cells over 3 %%: %d, of them with a band wider than 3 %%: %d; cells whose band is "
        "within 3 %%: %d, of them over 3 %%: %d\n",
        missed, missed_wide, narrow, narrow_missed);
  }
  return 0;
}
