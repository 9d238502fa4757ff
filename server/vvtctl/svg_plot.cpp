#include "svg_plot.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <tuple>
#include <utility>

namespace vvtctl::svg {

// Only this file uses vvtctl::svg, so its anonymous namespace stays its own in a unity batch.
namespace {

// The dashboard's palette (web/js/plot.js), so that the report and the dashboard agree.
constexpr std::array<const char*, 8> kColours = {"#1f5fbf", "#c0392b", "#1e8449", "#8e44ad",
                                                 "#b9770e", "#117a8b", "#6c3483", "#566573"};
constexpr std::array<const char*, 8> kDashes = {"",     "7 3",     "2 2", "9 3 2 3",
                                                "12 4", "4 2 1 2", "1 3", "14 3 3 3 3 3"};
constexpr double kCharWidth = 6.2;  // of the 11 px sans-serif font, for the legend layout
constexpr int kMaxTicks = 40;       // beyond this the step is below what doubles resolve

std::string px(double v) {
  if (!std::isfinite(v)) v = 0.0;
  v = std::clamp(v, -1e6, 1e6);  // pathological data must not give 300-digit coordinates
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.1f", v);
  return buffer;
}

// A tick label with as many decimals as the step needs (no "0.30000000000000004").
std::string tick_label(double v, double step, bool log_axis) {
  char buffer[32];
  if (std::abs(v) < std::abs(step) * 1e-9) v = 0.0;  // no "-0" or "2.7e-17"
  const double mag = std::abs(v);
  if (log_axis || mag >= 1e6 || (mag > 0 && mag < 1e-4) || !(step > 0) || !std::isfinite(step)) {
    std::snprintf(buffer, sizeof buffer, "%g", v);
  } else {
    const int decimals = std::clamp(static_cast<int>(-std::floor(std::log10(step) + 1e-9)), 0, 6);
    std::snprintf(buffer, sizeof buffer, "%.*f", decimals, v);
  }
  return buffer;
}

bool usable(double x, double y, bool log_x) {
  return std::isfinite(x) && std::isfinite(y) && (!log_x || x > 0.0);
}

struct Range {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  bool empty() const { return !(lo <= hi); }
  void add(double v) {
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
};

// A flat or tiny range gets some room, so that a constant signal still has an axis.
void widen(Range& r, bool log_axis) {
  const double scale = std::max(std::abs(r.lo), std::abs(r.hi));
  if (r.hi - r.lo > 1e-9 * scale && std::isfinite(r.hi - r.lo)) return;
  if (log_axis) {  // staying within the positive finite doubles
    r.lo = std::max(r.lo / 2.0, std::numeric_limits<double>::min());
    r.hi = std::min(r.hi * 2.0, std::numeric_limits<double>::max());
  } else {
    const double pad = 0.05 * scale > 1e-300 ? 0.05 * scale : 1.0;  // also when it underflows
    r.lo -= pad;
    r.hi += pad;
  }
}

struct Axis {
  std::vector<double> ticks;  // only those inside [lo, hi]
  double lo = 0, hi = 1;      // in axis units (log10 of the value on a log axis)
  double step = 1;            // between ticks, for the label precision
  bool log = false;
  double to_unit(double v) const { return log ? std::log10(v) : v; }
  // Halved so that a range spanning most of the doubles does not overflow.
  double fraction(double v) const { return (to_unit(v) / 2 - lo / 2) / (hi / 2 - lo / 2); }
};

// The data range plus 4 % on each side; nice ticks inside it.
Axis make_axis(Range r, bool log_axis) {
  widen(r, log_axis);
  Axis a;
  a.log = log_axis;
  a.lo = a.to_unit(r.lo);
  a.hi = a.to_unit(r.hi);
  const double pad = 0.08 * (a.hi / 2 - a.lo / 2);
  a.lo -= pad;
  a.hi += pad;
  const std::vector<double> all = log_axis ? log_ticks(r.lo, r.hi) : nice_ticks(r.lo, r.hi);
  if (all.size() > 1) a.step = all[1] - all[0];
  for (const double t : all) {
    if (log_axis && !(t > 0.0)) continue;
    const double f = a.fraction(t);
    if (f >= -1e-9 && f <= 1.0 + 1e-9) a.ticks.push_back(t);
  }
  return a;
}

struct LegendItem {
  double x, y;
  size_t series;
};

// Flows the legend entries into rows above the plot area; returns the rows' height.
double layout_legend(const std::vector<Series>& series, double left, double right, double top,
                     std::vector<LegendItem>& items) {
  double x = left, y = top;
  for (size_t i = 0; i < series.size(); ++i) {
    if (series[i].label.empty()) continue;
    const double w = 30.0 + kCharWidth * static_cast<double>(series[i].label.size());
    if (x > left && x + w > right) {
      x = left;
      y += 14.0;
    }
    items.push_back({x, y, i});
    x += w + 10.0;
  }
  return items.empty() ? 0.0 : y - top + 14.0;
}

std::string stroke_attributes(const Series& s, size_t position) {
  const size_t style = s.style >= 0 ? static_cast<size_t>(s.style) : position;
  const char* colour = kColours[style % kColours.size()];
  // Past the palette the dash moves on, so two series never share both colour and dash.
  const char* dash = kDashes[(style + style / kColours.size()) % kDashes.size()];
  std::string out = " fill=\"none\" stroke=\"" + std::string(colour) + "\" stroke-width=\"" +
                    (s.emphasis ? "3" : "1.5") + "\"";
  if (*dash) out += " stroke-dasharray=\"" + std::string(dash) + "\"";
  return out;
}

}  // namespace

std::string escape(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      case '\t':
      case '\n':
      case '\r':
        out += c;
        break;
      default:
        if (static_cast<unsigned char>(c) >= 0x20 && c != 0x7f) out += c;
    }
  }
  return out;
}

