#pragma once
/// @file
/// Sample statistics of repeated runs: mean, standard deviation and the half-width of the 95 %
/// confidence interval of the mean (Student's t).

#include <vector>

namespace vantage::experiment {

struct SampleStats {
  int n = 0;
  double mean = 0.0;    ///< NaN when n = 0
  double stddev = 0.0;  ///< sample standard deviation (divides by n - 1); NaN when n < 2
  double ci95 = 0.0;    ///< t_{0.975, n-1} * stddev / sqrt(n); NaN when n < 2
};

/// Statistics of `values` (NaN entries are ignored).
SampleStats sampleStats(const std::vector<double>& values);

/// Cumulative distribution function of Student's t with `df` degrees of freedom (df > 0).
double studentTCdf(double t, double df);

/// The p-quantile of Student's t with `df` degrees of freedom, 0 < p < 1 (e.g. p = 0.975, df = 9: 2.2622).
double studentTQuantile(double p, double df);

}  // namespace vantage::experiment
