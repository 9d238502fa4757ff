#pragma once
// The offline rendering of a campaign report (api/campaign.md): a self-contained HTML page (inline
// CSS and SVG, no scripts, nothing fetched), the report itself, and Table 3 as CSV and as text.
// The report comes from a server, so it is read defensively: a missing or malformed section is
// shown as "not available", a missing or non-finite number as "—".

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

namespace vvtctl {

// Writes report.html, report.json (pretty-printed), table3.csv into dir (created if missing).
// Throws std::runtime_error if the report is not a JSON object or a file cannot be written.
void write_campaign_report(const nlohmann::json& report, const std::filesystem::path& dir);

// Table 3 in the paper's layout (operating points down; advance and retard overshoot, settling,
// rise and effort across, PI next to OCC), fixed width for a terminal.
std::string table3_text(const nlohmann::json& report);

// The pieces write_campaign_report writes, for callers that want them in memory.
std::string campaign_report_html(const nlohmann::json& report);
std::string table3_csv(const nlohmann::json& report);

}  // namespace vvtctl
