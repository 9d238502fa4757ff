// vvtctl design: an OCC controller or the PI baseline as Controller JSON (design.md §3) on stdout;
// a one-line reason on stderr and nothing on stdout otherwise. Options: usage.cpp. The plant
// comes from the model in --domain (api::design_plant_from_json, the same rule as the REST job).

#include <fstream>
#include <iostream>
#include <sstream>
#include <string>

#include "arguments.hpp"
#include "commands.hpp"
#include "usage.hpp"
#include "vvt/api/controller_json.hpp"
#include "vvt/api/model_json.hpp"
#include "vvt/control/occ_design.hpp"
#include "vvt/control/pi_controller.hpp"
#include "vvt/error.hpp"
#include "vvt/lti/transfer_function.hpp"
#include "vvtctl_model_input.hpp"

namespace vvtctl {

int design_command(Args args) {
  const ParsedArguments parsed(
      args,
      {"model", "num", "den", "model-ts", "variant", "domain", "wp", "v", "r", "ybar", "q", "ts",
       "alpha", "update", "kp", "ki", "umin", "umax"},
      {});
  if (!parsed.positional().empty())
    throw UsageError("unexpected argument '" + parsed.positional()[0] + "'");
  const auto variant = parsed.value("variant");
  if (!variant) throw UsageError("--variant is required; usage: " + synopsis("design"));
  vvt::api::DesignDomain domain = vvt::api::DesignDomain::continuous;
  if (auto d = parsed.value("domain")) {
    try {
      domain = vvt::api::design_domain_from_string(*d);
    } catch (const vvt::InvalidArgument&) {
      throw UsageError("--domain must be continuous or discrete, got '" + *d + "'");
    }
  }
  const double ts = parsed.number("ts").value_or(0.005);
  if (!(ts > 0.0)) throw UsageError("--ts must be positive");
  vvt::control::Limits limits;
  limits.u_min = parsed.number("umin").value_or(0.0);
  limits.u_max = parsed.number("umax").value_or(5.0);
  if (!(limits.u_min < limits.u_max)) throw UsageError("--umin must be below --umax");

  vvt::control::Controller controller;
  if (*variant == "pi") {
    for (const char* bad : {"ybar", "q", "r", "alpha", "update", "domain"}) {
      if (parsed.has(bad))
        throw UsageError(std::string("--") + bad + " does not apply to --variant pi");
    }
    const auto kp = parsed.number("kp"), ki = parsed.number("ki");
    if (!kp || !ki) throw UsageError("--variant pi needs --kp and --ki");
    controller = vvt::control::pi_controller(*kp, *ki, ts, limits);
  } else {
    if (parsed.has("kp") || parsed.has("ki"))
      throw UsageError("--kp/--ki apply to --variant pi only");
    vvt::control::OccDesignSpec spec;
    spec.variant = vvt::control::occ_variant_from_string(*variant);
    spec.bench_ts = ts;
    spec.limits = limits;
    spec.wp = parsed.number("wp").value_or(1.0);
    spec.v = parsed.number("v").value_or(0.01);
    if (auto r = parsed.numbers("r"))
      spec.r = Eigen::Map<const Eigen::VectorXd>(r->data(), static_cast<Eigen::Index>(r->size()));
    if (parsed.has("ybar") == parsed.has("q"))
      throw UsageError("give exactly one of --ybar Y or --q Q");
    if (auto y = parsed.number("ybar")) spec.ybar = *y;
    if (auto q = parsed.number("q")) spec.q = *q;
    if (auto a = parsed.number("alpha")) spec.options.alpha = *a;
    if (auto s = parsed.value("update"))
      spec.options.update = vvt::control::occ_update_from_string(*s);
    const vvt::lti::StateSpace plant = read_model_input(parsed, domain);
    controller = vvt::control::design_occ_controller(plant, spec);
  }
  const nlohmann::json out = vvt::api::controller_to_json(controller);
  std::cout << out.dump(2) << "\n";
  return 0;
}

}  // namespace vvtctl
