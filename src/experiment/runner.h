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

enum class RunStatus { kFinished, kResumed, kFailed };

struct RunOutcome {
  std::string id;
  RunStatus status = RunStatus::kFinished;
  std::string error;   ///< the failure message (kFailed)
  double seconds = 0;  ///< wall time of the run in this invocation
};

/// What a run folder holds, compared with the run the spec asks for.
enum class RunState {
  kMissing,      ///< no folder: not run yet
  kUnfinished,   ///< a folder whose run.json is absent, "running" (killed, or still running) or "interrupted"
  kFailed,       ///< error.txt: the run threw or returned without finishing
  kCorrupt,      ///< run.json is there but not a readable run (not JSON, wrong format, no iterations)
  kConfigDiffers,///< a finished run whose recorded config is not the spec's run (see configDifference)
  kFinished,     ///< a finished run of exactly this run
};

/// "missing", "unfinished", "failed", "corrupt", "config_differs", "finished".
const char* toString(RunState s);

struct RunCheck {
  RunState state = RunState::kMissing;
  std::string detail;  ///< why (the error, the corruption, the differing key); "" for missing/finished
};

/// Inspects out_dir-relative run_dir against `run`: the config recorded in its run.json
/// ("config") must equal run.config but for recon.threads (it changes no result) and, when the
/// spec leaves robot.initial_state empty, robot.initial_state (the run records the robot's default).
RunCheck inspectRun(const RunSpec& run, const std::filesystem::path& run_dir);

/// "" when the two configs run the same reconstruction (as inspectRun compares them), else the
/// first differing key: "planner.vertices is 1000 in the folder, 2500 in the spec".
std::string configDifference(const Config& expected, const Config& recorded);

/// An experiment ready to run in out_dir: the resolved spec written to out_dir/experiment.yaml
/// (refused when the folder holds another), and the state of every run folder.
struct PreparedExperiment {
  ExperimentSpec resolved;
  std::vector<RunSpec> runs;
  std::vector<RunCheck> checks;  ///< per run, in run-list order
};

/// Resolves `spec`, writes (or checks) out_dir/experiment.yaml and inspects the run folders:
/// all of them, or only the run `only` names. Throws vantage::Error when out_dir holds another
/// experiment, and when a finished run folder's config differs from its run (naming every such
/// run and its first differing key: resume never reuses a run of another config, and never
/// deletes one without being asked).
PreparedExperiment prepareExperiment(const ExperimentSpec& spec, const std::filesystem::path& out_dir, bool quick,
                                     const std::string& only = "");

/// Performs one run as the runner does: clears run_dir, calls `run`, checks that run.json says
/// it finished, records error.txt when not (and returns the message) or provenance.json when it
/// did (and returns "").
std::string executeRun(const RunSpec& run, const std::filesystem::path& run_dir, const RunFunction& fn);

/// `vantage experiment FILE --run ID`: runs exactly the run `id` of the resolved spec into
/// out_dir/runs/<id>/ (writing experiment.yaml as runExperiment does), unless its folder already
/// holds that run finished (status kResumed). Does not write the result tables: `vantage report`
/// gathers them once every run is done. Throws vantage::Error for an unknown id (listing how to
/// get the ids) or a folder of another config.
RunOutcome runOne(const ExperimentSpec& spec, const std::filesystem::path& out_dir, bool quick,
                  const std::string& id, const RunFunction& run);

/// The counts of a prepared experiment's run states.
struct StateCounts {
  std::size_t finished = 0, failed = 0, unfinished = 0, missing = 0, corrupt = 0, differs = 0;
};
StateCounts countStates(const std::vector<RunCheck>& checks);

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
  kFinished,    ///< run.json with "format": "vantage-run", "state": "finished" and a summary.status, no error.txt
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
