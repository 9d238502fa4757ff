#pragma once
// One closed-loop experiment as the identification sees it: fast-rate reference and actuator
// command at every control tick, and the slow cam-phase measurements at their own instants.

#include <Eigen/Dense>

namespace vvt::ident {

struct MultirateRecord {
  double input_period_s = 0.005;  // T, the control tick
  Eigen::VectorXd r;              // reference (deg) at tick k, time k*T
  Eigen::VectorXd u;              // actuator command (V) at tick k
  Eigen::VectorXd y_time;         // measurement instants (s from the first tick), increasing
  Eigen::VectorXd y;              // measured cam phase (deg) at y_time
};

// Throws vvt::DataError naming the problem (sizes, non-finite values, times not increasing,
// measurements outside the record) if the record cannot be used.
void validate(const MultirateRecord& record);

}  // namespace vvt::ident
