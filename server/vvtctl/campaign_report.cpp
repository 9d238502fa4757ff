#include "campaign_report.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <optional>
#include <stdexcept>
#include <string_view>
#include <vector>

#include "svg_plot.hpp"

// A named namespace, not an anonymous one: vvtctl is compiled in unity batches, where every
// file's anonymous namespace is the same one.
namespace vvtctl::campaign_report_detail {

using nlohmann::json;

const std::string kDash = "—";  // a number that does not exist, or is not a finite number

// --- Defensive access: the report is input, so nothing here throws on a wrong shape. ---

const json& null_json() {
  static const json null;
  return null;
}

const json& get(const json& j, const char* key) {
  if (!j.is_object()) return null_json();
  const auto it = j.find(key);
  return it == j.end() ? null_json() : *it;
}

// The array under key, or an empty one.
const json& list(const json& j, const char* key) {
  static const json empty = json::array();
  const json& v = get(j, key);
  return v.is_array() ? v : empty;
}

std::optional<double> number(const json& j) {
  if (!j.is_number()) return std::nullopt;
  const double v = j.get<double>();
  return std::isfinite(v) ? std::optional(v) : std::nullopt;
}

// Numbers of a JSON array, NaN where an element is not a finite number (a gap in a plot).
std::vector<double> numbers(const json& j) {
  std::vector<double> out;
  if (!j.is_array()) return out;
  out.reserve(j.size());
  for (const auto& v : j) out.push_back(number(v).value_or(std::nan("")));
  return out;
}

// The shortest text that reads back as the same double (CSV keeps full precision).
std::string exact(double v) {
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, v);
  return std::string(buffer, result.ptr);
}

// An id or a plain value as text: integers as such, other numbers exactly, strings as given;
// "" for anything else. Not escaped.
std::string plain(const json& j) {
  if (j.is_number_integer()) return j.dump();
  if (j.is_string()) return j.get<std::string>();
  if (j.is_boolean()) return j.get<bool>() ? "true" : "false";
  if (const auto v = number(j)) return exact(*v);
  return "";
}

std::string fixed(const json& j, int decimals) {
  const auto v = number(j);
  if (!v) return kDash;
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, std::abs(*v) < 1e9 ? "%.*f" : "%.*g", decimals, *v);
  return buffer;
}

// plain(), or "—" where there is nothing to show.
std::string shown(const json& j) {
  const std::string s = plain(j);
  return s.empty() ? kDash : s;
}

std::string esc(std::string_view s) {
  return svg::escape(s);
}
std::string esc_plain(const json& j) {
  return esc(shown(j));
}

std::string yes_no(const json& j) {
  if (!j.is_boolean()) return kDash;
  return j.get<bool>() ? "yes" : "no";
}

// --- Table 3 ---

struct Metric {
  const char* key;
  const char* title;
  const char* unit;
  int decimals;
};
constexpr Metric kMetrics[] = {{"overshoot_deg", "overshoot", "deg", 1},
                               {"settling_s", "settling", "s", 2},
                               {"rise_s", "rise", "s", 2},
                               {"effort_vs", "effort", "V s", 2}};
struct Direction {
  const char* key;
  const char* title;
};
constexpr Direction kDirections[] = {{"advance", "advance (0 → 20 deg)"},
                                     {"retard", "retard (20 → 0 deg)"}};
struct Side {
  const char* key;
  const char* title;
};
constexpr Side kSides[] = {{"pi", "PI"}, {"occ", "OCC"}};
constexpr const char* kLineageIds[] = {"controller_id", "deployment_id", "experiment_id"};

const json& table3_rows(const json& report) {
  return list(get(report, "table3"), "rows");
}

std::string operating_point(const json& row) {
  return shown(get(row, "rpm")) + " rpm / " + shown(get(row, "oil_psi")) + " psi";
}

// "controller 21, deployment 5, experiment 33, bench 2": where a Table 3 cell came from.
std::string lineage(const json& row, const json& side) {
  std::string out;
  for (const char* id : kLineageIds) {
    const std::string name(id, std::string_view(id).find('_'));
    out += name + " " + shown(get(side, id)) + ", ";
  }
  return out + "bench " + shown(get(row, "bench_id"));
}

