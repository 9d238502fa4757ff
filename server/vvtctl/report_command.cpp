// vvtctl report render REPORT.json --out DIR   writes report.html, report.json, table3.csv into DIR
//                                              and prints the path of report.html
// vvtctl report table REPORT.json              prints Table 3 as a fixed-width text table
// Offline: REPORT.json is a campaign report as GET /api/v1/campaigns/{id}/report answers it
// (api/campaign.md).

#include <filesystem>
#include <iostream>
#include <stdexcept>
#include <string>

#include "arguments.hpp"
#include "campaign_report.hpp"
#include "commands.hpp"
#include "usage.hpp"
#include "vvtctl_model_input.hpp"

namespace vvtctl {

int report_command(Args args) {
  static const std::string usage = "usage: " + synopsis("report");
  const ParsedArguments parsed(args, {"out"}, {});
  const auto& positional = parsed.positional();
  if (positional.size() != 2) throw UsageError(usage);
  const std::string& action = positional[0];
  if (action != "render" && action != "table")
    throw UsageError("unknown action '" + action + "'; " + usage);
  if ((action == "render") != parsed.has("out"))
    throw UsageError(action == "render" ? "render needs --out DIR" : "--out applies to render");

  const nlohmann::json report = read_json_file(positional[1], "report");
  if (!report.is_object()) {  // say which file, before anything is written
    throw std::runtime_error("report " + positional[1] +
                             ": a campaign report is a JSON object, not " + report.type_name());
  }
  if (action == "table") {
    std::cout << table3_text(report);
    return 0;
  }
  const std::filesystem::path dir = *parsed.value("out");
  write_campaign_report(report, dir);
  std::cout << (dir / "report.html").string() << "\n";
  return 0;
}

}  // namespace vvtctl
