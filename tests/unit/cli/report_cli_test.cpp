// vvtctl report render / table, run as the real binary on the synthetic campaign report
// tests/data/campaign-report-example.json. Every expectation is derived from that fixture, so a
// change of the fixture changes what is checked, not whether the test passes.

#include "cli_runner.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include "test_paths.hpp"

// A named namespace: the cli tests are compiled as one unity batch, where every file's
// anonymous namespace is the same one.
namespace vvt::report_cli_test {

using namespace vvt::cli_testing;
using nlohmann::json;

const std::string kReportExample = std::string(VVT_TEST_DATA_DIR) + "/campaign-report-example.json";
const char* kDirections[] = {"advance", "retard"};
const char* kMetrics[] = {"overshoot_deg", "settling_s", "rise_s", "effort_vs"};
const char* kSides[] = {"pi", "occ"};
const char* kLineage[] = {"controller_id", "deployment_id", "experiment_id"};

json example_report() {
  std::ifstream in(kReportExample);
  return json::parse(in);
}

size_t occurrences(const std::string& text, const std::string& needle) {
  size_t n = 0;
  for (size_t at = text.find(needle); at != std::string::npos; at = text.find(needle, at + 1)) ++n;
  return n;
}

// The text of <section id="ID"> ... </section> (sections do not nest in the page).
std::string section(const std::string& html, const std::string& id) {
  const size_t begin = html.find("<section id=\"" + id + "\">");
  if (begin == std::string::npos) return "";
  return html.substr(begin, html.find("</section>", begin) - begin);
}

// What HTML-escaping must make of a string (written independently of the renderer's).
std::string html_escaped(const std::string& s) {
  std::string out;
  for (const char c : s) {
    if (c == '&')
      out += "&amp;";
    else if (c == '<')
      out += "&lt;";
    else if (c == '>')
      out += "&gt;";
    else if (c == '"')
      out += "&quot;";
    else if (c == '\'')
      out += "&#39;";
    else
      out += c;
  }
  return out;
}

// An RFC 4180 reader: quoted fields may hold commas, quotes ("") and line breaks.
std::vector<std::vector<std::string>> read_csv(const std::string& text) {
  std::vector<std::vector<std::string>> rows(1, std::vector<std::string>(1));
  bool quoted = false;
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quoted) {
      if (c == '"' && i + 1 < text.size() && text[i + 1] == '"') {
        rows.back().back() += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        rows.back().back() += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      rows.back().emplace_back();
    } else if (c == '\n') {
      rows.emplace_back(1);
    } else if (c != '\r') {
      rows.back().back() += c;
    }
  }
  if (rows.back().size() == 1 && rows.back()[0].empty()) rows.pop_back();  // the final newline
  return rows;
}

std::string id_text(const json& j) {
  return j.is_string() ? j.get<std::string>() : j.dump();
}

void expect_one_line_failure(const CliRun& r, const std::string& what) {
  EXPECT_NE(r.code, 0) << what;
  EXPECT_TRUE(r.out.empty()) << what << ": stdout was '" << r.out << "'";
  ASSERT_FALSE(r.err.empty()) << what;
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << what << ": stderr must be one line: " << r.err;
}

struct Rendered {
  CliRun run;
  std::string html, csv;
  json report_json;
};

Rendered render(const fs::path& input, const std::string& name) {
  const fs::path dir = temp_dir() / name;
  Rendered out;
  out.run = vvtctl("report render " + input.string() + " --out " + dir.string());
  if (out.run.code != 0) return out;
  out.html = slurp(dir / "report.html");
  out.csv = slurp(dir / "table3.csv");
  std::ifstream json_in(dir / "report.json");
  out.report_json = json::parse(json_in);
  return out;
}

