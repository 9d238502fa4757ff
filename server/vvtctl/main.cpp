// vvtctl: the command-line client of vvtlab. Offline verbs run core jobs on files.

#include <exception>
#include <iostream>
#include <string_view>
#include <vector>

#include "arguments.hpp"
#include "commands.hpp"
#include "usage.hpp"

namespace {

struct Verb {
  std::string_view name;
  int (*run)(vvtctl::Args);
  std::string_view summary;
};

constexpr Verb kVerbs[] = {
    {"identify", vvtctl::identify_command,
     "identify FILE.csv: closed-loop multirate q-Markov Cover"},
    {"design", vvtctl::design_command, "design --model M.json --variant V: OCC / PI controller"},
    {"analyze", vvtctl::analyze_command,
     "analyze --model M.json --controller C.json: loop analysis"},
    {"simulate", vvtctl::simulate_command, "simulate --plan P: run the simulated phaser bench"},
    {"report", vvtctl::report_command, "report render REPORT.json --out DIR | table REPORT.json"},
    {"health", vvtctl::health_command, "health: server status (online: --server URL --token T)"},
    {"benches", vvtctl::benches_command,
     "benches list|get|create|delete|stop|faults|operating-point"},
    {"experiments", vvtctl::experiments_command,
     "experiments list|get|import F.csv|export|delete|start"},
    {"models", vvtctl::models_command, "models list|get|create MODEL.json|delete"},
    {"families", vvtctl::families_command, "families list|get|create|add-model|nominal|bode|..."},
    {"controllers", vvtctl::controllers_command,
     "controllers list|get|create B.json|delete|deploy"},
    {"jobs", vvtctl::jobs_command, "jobs list|get|submit|wait|cancel|rerun"},
    {"tokens", vvtctl::tokens_command, "tokens list|get|create|revoke (admin)"},
    {"campaign", vvtctl::campaign_command,
     "campaign [--points all|RPM:PSI,...] [--report DIR] | --resume ID: the paper's study"},
    {"stream", vvtctl::stream_command,
     "stream --bench B [--experiment E] [--count N] [--duration S]: live ticks as JSON lines"},
};

void print_usage(std::ostream& out) {
  out << "usage: vvtctl <verb> [options]   (vvtctl <verb> --help for its options)\n\nverbs:\n";
  for (const auto& verb : kVerbs) out << "  " << verb.summary << "\n";
}

// `vvtctl VERB ... --help`: the verb's help on stdout, and nothing else is done.
bool asks_for_help(vvtctl::Args args) {
  for (const auto& a : args) {
    if (a == "--help" || a == "-h") return true;
  }
  return false;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string_view> args(argv + 1, argv + argc);
  if (args.empty() || args[0] == "--help" || args[0] == "-h" || args[0] == "help") {
    print_usage(args.empty() ? std::cerr : std::cout);
    return args.empty() ? 2 : 0;
  }
  for (const auto& verb : kVerbs) {
    if (verb.name != args[0]) continue;
    if (asks_for_help(vvtctl::Args(args).subspan(1))) {
      std::cout << vvtctl::verb_help(verb.name);
      if (vvtctl::is_online_verb(verb.name)) std::cout << vvtctl::online_options_help();
      return 0;
    }
    try {
      return verb.run(vvtctl::Args(args).subspan(1));
    } catch (const vvtctl::UsageError& e) {
      std::cerr << "vvtctl " << verb.name << ": " << e.what() << "\n";
      return 2;
    } catch (const std::exception& e) {
      std::cerr << "vvtctl " << verb.name << ": " << e.what() << "\n";
      return 1;
    }
  }
  std::cerr << "vvtctl: unknown verb '" << args[0] << "'\n";
  print_usage(std::cerr);
  return 2;
}
