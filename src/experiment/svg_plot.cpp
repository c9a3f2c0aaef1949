#include "vantage/experiment/svg_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

namespace vantage::experiment {
namespace {

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", v);
  return buf;
}

std::string tickLabel(double v, double step) {
  int decimals = 0;
  while (decimals < 6 &&
         std::abs(step * std::pow(10.0, decimals) - std::round(step * std::pow(10.0, decimals))) > 1e-9)
    ++decimals;
  if (std::abs(v) < step * 1e-9) v = 0.0;
  const double a = std::abs(v);
  char buf[48];
  if (a != 0.0 && (a >= 1e6 || a < 1e-4))
    std::snprintf(buf, sizeof buf, "%.2g", v);
  else
    std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

}  // namespace

std::string escapeXml(const std::string& s) {
  std::string out;
  for (char c : s) {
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

std::string seriesColor(std::size_t i) {
  static const char* kPalette[] = {"#0072b2", "#d55e00", "#009e73", "#cc79a7", "#e69f00",
                                   "#56b4e9", "#000000", "#999933", "#882255", "#44aa99"};
  return kPalette[i % (sizeof kPalette / sizeof *kPalette)];
}

std::vector<double> niceTicks(double lo, double hi, int target) {
  if (!(hi > lo)) {
    const double pad = lo == 0.0 ? 1.0 : std::abs(lo) * 0.1;
    lo -= pad;
    hi += pad;
  }
  const double raw = (hi - lo) / std::max(1, target);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  for (double m : {1.0, 2.0, 2.5, 5.0, 10.0})
    if (m * mag >= raw) {
      step = m * mag;
      break;
    }
  std::vector<double> ticks;
  const double first = std::floor(lo / step + 1e-9) * step;
  for (double t = first; t <= hi + step * 0.999; t += step) ticks.push_back(t);
  return ticks;
}

std::string renderPlot(const PlotSpec& plot, int width, int height) {
  const double left = 70, right = 190, top = 40, bottom = 52;
  const double pw = width - left - right, ph = height - top - bottom;

  double xmin = std::numeric_limits<double>::infinity(), xmax = -xmin, ymin = xmin, ymax = -xmin;
  for (const auto& s : plot.series)
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      if (std::isnan(s.y[i])) continue;
      xmin = std::min(xmin, s.x[i]);
      xmax = std::max(xmax, s.x[i]);
      double lo = s.y[i], hi = s.y[i];
      if (i < s.lo.size() && !std::isnan(s.lo[i])) lo = std::min(lo, s.lo[i]);
      if (i < s.hi.size() && !std::isnan(s.hi[i])) hi = std::max(hi, s.hi[i]);
      ymin = std::min(ymin, lo);
      ymax = std::max(ymax, hi);
    }
  if (!std::isfinite(xmin)) xmin = 0, xmax = 1, ymin = 0, ymax = 1;
  if (plot.y_from_zero) ymin = std::min(ymin, 0.0), ymax = std::max(ymax, 0.0);
  std::vector<double> yt = niceTicks(ymin, ymax, 5);
  std::vector<double> xt;
  if (plot.integer_x) {
    const double span = std::max(1.0, xmax - xmin);
    // Whole steps of 1, 2, 5, 10, ... with at most 12 ticks, so that scans fall on ticks.
    double step = 1.0;
    for (double mag = 1.0; span / step > 12.0; mag *= 10.0)
      for (double m : {1.0, 2.0, 5.0}) {
        step = m * mag;
        if (span / step <= 12.0) break;
      }
    for (double t = std::floor(xmin); t <= xmax + 1e-9; t += step) xt.push_back(t);
    if (xmax == xmin) xt = {xmin};
  } else {
    xt = niceTicks(xmin, xmax, 6);
  }
  const double y0 = yt.front(), y1 = yt.back();
  const double x0 = xt.size() > 1 ? std::min(xt.front(), xmin) : xmin - 0.5;
  const double x1 = xt.size() > 1 ? std::max(xt.back(), xmax) : xmax + 0.5;
  auto X = [&](double v) { return left + (v - x0) / (x1 - x0) * pw; };
  auto Y = [&](double v) { return top + ph - (v - y0) / (y1 - y0) * ph; };

  std::ostringstream o;
  o << "<svg class=\"plot\" id=\"svg-" << escapeXml(plot.name)
    << "\" xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"0 0 " << width << ' ' << height << "\" width=\""
    << width << "\" height=\"" << height
    << "\" font-family=\"Helvetica, Arial, sans-serif\" font-size=\"12\" role=\"img\">\n";
  o << "<title>" << escapeXml(plot.title) << "</title>\n";
  o << "<rect x=\"0\" y=\"0\" width=\"" << width << "\" height=\"" << height << "\" fill=\"#ffffff\"/>\n";
  o << "<text x=\"" << num(left + pw / 2)
    << "\" y=\"22\" text-anchor=\"middle\" font-size=\"14\" font-weight=\"bold\" fill=\"#222\">"
    << escapeXml(plot.title) << "</text>\n";
  // Grid and ticks.
  o << "<g class=\"grid\" stroke=\"#e3e3e3\" stroke-width=\"1\">\n";
  for (double t : yt)
    o << "<line x1=\"" << num(left) << "\" x2=\"" << num(left + pw) << "\" y1=\"" << num(Y(t)) << "\" y2=\""
      << num(Y(t)) << "\"/>\n";
  for (double t : xt)
    o << "<line x1=\"" << num(X(t)) << "\" x2=\"" << num(X(t)) << "\" y1=\"" << num(top) << "\" y2=\""
      << num(top + ph) << "\"/>\n";
  o << "</g>\n<g class=\"ticks\" fill=\"#444\">\n";
  const double ystep = yt.size() > 1 ? yt[1] - yt[0] : 1.0;
  for (double t : yt)
    o << "<text x=\"" << num(left - 6) << "\" y=\"" << num(Y(t) + 4) << "\" text-anchor=\"end\">"
      << tickLabel(t, ystep) << "</text>\n";
  for (double t : xt)
    o << "<text x=\"" << num(X(t)) << "\" y=\"" << num(top + ph + 16) << "\" text-anchor=\"middle\">"
      << tickLabel(t, 1.0) << "</text>\n";
  o << "</g>\n";
  o << "<rect x=\"" << num(left) << "\" y=\"" << num(top) << "\" width=\"" << num(pw) << "\" height=\""
    << num(ph) << "\" fill=\"none\" stroke=\"#888\"/>\n";
  o << "<text x=\"" << num(left + pw / 2) << "\" y=\"" << num(height - 12.0)
    << "\" text-anchor=\"middle\" fill=\"#222\">" << escapeXml(plot.x_label) << "</text>\n";
  o << "<text transform=\"translate(16 " << num(top + ph / 2)
    << ") rotate(-90)\" text-anchor=\"middle\" fill=\"#222\">" << escapeXml(plot.y_label) << "</text>\n";

  // Bands first, lines over them.
  for (std::size_t s = 0; s < plot.series.size(); ++s) {
    const auto& se = plot.series[s];
    if (se.lo.size() != se.x.size() || se.hi.size() != se.x.size()) continue;
    // One polygon per run of consecutive points with a band of the same kind.
    auto kind = [&](std::size_t k) { return k < se.minmax.size() && se.minmax[k] != 0; };
    std::size_t i = 0;
    while (i < se.x.size()) {
      while (i < se.x.size() && (std::isnan(se.lo[i]) || std::isnan(se.hi[i]))) ++i;
      std::size_t j = i;
      while (j < se.x.size() && !std::isnan(se.lo[j]) && !std::isnan(se.hi[j]) && kind(j) == kind(i)) ++j;
      if (j > i + 0) {
        std::ostringstream d;
        for (std::size_t k = i; k < j; ++k)
          d << (k == i ? "M" : "L") << num(X(se.x[k])) << ',' << num(Y(se.hi[k]));
        for (std::size_t k = j; k-- > i;) d << 'L' << num(X(se.x[k])) << ',' << num(Y(se.lo[k]));
        d << 'Z';
        const bool mm = kind(i);
        o << "<path class=\"band\" data-band=\"" << (mm ? "minmax" : "ci95") << "\" d=\"" << d.str()
          << "\" fill=\"" << seriesColor(s) << "\" fill-opacity=\"" << (mm ? "0.10" : "0.16") << "\" stroke=\""
          << seriesColor(s) << "\" stroke-opacity=\"" << (mm ? "0.6" : "0.25") << "\" stroke-width=\""
          << (mm ? "1" : "0.5") << "\"" << (mm ? " stroke-dasharray=\"4 3\"" : "") << "/>\n";
      }
      i = j;
    }
  }
  for (std::size_t s = 0; s < plot.series.size(); ++s) {
    const auto& se = plot.series[s];
    std::ostringstream d;
    bool pen = false;
    for (std::size_t k = 0; k < se.x.size(); ++k) {
      if (std::isnan(se.y[k])) {
        pen = false;
        continue;
      }
      d << (pen ? "L" : "M") << num(X(se.x[k])) << ',' << num(Y(se.y[k]));
      pen = true;
    }
    o << "<path class=\"line\" data-series=\"" << escapeXml(se.label) << "\" d=\"" << d.str()
      << "\" fill=\"none\" stroke=\"" << seriesColor(s)
      << "\" stroke-width=\"2\" stroke-linejoin=\"round\"/>\n";
    o << "<g fill=\"" << seriesColor(s) << "\">";
    for (std::size_t k = 0; k < se.x.size(); ++k)
      if (!std::isnan(se.y[k]))
        o << "<circle cx=\"" << num(X(se.x[k])) << "\" cy=\"" << num(Y(se.y[k])) << "\" r=\"2.5\"/>";
    o << "</g>\n";
  }
  // Legend.
  o << "<g class=\"legend\">\n";
  const double lx = left + pw + 16;
  for (std::size_t s = 0; s < plot.series.size(); ++s) {
    const double ly = top + 8 + 20.0 * s;
    o << "<rect x=\"" << num(lx) << "\" y=\"" << num(ly - 6) << "\" width=\"18\" height=\"12\" fill=\""
      << seriesColor(s) << "\" fill-opacity=\"0.16\"/><line x1=\"" << num(lx) << "\" x2=\"" << num(lx + 18)
      << "\" y1=\"" << num(ly) << "\" y2=\"" << num(ly) << "\" stroke=\"" << seriesColor(s)
      << "\" stroke-width=\"2\"/><text x=\"" << num(lx + 24) << "\" y=\"" << num(ly + 4)
      << "\" fill=\"#222\">" << escapeXml(plot.series[s].label) << "</text>\n";
  }
  o << "</g>\n</svg>\n";
  return o.str();
}

}  // namespace vantage::experiment
