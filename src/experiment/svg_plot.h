#pragma once
/// @file
/// A small SVG line-plot writer for the report: axes with round ticks, one line per series with
/// an optional band (e.g. the 95 % confidence interval), a legend. Presentation attributes only,
/// so the same text works inline in HTML and as a stand-alone .svg file.

#include <string>
#include <vector>

namespace vantage::experiment {

struct PlotSeries {
  std::string label;
  std::vector<double> x;
  std::vector<double> y;   ///< NaN: no point (the line breaks)
  std::vector<double> lo;  ///< band, same size as x or empty; NaN: no band there
  std::vector<double> hi;
  /// Per point, 1 where the band is the runs' min-max rather than a confidence interval (drawn
  /// with a dashed outline); empty: every band is an interval.
  std::vector<char> minmax;
};

struct PlotSpec {
  std::string name;  ///< id of the plot (file name without .svg)
  std::string title;
  std::string x_label;
  std::string y_label;
  std::vector<PlotSeries> series;
  bool y_from_zero = true;  ///< include 0 in the y range
  bool integer_x = true;    ///< x ticks at integers (scans)
};

/// Round tick positions covering [lo, hi] (about `target` of them, steps 1, 2, 2.5 or 5 times a power of
/// ten).
std::vector<double> niceTicks(double lo, double hi, int target = 5);

/// The plot as an <svg class="plot" ...> element (with the xmlns, so it also stands alone).
std::string renderPlot(const PlotSpec& plot, int width = 680, int height = 380);

/// Escapes &, <, >, " for HTML and SVG text.
std::string escapeXml(const std::string& s);

/// The colour of series i (a palette readable by colour-blind viewers).
std::string seriesColor(std::size_t i);

}  // namespace vantage::experiment
