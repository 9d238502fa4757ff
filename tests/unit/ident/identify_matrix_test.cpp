// Issue 14: a seeded matrix of closed-loop experiments, every cell scored against the true plant.
// Rate ratio 1..8 and off grid (900 rpm), 1..3 inverse-PRBS periods with and without a settled
// lead-in, nominal 0 / 14 deg and a nonzero actuator offset u0, sensor levels, both methods.
// Every cell must return a plant, within a bound derived for that cell from the method (below);
// a returned plant that is wrong is the failure this matrix exists to catch.
//
// The bound of a cell, on the largest relative error e = max_w |G^(w) - G(w)| / |G(w)| over
// 0.1-5 Hz of the identified plant G^ against the true G:
//   e <= b + kSigmas sigma, by the triangle inequality through G_clean below.
//  - b, the method's bias for the cell's sampling geometry (rate ratio, periods, lead-in): the
//    error of G_clean, the same method on the same experiment without quantisation or noise, at
//    the 0 deg operating point with u0 = 0. It holds the FIR truncation, the off-grid
//    interpolation and, for the indirect method above N = 1, the bias of the N-periodic loop.
//    The 0 deg twin is where even the old code's operating-point assumption (y_op = 0) was true,
//    so b is the method's bias, not the operating point's.
//  - sigma, the standard deviation the sensor's noise leaves in max_w |G^ - G_clean| / |G|. Both
//    methods estimate the L = 299 fast Markov parameters of a map driven by the excitation, a
//    near-white +-a sequence, from n_s output samples of noise variance
//    s2 = noise^2 + quantisation^2 / 12: the least-squares / cross-correlation estimates carry
//    variance s2 / (n_s a^2) each, and the frequency response of the L-lag estimate of the
//    closed loop T (r -> y) has sigma_T^2 = L s2 / (n_s a^2) at every frequency. The realized
//    model is fitted to that whole estimate (the cover's B and D are refitted on all L lags), so
//    sigma_T is its noise level too. The plant follows as G = T / (kp (1 - T)) for the indirect
//    method, dG / G = dT / (T (1 - T)), and as the ratio of the excitation's correlations with y
//    and with the noise-free measured u for the direct one (instrumental variable),
//    dG / G = dT / T, with T = kp G / (1 + kp G) of the true plant. A low-order model does not
//    keep its error at the frequency where the data put it (an error in a pole or the gain moves
//    the whole response), so sigma is the largest amplified sigma_T over the band. (Measured, the
//    bound is conservative by about 3-10x; per frequency, or with the q Markov parameters the
//    cover matches instead of L, it is not a bound: at N = 1, q = 15, the realization spreads the
//    low-frequency error of its 75 ms window over the band, 1.15 x the per-frequency value.)
//  - kSigmas = 4: a one-sided Gaussian tail of 3e-5.
// The operating point is data, not information about the plant: the three operating points of a
// cell must give the same plant to rounding (the y_op bug of issue 14 made them differ by 1.0 or
// more, and put its 14 deg cells far outside their bound).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <string>
#include <vector>

#include "reference_data.hpp"
#include "vvt/error.hpp"
#include "vvt/ident/identify.hpp"
#include "vvt/ident/synthetic_experiment.hpp"
#include "vvt/lti/analysis.hpp"
#include "vvt/lti/transfer_function.hpp"

namespace vvt::ident {
// Named (not anonymous): the unity build puts this file next to identify_test.cpp.
namespace identify_matrix {

constexpr double kKp = 0.1;          // V/deg, the bench P gain (SyntheticExperimentOptions)
constexpr double kAmplitude = 12.0;  // deg, the PRBS amplitude a
constexpr double kSigmas = 4.0;
constexpr double kOperatingPointInvariance = 1e-6;

lti::StateSpace truth() {
  const auto tf = vvt::testing::paper_model("G_nominal_eq25");
  return lti::to_state_space(lti::TransferFunction{tf.num, tf.den, 0.0});
}

const std::vector<double>& band() {
  static const std::vector<double> w = lti::log_frequencies_rad(0.1, 5.0, 40);
  return w;
}

double max_relative_error(const lti::StateSpace& model, const lti::StateSpace& plant) {
  double worst = 0.0;
  for (double w : band()) {
    const std::complex<double> g = lti::frequency_response_siso(plant, w);
    worst = std::max(worst, std::abs(lti::frequency_response_siso(model, w) - g) / std::abs(g));
  }
  return worst;
}

enum class OperatingPoint { zero, nominal14, offset_u0 };
const char* name(OperatingPoint op) {
  switch (op) {
    case OperatingPoint::zero:
      return "0deg";
    case OperatingPoint::nominal14:
      return "14deg";
    case OperatingPoint::offset_u0:
      return "u0";
  }
  return "?";
}

struct Sensor {
  const char* name;
  double quantization;
  double noise;
};
constexpr Sensor kClean{"clean", 0.0, 0.0};
constexpr Sensor kPaper{"q1n0.3", 1.0, 0.3};

struct Cell {
  int ratio;  // ticks per measurement; 0 = 900 rpm (33.3 ms, off grid)
  int periods;
  bool lead_in;
  OperatingPoint op;
  Sensor sensor;
  IdentifyMethod method;
};

std::string label(const Cell& c) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "N=%s p=%d %s %-5s %-6s %-8s",
                c.ratio == 0 ? "6.7" : std::to_string(c.ratio).c_str(), c.periods,
                c.lead_in ? "lead" : "none", name(c.op), c.sensor.name, to_string(c.method));
  return buf;
}

