#include "usage.hpp"

#include <utility>

namespace vvtctl {

namespace {

constexpr std::string_view kOnline =
    "\nonline options: --server URL (default $VVT_SERVER or http://127.0.0.1:8080) --token T "
    "(default $VVT_TOKEN)\n";

constexpr std::pair<std::string_view, std::string_view> kHelp[] = {
    {"identify",
     "identify FILE.csv [--method indirect|direct] [--markov Q] [--order N|auto] [--kp K]\n"
     "                  [--remove-mode-hz F] [--covariance markov|data] [--refine oe|none]\n"
     "                  [--uncertainty]\n"
     "Identifies the open-loop plant of a closed-loop experiment CSV by the multirate q-Markov\n"
     "Cover, refines it by closed-loop output error (--refine oe: the plant's continuous\n"
     "coefficients fitted to the measured phase of the bench loop simulated from r; none: the\n"
     "cover's model) and prints the identification JSON. --uncertainty adds the refined model's\n"
     "95 % frequency-response band and parameter covariance (\"uncertainty\"). The CSV's metadata\n"
     "give kp and the input period when the flags are absent. Defaults: --method direct, --order\n"
     "auto, --refine oe.\n"},
    {"design",
     "design (--model M.json | --num b0,b1,.. --den a0,a1,.. [--model-ts T])\n"
     "       --variant single|integrator|dual_input|pi [--domain continuous|discrete]\n"
     "       [--wp 1] [--v 0.01] [--r 1[,20]] (--ybar Y | --q Q) [--ts 0.005] [--alpha A]\n"
     "       [--update secant|fixed] [--umin 0] [--umax 5]   |   --variant pi --kp KP --ki KI\n"
     "Designs an OCC controller (the paper's Eq. 29-31 structures) or the PI baseline and prints\n"
     "its Controller JSON. --domain continuous (the default) designs on the model's continuous\n"
     "form (its \"continuous\" member, or its d2c) and discretises by Tustin at --ts: the paper's\n"
     "design, the one that works on the multirate bench. --domain discrete designs directly on a\n"
     "discrete model at its own period (a continuous model stays continuous).\n"},
    {"analyze",
     "analyze (--model M.json | --num .. --den .. [--model-ts T]) --controller C.json\n"
     "        [--step 20] [--duration 3] [--band 1]\n"
     "        [--sampled [--ratio 4] [--quant 1] [--umin 0] [--umax 5] [--u0 2.5]]\n"
     "Prints stability, closed-loop poles, margins and step metrics as JSON; --sampled adds the\n"
     "bench loop (5 ms executor, held and quantised measurement every --ratio ticks, limits).\n"},
    {"simulate",
     "simulate --plan prbs_id|step_test|open_loop --rpm R --oil-psi P [--oil-temp 90] [--seed S]\n"
     "         [--duration D] [--u0 V] [--initial-phase DEG] [plan options]\n"
     "  prbs_id:   [--kp 0.1] [--prbs-order 13] [--amplitude 12] [--nominal 14] [--periods 1]\n"
     "             [--prbs-hold 1] [--settle 2]\n"
     "  step_test: (--controller C.json | --pi KP,KI) [--steps 0,20,0] [--hold 3] [--settle 1]\n"
     "  open_loop: --volts V0,V1[,...] --switch-at T[,...]\n"
     "Runs the plan on the simulated phaser (accelerated time) and writes the experiment CSV to\n"
     "stdout.\n"},
    {"report",
     "report render REPORT.json --out DIR | report table REPORT.json\n"
     "render writes report.html, report.json and table3.csv into DIR and prints the path of\n"
     "report.html; table prints Table 3 as text. REPORT.json is a campaign report as\n"
     "GET /api/v1/campaigns/{id}/report answers it.\n"},
    {"health", "health\nPrints the server's health (database, jobs, agents).\n"},
    {"benches",
     "benches list | get ID | create --name N [--driver sim|udp|replay|real] [--description T]\n"
     "        | delete ID | stop ID | faults ID | operating-point ID --rpm R --oil-psi P\n"
     "        [--oil-temp T]\n"
     "list takes --limit and --offset.\n"},
    {"experiments",
     "experiments list [--bench-id B] [--kind import|prbs|step|open_loop]\n"
     "            [--status pending|running|complete|failed|stopped] [--rpm-min R] [--rpm-max R]\n"
     "            [--created-after DATE] [--created-before DATE] [--limit N] [--offset N]\n"
     "            | get ID | import FILE.csv [--name N] [--bench-id B] | export ID\n"
     "            [--format csv|json] | delete ID | start --bench B --plan JSON|FILE\n"},
    {"models",
     "models list [--family-id F] [--experiment-id E] | get ID\n"
     "       | create MODEL.json [--name N] [--kind open|closed] [--family-id F] | delete ID\n"},
    {"families",
     "families list | get ID | create --name N [--description D] | add-model ID --model M\n"
     "         | remove-model ID --model M | nominal ID --model M\n"
     "         | bode ID [--f-lo-hz F] [--f-hi-hz F] [--points N] | delete ID\n"},
    {"controllers",
     "controllers list [--model-id M] | get ID | create BODY.json | delete ID\n"
     "            | deploy ID --bench B [--family F]\n"
     "BODY.json is {\"transfer_function\":{...}}, {\"state_space\":{...}} or "
     "{\"controller\":{...}}\n"
     "(api/openapi.yaml). A deploy is validated on the family first and refused if it fails.\n"},
    {"jobs",
     "jobs list [--status S] [--kind K] | get ID | wait ID [--timeout 600] | cancel ID | rerun ID\n"
     "     | submit --kind identify|design|analyze|compare [--experiment E] [--model M]\n"
     "       [--controller C] [--family F] [--campaign C] [--name N] [--params JSON]\n"
     "       [--time-limit S] [--idempotency-key K] [--wait]\n"},
    {"tokens",
     "tokens list | get ID | create --name N --role viewer|operator|admin | revoke ID\n"
     "Admin only. A new token's secret is printed once.\n"},
    {"campaign",
     "campaign [--name N | --resume ID] [--points all|RPM:PSI,...] [--benches ID,...]\n"
     "         [--hold S] [--timeout S] [--report DIR] [--json]\n"
     "The paper's study against a running server and its connected benches: identification,\n"
     "designs, PI and OCC step tests at every operating point; prints progress on stderr and\n"
     "Table 3 on stdout, and writes the report with --report DIR.\n"},
    {"stream",
     "stream --bench B [--experiment E] [--count N] [--duration S]\n"
     "Follows a bench live over the stream WebSocket and prints one JSON object per control\n"
     "tick: {\"bench_id\",\"t\",\"r\",\"u\",\"y\"} (+ \"experiment_id\", \"k\" while "
     "recording).\n"},
};

constexpr std::string_view kOnlineVerbs[] = {"health",   "benches",     "experiments", "models",
                                             "families", "controllers", "jobs",        "tokens",
                                             "campaign", "stream"};

}  // namespace

std::string_view verb_help(std::string_view verb) {
  for (const auto& [name, text] : kHelp) {
    if (name == verb) return text;
  }
  return {};
}

std::string synopsis(std::string_view verb) {
  // The first line and its indented continuations, on one line.
  std::string_view rest = verb_help(verb);
  std::string out;
  bool first = true;
  while (!rest.empty()) {
    const std::size_t end = rest.find('\n');
    std::string_view line = rest.substr(0, end);
    rest = end == std::string_view::npos ? std::string_view() : rest.substr(end + 1);
    if (!first && (line.empty() || line.front() != ' ')) break;
    const std::size_t start = line.find_first_not_of(' ');
    if (start == std::string_view::npos) continue;
    if (!first) out += ' ';
    out += line.substr(start);
    first = false;
  }
  return out;
}

bool is_online_verb(std::string_view verb) {
  for (const auto& v : kOnlineVerbs) {
    if (v == verb) return true;
  }
  return false;
}

std::string_view online_options_help() {
  return kOnline;
}

}  // namespace vvtctl
