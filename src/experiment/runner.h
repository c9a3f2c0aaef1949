#pragma once
/// @file
/// Runs every run of an experiment, N at a time, each in out_dir/runs/<id>/, resuming what an
/// earlier invocation left unfinished.

#include <chrono>
#include <filesystem>
#include <functional>
#include <iosfwd>
#include <mutex>
#include <string>
#include <vector>

#include "vantage/core/config.h"
#include "vantage/experiment/spec.h"

namespace vantage::experiment {

/// Performs one run: writes run_dir/run.json (docs/run-format.md) with a finished summary, or throws.
using RunFunction = std::function<void(const Config& config, const std::filesystem::path& run_dir)>;

struct RunOptions {
  int jobs = 1;        ///< runs in parallel; 0: one per hardware thread
  bool quick = false;  ///< apply the spec's quick settings (resolveSpec)
};

/// Where the runner stands; passed to the progress callback after every change.
struct Progress {
  std::size_t total = 0;    ///< runs in the experiment
  std::size_t resumed = 0;  ///< finished by an earlier invocation (skipped)
  std::size_t done = 0;     ///< finished, resumed ones included
  std::size_t running = 0;
  std::size_t failed = 0;
  double elapsed_s = 0.0;  ///< since this invocation started
  double eta_s = -1.0;     ///< estimated seconds left; negative: unknown yet
  bool finished = false;   ///< the last call
};

using ProgressCallback = std::function<void(const Progress&)>;

enum class RunStatus { kFinished, kResumed, kFailed };

struct RunOutcome {
  std::string id;
  RunStatus status = RunStatus::kFinished;
  std::string error;   ///< the failure message (kFailed)
  double seconds = 0;  ///< wall time of the run in this invocation
};

struct ExperimentResult {
  std::vector<RunOutcome> runs;  ///< in run-list order
  std::size_t finished = 0;      ///< run now
  std::size_t resumed = 0;       ///< skipped, finished earlier
  std::size_t failed = 0;
  double elapsed_s = 0;
};

/// State of a run folder as the runner sees it.
enum class RunFolderState {
  kMissing,     ///< no folder
  kUnfinished,  ///< a folder without a finished run.json (interrupted, or failed: error.txt)
  kFinished,    ///< run.json with "format": "vantage-run" and summary.status other than "running", no error.txt
};

RunFolderState runFolderState(const std::filesystem::path& run_dir);

/// Runs the experiment into out_dir: writes out_dir/experiment.yaml (the resolved spec) first,
/// skips finished runs, deletes and repeats unfinished ones, records a run that throws in
/// out_dir/runs/<id>/error.txt and out_dir/failures.csv and goes on with the others, and finally
/// writes the result tables (writeResults). Throws vantage::Error when out_dir already holds a
/// different experiment (another resolved spec).
ExperimentResult runExperiment(const ExperimentSpec& spec, const std::filesystem::path& out_dir,
                               const RunOptions& options, const RunFunction& run,
                               const ProgressCallback& progress = {});

/// Draws progress as a bar: redrawn in place with '\r' on a terminal, one plain line per
/// finished run otherwise.
class ProgressBar {
 public:
  ProgressBar(std::ostream& out, bool terminal) : out_(out), terminal_(terminal) {}
  void operator()(const Progress& p);
  /// One line of text for `p` (without '\r' or newline).
  static std::string format(const Progress& p);

 private:
  std::ostream& out_;
  bool terminal_;
  std::size_t last_done_ = static_cast<std::size_t>(-1);
  std::size_t last_failed_ = 0;
  std::mutex mutex_;
};

/// A callback drawing a ProgressBar on stderr (terminal mode when stderr is a terminal).
ProgressCallback stderrProgress();

}  // namespace vantage::experiment
