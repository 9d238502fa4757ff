// vvtctl campaign: the paper's study against a running server and its connected benches; prints
// progress on stderr and Table 3 on stdout, and writes the report with --report DIR.

#include <ctime>
#include <iostream>
#include <sstream>

#include "campaign_report.hpp"
#include "campaign_runner.hpp"
#include "commands.hpp"
#include "online.hpp"
#include "usage.hpp"

namespace vvtctl {

using nlohmann::json;

namespace {

const std::string kCampaignUsage = synopsis("campaign");

std::string default_name() {
  const std::time_t now = std::time(nullptr);
  char buf[64];
  std::strftime(buf, sizeof buf, "paper campaign %Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
  return buf;
}

}  // namespace

int campaign_command(Args raw) {
  ParsedArguments args(
      raw, online_options({"name", "resume", "points", "benches", "hold", "timeout", "report"}),
      {"json"});
  if (!args.positional().empty()) throw UsageError("usage: " + kCampaignUsage);
  CampaignOptions options;
  options.name = args.value("name").value_or(default_name());
  if (auto id = args.integer("resume")) {
    if (*id <= 0) throw UsageError("--resume takes a campaign id");
    if (args.has("name") || args.has("points") || args.has("hold")) {
      throw UsageError("--resume keeps the campaign's own name, points and hold");
    }
    options.resume_id = *id;
  }
  if (auto p = args.value("points")) options.points = parse_points(*p);
  if (auto b = args.value("benches")) {
    std::stringstream in(*b);
    for (std::string item; std::getline(in, item, ',');) {
      const double id = parse_number(item, "--benches");
      if (id < 1 || id != static_cast<long long>(id)) throw UsageError("--benches takes ids");
      options.benches.push_back(static_cast<long long>(id));
    }
  }
  if (auto h = args.number("hold")) {
    if (*h < 1 || *h > 60) throw UsageError("--hold must be within 1..60 s");
    options.hold_s = *h;
  }
  if (auto t = args.number("timeout")) {
    if (*t <= 0) throw UsageError("--timeout must be positive");
    options.timeout_s = *t;
  }

  CampaignRunner runner([&args] { return connect(args); }, options, std::cerr);
  const long long id = runner.run();
  const json report = runner.report();
  if (auto dir = args.value("report")) {
    write_campaign_report(report, *dir);
    std::cerr << "report: " << *dir << "/report.html (and report.json, table3.csv)\n";
  }
  if (args.has("json")) {
    std::cout << report.dump(2) << "\n";
  } else {
    std::cout << "campaign " << id << "\n" << table3_text(report);
  }
  return 0;
}

}  // namespace vvtctl
