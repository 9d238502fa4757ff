#pragma once
// The optional "limits" member {u_min, u_max} (volts) of a request: controllers entered by hand
// and design jobs read it the same way, so both reject the same bad limits with the same error.

#include "json_input.hpp"
#include "vvt/control/controller.hpp"

namespace vvt::server {

// Absent: the bench default (control::Limits{}). Present: both bounds required, no other member,
// and control::validate's rule (finite, u_min < u_max), else 422 naming the field.
control::Limits read_limits(ObjectReader& in);

}  // namespace vvt::server
