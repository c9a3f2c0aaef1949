#pragma once
/// @file
/// Sample statistics of repeated runs: mean, standard deviation and the half-width of the 95 %
/// confidence interval of the mean (Student's t).

#include <string>
#include <vector>

namespace vantage::experiment {

struct SampleStats {
  int n = 0;
  double mean = 0.0;    ///< NaN when n = 0
  double stddev = 0.0;  ///< sample standard deviation (divides by n - 1); NaN when n < 2
  double ci95 = 0.0;    ///< t_{0.975, n-1} * stddev / sqrt(n); NaN when n < 2
  double min = 0.0;     ///< NaN when n = 0
  double max = 0.0;     ///< NaN when n = 0
};

/// Runs per configuration from which a band is the 95 % confidence interval of the mean; below
/// it the band is the range of the runs (with 2 runs, t = 12.7 makes the interval meaningless).
inline constexpr int kMinRunsForInterval = 5;

/// The values a figure can physically take: [lo, hi], -inf / +inf where unbounded.
struct PhysicalRange {
  double lo;
  double hi;
};

/// The physical range of a per-scan figure of runs.csv: [0, 1] for coverages and fractions,
/// [0, inf) for lengths, times, volumes, counts, utilities and efficiencies (coverage never
/// drops: P_obj only grows), unbounded for figures it does not know.
PhysicalRange physicalRange(const std::string& figure);

/// The band drawn around a mean: lo <= mean <= hi.
struct Band {
  double lo;  ///< NaN when n = 0
  double hi;
  bool interval;  ///< true: the clipped 95 % interval of the mean (n >= kMinRunsForInterval); false: min-max
};

/// The band of `s` for a figure with `range`: the 95 % interval of the mean clipped to `range`
/// when n >= kMinRunsForInterval, else the runs' min and max (n = 1: the value itself).
Band bandOf(const SampleStats& s, const PhysicalRange& range);

/// Statistics of `values` (NaN entries are ignored).
SampleStats sampleStats(const std::vector<double>& values);

/// Cumulative distribution function of Student's t with `df` degrees of freedom (df > 0).
double studentTCdf(double t, double df);

/// The p-quantile of Student's t with `df` degrees of freedom, 0 < p < 1 (e.g. p = 0.975, df = 9: 2.2622).
double studentTQuantile(double p, double df);

}  // namespace vantage::experiment
