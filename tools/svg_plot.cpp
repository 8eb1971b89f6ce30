#include "tools/svg_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>

namespace meshgrasp::tools {
namespace {

std::string Number(double value, int decimals = 1) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.*f", decimals, value);
  return text;
}

// Chart geometry shared by the plots: the SVG's size and the plot area inside its margins.
struct Frame {
  double width, height, left, right, top, bottom;
  double PlotWidth() const { return width - left - right; }
  double PlotHeight() const { return height - top - bottom; }
};

std::string Open(const Frame& f, const std::string& title) {
  return "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"plot\" width=\"" + Number(f.width, 0) +
         "\" height=\"" + Number(f.height, 0) + "\" viewBox=\"0 0 " + Number(f.width, 0) + " " +
         Number(f.height, 0) + "\" role=\"img\" aria-label=\"" + EscapeHtml(title) +
         "\"><rect width=\"100%\" height=\"100%\" fill=\"#fff\"/><text x=\"" +
         Number(f.width / 2, 0) + "\" y=\"18\" text-anchor=\"middle\" class=\"title\">" +
         EscapeHtml(title) + "</text>";
}

std::string Text(double x, double y, const std::string& text, const std::string& anchor,
                 const std::string& extra = "") {
  return "<text x=\"" + Number(x) + "\" y=\"" + Number(y) + "\" text-anchor=\"" + anchor + "\"" +
         extra + ">" + EscapeHtml(text) + "</text>";
}

std::string Line(double x1, double y1, double x2, double y2, const std::string& stroke,
                 double stroke_width = 1.0) {
  return "<line x1=\"" + Number(x1) + "\" y1=\"" + Number(y1) + "\" x2=\"" + Number(x2) +
         "\" y2=\"" + Number(y2) + "\" stroke=\"" + stroke + "\" stroke-width=\"" +
         Number(stroke_width) + "\"/>";
}

// The y axis from y_min to y_max with five grid lines; `y` maps a value to its pixel row.
template <typename Map>
std::string YAxis(const Frame& f, double y_min, double y_max, const std::string& label,
                  const Map& y, int decimals) {
  std::string svg;
  for (int k = 0; k <= 4; ++k) {
    const double value = y_min + (y_max - y_min) * k / 4.0;
    svg += Line(f.left, y(value), f.width - f.right, y(value), "#ddd");
    svg += Text(f.left - 6, y(value) + 4, Number(value, decimals), "end");
  }
  svg += Line(f.left, f.top, f.left, f.height - f.bottom, "#333");
  svg += Text(14, f.top + f.PlotHeight() / 2, label, "middle",
              " transform=\"rotate(-90 14 " + Number(f.top + f.PlotHeight() / 2) + ")\"");
  return svg;
}

std::string Legend(const Frame& f, const std::vector<SvgSeries>& series) {
  std::string svg;
  double x = f.left;
  for (const SvgSeries& s : series) {
    svg += "<rect x=\"" + Number(x) + "\" y=\"" + Number(f.height - 16) +
           "\" width=\"10\" height=\"10\" fill=\"" + s.color + "\"/>";
    svg += Text(x + 14, f.height - 7, s.name, "start");
    x += 24 + 7.0 * s.name.size();
  }
  return svg;
}

double Quantile(const std::vector<double>& sorted, double q) {
  const double position = q * (sorted.size() - 1);
  const size_t below = static_cast<size_t>(std::floor(position));
  const size_t above = std::min(below + 1, sorted.size() - 1);
  return sorted[below] + (position - below) * (sorted[above] - sorted[below]);
}

}  // namespace

std::string EscapeHtml(const std::string& text) {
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
      default:
        out += c;
    }
  }
  return out;
}

std::string SeriesColor(int k) {
  static const char* palette[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728",
                                  "#9467bd", "#8c564b", "#e377c2", "#7f7f7f"};
  return palette[k % 8];
}