std::vector<double> nice_ticks(double lo, double hi, int target) {
  if (!(std::isfinite(lo) && std::isfinite(hi) && lo < hi) || !std::isfinite(hi - lo) || target < 1)
    return {lo, hi};
  const double raw = (hi - lo) / target;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = 10.0 * mag;
  for (const double m : {1.0, 2.0, 5.0}) {
    if (m * mag >= raw) {
      step = m * mag;
      break;
    }
  }
  const double first = std::floor(lo / step), last = std::ceil(hi / step);
  if (!(last - first <= kMaxTicks)) return {lo, hi};
  std::vector<double> ticks;
  for (int k = 0; k <= static_cast<int>(last - first); ++k) {
    const double v = (first + k) * step;
    if (!ticks.empty() && !(v > ticks.back())) return {lo, hi};  // step below the resolution
    ticks.push_back(v);
  }
  return ticks;
}

std::vector<double> log_ticks(double lo, double hi) {
  if (!(lo > 0.0 && hi > lo && std::isfinite(hi))) return {lo, hi};
  if (hi / lo < 10.0) {  // less than a decade: ordinary ticks read better
    std::vector<double> ticks;
    for (const double t : nice_ticks(lo, hi))
      if (t > 0.0) ticks.push_back(t);
    return ticks;
  }
  const double first = std::floor(std::log10(lo)), last = std::ceil(std::log10(hi));
  const int decades = static_cast<int>(last - first);
  std::vector<double> ticks;
  if (decades <= 2) {  // 1, 2, 5 × 10^k
    for (int k = 0; k <= decades; ++k) {
      for (const double m : {1.0, 2.0, 5.0}) {
        if (k < decades || m == 1.0) ticks.push_back(m * std::pow(10.0, first + k));
      }
    }
    return ticks;
  }
  const int every = std::max(1, (decades + 7) / 8);  // at most about 8 labels
  for (int k = 0; k <= decades; k += every) ticks.push_back(std::pow(10.0, first + k));
  if (ticks.back() < hi) ticks.push_back(std::pow(10.0, first + decades));
  return ticks;
}