SyntheticExperiment run(const Cell& c, std::uint64_t seed) {
  SyntheticExperimentOptions so;
  if (c.ratio == 0) {
    so.output_period_s = 1.0 / 30.0;
  } else {
    so.output_every_ticks = c.ratio;
  }
  so.kp = kKp;
  so.prbs = {11, kAmplitude, 1, c.periods};
  so.lead_in_s = c.lead_in ? 2.0 : 0.0;
  so.reference_nominal_deg = c.op == OperatingPoint::nominal14 ? 14.0 : 0.0;
  so.input_offset_v = c.op == OperatingPoint::offset_u0 ? 0.8 : 0.0;
  so.quantization_deg = c.sensor.quantization;
  so.noise_std_deg = c.sensor.noise;
  so.seed = seed;
  return simulate_prbs_experiment(truth(), so);
}

struct Outcome {
  bool identified = false;
  double error = 0.0;
  IdentificationResult result;
  std::string why;
};

Outcome score(const SyntheticExperiment& ex, IdentifyMethod method) {
  IdentifyOptions o;
  o.method = method;
  o.order = 2;
  o.kp = kKp;
  Outcome out;
  try {
    out.result = identify(ex.record, o);
    out.identified = true;
    out.error = max_relative_error(out.result.open_loop_continuous, truth());
  } catch (const DataError& e) {
    out.why = std::string("DataError: ") + e.what();
  } catch (const NumericalError& e) {
    out.why = std::string("NumericalError: ") + e.what();
  }
  return out;
}

bool has_warning(const IdentificationResult& r, IdentifyWarningCode code) {
  for (const auto& w : r.warnings) {
    if (w.code == code) return true;
  }
  return false;
}

// sigma of the header for a cell's experiment.
double noise_sigma(const Sensor& s, const SyntheticExperiment& ex, const IdentificationResult& r,
                   IdentifyMethod method) {
  const double s2 = s.noise * s.noise + s.quantization * s.quantization / 12.0;
  if (!(s2 > 0.0)) return 0.0;
  // Output samples after one impulse length (1.5 s), the rows the estimators use.
  const double n_s = static_cast<double>((ex.record.y_time.array() >= 1.5).count());
  const double lags = static_cast<double>(r.markov.size() - 1);  // h_0 = 0 is not estimated
  const double sigma_t = std::sqrt(lags * s2 / n_s) / kAmplitude;
  const lti::StateSpace g = truth();
  double worst = 0.0;
  for (double w : band()) {
    const std::complex<double> l = kKp * lti::frequency_response_siso(g, w);
    const std::complex<double> t = l / (1.0 + l);
    const double amplification =
        method == IdentifyMethod::indirect ? 1.0 / std::abs(t * (1.0 - t)) : 1.0 / std::abs(t);
    worst = std::max(worst, sigma_t * amplification);
  }
  return worst;
}

double plant_difference(const IdentificationResult& a, const IdentificationResult& b) {
  return max_relative_error(a.open_loop_continuous, b.open_loop_continuous);
}

