// Issue 14: a seeded matrix of closed-loop experiments, every cell scored against the true plant.
// Rate ratio 1..8 and off grid (900 rpm), 1..3 inverse-PRBS periods with and without a settled
// lead-in, nominal 0 / 14 deg and a nonzero actuator offset u0, sensor levels, both methods.
// A cell either returns a plant within tolerance or throws an error that says why; a returned
// plant that is wrong is the failure this matrix exists to catch.
#include <gtest/gtest.h>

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

lti::StateSpace truth() {
  const auto tf = vvt::testing::paper_model("G_nominal_eq25");
  return lti::to_state_space(lti::TransferFunction{tf.num, tf.den, 0.0});
}

double max_relative_error(const lti::StateSpace& model, const lti::StateSpace& plant) {
  double worst = 0.0;
  for (double w : lti::log_frequencies_rad(0.1, 5.0, 40)) {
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
  so.prbs = {11, 12.0, 1, c.periods};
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

// Largest relative difference of two identified plants over the band.
double plant_difference(const IdentificationResult& a, const IdentificationResult& b) {
  return max_relative_error(a.open_loop_continuous, b.open_loop_continuous);
}

// Bounds at the paper's sensor (1 deg quantisation, 0.3 deg noise) and one order-11 period or
// more, measured on this seeded matrix: the direct method is within 10 % in every cell; the
// indirect one carries the variance of the H -> G conversion (1 / (1 - H) amplifies it at low
// frequency) and, above N = 1, the bias of the periodic loop, which it reports as a warning.
constexpr double kDirectBound = 0.10;
constexpr double kIndirectBound = 0.20;
// The operating point is data, not information about the plant: identical experiments shifted to
// another nominal phase or actuator offset must give the same plant to rounding. (The y_op bug
// of issue 14 made this difference 1.0 or more.)
constexpr double kOperatingPointInvariance = 1e-6;

class IdentifyMatrix : public ::testing::TestWithParam<int> {};

TEST_P(IdentifyMatrix, EveryCellIsRightOrSaysWhy) {
  const int ratio = GetParam();
  const Sensor paper{"q1n0.3", 1.0, 0.3};
  for (int periods : {1, 2, 3}) {
    for (bool lead : {false, true}) {
      const Cell base{
          ratio, periods, lead, OperatingPoint::nominal14, paper, IdentifyMethod::direct};
      const SyntheticExperiment ex = run(base, 7);
      // The operating-point variants on the cells where the issue-14 bug lived (2 and 3 periods,
      // no lead-in): 0 deg at two periods, 0 deg with an actuator offset u0 at three.
      std::vector<SyntheticExperiment> variants;
      if (periods >= 2 && !lead) {
        Cell v = base;
        v.op = periods == 2 ? OperatingPoint::zero : OperatingPoint::offset_u0;
        variants.push_back(run(v, 7));
      }
      for (IdentifyMethod method : {IdentifyMethod::direct, IdentifyMethod::indirect}) {
        Cell c = base;
        c.method = method;
        const Outcome r = score(ex, method);
        if (!r.identified) {
          std::printf("[matrix] %s  refused: %s\n", label(c).c_str(), r.why.c_str());
          EXPECT_FALSE(r.why.empty());
          // Only the indirect method on a single period may refuse (measured: N = 1 with a
          // lead-in, whose realized open loop is unstable).
          EXPECT_TRUE(method == IdentifyMethod::indirect && periods == 1) << label(c) << r.why;
          continue;
        }
        std::printf("[matrix] %s  err %.4f  %s cond %.3g%s\n", label(c).c_str(), r.error,
                    r.result.fit.estimator.c_str(), r.result.fit.estimator_condition,
                    r.result.warnings.empty() ? "" : "  (warned)");
        EXPECT_GT(r.result.fit.estimator_condition, 0.0) << label(c);
        if (method == IdentifyMethod::direct) {
          EXPECT_LT(r.error, kDirectBound) << label(c);
        } else {
          EXPECT_LT(r.error, kIndirectBound) << label(c);
          EXPECT_EQ(has_warning(r.result, IdentifyWarningCode::indirect_periodic_loop), ratio != 1)
              << label(c);
        }
        for (const SyntheticExperiment& v : variants) {
          const Outcome rv = score(v, method);
          ASSERT_TRUE(rv.identified) << label(c) << " variant: " << rv.why;
          EXPECT_LT(plant_difference(r.result, rv.result), kOperatingPointInvariance) << label(c);
        }
      }
    }
  }
}

std::string ratio_name(const ::testing::TestParamInfo<int>& p) {
  return p.param == 0 ? std::string("OffGrid900rpm") : "N" + std::to_string(p.param);
}

INSTANTIATE_TEST_SUITE_P(RateRatios, IdentifyMatrix, ::testing::Values(1, 2, 3, 4, 5, 6, 7, 8, 0),
                         ratio_name);

// Sensor levels at an odd and an even ratio, two periods: noise-free data pin the methods' bias
// (the direct method's is the FIR truncation and interpolation only), the others their variance.
TEST(IdentifyMatrixSensors, ErrorsFollowTheSensorLevel) {
  const Sensor sensors[] = {
      {"clean", 0.0, 0.0}, {"q1", 1.0, 0.0}, {"q1n0.3", 1.0, 0.3}, {"q0.1n1", 0.1, 1.0}};
  for (int ratio : {3, 4}) {
    for (const Sensor& s : sensors) {
      const Cell base{ratio, 2, false, OperatingPoint::nominal14, s, IdentifyMethod::direct};
      const SyntheticExperiment ex = run(base, 5);
      for (IdentifyMethod method : {IdentifyMethod::direct, IdentifyMethod::indirect}) {
        Cell c = base;
        c.method = method;
        const Outcome r = score(ex, method);
        ASSERT_TRUE(r.identified) << label(c) << r.why;
        std::printf("[sensor] %s  err %.4f  %s\n", label(c).c_str(), r.error,
                    r.result.fit.estimator.c_str());
        // Noise-free: the direct method's bias is the FIR truncation only (measured 0.02-0.03 %),
        // the indirect one's the periodic loop (4.4 % at N = 3, 6.8 % at N = 4). At 1 deg noise
        // (three times the paper's) the variance triples: measured 7.4 % and 10.0 % (direct),
        // 7.3 % and 7.6 % (indirect).
        const bool clean = s.quantization == 0.0 && s.noise == 0.0;
        const bool heavy = s.noise > 0.5;
        if (method == IdentifyMethod::direct) {
          EXPECT_LT(r.error, clean ? 0.001 : heavy ? 0.15 : kDirectBound) << label(c);
        } else {
          EXPECT_LT(r.error, clean ? 0.08 : kIndirectBound) << label(c);
        }
      }
    }
  }
}

}  // namespace identify_matrix
}  // namespace vvt::ident
