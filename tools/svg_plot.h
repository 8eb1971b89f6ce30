#pragma once
// The report's plots as inline SVG, written by hand: three kinds of chart, each a few dozen
// lines, where a plotting library would bring a runtime (gnuplot, a browser's JavaScript) that a
// static page read from a CI artefact should not need.

#include <string>
#include <vector>

namespace meshgrasp::tools {

/// A series' legend name and its colour ("#1f77b4").
struct SvgSeries {
  std::string name;
  std::string color;
};

/// Box plots (median, quartiles, whiskers to the extremes, each value a dot) of values in
/// [y_min, y_max]: one group per `groups` entry, one box per series within it.
/// values[group][series] holds that box's values (may be empty: no box).
std::string BoxPlotSvg(const std::string& title, const std::string& y_label, double y_min,
                       double y_max, const std::vector<std::string>& groups,
                       const std::vector<SvgSeries>& series,
                       const std::vector<std::vector<std::vector<double>>>& values);

/// A success rate against a binned quantity: bin k spans [edges[k], edges[k + 1]); for each
/// series a line through the bins' rates (hits[s][k] of totals[k]), each point labelled in the
/// bottom axis with its count. Bins without trials are skipped.
std::string RateByBinSvg(const std::string& title, const std::string& x_label,
                         const std::vector<double>& edges, const std::vector<int>& totals,
                         const std::vector<SvgSeries>& series,
                         const std::vector<std::vector<int>>& hits);

/// One horizontal bar split into `parts` (name, value) in order, each labelled, with its total.
std::string StackedBarSvg(const std::string& title, const std::string& unit,
                          const std::vector<std::pair<std::string, double>>& parts);

/// A colour for series k (a fixed palette, repeated).
std::string SeriesColor(int k);

/// `text` with &, <, > and " escaped, for HTML, SVG and XML.
std::string EscapeHtml(const std::string& text);

}  // namespace meshgrasp::tools