TEST(ReportCli, RenderWritesOneSelfContainedPage) {
  const json report = example_report();
  const Rendered r = render(kReportExample, "full");
  ASSERT_EQ(r.run.code, 0) << r.run.err;
  EXPECT_EQ(r.run.out, (temp_dir() / "full" / "report.html").string() + "\n");
  EXPECT_EQ(r.report_json, report);  // report.json is the report as given
  ASSERT_FALSE(r.html.empty());
  for (const char* external : {"http://", "https://", "<script", "<link", "src=", "url("})
    EXPECT_EQ(r.html.find(external), std::string::npos) << external;
  EXPECT_NE(r.html.find("<style>"), std::string::npos);

  // One overlay and one effort plot per operating point and direction; a magnitude and a phase
  // plot for the family; a q and a Y plot for every design with an iteration history.
  const size_t points = report.at("table3").at("rows").size();
  EXPECT_GE(occurrences(section(r.html, "fig17"), "<svg"), 2 * points);
  EXPECT_GE(occurrences(section(r.html, "fig18"), "<svg"), 2 * points);
  EXPECT_EQ(occurrences(section(r.html, "fig13"), "<svg"), 2u);
  size_t iterated = 0;
  for (const auto& d : report.at("designs")) iterated += !d.at("iterations").empty();
  EXPECT_EQ(occurrences(section(r.html, "designs"), "<svg"), 2 * iterated);
  for (const char* id : {"fig17", "fig18", "fig13"}) {
    EXPECT_GE(occurrences(section(r.html, id), "<polyline"), 2u) << id;
    EXPECT_EQ(section(r.html, id).find("no data"), std::string::npos) << id;
  }
  // Every family model is a line of the Bode plots, the nominal one drawn thicker.
  for (const auto& m : report.at("family").at("models")) {
    EXPECT_NE(section(r.html, "fig13").find("model " + id_text(m.at("model_id"))),
              std::string::npos);
  }
  EXPECT_NE(section(r.html, "fig13").find("stroke-width=\"3\""), std::string::npos);
}

TEST(ReportCli, EscapesEveryStringAndShowsLineageAndFailures) {
  const json report = example_report();
  const Rendered r = render(kReportExample, "escaping");
  ASSERT_EQ(r.run.code, 0) << r.run.err;
  std::vector<std::string> raw = {report.at("campaign").at("name"), report.at("family").at("name")};
  size_t failing = 0;
  for (const auto& d : report.at("designs")) {
    for (const auto& [key, value] : d.at("params").items())
      if (value.is_string()) raw.push_back(value);
    for (const auto& m : d.at("validation").at("models")) {
      if (!m.at("reason").get<std::string>().empty()) raw.push_back(m.at("reason"));
      failing += !m.at("ok").get<bool>();
    }
  }
  size_t markup = 0;
  for (const std::string& s : raw) {
    if (s.find_first_of("<>&\"'") == std::string::npos) continue;
    ++markup;
    EXPECT_EQ(r.html.find(s), std::string::npos) << "raw: " << s;
    // Parameters are shown as JSON, where a quote is \" first.
    std::string as_json = json(s).dump();
    as_json = as_json.substr(1, as_json.size() - 2);
    EXPECT_TRUE(r.html.find(html_escaped(s)) != std::string::npos ||
                r.html.find(html_escaped(as_json)) != std::string::npos)
        << "escaped: " << html_escaped(s);
  }
  EXPECT_GE(markup, 3u) << "the fixture must hold strings with markup to test escaping";

  // Lineage: each Table 3 row names the experiment, deployment and controller of each side.
  const std::string table3 = section(r.html, "table3");
  for (const auto& row : report.at("table3").at("rows")) {
    for (const char* side : kSides) {
      for (const char* id : kLineage) {
        const std::string name = std::string(id).substr(0, std::string(id).find('_'));
        EXPECT_NE(table3.find(name + " " + id_text(row.at(side).at(id))), std::string::npos)
            << name << " " << row.at(side).at(id);
      }
    }
  }
  // A null metric is a "not available" cell, one per null in the fixture.
  size_t nulls = 0;
  for (const auto& row : report.at("table3").at("rows")) {
    for (const char* side : kSides) {
      for (const char* d : kDirections) {
        for (const char* m : kMetrics) nulls += row.at(side).at(d).at(m).is_null();
      }
    }
  }
  EXPECT_GE(nulls, 1u) << "the fixture must hold a null metric";
  EXPECT_EQ(occurrences(table3, "class=\"na\""), nulls);
  // A failing validation model is marked, and only those.
  EXPECT_GE(failing, 1u) << "the fixture must hold a failing validation model";
  EXPECT_EQ(occurrences(section(r.html, "designs"), "<tr class=\"fail\">"), failing);
}

