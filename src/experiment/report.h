#pragma once
/// @file
/// The experiment report: one self-contained HTML page (inline SVG and CSS, no script, no
/// network) with the per-scan plots of the paper's figures 6, 7, 8, 10, 11, 12 and a table of
/// the paper's claims checked against this experiment's summary.csv.

#include <filesystem>
#include <string>
#include <vector>

#include "vantage/experiment/csv.h"

namespace vantage::experiment {

enum class Verdict {
  kHolds,
  kFails,
  kNotEvaluated,
  kTooFewRuns,  ///< evaluated, but on fewer than kMinRunsForClaims runs per configuration: undecided
};

/// Runs per configuration a claim needs to be decided (the same as a band needs to be an interval).
inline constexpr int kMinRunsForClaims = 5;

/// One number a claim is judged on. `source` says where it comes from, so a reader (and the
/// tests) can check it against summary.csv:
///   "cell:<config>:<scan>:<column>"                   a summary.csv cell
///   "diff:<config a>:<config b>:<scan a>:<scan b>:<column>"  cell of a minus cell of b
///   "scanmean:<config>:<first scan>:<column>"         mean of the column over the config's scans >= first
///   scan
struct ClaimNumber {
  std::string label;
  double value = 0.0;
  std::string source;
};

struct ClaimResult {
  std::string id;     ///< "a", "b", "c", "d"
  std::string claim;  ///< the paper's claim, in words
  std::string group;  ///< the other swept values this evaluation holds fixed ("" if none)
  Verdict verdict = Verdict::kNotEvaluated;
  std::string reason;  ///< how it was decided, or why it was not evaluated
  std::vector<ClaimNumber> numbers;
};

/// Evaluates the paper's claims on a summary table (as summary.csv):
///  (a) coverage grows with K = planner.vertices and saturates: final mean coverage
///      non-decreasing in K (a drop smaller than the larger CI half-width of the two is
///      tolerated) and the gain 20k -> 40k smaller than 5k -> 10k or within 0.01 (1 % coverage);
///      without those K values the last doubling is compared with the one two steps lower;
///  (b) K = 10,000 (else the middle of an odd number of K values) has the highest mean over
///      scans >= 2 of the per-scan mean efficiency (scan 1 is not planned);
///  (c) ORT beats RS (planner.planner ort vs rs): higher final mean coverage;
///  (d) FIG and VUV beat SIG and RSV (utility.metric): every one of fig/vuv present has a higher
///      final mean coverage than every one of sig/rsv present.
/// "Final" is each configuration's last scan row. A claim is evaluated once per combination of
/// the other swept keys; a claim whose key is not swept gives one kNotEvaluated result. When a
/// configuration it compares has fewer than kMinRunsForClaims runs (coverage_n at its last
/// scan), the verdict is kTooFewRuns and the reason says what the means alone would say.
std::vector<ClaimResult> evaluateClaims(const CsvTable& summary);

/// Writes out_dir/report.html and out_dir/plots/<name>.svg from out_dir/summary.csv and
/// out_dir/experiment.yaml; failures.csv, if present, lists the runs missing from the results
/// (failed, missing, unfinished, corrupt, of another config) in the report, and runs.csv, if
/// present, gives the Vantage versions and commits that made the runs. Plot bands are the
/// summary's _lo/_hi (the 95 % interval clipped to the figure's range where n >= 5, min-max
/// below). Throws vantage::Error naming the missing or malformed file.
void writeReport(const std::filesystem::path& out_dir);

/// The text a number is shown with in the report (4 significant digits).
std::string displayNumber(double v);

}  // namespace vantage::experiment
