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
  std::string estimator, why;
};

Outcome score(const Cell& c, const SyntheticExperiment& ex) {
  IdentifyOptions o;
  o.method = c.method;
  o.order = 2;
  Outcome out;
  try {
    const IdentificationResult r = identify(ex.record, o);
    out.identified = true;
    out.error = max_relative_error(r.open_loop_continuous, truth());
    out.estimator = r.fit.estimator;
  } catch (const DataError& e) {
    out.why = std::string("DataError: ") + e.what();
  } catch (const NumericalError& e) {
    out.why = std::string("NumericalError: ") + e.what();
  }
  return out;
}

TEST(IdentifyMatrix, EveryCellIsRightOrSaysWhy) {
  const Sensor paper{"q1n0.3", 1.0, 0.3};
  std::vector<Cell> cells;
  for (int ratio : {1, 2, 3, 4, 5, 6, 7, 8, 0}) {
    for (int periods : {1, 2, 3}) {
      for (bool lead : {false, true}) {
        for (OperatingPoint op :
             {OperatingPoint::zero, OperatingPoint::nominal14, OperatingPoint::offset_u0}) {
          for (IdentifyMethod m : {IdentifyMethod::indirect, IdentifyMethod::direct}) {
            cells.push_back({ratio, periods, lead, op, paper, m});
          }
        }
      }
    }
  }
  int wrong = 0, refused = 0;
  for (const Cell& c : cells) {
    const SyntheticExperiment ex = run(c, 7);
    const Outcome r = score(c, ex);
    if (r.identified) {
      std::printf("[matrix] %s  err %7.4f  %s\n", label(c).c_str(), r.error, r.estimator.c_str());
      if (r.error > 0.10) ++wrong;
    } else {
      std::printf("[matrix] %s  refused: %s\n", label(c).c_str(), r.why.c_str());
      ++refused;
    }
  }
  std::printf("[matrix] %zu cells, %d wrong, %d refused\n", cells.size(), wrong, refused);
  EXPECT_EQ(wrong, 0);
}

}  // namespace identify_matrix
}  // namespace vvt::ident
