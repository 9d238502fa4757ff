// vvtctl identify FILE.csv [--method indirect|direct] [--markov Q] [--order N|auto] [--kp K]
//                          [--remove-mode-hz F] [--covariance markov|data] [--refine oe|none]
//                          [--uncertainty]
// Reads an experiment CSV (design.md §3), identifies the open-loop plant by the multirate q-Markov
// Cover and prints the identification JSON. Metadata kp / input_period_s apply when flags are
// absent.

#include <cmath>
#include <iostream>
#include <string>

#include "arguments.hpp"
#include "commands.hpp"
#include "vvt/api/experiment_csv.hpp"
#include "vvt/api/identification_json.hpp"
#include "vvt/error.hpp"
#include "vvt/ident/identify.hpp"

namespace vvtctl {

namespace {

bool all_finite(const nlohmann::json& j) {
  if (j.is_number_float()) return std::isfinite(j.get<double>());
  if (j.is_array() || j.is_object()) {
    for (const auto& item : j) {
      if (!all_finite(item)) return false;
    }
  }
  return true;
}

}  // namespace

int identify_command(Args args) {
  const ParsedArguments parsed(
      args, {"method", "markov", "order", "kp", "remove-mode-hz", "covariance", "refine"},
      {"uncertainty"});
  if (parsed.positional().size() != 1) {
    throw UsageError("expected one experiment CSV file (vvtctl identify FILE.csv [options])");
  }
  const std::string path = parsed.positional()[0];

  vvt::ident::IdentifyOptions options;
  if (auto method = parsed.value("method")) {
    if (*method != "indirect" && *method != "direct") {
      throw UsageError("--method must be indirect or direct, got '" + *method + "'");
    }
    options.method = vvt::ident::identify_method_from_string(*method);
  }
  if (auto c = parsed.value("covariance")) {
    if (*c != "markov" && *c != "data")
      throw UsageError("--covariance must be markov or data, got '" + *c + "'");
    options.covariance = vvt::ident::identify_covariance_from_string(*c);
  }
  if (auto q = parsed.integer("markov")) {
    if (*q < 0) throw UsageError("--markov must be >= 0 (0 = choose)");
    options.markov_count = *q;
  }
  if (auto order = parsed.value("order"); order && *order != "auto") {
    const auto n = parsed.integer("order");
    if (!n || *n < 1) throw UsageError("--order must be a positive integer or 'auto'");
    options.order = *n;
  }
  if (auto f = parsed.number("remove-mode-hz")) {
    if (!(*f > 0.0)) throw UsageError("--remove-mode-hz must be positive");
    options.remove_mode_hz = *f;
  }
  if (auto refine = parsed.value("refine")) {
    if (*refine != "oe" && *refine != "none")
      throw UsageError("--refine must be oe or none, got '" + *refine + "'");
    options.refine = vvt::ident::identify_refinement_from_string(*refine);
  }
  options.uncertainty = parsed.has("uncertainty");
  if (options.uncertainty && options.refine != vvt::ident::IdentifyRefinement::oe)
    throw UsageError("--uncertainty needs --refine oe (the band is the refinement's)");
  if (options.uncertainty && options.covariance == vvt::ident::IdentifyCovariance::data &&
      !options.remove_mode_hz)
    throw UsageError(
        "--uncertainty with --covariance data needs --remove-mode-hz (a refined plant)");

  vvt::api::ExperimentCsv csv;
  try {
    csv = vvt::api::read_experiment_csv_file(path);
  } catch (const vvt::api::CsvError& e) {
    std::cerr << "vvtctl identify: " << path << ": " << e.what() << "\n";
    return 1;
  }
  if (auto kp = parsed.number("kp")) {
    options.kp = *kp;
  } else if (csv.metadata.kp) {
    options.kp = *csv.metadata.kp;
  } else {
    std::cerr << "vvtctl identify: " << path
              << ": loop gain unknown: pass --kp or add a '# kp: <V/deg>' metadata line\n";
    return 1;
  }
  if (!(std::abs(options.kp) > 0.0)) throw UsageError("--kp must be nonzero");

  try {
    const vvt::ident::IdentificationResult result = vvt::ident::identify(csv.record, options);
    const nlohmann::json out = vvt::api::identification_to_json(result);
    if (!all_finite(out)) {
      std::cerr << "vvtctl identify: " << path << ": identification produced non-finite numbers\n";
      return 1;
    }
    std::cout << out.dump(2) << "\n";
    // The JSON carries them too; a person at a terminal should not have to dig for them.
    for (const auto& w : result.warnings) {
      std::cerr << "vvtctl identify: warning [" << vvt::ident::to_string(w.code)
                << "]: " << w.message << "\n";
    }
    return 0;
  } catch (const vvt::DataError& e) {
    std::cerr << "vvtctl identify: " << path << ": " << e.what() << "\n";
  } catch (const vvt::NumericalError& e) {
    std::cerr << "vvtctl identify: " << path << ": " << e.what() << "\n";
  } catch (const vvt::InvalidArgument& e) {
    std::cerr << "vvtctl identify: " << path << ": " << e.what() << "\n";
  }
  return 1;
}

}  // namespace vvtctl
