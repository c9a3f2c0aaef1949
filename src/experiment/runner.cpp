#include "vantage/experiment/runner.h"

#include <unistd.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "vantage/core/atomic_file.h"
#include "vantage/core/error.h"
#include "vantage/experiment/results.h"

namespace vantage::experiment {
namespace fs = std::filesystem;

RunFolderState runFolderState(const fs::path& run_dir) {
  std::error_code ec;
  if (!fs::is_directory(run_dir, ec)) return RunFolderState::kMissing;
  if (fs::exists(run_dir / "error.txt", ec)) return RunFolderState::kUnfinished;  // failed, whatever run.json says
  std::ifstream in(run_dir / "run.json");
  if (!in) return RunFolderState::kUnfinished;
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded() || !j.is_object()) return RunFolderState::kUnfinished;
  if (j.value("format", "") != "vantage-run") return RunFolderState::kUnfinished;
  if (!j.contains("iterations") || !j["iterations"].is_array()) return RunFolderState::kUnfinished;
  if (!j.contains("summary") || !j["summary"].is_object()) return RunFolderState::kUnfinished;
  const auto& status = j["summary"]["status"];
  if (!status.is_string() || status.get<std::string>() == "running" || status.get<std::string>().empty())
    return RunFolderState::kUnfinished;
  return RunFolderState::kFinished;
}

namespace {

std::string readText(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

ExperimentResult runExperiment(const ExperimentSpec& spec, const fs::path& out_dir, const RunOptions& options,
                               const RunFunction& run, const ProgressCallback& progress) {
  if (!run) throw Error("runExperiment: no run function given");
  if (options.jobs < 0)
    throw Error("--jobs: got " + std::to_string(options.jobs) + ", expected 0 (all cores) or more");
  const int jobs = options.jobs == 0 ? std::max(1u, std::thread::hardware_concurrency()) : options.jobs;

  const ExperimentSpec resolved = resolveSpec(spec, options.quick);
  const std::vector<RunSpec> runs = expandRuns(resolved);
  const std::string yaml = specToYaml(resolved);
  const fs::path spec_file = out_dir / "experiment.yaml";
  if (fs::exists(spec_file) && readText(spec_file) != yaml)
    throw Error("output folder '" + out_dir.string() +
                "' holds a different experiment (its experiment.yaml differs from '" + spec.source.string() +
                (options.quick ? "' with --quick" : "'") +
                "); choose another output folder or delete this one");
  writeFileAtomic(spec_file, yaml);

  const auto start = std::chrono::steady_clock::now();
  auto elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };

  ExperimentResult result;
  result.runs.resize(runs.size());
  std::vector<std::size_t> pending;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    result.runs[i].id = runs[i].id;
    if (runFolderState(out_dir / "runs" / runs[i].id) == RunFolderState::kFinished) {
      result.runs[i].status = RunStatus::kResumed;
      ++result.resumed;
    } else {
      pending.push_back(i);
    }
  }

  std::mutex mutex;  // guards the counters below, failures.csv and the progress callback
  Progress state;
  state.total = runs.size();
  state.resumed = result.resumed;
  state.done = result.resumed;
  std::size_t completed_now = 0;
  auto report = [&](bool finished) {  // call with `mutex` held
    state.elapsed_s = elapsed();
    const std::size_t remaining = state.total - state.done - state.failed;
    state.eta_s =
        completed_now > 0 ? state.elapsed_s / completed_now * remaining : (remaining == 0 ? 0.0 : -1.0);
    state.finished = finished;
    if (progress) progress(state);
  };
  {
    std::lock_guard lock(mutex);
    report(false);
  }

  std::atomic<std::size_t> next{0};
  auto worker = [&] {
    for (;;) {
      const std::size_t k = next.fetch_add(1);
      if (k >= pending.size()) return;
      const std::size_t i = pending[k];
      const RunSpec& r = runs[i];
      const fs::path dir = out_dir / "runs" / r.id;
      {
        std::lock_guard lock(mutex);
        ++state.running;
        report(false);
      }
      const auto t0 = std::chrono::steady_clock::now();
      std::string error;
      try {
        fs::remove_all(dir);  // a partial folder from an interrupted or failed attempt
        fs::create_directories(dir);
        run(r.config, dir);
        if (runFolderState(dir) != RunFolderState::kFinished)
          error =
              "the run returned without writing a finished run.json (summary.status other than 'running')";
      } catch (const std::exception& e) {
        error = e.what();
        if (error.empty()) error = "exception without a message";
      } catch (...) {
        error = "unknown exception";
      }
      RunOutcome& outcome = result.runs[i];
      outcome.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      if (!error.empty()) {
        outcome.status = RunStatus::kFailed;
        outcome.error = error;
        try {
          writeFileAtomic(dir / "error.txt", error + "\n");
        } catch (const std::exception&) {
          // The failure still reaches failures.csv through the outcome below.
        }
      }
      std::lock_guard lock(mutex);
      --state.running;
      ++completed_now;
      if (error.empty()) {
        ++state.done;
      } else {
        ++state.failed;
        writeFailures(out_dir, runs);
      }
      report(false);
    }
  };
  const int threads = std::min<int>(jobs, static_cast<int>(std::max<std::size_t>(pending.size(), 1)));
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();

  for (const auto& o : result.runs) {
    result.finished += o.status == RunStatus::kFinished;
    result.failed += o.status == RunStatus::kFailed;
  }
  writeResults(out_dir);
  result.elapsed_s = elapsed();
  {
    std::lock_guard lock(mutex);
    report(true);
  }
  return result;
}

namespace {
std::string clock(double s) {
  if (s < 0 || !std::isfinite(s)) return "--:--:--";
  const long t = std::lround(s);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%02ld:%02ld:%02ld", t / 3600, (t / 60) % 60, t % 60);
  return buf;
}
}  // namespace

std::string ProgressBar::format(const Progress& p) {
  constexpr int kWidth = 24;
  const double frac = p.total ? static_cast<double>(p.done + p.failed) / p.total : 1.0;
  const int filled = static_cast<int>(frac * kWidth);
  std::string bar = "[" + std::string(filled, '#') + std::string(kWidth - filled, '.') + "]";
  std::ostringstream s;
  s << bar << ' ' << p.done << '/' << p.total << " done";
  if (p.resumed) s << " (" << p.resumed << " resumed)";
  s << ", " << p.running << " running, " << p.failed << " failed, " << clock(p.elapsed_s) << " elapsed, "
    << (p.eta_s < 0 ? std::string("--:--:--") : clock(p.eta_s)) << " left";
  return s.str();
}

void ProgressBar::operator()(const Progress& p) {
  std::lock_guard lock(mutex_);
  const std::string line = format(p);
  if (terminal_) {
    out_ << '\r' << line << "\x1b[K";
    if (p.finished) out_ << '\n';
    out_.flush();
    return;
  }
  // Plain lines: one at the start and one when a run ends, none while runs start.
  if (p.done != last_done_ || p.failed != last_failed_) {
    out_ << line << '\n';
    out_.flush();
    last_done_ = p.done;
    last_failed_ = p.failed;
  }
}

ProgressCallback stderrProgress() {
  auto bar = std::make_shared<ProgressBar>(std::cerr, ::isatty(::fileno(stderr)) != 0);
  return [bar](const Progress& p) { (*bar)(p); };
}

}  // namespace vantage::experiment
