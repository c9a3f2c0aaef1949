#include "vantage/experiment/stats.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "vantage/core/error.h"

namespace vantage::experiment {
namespace {

/// Continued fraction of the regularised incomplete beta function I_x(a, b), evaluated with the
/// modified Lentz method; converges fast for x < (a + 1) / (a + b + 2).
double betaContinuedFraction(double a, double b, double x) {
  constexpr double kTiny = 1e-300;
  constexpr double kEps = 1e-15;
  double c = 1.0;
  double d = 1.0 - (a + b) * x / (a + 1.0);
  if (std::abs(d) < kTiny) d = kTiny;
  d = 1.0 / d;
  double f = d;
  for (int m = 1; m <= 500; ++m) {
    // Even step: d_{2m} = m (b - m) x / ((a + 2m - 1)(a + 2m)).
    const double even = m * (b - m) * x / ((a + 2.0 * m - 1.0) * (a + 2.0 * m));
    d = 1.0 + even * d;
    if (std::abs(d) < kTiny) d = kTiny;
    c = 1.0 + even / c;
    if (std::abs(c) < kTiny) c = kTiny;
    d = 1.0 / d;
    f *= c * d;
    // Odd step: d_{2m+1} = -(a + m)(a + b + m) x / ((a + 2m)(a + 2m + 1)).
    const double odd = -(a + m) * (a + b + m) * x / ((a + 2.0 * m) * (a + 2.0 * m + 1.0));
    d = 1.0 + odd * d;
    if (std::abs(d) < kTiny) d = kTiny;
    c = 1.0 + odd / c;
    if (std::abs(c) < kTiny) c = kTiny;
    d = 1.0 / d;
    const double delta = c * d;
    f *= delta;
    if (std::abs(delta - 1.0) < kEps) break;
  }
  return f;
}

double regularizedBeta(double a, double b, double x) {
  if (x <= 0.0) return 0.0;
  if (x >= 1.0) return 1.0;
  const double log_front =
      std::lgamma(a + b) - std::lgamma(a) - std::lgamma(b) + a * std::log(x) + b * std::log1p(-x);
  const double front = std::exp(log_front);
  if (x < (a + 1.0) / (a + b + 2.0)) return front * betaContinuedFraction(a, b, x) / a;
  return 1.0 - front * betaContinuedFraction(b, a, 1.0 - x) / b;
}

}  // namespace

double studentTCdf(double t, double df) {
  if (!(df > 0)) throw Error("studentTCdf: degrees of freedom must be > 0, got " + std::to_string(df));
  const double x = df / (df + t * t);
  const double tail = 0.5 * regularizedBeta(df / 2.0, 0.5, x);  // P(T > |t|)
  return t >= 0 ? 1.0 - tail : tail;
}

double studentTQuantile(double p, double df) {
  if (!(p > 0.0 && p < 1.0)) throw Error("studentTQuantile: p must be in (0, 1), got " + std::to_string(p));
  if (p < 0.5) return -studentTQuantile(1.0 - p, df);
  double lo = 0.0, hi = 1.0;
  while (studentTCdf(hi, df) < p) hi *= 2.0;
  for (int i = 0; i < 200 && hi - lo > 1e-14 * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    (studentTCdf(mid, df) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

SampleStats sampleStats(const std::vector<double>& values) {
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  SampleStats s;
  double sum = 0.0;
  for (double v : values)
    if (!std::isnan(v)) {
      sum += v;
      ++s.n;
    }
  if (s.n == 0) return {0, kNaN, kNaN, kNaN, kNaN, kNaN};
  s.mean = sum / s.n;
  s.min = std::numeric_limits<double>::infinity();
  s.max = -s.min;
  for (double v : values)
    if (!std::isnan(v)) s.min = std::min(s.min, v), s.max = std::max(s.max, v);
  if (s.n < 2) {
    s.stddev = kNaN;
    s.ci95 = kNaN;
    return s;
  }
  double ss = 0.0;
  for (double v : values)
    if (!std::isnan(v)) ss += (v - s.mean) * (v - s.mean);
  s.stddev = std::sqrt(ss / (s.n - 1));
  s.ci95 = studentTQuantile(0.975, s.n - 1) * s.stddev / std::sqrt(static_cast<double>(s.n));
  return s;
}

PhysicalRange physicalRange(const std::string& f) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  auto starts = [&](const char* p) { return f.rfind(p, 0) == 0; };
  auto ends = [&](const std::string& e) { return f.size() >= e.size() && f.compare(f.size() - e.size(), e.size(), e) == 0; };
  if (f == "coverage" || f == "voxel_coverage" || f == "coverage_increment" || f == "registration_fitness" ||
      f == "cloud_accuracy" || f == "scan_accuracy" || f == "registration_accepted" ||
      f == "coverage_whole")
    return {0.0, 1.0};
  if (f == "unknown_volume_m3" || f == "path_length" || f == "cumulative_path_length" || f == "efficiency" ||
      f == "best_utility" || f == "points_added" || ends("_s") || ends("_seconds") || f == "planner_seconds" ||
      starts("voxels_") || starts("pose_error_") || f == "registration_rmse" || f == "registration_iterations" ||
      f == "registration_correction_m" || f == "registration_correction_rad" || f == "registration_correction_sigmas" ||
      f == "registration_table_sigma_m")
    return {0.0, kInf};
  // Planner statistics are counts, scores and times.
  if (starts("planner_")) return {0.0, kInf};
  return {-kInf, kInf};
}

Band bandOf(const SampleStats& s, const PhysicalRange& range) {
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  if (s.n == 0 || std::isnan(s.mean)) return {kNaN, kNaN, false};
  if (s.n < kMinRunsForInterval || std::isnan(s.ci95)) return {s.min, s.max, false};
  return {std::clamp(s.mean - s.ci95, range.lo, range.hi), std::clamp(s.mean + s.ci95, range.lo, range.hi), true};
}

}  // namespace vantage::experiment