// Terminal columns of UTF-8 text ("—" and "→" are one column, three bytes).
size_t columns(const std::string& s) {
  size_t n = 0;
  for (const char c : s) n += (static_cast<unsigned char>(c) & 0xC0) != 0x80;
  return n;
}
std::string pad(const std::string& s, size_t width, bool right) {
  if (columns(s) >= width) return s;
  const std::string fill(width - columns(s), ' ');
  return right ? fill + s : s + fill;
}
std::string centre(const std::string& s, size_t width) {
  return pad(pad(s, (width + columns(s)) / 2, true), width, false);
}

// --- CSV (RFC 4180) ---

std::string csv_cell(const json& j) {
  const std::string s = plain(j);
  if (s.find_first_of(",\"\r\n") == std::string::npos) return s;
  std::string out = "\"";
  for (const char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

// --- HTML pieces ---

constexpr const char* kStyle = R"css(
body{font:14px/1.45 system-ui,sans-serif;color:#222;margin:0 auto;max-width:1200px;padding:0 16px 48px}
h1{font-size:22px;margin:20px 0 4px}h2{font-size:18px;margin:32px 0 8px;border-bottom:1px solid #ccc}
h3{font-size:15px;margin:20px 0 6px}
dl.meta{display:grid;grid-template-columns:max-content 1fr;gap:2px 12px;margin:8px 0}
dl.meta dt{color:#555}dl.meta dd{margin:0}
table{border-collapse:collapse;margin:6px 0 12px;font-variant-numeric:tabular-nums}
th,td{border:1px solid #bbb;padding:2px 7px;text-align:right}th{background:#f0f0f0}
td.text,th.text{text-align:left}td.na{color:#888}
tr.fail td{background:#fbe3e1}tr.fail td.verdict{font-weight:bold}p.failure{color:#a02a1e}
.plots{display:flex;flex-wrap:wrap;gap:8px}figure{margin:8px 0 16px}
figcaption{font-size:12px;color:#444}p.na{color:#888;font-style:italic}
code{font-size:12px;background:#f4f4f4;padding:1px 4px;overflow-wrap:anywhere}nav a{margin-right:12px}
)css";

const std::string kNotAvailable = "<p class=\"na\">not available</p>\n";

std::string th(const std::string& text, const char* attributes = "") {
  return std::string("<th") + attributes + ">" + text + "</th>";
}
std::string td(const std::string& text, const std::string& cls = "",
               const std::string& title = "") {
  std::string out = "<td";
  if (!cls.empty()) out += " class=\"" + cls + "\"";
  if (!title.empty()) out += " title=\"" + esc(title) + "\"";
  return out + ">" + text + "</td>";
}
std::string num_td(const json& j, int decimals, const std::string& title = "") {
  const std::string v = fixed(j, decimals);
  return td(v, v == kDash ? "na" : "", title);
}

std::string html_table3(const json& report) {
  const json& t3 = get(report, "table3");
  const json& rows = table3_rows(report);
  if (rows.empty()) return kNotAvailable;
  std::string out = "<p>Settling into ± " + esc(fixed(get(t3, "settling_band_deg"), 2)) +
                    " deg; effort ∫|u − u<sub>before</sub>| dt over " +
                    esc(fixed(get(t3, "effort_window_s"), 2)) +
                    " s after the step. Hover a cell for its ids; — : the metric does not exist "
                    "(not settled, or 90 % never reached).</p>\n<table>\n<thead><tr>" +
                    th("operating point", " rowspan=\"3\" class=\"text\"");
  for (const auto& d : kDirections) out += th(d.title, " colspan=\"8\"");
  out += "</tr>\n<tr>";
  for (size_t d = 0; d < std::size(kDirections); ++d) {
    for (const auto& m : kMetrics) out += th(std::string(m.title) + " " + m.unit, " colspan=\"2\"");
  }
  out += "</tr>\n<tr>";
  for (size_t i = 0; i < std::size(kDirections) * std::size(kMetrics); ++i) {
    for (const auto& s : kSides) out += th(s.title);
  }
  out += "</tr></thead>\n<tbody>\n";
  for (const auto& row : rows) {
    out += "<tr>" + td(esc(operating_point(row)), "text");
    for (const auto& d : kDirections) {
      for (const auto& m : kMetrics) {
        for (const auto& s : kSides) {
          const json& side = get(row, s.key);
          const json& step = get(side, d.key);
          std::string title = std::string(s.title) + " " + d.key + " " + m.key + " = " +
                              (number(get(step, m.key)) ? exact(*number(get(step, m.key))) : "—") +
                              " (" + lineage(row, side) + ")";
          if (get(step, "settled").is_boolean() && !get(step, "settled").get<bool>())
            title += "; not settled";
          out += num_td(get(step, m.key), m.decimals, title);
        }
      }
    }
    out += "</tr>\n";
  }
  out += "</tbody></table>\n<h3>Lineage of each row</h3>\n<table><thead><tr>" +
         th("operating point", " class=\"text\"") + th("bench");
  for (const auto& s : kSides) {
    for (const char* id : kLineageIds)
      out += th(std::string(s.title) + " " + std::string(id, std::string_view(id).find('_')));
  }
  out += "</tr></thead>\n<tbody>\n";
  for (const auto& row : rows) {
    out += "<tr>" + td(esc(operating_point(row)), "text") + td(esc_plain(get(row, "bench_id")));
    for (const auto& s : kSides) {
      for (const char* id : kLineageIds) out += td(esc_plain(get(get(row, s.key), id)));
    }
    out += "</tr>\n";
  }
  return out + "</tbody></table>\n";
}

// --- Step records (Fig. 17, Fig. 18) ---

struct OperatingPoint {
  std::string rpm, psi;
  bool operator==(const OperatingPoint&) const = default;
};

OperatingPoint point_of(const json& j) {
  return {shown(get(j, "rpm")), shown(get(j, "oil_psi"))};
}

// The operating points in Table 3's order, then any that only the step records have.
std::vector<OperatingPoint> step_points(const json& report) {
  std::vector<OperatingPoint> out;
  auto add = [&](const json& j) {
    const OperatingPoint p = point_of(j);
    if (std::find(out.begin(), out.end(), p) == out.end()) out.push_back(p);
  };
  for (const auto& row : table3_rows(report)) add(row);
  for (const auto& step : list(report, "steps")) add(step);
  return out;
}

std::string label_title(const std::string& label) {
  if (label == "pi") return "PI";
  if (label == "occ") return "OCC";
  return label;
}
int label_style(const std::string& label) {
  if (label == "pi") return 0;
  if (label == "occ") return 1;
  return 2;
}

// The part of one signal around a step, with time measured from the step.
svg::Series windowed(const std::string& label, const json& t_s, const json& v, double from,
                     double to, double offset) {
  svg::Series s;
  s.label = label;
  const std::vector<double> t = numbers(t_s), y = numbers(v);
  for (size_t i = 0; i < std::min(t.size(), y.size()); ++i) {
    if (std::isnan(t[i])) {
      s.x.push_back(t[i]);
      s.y.push_back(t[i]);
    } else if (t[i] >= from && t[i] < to) {
      s.x.push_back(t[i] - offset);
      s.y.push_back(y[i]);
    }
  }
  return s;
}

// The window of a step: from 0.5 s before it for as long as the plan holds a step (the time
// between advance and retard), or 4 s when that is unknown.
struct Window {
  double at, from, to;
};
std::optional<Window> step_window(const json& step, const char* direction) {
  const auto advance = number(get(step, "advance_at_s"));
  const auto retard = number(get(step, "retard_at_s"));
  const auto at = std::string_view(direction) == "advance" ? advance : retard;
  if (!at) return std::nullopt;
  double length = 4.0;
  if (advance && retard && *retard != *advance) length = std::abs(*retard - *advance);
  return Window{*at, *at - 0.5, *at + length};
}

enum class Signal { output, command };

std::string step_figure(const json& report, const OperatingPoint& p, Signal signal) {
  std::string plots, caption;
  for (const auto& d : kDirections) {
    std::vector<svg::Series> series;
    bool have_reference = false;
    for (const auto& step : list(report, "steps")) {
      if (!(point_of(step) == p)) continue;
      const auto w = step_window(step, d.key);
      if (!w) continue;
      const std::string label = plain(get(step, "label"));
      const json& ticks = get(step, "ticks");
      if (signal == Signal::output) {
        if (!have_reference && get(ticks, "r_deg").is_array()) {
          svg::Series r =
              windowed("r", get(ticks, "t_s"), get(ticks, "r_deg"), w->from, w->to, w->at);
          r.style = 7;
          series.insert(series.begin(), std::move(r));
          have_reference = true;
        }
        const json& m = get(step, "measurements");
        series.push_back(windowed(label_title(label) + " y", get(m, "t_s"), get(m, "y_deg"),
                                  w->from, w->to, w->at));
      } else {
        series.push_back(windowed(label_title(label) + " u", get(ticks, "t_s"), get(ticks, "u_v"),
                                  w->from, w->to, w->at));
      }
      series.back().style = label_style(label);
    }
    svg::Plot plot;
    plot.title = p.rpm + " rpm / " + p.psi + " psi, " + d.title;
    plot.x_label = "time from the step, s";
    plot.y_label = signal == Signal::output ? "cam phase, deg" : "command u, V";
    plot.width = 400;
    plot.height = 230;
    plots += svg::line_plot(plot, series) + "\n";
  }
  for (const auto& step : list(report, "steps")) {
    if (point_of(step) == p)
      caption += "; " + label_title(plain(get(step, "label"))) + " experiment " +
                 shown(get(step, "experiment_id"));
  }
  return "<figure><div class=\"plots\">\n" + plots + "</div><figcaption>" +
         esc(p.rpm + " rpm / " + p.psi + " psi" + caption) + "</figcaption></figure>\n";
}

std::string html_steps(const json& report, Signal signal) {
  if (list(report, "steps").empty()) return kNotAvailable;
  std::string out;
  for (const auto& p : step_points(report)) out += step_figure(report, p, signal);
  return out;
}

// --- Family (Fig. 13) and mode removal ---

bool is_nominal(const json& family, const json& model) {
  if (get(model, "nominal").is_boolean()) return get(model, "nominal").get<bool>();
  const std::string nominal = plain(get(family, "nominal_model_id"));
  return !nominal.empty() && nominal == plain(get(model, "model_id"));
}

std::string coefficients(const json& j) {
  if (!j.is_array()) return kDash;
  std::string out;
  for (const auto& v : j)
    out += (out.empty() ? "" : ", ") + (number(v) ? exact(*number(v)) : kDash);
  return "[" + out + "]";
}

std::string html_family(const json& report) {
  const json& family = get(report, "family");
  const json& models = list(family, "models");
  if (!family.is_object()) return kNotAvailable;
  std::string out = "<p>Family " + esc_plain(get(family, "id")) + " “" +
                    esc(plain(get(family, "name"))) + "”, nominal model " +
                    esc_plain(get(family, "nominal_model_id")) + ".</p>\n";
  if (models.empty()) return out + kNotAvailable;
  std::vector<svg::Series> magnitude, phase;
  for (const auto& m : models) {
    const json& bode = get(m, "bode");
    svg::Series s;
    s.label = "model " + shown(get(m, "model_id")) + ", " + operating_point(m) +
              (is_nominal(family, m) ? ", nominal" : "");
    s.emphasis = is_nominal(family, m);
    s.x = numbers(get(bode, "f_hz"));
    s.y = numbers(get(bode, "mag_db"));
    magnitude.push_back(s);
    s.y = numbers(get(bode, "phase_deg"));
    phase.push_back(std::move(s));
  }
  svg::Plot plot;
  plot.x_scale = svg::Scale::log10;
  plot.x_label = "frequency, Hz";
  plot.width = 560;
  plot.height = 280;
  plot.title = "magnitude";
  plot.y_label = "magnitude, dB";
  out += "<figure><div class=\"plots\">\n" + svg::line_plot(plot, magnitude) + "\n";
  plot.title = "phase";
  plot.y_label = "phase, deg";
  out += svg::line_plot(plot, phase) +
         "\n</div><figcaption>Continuous models of the family; the nominal model is drawn "
         "thicker.</figcaption></figure>\n<table><thead><tr>" +
         th("model") + th("experiment") + th("rpm") + th("oil psi") + th("order") + th("nominal") +
         th("numerator", " class=\"text\"") + th("denominator", " class=\"text\"") +
         th("note", " class=\"text\"") + "</tr></thead>\n<tbody>\n";
  for (const auto& m : models) {
    const json& tf = get(m, "tf");
    out += "<tr>" + td(esc_plain(get(m, "model_id"))) + td(esc_plain(get(m, "experiment_id"))) +
           td(esc_plain(get(m, "rpm"))) + td(esc_plain(get(m, "oil_psi"))) +
           td(esc_plain(get(m, "order"))) + td(is_nominal(family, m) ? "yes" : "no") +
           td(esc(coefficients(get(tf, "num"))), "text") +
           td(esc(coefficients(get(tf, "den"))), "text") +
           td(esc(plain(get(m, "bode_error"))), "text") + "</tr>\n";
  }
  return out + "</tbody></table>\n";
}

std::string html_mode_removal(const json& report) {
  const json& rows = list(report, "mode_removal");
  if (rows.empty()) return kNotAvailable;
  std::string out = "<table><thead><tr>" + th("rpm") + th("oil psi") + th("model") +
                    th("experiment") + th("order") + th("removed mode, Hz") + th("rpm/120, Hz") +
                    th("residual resonance") + "</tr></thead>\n<tbody>\n";
  for (const auto& r : rows) {
    const auto rpm = number(get(r, "rpm"));
    out += "<tr>" + td(esc_plain(get(r, "rpm"))) + td(esc_plain(get(r, "oil_psi"))) +
           td(esc_plain(get(r, "model_id"))) + td(esc_plain(get(r, "experiment_id"))) +
           td(esc_plain(get(r, "order"))) + num_td(get(r, "removed_mode_hz"), 2) +
           num_td(rpm ? json(*rpm / 120.0) : json(), 2) + num_td(get(r, "residual_resonance"), 3) +
           "</tr>\n";
  }
  return out +
         "</tbody></table>\n<p>The engine-cycle frequency rpm/120 is shown for "
         "comparison with the removed mode.</p>\n";
}

// --- Designs ---

// The server's validation report names some fields differently from api/campaign.md ("id",
// "passed"); either is read.
const json& either(const json& j, const char* key, const char* alias) {
  const json& v = get(j, key);
  return v.is_null() ? get(j, alias) : v;
}

std::string html_validation(const json& design) {
  const json& v = get(design, "validation");
  if (!v.is_object()) return "<h4>Validation</h4>\n" + kNotAvailable;
  const json& ok = either(v, "ok", "passed");
  std::string out = "<h4>Validation on family " + esc_plain(get(v, "family_id")) + ": " +
                    (ok.is_boolean() ? (ok.get<bool>() ? "ok" : "FAILED") : kDash) + "</h4>\n";
  const json& minima = get(v, "minima");
  if (minima.is_object()) {
    out += "<p>Required: gain margin ≥ " + esc(fixed(get(minima, "gain_margin_db"), 1)) +
           " dB, phase margin ≥ " + esc(fixed(get(minima, "phase_margin_deg"), 1)) + " deg.</p>\n";
  }
  if (const std::string failure = plain(get(v, "failure")); !failure.empty())
    out += "<p class=\"failure\">" + esc(failure) + "</p>\n";
  const json& models = list(v, "models");
  if (models.empty()) return out + kNotAvailable;
  out += "<table><thead><tr>" + th("model") + th("ok") + th("stable") + th("spectral radius") +
         th("gain margin, dB") + th("phase margin, deg") + th("reason", " class=\"text\"") +
         "</tr></thead>\n<tbody>\n";
  for (const auto& m : models) {
    const json& model_ok = either(m, "ok", "passed");
    const bool failed = model_ok.is_boolean() && !model_ok.get<bool>();
    out += std::string(failed ? "<tr class=\"fail\">" : "<tr>") +
           td(esc_plain(either(m, "model_id", "id"))) + td(yes_no(model_ok), "verdict") +
           td(yes_no(get(m, "stable"))) + num_td(get(m, "spectral_radius"), 4) +
           num_td(get(m, "gain_margin_db"), 1) + num_td(get(m, "phase_margin_deg"), 1) +
           td(esc(plain(get(m, "reason"))), "text") + "</tr>\n";
  }
  return out + "</tbody></table>\n";
}

// The diagonal of a square JSON matrix (variances), NaN where an entry is missing.
std::vector<double> diagonal(const json& matrix) {
  std::vector<double> out;
  if (!matrix.is_array()) return out;
  for (size_t i = 0; i < matrix.size(); ++i) {
    const json& row = matrix[i];
    out.push_back(row.is_array() && i < row.size() ? number(row[i]).value_or(std::nan(""))
                                                   : std::nan(""));
  }
  return out;
}

// Six significant digits: enough to follow an iteration, without float noise.
std::string value_list(const std::vector<double>& values) {
  std::string out;
  for (const double v : values) {
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "%.6g", v);
    out += (out.empty() ? "" : ", ") + (std::isfinite(v) ? std::string(buffer) : kDash);
  }
  return out.empty() ? kDash : out;
}

// One series per component of a per-iteration vector (q_1, q_2, ... or y_11, y_22, ...).
std::vector<svg::Series> per_iteration(const std::vector<std::vector<double>>& rows,
                                       const std::string& name) {
  std::vector<svg::Series> out;
  for (size_t it = 0; it < rows.size(); ++it) {
    for (size_t k = 0; k < rows[it].size() && k < 8; ++k) {
      if (out.size() <= k) out.push_back({name + std::to_string(k + 1), {}, {}});
      out[k].x.push_back(static_cast<double>(it + 1));
      out[k].y.push_back(rows[it][k]);
    }
  }
  return out;
}

std::string html_iterations(const json& design) {
  const json& iterations = list(design, "iterations");
  if (iterations.empty()) {
    return "<h4>Iteration history</h4>\n" +
           std::string(plain(get(design, "label")) == "pi"
                           ? "<p class=\"na\">none (PI is not iterated)</p>\n"
                           : kNotAvailable);
  }
  std::vector<std::vector<double>> q, y;
  std::string rows;
  for (size_t i = 0; i < iterations.size(); ++i) {
    const json& it = iterations[i];
    q.push_back(get(it, "q").is_array()
                    ? numbers(get(it, "q"))
                    : std::vector<double>{number(get(it, "q")).value_or(std::nan(""))});
    y.push_back(diagonal(get(it, "y")));
    rows += "<tr>" + td(std::to_string(i + 1)) + td(esc(value_list(q.back())), "text") +
            td(esc(value_list(y.back())), "text") + "</tr>\n";
  }
  svg::Plot plot;
  plot.x_label = "iteration";
  plot.width = 360;
  plot.height = 210;
  plot.title = "weights q";
  plot.y_label = "q";
  std::string plots = svg::line_plot(plot, per_iteration(q, "q")) + "\n";
  std::vector<svg::Series> variance = per_iteration(y, "y");
  const json& ybar = get(get(design, "params"), "ybar");
  if (number(ybar) && !y.empty()) {  // the constraint the iteration approaches
    variance.push_back(
        {"Ybar", {1.0, static_cast<double>(y.size())}, {*number(ybar), *number(ybar)}});
    variance.back().style = 7;
  }
  plot.title = "output variance (diagonal of Y)";
  plot.y_label = "variance, deg²";
  plots += svg::line_plot(plot, variance) + "\n";
  // A long iteration (up to hundreds of LQG solves) stays folded; <details> needs no script.
  return "<h4>Iteration history</h4>\n<div class=\"plots\">\n" + plots + "</div>\n<details" +
         (iterations.size() <= 12 ? " open" : "") + "><summary>" +
         std::to_string(iterations.size()) + " iterations</summary>\n<table><thead><tr>" +
         th("iteration") + th("q", " class=\"text\"") + th("diag Y", " class=\"text\"") +
         "</tr></thead>\n<tbody>\n" + rows + "</tbody></table></details>\n";
}

std::string html_designs(const json& report) {
  const json& designs = list(report, "designs");
  if (designs.empty()) return kNotAvailable;
  std::string out;
  for (const auto& d : designs) {
    out +=
        "<article>\n<h3>" + esc_plain(get(d, "label")) +
        "</h3>\n<dl class=\"meta\"><dt>controller</dt><dd>" + esc_plain(get(d, "controller_id")) +
        "</dd><dt>model</dt><dd>" + esc_plain(get(d, "model_id")) + "</dd><dt>design job</dt><dd>" +
        esc_plain(get(d, "job_id")) + "</dd><dt>verdict</dt><dd>" + esc_plain(get(d, "verdict")) +
        "</dd><dt>inputs</dt><dd>" + esc_plain(get(d, "inputs")) + "</dd><dt>params</dt><dd>" +
        (get(d, "params").is_null()
             ? kDash
             : "<code>" +
                   esc(get(d, "params").dump(-1, ' ', false, json::error_handler_t::replace)) +
                   "</code>") +
        "</dd></dl>\n";
    out += html_validation(d) + html_iterations(d) + "</article>\n";
  }
  return out;
}

std::string html_header(const json& report) {
  const json& c = get(report, "campaign");
  const std::string name = plain(get(c, "name"));
  std::string out =
      "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
      "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
      "<title>Campaign " +
      esc_plain(get(c, "id")) + (name.empty() ? "" : ": " + esc(name)) + "</title>\n<style>" +
      kStyle + "</style>\n</head>\n<body>\n<header>\n<h1>Campaign " + esc_plain(get(c, "id")) +
      (name.empty() ? "" : ": " + esc(name)) + "</h1>\n";
  out += "<dl class=\"meta\"><dt>campaign</dt><dd>" + esc_plain(get(c, "id")) +
         "</dd><dt>name</dt><dd>" + (name.empty() ? kDash : esc(name)) +
         "</dd><dt>created</dt><dd>" + esc_plain(get(c, "created_at")) +
         "</dd><dt>report generated</dt><dd>" + esc_plain(get(report, "generated_at")) +
         "</dd><dt>compare job</dt><dd>" + esc_plain(get(report, "job_id")) + "</dd></dl>\n";
  return out +
         "<nav><a href=\"#table3\">Table 3</a><a href=\"#fig17\">Fig. 17</a>"
         "<a href=\"#fig18\">Fig. 18</a><a href=\"#fig13\">Fig. 13</a>"
         "<a href=\"#modes\">mode removal</a><a href=\"#designs\">designs</a></nav>\n"
         "</header>\n";
}

std::string section(const char* id, const std::string& heading, const std::string& body) {
  return std::string("<section id=\"") + id + "\">\n<h2>" + heading + "</h2>\n" + body +
         "</section>\n";
}

void require_object(const json& report) {
  if (!report.is_object())
    throw std::runtime_error(std::string("campaign report must be a JSON object, not ") +
                             report.type_name());
}

void write_file(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
  out.close();
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

std::string render_html(const json& report) {
  require_object(report);
  return html_header(report) +
         section("table3", "Table 3: step tests, PI vs OCC", html_table3(report)) +
         section("fig17", "Fig. 17: step responses, PI vs OCC",
                 html_steps(report, Signal::output)) +
         section("fig18", "Fig. 18: control effort, PI vs OCC",
                 html_steps(report, Signal::command)) +
         section("fig13", "Fig. 13: the model family", html_family(report)) +
         section("modes", "Engine-cycle mode removal", html_mode_removal(report)) +
         section("designs", "Designs", html_designs(report)) + "</body>\n</html>\n";
}

std::string render_csv(const json& report) {
  require_object(report);
  std::string out = "rpm,oil_psi";
  for (const auto& d : kDirections) {
    for (const auto& m : kMetrics) {
      for (const auto& s : kSides) out += std::string(",") + d.key + "_" + m.key + "_" + s.key;
    }
  }
  out += ",bench_id";
  for (const auto& s : kSides) {
    for (const char* id : kLineageIds) out += std::string(",") + s.key + "_" + id;
  }
  out += "\n";
  for (const auto& row : table3_rows(report)) {
    // Appended piece by piece: GCC 12 at -O3 warns (-Wstringop-overflow, a false positive) on
    // "," + std::string here.
    out += csv_cell(get(row, "rpm"));
    out += ',';
    out += csv_cell(get(row, "oil_psi"));
    for (const auto& d : kDirections) {
      for (const auto& m : kMetrics) {
        for (const auto& s : kSides) {
          const auto v = number(get(get(get(row, s.key), d.key), m.key));
          out += ',';
          if (v) out += exact(*v);
        }
      }
    }
    out += ',';
    out += csv_cell(get(row, "bench_id"));
    for (const auto& s : kSides) {
      for (const char* id : kLineageIds) {
        out += ',';
        out += csv_cell(get(get(row, s.key), id));
      }
    }
    out += "\n";
  }
  return out;
}

// No control characters from the report reach a terminal (no line breaks, no escape sequences).
std::string printable(std::string s) {
  for (char& c : s) {
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) c = '?';
  }
  return s;
}

std::string render_text(const json& report) {
  require_object(report);
  const auto& rows = table3_rows(report);
  if (rows.empty()) return "Table 3: not available\n";
  const auto& t3 = get(report, "table3");
  constexpr size_t kPoint = 12, kCell = 7, kPair = 2 * kCell, kBlock = 4 * kPair;
  std::string out = "Table 3: step tests, PI vs OCC. Overshoot in deg; settling (into ± " +
                    fixed(get(t3, "settling_band_deg"), 2) +
                    " deg) and 10-90 % rise in s;\neffort over " +
                    fixed(get(t3, "effort_window_s"), 2) + " s after the step in V s; " + kDash +
                    ": does not exist.\n";
  std::string head1 = pad("", kPoint, false), head2 = head1,
              head3 = pad("rpm", 6, true) + pad("psi", 6, true);
  for (const auto& d : kDirections) {
    head1 += " |" + centre(d.title, kBlock);
    head2 += " |";
    head3 += " |";
    for (const auto& m : kMetrics) {
      head2 += centre(m.title, kPair);
      for (const auto& s : kSides) head3 += pad(s.title, kCell, true);
    }
  }
  for (std::string* head : {&head1, &head2, &head3}) {
    head->erase(head->find_last_not_of(' ') + 1);
    out += *head + "\n";
  }
  for (const auto& row : rows) {
    std::string line = pad(printable(shown(get(row, "rpm"))), 6, true) +
                       pad(printable(shown(get(row, "oil_psi"))), 6, true);
    for (const auto& d : kDirections) {
      line += " |";
      for (const auto& m : kMetrics) {
        for (const auto& s : kSides) {
          const auto& v = get(get(get(row, s.key), d.key), m.key);
          line += pad(fixed(v, m.decimals), kCell, true);
        }
      }
    }
    out += line + "\n";
  }
  return out;
}

void write_all(const json& report, const std::filesystem::path& dir) {
  require_object(report);
  std::error_code error;
  std::filesystem::create_directories(dir, error);
  if (error) throw std::runtime_error("cannot create " + dir.string() + ": " + error.message());
  write_file(dir / "report.html", render_html(report));
  write_file(dir / "report.json",
             report.dump(2, ' ', false, json::error_handler_t::replace) + "\n");
  write_file(dir / "table3.csv", render_csv(report));
}

}  // namespace vvtctl::campaign_report_detail

namespace vvtctl {

void write_campaign_report(const nlohmann::json& report, const std::filesystem::path& dir) {
  campaign_report_detail::write_all(report, dir);
}
std::string table3_text(const nlohmann::json& report) {
  return campaign_report_detail::render_text(report);
}
std::string campaign_report_html(const nlohmann::json& report) {
  return campaign_report_detail::render_html(report);
}
std::string table3_csv(const nlohmann::json& report) {
  return campaign_report_detail::render_csv(report);
}

}  // namespace vvtctl