std::string line_plot(const Plot& plot, const std::vector<Series>& series) {
  const bool log_x = plot.x_scale == Scale::log10;
  const double width = std::clamp(plot.width, 160.0, 4000.0);
  const double height = std::clamp(plot.height, 120.0, 4000.0);
  std::string out = "<svg";
  if (plot.xmlns) out += " xmlns=\"http://www.w3.org/2000/svg\"";
  out += " class=\"plot\" viewBox=\"0 0 " + px(width) + " " + px(height) + "\" width=\"" +
         px(width) + "\" height=\"" + px(height) + "\" role=\"img\" aria-label=\"" +
         escape(plot.title) + "\" font-family=\"sans-serif\" font-size=\"11\">\n<title>" +
         escape(plot.title) + "</title>\n";
  out += "<text x=\"" + px(width / 2) +
         "\" y=\"14\" text-anchor=\"middle\" font-size=\"12\" font-weight=\"bold\">" +
         escape(plot.title) + "</text>\n";

  Range xr, yr;
  for (const auto& s : series) {
    const size_t n = std::min(s.x.size(), s.y.size());
    for (size_t i = 0; i < n; ++i) {
      if (!usable(s.x[i], s.y[i], log_x)) continue;
      xr.add(s.x[i]);
      yr.add(s.y[i]);
    }
  }
  const double left = 58, right = width - 14, bottom = height - 34;
  std::vector<LegendItem> legend;
  const double top = 24 + layout_legend(series, left, right, 22, legend) + 6;
  if (xr.empty() || bottom - top < 20) {
    out += "<text x=\"" + px(width / 2) + "\" y=\"" + px(height / 2) +
           "\" text-anchor=\"middle\" fill=\"#666\">no data</text>\n</svg>";
    return out;
  }
  const Axis xa = make_axis(xr, log_x), ya = make_axis(yr, false);
  auto to_px = [&](double x, double y) {
    return std::pair{left + xa.fraction(x) * (right - left),
                     bottom - ya.fraction(y) * (bottom - top)};
  };

  // Legend: a short line in the series' stroke, then its label.
  for (const auto& item : legend) {
    const Series& s = series[item.series];
    out += "<line x1=\"" + px(item.x) + "\" y1=\"" + px(item.y + 4) + "\" x2=\"" + px(item.x + 24) +
           "\" y2=\"" + px(item.y + 4) + "\"" + stroke_attributes(s, item.series) + "/><text x=\"" +
           px(item.x + 28) + "\" y=\"" + px(item.y + 8) + "\">" + escape(s.label) + "</text>\n";
  }

  // Grid and tick labels.
  out += "<g stroke=\"#e4e4e4\" stroke-width=\"1\">\n";
  for (const double t : xa.ticks) {
    const double x = to_px(t, 0).first;
    if (x < left - 0.5 || x > right + 0.5) continue;
    out += "<line x1=\"" + px(x) + "\" y1=\"" + px(top) + "\" x2=\"" + px(x) + "\" y2=\"" +
           px(bottom) + "\"/>\n";
  }
  for (const double t : ya.ticks) {
    const double y = to_px(xr.lo, t).second;
    if (y < top - 0.5 || y > bottom + 0.5) continue;
    out += "<line x1=\"" + px(left) + "\" y1=\"" + px(y) + "\" x2=\"" + px(right) + "\" y2=\"" +
           px(y) + "\"/>\n";
  }
  out += "</g>\n<g fill=\"#222\">\n";
  for (const double t : xa.ticks) {
    const double x = to_px(t, 0).first;
    if (x < left - 0.5 || x > right + 0.5) continue;
    out += "<text x=\"" + px(x) + "\" y=\"" + px(bottom + 13) + "\" text-anchor=\"middle\">" +
           escape(tick_label(t, xa.step, log_x)) + "</text>\n";
  }
  for (const double t : ya.ticks) {
    const double y = to_px(xr.lo, t).second;
    if (y < top - 0.5 || y > bottom + 0.5) continue;
    out += "<text x=\"" + px(left - 4) + "\" y=\"" + px(y + 4) + "\" text-anchor=\"end\">" +
           escape(tick_label(t, ya.step, false)) + "</text>\n";
  }
  out += "</g>\n<rect x=\"" + px(left) + "\" y=\"" + px(top) + "\" width=\"" + px(right - left) +
         "\" height=\"" + px(bottom - top) + "\" fill=\"none\" stroke=\"#222\"/>\n";
  out += "<text x=\"" + px((left + right) / 2) + "\" y=\"" + px(height - 6) +
         "\" text-anchor=\"middle\">" + escape(plot.x_label) + "</text>\n";
  out += "<text transform=\"translate(14 " + px((top + bottom) / 2) +
         ") rotate(-90)\" text-anchor=\"middle\">" + escape(plot.y_label) + "</text>\n";

  // Series: emphasised ones last, so that they stay on top.
  std::vector<size_t> order(series.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_partition(order.begin(), order.end(), [&](size_t i) { return !series[i].emphasis; });
  for (const size_t index : order) {
    const Series& s = series[index];
    const std::string stroke = stroke_attributes(s, index);
    const size_t n = std::min(s.x.size(), s.y.size());
    std::string points;
    size_t count = 0;
    double last_x = 0, last_y = 0;
    auto flush = [&] {
      if (count == 1) {  // a lone point between gaps would be invisible as a line
        out +=
            "<circle cx=\"" + px(last_x) + "\" cy=\"" + px(last_y) + "\" r=\"2\"" + stroke + "/>\n";
      } else if (count > 1) {
        out += "<polyline points=\"" + points + "\"" + stroke + "/>\n";
      }
      points.clear();
      count = 0;
    };
    for (size_t i = 0; i < n; ++i) {
      if (!usable(s.x[i], s.y[i], log_x)) {
        flush();
        continue;
      }
      std::tie(last_x, last_y) = to_px(s.x[i], s.y[i]);
      if (count++) points += ' ';
      points += px(last_x) + "," + px(last_y);
    }
    flush();
  }
  out += "</svg>";
  return out;
}

}  // namespace vvtctl::svg
