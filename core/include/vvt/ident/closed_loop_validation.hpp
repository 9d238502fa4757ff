#pragma once
// An identified plant validated against a closed-loop experiment (the paper's Figs. 11-12): the
// model is run in the experiment's own loop (the P controller of gain kp on the held measurement,
// the experiment's reference, its measurement instants) by the loop engine, and its output is
// compared with the measured one. The model is linear about an operating point: its loop starts
// at rest, driven by r - r_rest, with r_rest the reference the bench loop rested at before the
// record (the PRBS nominal; default r(0)), and the output operating point is fitted as the mean
// difference over the instants after `settle_s`. With a wrong r_rest the start differs by a
// transient that a long enough settle leaves out.

#include <optional>

#include <Eigen/Dense>

#include "vvt/ident/multirate_record.hpp"
#include "vvt/lti/state_space.hpp"

namespace vvt::ident {

struct ClosedLoopValidation {
  Eigen::VectorXd y_time;      // the measurement instants (s)
  Eigen::VectorXd r;           // the reference at each instant (deg; the tick it falls in)
  Eigen::VectorXd y_measured;  // deg
  Eigen::VectorXd y_model;     // deg: the model loop's output plus the fitted operating point
  double output_offset = 0.0;  // that operating point (deg)
  // ||y_measured - y_model|| / ||y_measured - mean(y_measured)|| over the instants after settle:
  // 0 is a perfect fit, 1 no better than the mean.
  double nrmse = 0.0;
  int compared = 0;  // instants after settle
};

// `plant` SISO; continuous (any measurement instants) or discrete at the record's period (on-grid
// instants only). Throws InvalidArgument (plant, kp, settle), DataError (a record that cannot be
// used, or fewer than 2 instants after settle).
ClosedLoopValidation validate_closed_loop(const lti::StateSpace& plant,
                                          const MultirateRecord& record, double kp,
                                          double settle_s = 0.0,
                                          std::optional<double> reference_at_rest = std::nullopt);

}  // namespace vvt::ident