// One cell at the given sensor and all three operating points against its derived bound;
// returns the largest error / bound ratio.
double check_cell(int ratio, int periods, bool lead, const Sensor& sensor, IdentifyMethod method,
                  std::uint64_t seed) {
  const Cell twin{ratio, periods, lead, OperatingPoint::zero, kClean, method};
  const Outcome clean = score(run(twin, seed), method);
  EXPECT_TRUE(clean.identified) << label(twin) << " " << clean.why;
  if (!clean.identified) return 0.0;
  double worst_ratio = 0.0;
  std::vector<IdentificationResult> plants;
  for (OperatingPoint op :
       {OperatingPoint::zero, OperatingPoint::nominal14, OperatingPoint::offset_u0}) {
    const Cell c{ratio, periods, lead, op, sensor, method};
    const SyntheticExperiment ex = run(c, seed);
    const Outcome r = score(ex, method);
    // No refusals: every cell of the matrix has the data to identify the plant.
    EXPECT_TRUE(r.identified) << label(c) << " " << r.why;
    if (!r.identified) {
      std::printf("[matrix] %s  refused: %s\n", label(c).c_str(), r.why.c_str());
      continue;
    }
    const double sigma = noise_sigma(sensor, ex, r.result, method);
    const double bound = clean.error * (1.0 + 1e-6) + 1e-9 + kSigmas * sigma;
    const double ratio_to_bound = r.error / bound;
    // (Noise-free cells meet their bias, ratio 1 by construction: not counted.)
    if (sigma > 0.0) worst_ratio = std::max(worst_ratio, ratio_to_bound);
    std::printf(
        "[matrix] %s  err %.4f  bound %.4f (bias %.4f + %.0f x %.4f)  err/bound %.2f  %s "
        "cond %.3g%s\n",
        label(c).c_str(), r.error, bound, clean.error, kSigmas, sigma, ratio_to_bound,
        r.result.fit.estimator.c_str(), r.result.fit.estimator_condition,
        r.result.warnings.empty() ? "" : "  (warned)");
    EXPECT_LE(r.error, bound) << label(c);
    EXPECT_GT(r.result.fit.estimator_condition, 0.0) << label(c);
    if (method == IdentifyMethod::indirect) {
      EXPECT_EQ(has_warning(r.result, IdentifyWarningCode::indirect_periodic_loop), ratio != 1)
          << label(c);
    }
    if (!plants.empty()) {
      EXPECT_LT(plant_difference(plants.front(), r.result), kOperatingPointInvariance) << label(c);
    }
    plants.push_back(r.result);
  }
  return worst_ratio;
}

class IdentifyMatrix : public ::testing::TestWithParam<int> {};

TEST_P(IdentifyMatrix, EveryCellWithinItsDerivedBound) {
  const int ratio = GetParam();
  double worst = 0.0;
  for (int periods : {1, 2, 3}) {
    for (bool lead : {false, true}) {
      for (IdentifyMethod method : {IdentifyMethod::direct, IdentifyMethod::indirect}) {
        worst = std::max(worst, check_cell(ratio, periods, lead, kPaper, method, 7));
      }
    }
  }
  std::printf("[matrix] ratio %s: worst error / bound %.3f\n",
              ratio == 0 ? "6.7 (900 rpm)" : std::to_string(ratio).c_str(), worst);
}

std::string ratio_name(const ::testing::TestParamInfo<int>& p) {
  return p.param == 0 ? std::string("OffGrid900rpm") : "N" + std::to_string(p.param);
}

INSTANTIATE_TEST_SUITE_P(RateRatios, IdentifyMatrix, ::testing::Values(1, 2, 3, 4, 5, 6, 7, 8, 0),
                         ratio_name);

// Sensor levels at odd, even and off-grid ratios, two periods without a lead-in: noise-free data
// (bound = the bias itself), quantisation alone, the paper's sensor, and heavy noise.
TEST(IdentifyMatrixSensors, ErrorsFollowTheSensorLevel) {
  const Sensor sensors[] = {kClean, {"q1", 1.0, 0.0}, kPaper, {"q0.1n1", 0.1, 1.0}};
  double worst = 0.0;
  for (int ratio : {3, 4, 0}) {
    for (const Sensor& s : sensors) {
      for (IdentifyMethod method : {IdentifyMethod::direct, IdentifyMethod::indirect}) {
        worst = std::max(worst, check_cell(ratio, 2, false, s, method, 5));
      }
    }
  }
  std::printf("[sensor] worst error / bound %.3f\n", worst);
}

// The automatic order (order 0) on the matrix's experiments: the true plant is 2nd order, and
// every cell at the paper's sensor (ratio 1-8 and 900 rpm, 1-3 periods, with and without lead-in,
// both methods) must find 2. The largest-gap rule found 1 in 9 of these 108 cells.
TEST(IdentifyMatrixOrder, AutomaticOrderFindsTheSecondOrderPlantInEveryCell) {
  int cells = 0;
  for (int ratio : {1, 2, 3, 4, 5, 6, 7, 8, 0}) {
    for (int periods : {1, 2, 3}) {
      for (bool lead : {false, true}) {
        for (IdentifyMethod method : {IdentifyMethod::direct, IdentifyMethod::indirect}) {
          const Cell c{ratio, periods, lead, OperatingPoint::nominal14, kPaper, method};
          IdentifyOptions o;
          o.method = method;
          o.kp = kKp;
          o.refine = IdentifyRefinement::none;
          const IdentificationResult r = identify(run(c, 7).record, o);
          EXPECT_EQ(r.order, 2) << label(c) << " gap " << r.fit.eigenvalue_gap_ratio;
          ++cells;
        }
      }
    }
  }
  EXPECT_EQ(cells, 108);
}

}  // namespace identify_matrix
}  // namespace vvt::ident
