#include "limits_input.hpp"

#include <string>

#include "problem.hpp"
#include "vvt/error.hpp"

namespace vvt::server {

control::Limits read_limits(ObjectReader& in) {
  control::Limits limits;
  const nlohmann::json* member = in.optional_object("limits");
  if (member == nullptr) return limits;
  const std::string field = in.field("limits");
  ObjectReader reader(*member, field);
  limits.u_min = reader.required_number("u_min");
  limits.u_max = reader.required_number("u_max");
  reader.done();
  try {
    control::validate(limits);
  } catch (const InvalidArgument& e) {
    throw unprocessable(field + ": " + e.what(), field);
  }
  return limits;
}

}  // namespace vvt::server