std::string BoxPlotSvg(const std::string& title, const std::string& y_label, double y_min,
                       double y_max, const std::vector<std::string>& groups,
                       const std::vector<SvgSeries>& series,
                       const std::vector<std::vector<std::vector<double>>>& values) {
  const double group_width = std::max(90.0, 22.0 * series.size() + 20.0);
  const Frame f{70 + group_width * groups.size() + 20, 300, 60, 20, 30, 60};
  const auto y = [&](double v) {
    return f.top + f.PlotHeight() * (1.0 - (v - y_min) / (y_max - y_min));
  };
  std::string svg = Open(f, title) + YAxis(f, y_min, y_max, y_label, y, 2);
  const double box_width = (group_width - 20.0) / std::max<size_t>(1, series.size());
  for (size_t g = 0; g < groups.size(); ++g) {
    const double x0 = f.left + g * group_width + 10;
    svg += Text(x0 + (group_width - 20) / 2, f.height - f.bottom + 16, groups[g], "middle");
    for (size_t s = 0; s < series.size(); ++s) {
      if (g >= values.size() || s >= values[g].size() || values[g][s].empty()) continue;
      std::vector<double> sorted = values[g][s];
      std::sort(sorted.begin(), sorted.end());
      const double cx = x0 + (s + 0.5) * box_width;
      const double half = std::max(2.0, box_width * 0.35);
      const std::string& color = series[s].color;
      const double q1 = Quantile(sorted, 0.25), median = Quantile(sorted, 0.5),
                   q3 = Quantile(sorted, 0.75);
      svg += "<g class=\"box\"><title>" +
             EscapeHtml(groups[g] + " " + series[s].name + ": median " + Number(median, 2) +
                        ", n " + std::to_string(sorted.size())) +
             "</title>";
      svg += Line(cx, y(sorted.front()), cx, y(sorted.back()), color);
      svg += "<rect x=\"" + Number(cx - half) + "\" y=\"" + Number(y(q3)) + "\" width=\"" +
             Number(2 * half) + "\" height=\"" + Number(std::max(1.0, y(q1) - y(q3))) +
             "\" fill=\"" + color + "\" fill-opacity=\"0.25\" stroke=\"" + color + "\"/>";
      svg += Line(cx - half, y(median), cx + half, y(median), color, 2.0);
      for (const double v : sorted) {
        svg += "<circle cx=\"" + Number(cx) + "\" cy=\"" + Number(y(v)) + "\" r=\"1.8\" fill=\"" +
               color + "\"/>";
      }
      svg += "</g>";
    }
  }
  return svg + Legend(f, series) + "</svg>";
}

std::string RateByBinSvg(const std::string& title, const std::string& x_label,
                         const std::vector<double>& edges, const std::vector<int>& totals,
                         const std::vector<SvgSeries>& series,
                         const std::vector<std::vector<int>>& hits) {
  const int bins = static_cast<int>(totals.size());
  const Frame f{520, 300, 60, 20, 30, 74};
  const auto y = [&](double v) { return f.top + f.PlotHeight() * (1.0 - v); };
  const auto x = [&](int k) { return f.left + f.PlotWidth() * (k + 0.5) / std::max(1, bins); };
  std::string svg = Open(f, title) + YAxis(f, 0.0, 1.0, "success rate", y, 2);
  for (int k = 0; k < bins; ++k) {
    svg += Text(x(k), f.height - f.bottom + 15, Number(edges[k], 2) + "-" + Number(edges[k + 1], 2),
                "middle");
    svg += Text(x(k), f.height - f.bottom + 29, "n " + std::to_string(totals[k]), "middle",
                " class=\"muted\"");
  }
  svg += Text(f.left + f.PlotWidth() / 2, f.height - 26, x_label, "middle");
  for (size_t s = 0; s < series.size(); ++s) {
    std::string points;
    for (int k = 0; k < bins; ++k) {
      if (totals[k] == 0) continue;
      const double rate = static_cast<double>(hits[s][k]) / totals[k];
      points += Number(x(k)) + "," + Number(y(rate)) + " ";
      svg += "<circle cx=\"" + Number(x(k)) + "\" cy=\"" + Number(y(rate)) +
             "\" r=\"3.5\" fill=\"" + series[s].color + "\"><title>" +
             EscapeHtml(series[s].name + ": " + std::to_string(hits[s][k]) + " of " +
                        std::to_string(totals[k])) +
             "</title></circle>";
    }
    svg += "<polyline fill=\"none\" stroke=\"" + series[s].color +
           "\" stroke-width=\"1.5\" points=\"" + points + "\"/>";
  }
  return svg + Legend(f, series) + "</svg>";
}

std::string StackedBarSvg(const std::string& title, const std::string& unit,
                          const std::vector<std::pair<std::string, double>>& parts) {
  const Frame f{900, 140, 20, 20, 30, 40};
  double total = 0.0;
  for (const auto& part : parts) total += std::max(0.0, part.second);
  std::string svg = Open(f, title + " (total " + Number(total, 0) + " " + unit + ")");
  double x = f.left;
  int k = 0;
  for (const auto& [name, value] : parts) {
    const double width = total > 0 ? f.PlotWidth() * std::max(0.0, value) / total : 0.0;
    svg += "<rect x=\"" + Number(x) + "\" y=\"" + Number(f.top + 10) + "\" width=\"" +
           Number(width) + "\" height=\"36\" fill=\"" + SeriesColor(k) + "\"><title>" +
           EscapeHtml(name + ": " + Number(value) + " " + unit) + "</title></rect>";
    // A label inside the part where it fits, else on one of three rows below it in turn.
    if (width > 7.0 * name.size() + 8) {
      svg += Text(x + width / 2, f.top + 32, name, "middle", " fill=\"#fff\"");
    } else if (width > 2) {
      svg += Line(x + width / 2, f.top + 46, x + width / 2, f.top + 50 + 13 * (k % 3), "#999");
      svg += Text(x + width / 2, f.top + 60 + 13 * (k % 3), name, "middle", " class=\"muted\"");
    }
    x += width;
    ++k;
  }
  return svg + "</svg>";
}

}  // namespace meshgrasp::tools
