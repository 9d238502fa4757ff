// vvtctl analyze (--model M.json | --num .. --den .. [--model-ts T]) --controller C.json
//                [--step 20] [--duration 3] [--band 1]
//                [--sampled [--ratio 4] [--quant 1] [--umin 0] [--umax 5] [--u0 2.5]]
// Prints stability, closed-loop poles, margins and step metrics as JSON. The linear analysis uses
// the controller's continuous part with a continuous model and its discrete part with a discrete
// model; --sampled adds the bench loop (5 ms executor, held and quantised measurement, limits).

#include <iostream>
#include <string>

#include "arguments.hpp"
#include "commands.hpp"
#include "vvt/api/controller_json.hpp"
#include "vvt/api/loop_report.hpp"
#include "vvtctl_model_input.hpp"

namespace vvtctl {

// Option checks stay here (usage errors, exit 2, in the original order); the report itself is
// api::loop_report, the same code path as the server's analyze job.
int analyze_command(Args args) {
  const ParsedArguments parsed(args,
                               {"model", "num", "den", "model-ts", "controller", "step", "duration",
                                "band", "ratio", "quant", "umin", "umax", "u0"},
                               {"sampled"});
  if (!parsed.positional().empty())
    throw UsageError("unexpected argument '" + parsed.positional()[0] + "'");
  const auto controller_path = parsed.value("controller");
  if (!controller_path) throw UsageError("--controller C.json is required");
  vvt::api::LoopReportOptions options;
  options.sampled = parsed.has("sampled");
  for (const char* opt : {"ratio", "quant", "umin", "umax", "u0"}) {
    if (!options.sampled && parsed.has(opt))
      throw UsageError(std::string("--") + opt + " needs --sampled");
  }
  options.step_deg = parsed.number("step").value_or(options.step_deg);
  if (options.step_deg == 0.0) throw UsageError("--step must be nonzero");
  options.duration_s = parsed.number("duration").value_or(options.duration_s);
  if (!(options.duration_s > 0.0)) throw UsageError("--duration must be positive");
  options.band_deg = parsed.number("band").value_or(options.band_deg);
  if (!(options.band_deg > 0.0)) throw UsageError("--band must be positive");

  const vvt::lti::StateSpace plant = read_model_input(parsed);
  vvt::control::Controller controller;
  try {
    controller = vvt::api::controller_from_json(read_json_file(*controller_path, "controller"),
                                                "controller");
  } catch (const vvt::api::JsonError& e) {
    throw std::runtime_error(*controller_path + ": " + e.what());
  }
  if (!plant.is_siso()) throw std::runtime_error("model must be SISO");

  if (options.sampled) {
    options.ratio = parsed.integer("ratio").value_or(options.ratio);
    options.quant_deg = parsed.number("quant").value_or(options.quant_deg);
    options.u0 = parsed.number("u0").value_or(options.u0);
    options.u_min = parsed.number("umin");
    options.u_max = parsed.number("umax");
    if (options.ratio < 1) throw UsageError("--ratio must be >= 1");
    if (options.quant_deg < 0.0) throw UsageError("--quant must be >= 0");
    if (!(options.u_min.value_or(controller.limits.u_min) <
          options.u_max.value_or(controller.limits.u_max)))
      throw UsageError("--umin must be below --umax");
  }
  std::cout << vvt::api::loop_report(plant, controller, options).dump(2) << "\n";
  return 0;
}

}  // namespace vvtctl