TEST(ReportCli, Table3CsvHoldsTheReportsNumbersAndIds) {
  const json report = example_report();
  const Rendered r = render(kReportExample, "csv");
  ASSERT_EQ(r.run.code, 0) << r.run.err;
  const auto rows = read_csv(r.csv);
  const auto& expected = report.at("table3").at("rows");
  ASSERT_EQ(rows.size(), 1 + expected.size()) << r.csv;
  const auto& header = rows[0];
  ASSERT_EQ(header.size(), 2u + 2 * 4 * 2 + 1 + 2 * 3) << r.csv;
  EXPECT_EQ(header[0], "rpm");
  EXPECT_EQ(header[1], "oil_psi");
  for (size_t i = 0; i < expected.size(); ++i) {
    const auto& cells = rows[i + 1];
    const json& row = expected[i];
    ASSERT_EQ(cells.size(), header.size()) << "row " << i;
    EXPECT_EQ(std::stod(cells[0]), row.at("rpm").get<double>());
    EXPECT_EQ(std::stod(cells[1]), row.at("oil_psi").get<double>());
    size_t metrics = 0, ids = 0;
    for (size_t c = 2; c < header.size(); ++c) {
      const std::string& name = header[c];
      json value;
      for (const char* d : kDirections) {
        for (const char* m : kMetrics) {
          for (const char* s : kSides) {
            if (name == std::string(d) + "_" + m + "_" + s) {
              value = row.at(s).at(d).at(m);
              ++metrics;
            }
          }
        }
      }
      if (name == "bench_id") {
        value = row.at("bench_id");
        ++ids;
      }
      for (const char* s : kSides) {
        for (const char* id : kLineage) {
          if (name == std::string(s) + "_" + id) {
            value = row.at(s).at(id);
            ++ids;
          }
        }
      }
      if (value.is_null()) {
        EXPECT_EQ(cells[c], "") << name;
      } else {
        ASSERT_FALSE(cells[c].empty()) << name;
        EXPECT_EQ(std::stod(cells[c]), value.get<double>()) << name;  // exact: no rounding
      }
    }
    EXPECT_EQ(metrics, 16u) << "every metric column is named direction_metric_side";
    EXPECT_EQ(ids, 7u) << "bench and the ids of both sides";
  }
}

TEST(ReportCli, TableTextHasEachOperatingPointsRow) {
  const json report = example_report();
  const CliRun r = vvtctl("report table " + kReportExample);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;
  for (const auto& row : report.at("table3").at("rows")) {
    // The row's words: rpm, psi, then per direction (| separated) each metric's PI and OCC.
    std::vector<std::string> expected = {id_text(row.at("rpm")), id_text(row.at("oil_psi"))};
    for (const char* d : kDirections) {
      expected.push_back("|");
      for (const char* m : kMetrics) {
        for (const char* s : kSides) {
          const json& v = row.at(s).at(d).at(m);
          char buffer[32];
          std::snprintf(buffer, sizeof buffer, "%.*f", std::string(m) == "overshoot_deg" ? 1 : 2,
                        v.is_number() ? v.get<double>() : 0.0);
          expected.push_back(v.is_number() ? buffer : "—");
        }
      }
    }
    bool found = false;
    std::istringstream lines(r.out);
    for (std::string line; std::getline(lines, line);) {
      std::istringstream words(line);
      std::vector<std::string> got;
      for (std::string w; words >> w;) got.push_back(w);
      if (got.size() >= 2 && got[0] == expected[0] && got[1] == expected[1]) {
        EXPECT_EQ(got, expected) << line;
        found = true;
      }
    }
    EXPECT_TRUE(found) << "no line for " << expected[0] << " rpm / " << expected[1] << " psi in\n"
                       << r.out;
  }
}

