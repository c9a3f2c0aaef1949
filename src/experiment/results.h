#pragma once
/// @file
/// The result tables of an experiment, built from its run folders (re-runnable at any time):
///
/// - runs.csv: one row per run and scan: id, config, seed, every swept key, scan, every numeric
///   per-scan figure of run.json (the documented ones first, then any other numeric field; nested
///   objects such as "planner" as planner_<field>), cumulative_path_length, and the
///   vantage_version and vantage_commit that made the run (its provenance.json; "unknown" if none).
/// - summary.csv: one row per configuration (the swept values without the seed) and scan, with
///   <figure>_n, _mean, _std, _ci95 (half-width of the 95 % confidence interval of the mean,
///   Student's t with n - 1 degrees of freedom), _min, _max, and _lo, _hi: the band the report
///   draws (bandOf: the interval clipped to the figure's physicalRange where n >= 5, min-max
///   below) for every figure.
/// - failures.csv: every run that is not in runs.csv, with its status (failed, missing,
///   unfinished, corrupt, config_differs) and the message: nothing is dropped without a word.
///
/// Runs that stopped early (fewer scans than others of their configuration): the state figures
/// coverage, voxel_coverage, unknown_volume_m3 and cumulative_path_length carry the run's last
/// value forward (the reconstruction stays as it was), so every run counts in every scan of
/// those; every other figure (increments, times, efficiency, path length, utility, planner
/// statistics) describes a scan that did not happen and is excluded from the scans after the
/// run's last one (their n drops).

#include <filesystem>
#include <string>
#include <vector>

#include "vantage/experiment/spec.h"

namespace vantage::experiment {

struct ResultsSummary {
  std::size_t runs = 0;            ///< in the experiment
  std::size_t finished = 0;        ///< with a finished run.json of the spec's config (in runs.csv)
  std::size_t failed = 0;          ///< with error.txt (in failures.csv)
  std::size_t missing = 0;         ///< no folder, or no finished run.json (not run yet, or interrupted)
  std::size_t corrupt = 0;         ///< a run.json that cannot be read as a run
  std::size_t config_differs = 0;  ///< a finished run of another config than the spec's
};

/// Writes runs.csv, summary.csv and failures.csv in out_dir from out_dir/experiment.yaml and
/// out_dir/runs/<id>/run.json, atomically. Throws vantage::Error naming the file that is missing or
/// malformed.
ResultsSummary writeResults(const std::filesystem::path& out_dir);

/// Writes out_dir/failures.csv (id, config, seed, swept keys, error) for the runs whose folder holds
/// error.txt.
std::size_t writeFailures(const std::filesystem::path& out_dir, const std::vector<RunSpec>& runs);

/// The per-scan figures documented in docs/run-format.md, in column order.
const std::vector<std::string>& documentedFigures();

/// True for the figures whose last value is carried forward after a run's last scan.
bool carriedForward(const std::string& figure);

}  // namespace vantage::experiment
