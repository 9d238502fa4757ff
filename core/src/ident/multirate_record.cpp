#include "vvt/ident/multirate_record.hpp"

#include <cmath>
#include <string>

#include "vvt/error.hpp"

namespace vvt::ident {

void validate(const MultirateRecord& record) {
  if (!(record.input_period_s > 0.0) || !std::isfinite(record.input_period_s)) {
    throw DataError("input_period_s must be a positive number");
  }
  if (record.r.size() != record.u.size()) {
    throw DataError("r and u must have one value per tick (" + std::to_string(record.r.size()) +
                    " vs " + std::to_string(record.u.size()) + ")");
  }
  if (record.y.size() != record.y_time.size()) {
    throw DataError("y and y_time must have the same length");
  }
  for (Eigen::Index k = 0; k < record.r.size(); ++k) {
    if (!std::isfinite(record.r(k)) || !std::isfinite(record.u(k))) {
      throw DataError("non-finite r or u at tick " + std::to_string(k));
    }
  }
  const double t_end = static_cast<double>(record.r.size()) * record.input_period_s;
  for (Eigen::Index j = 0; j < record.y.size(); ++j) {
    if (!std::isfinite(record.y(j)) || !std::isfinite(record.y_time(j))) {
      throw DataError("non-finite measurement " + std::to_string(j));
    }
    if (record.y_time(j) < 0.0 || record.y_time(j) >= t_end) {
      throw DataError("measurement " + std::to_string(j) + " lies outside the record");
    }
    if (j > 0 && !(record.y_time(j) > record.y_time(j - 1))) {
      throw DataError("measurement times must increase (measurement " + std::to_string(j) + ")");
    }
  }
}

}  // namespace vvt::ident