TEST(ReportCli, MalformedInputFailsWithOneLine) {
  const fs::path not_json = write_file("report-not-json.json", "{\"campaign\": ");
  const fs::path array = write_file("report-array.json", "[{\"campaign\": {}}]");
  const fs::path good = kReportExample;
  const fs::path out = temp_dir() / "refused";
  expect_one_line_failure(vvtctl("report render " + not_json.string() + " --out " + out.string()),
                          "not JSON");
  expect_one_line_failure(vvtctl("report table " + not_json.string()), "table of not JSON");
  const CliRun a = vvtctl("report render " + array.string() + " --out " + out.string());
  expect_one_line_failure(a, "array");
  EXPECT_NE(a.err.find("object"), std::string::npos) << a.err;
  EXPECT_FALSE(fs::exists(out)) << "nothing is written for a refused report";
  expect_one_line_failure(vvtctl("report table " + array.string()), "table of an array");
  expect_one_line_failure(vvtctl("report table /nonexistent/report.json"), "missing file");
  expect_one_line_failure(vvtctl("report render " + good.string()), "render without --out");
  expect_one_line_failure(vvtctl("report table " + good.string() + " --out " + out.string()),
                          "table with --out");
  expect_one_line_failure(vvtctl("report draw " + good.string()), "unknown action");
  expect_one_line_failure(vvtctl("report"), "no arguments");
}

TEST(ReportCli, MissingOrOddSectionsStillRender) {
  // Only a campaign and two Table 3 rows, one of them a bare number and one with a string rpm
  // that needs CSV quoting; the other sections missing or of the wrong type.
  json sparse = {{"campaign", {{"id", 9}, {"name", "sparse"}}},
                 {"designs", "not a list"},
                 {"family", {{"id", 1}, {"models", {{{"model_id", 5}}}}}},
                 {"table3", {{"rows", {42, {{"rpm", "1,500 \"approx\""}, {"pi", nullptr}}}}}}};
  const fs::path path = write_file("report-sparse.json", sparse.dump());
  const Rendered r = render(path, "sparse");
  ASSERT_EQ(r.run.code, 0) << r.run.err;
  EXPECT_GE(occurrences(r.html, "not available"), 4u);  // steps x2, mode removal, designs
  EXPECT_NE(r.html.find("sparse"), std::string::npos);
  const auto rows = read_csv(r.csv);
  ASSERT_EQ(rows.size(), 3u) << r.csv;
  EXPECT_EQ(rows[2][0], "1,500 \"approx\"");
  EXPECT_EQ(rows[1].size(), rows[0].size());
  EXPECT_EQ(rows[2].size(), rows[0].size());

  const fs::path empty = write_file("report-empty.json", "{}");
  const Rendered e = render(empty, "empty");
  ASSERT_EQ(e.run.code, 0) << e.run.err;
  EXPECT_GE(occurrences(e.html, "not available"), 6u);  // every section
  EXPECT_EQ(read_csv(e.csv).size(), 1u);                // the header only
  const CliRun t = vvtctl("report table " + empty.string());
  ASSERT_EQ(t.code, 0) << t.err;
  EXPECT_NE(t.out.find("not available"), std::string::npos) << t.out;
}

}  // namespace vvt::report_cli_test
