#pragma once
// A small SVG line-plot writer for offline, self-contained reports: no scripts, no external
// assets, readable in grayscale (every series has its own dash pattern as well as its colour).
// It knows nothing about what it plots.

#include <string>
#include <string_view>
#include <vector>

namespace vvtctl::svg {

enum class Scale { linear, log10 };

struct Series {
  std::string label;
  std::vector<double> x, y;  // same length; a non-finite x or y (or x <= 0 on a log axis) breaks
                             // the line there
  int style = -1;            // index into the colour/dash palette; -1: the series' position
  bool emphasis = false;     // drawn thicker (e.g. the nominal model)
};

struct Plot {
  std::string title, x_label, y_label;
  Scale x_scale = Scale::linear;
  double width = 420, height = 240;  // pixels, the whole figure including axes and legend
  bool xmlns = false;  // inline <svg> in HTML needs no namespace; a standalone .svg file does
};

// One <svg> element. Axis ranges are the finite data's plus a small margin, with nice ticks inside;
// a plot without any finite point says so instead of drawing axes.
std::string line_plot(const Plot& plot, const std::vector<Series>& series);

// Tick values covering [lo, hi] in steps of 1, 2 or 5 × 10^k, about `target` of them. The first
// tick is <= lo and the last >= hi. lo < hi, both finite; otherwise {lo, hi} as given.
std::vector<double> nice_ticks(double lo, double hi, int target = 5);

// Ticks for a log axis covering [lo, hi], lo > 0: decades (every n-th over a wide range), with 2
// and 5 × 10^k over two decades or less, and ordinary nice ticks within one decade.
std::vector<double> log_ticks(double lo, double hi);

// Escapes & < > " ' for XML/HTML text and attribute values; drops control characters that XML
// does not allow.
std::string escape(std::string_view text);

}  // namespace vvtctl::svg
