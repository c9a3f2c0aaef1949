#include "vantage/experiment/results.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "vantage/core/atomic_file.h"
#include "vantage/core/error.h"
#include "vantage/experiment/csv.h"
#include "vantage/core/provenance.h"
#include "vantage/experiment/runner.h"
#include "vantage/experiment/stats.h"

namespace vantage::experiment {
namespace fs = std::filesystem;
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// One run's per-scan figures: scan number -> figure -> value.
struct RunRecord {
  const RunSpec* run = nullptr;
  std::map<int, std::map<std::string, double>> scans;
  Provenance provenance;
};

/// A run that is not in runs.csv, for failures.csv.
struct Problem {
  const RunSpec* run = nullptr;
  RunState state = RunState::kMissing;
  std::string detail;
};

std::string problemText(const Problem& p) {
  switch (p.state) {
    case RunState::kMissing: return "no run folder (not run yet)";
    case RunState::kUnfinished: return "unfinished: " + p.detail;
    case RunState::kCorrupt: return "corrupt: " + p.detail;
    case RunState::kConfigDiffers: return "config differs from the spec: " + p.detail;
    default: return p.detail;
  }
}

std::string failuresText(const std::vector<RunSpec>& runs, const std::vector<Problem>& problems) {
  std::vector<std::string> header = {"id", "config", "seed"};
  if (!runs.empty())
    for (const auto& p : runs.front().params) header.push_back(p.key);
  header.push_back("status");
  header.push_back("error");
  std::string text = csvLine(header);
  for (const auto& p : problems) {
    std::vector<std::string> row = {p.run->id, p.run->config_id, std::to_string(p.run->seed)};
    for (const auto& v : p.run->params) row.push_back(v.value);
    row.push_back(toString(p.state));
    row.push_back(problemText(p));
    text += csvLine(row);
  }
  return text;
}

double jsonNumber(const nlohmann::json& v) {
  return v.is_number() ? v.get<double>() : kNaN;
}

RunRecord readRun(const RunSpec& run, const fs::path& file, std::set<std::string>& extra) {
  std::ifstream in(file);
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw Error(file.string() + ": not valid JSON: " + e.what());
  }
  RunRecord rec;
  rec.run = &run;
  const auto& its = j["iterations"];
  for (std::size_t k = 0; k < its.size(); ++k) {
    const auto& it = its[k];
    if (!it.is_object())
      throw Error(file.string() + ": iterations[" + std::to_string(k) + "] is not an object");
    int scan = static_cast<int>(k) + 1;
    if (it.contains("scan")) {
      if (!it["scan"].is_number_integer() || it["scan"].get<int>() < 1)
        throw Error(file.string() + ": iterations[" + std::to_string(k) + "].scan must be an integer >= 1");
      scan = it["scan"].get<int>();
    }
    auto& row = rec.scans[scan];
    for (const auto& [key, value] : it.items()) {
      if (key == "scan") continue;
      if (value.is_number() || value.is_null()) {
        row[key] = jsonNumber(value);
        extra.insert(key);
      } else if (value.is_object()) {
        for (const auto& [sub, sv] : value.items())
          if (sv.is_number()) {
            row[key + "_" + sub] = sv.get<double>();
            extra.insert(key + "_" + sub);
          }
      }
    }
  }
  // Cumulative path length and robot time (planning + motion + update), over the scans in order.
  double total = 0.0, robot = 0.0;
  for (auto& [scan, row] : rec.scans) {
    const auto p = row.find("path_length");
    if (p != row.end() && !std::isnan(p->second)) total += p->second;
    row["cumulative_path_length"] = total;
    for (const char* f : {"t_plan_s", "t_move_s", "t_update_s"}) {
      const auto t = row.find(f);
      if (t != row.end() && !std::isnan(t->second)) robot += t->second;
    }
    row["robot_time_s"] = robot;
  }
  return rec;
}

constexpr double kInf = std::numeric_limits<double>::infinity();

double median(std::vector<double> v) {
  if (v.empty()) return kNaN;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/// The value of `figure` at `scan`, carried forward past the run's last scan when the figure is.
double valueAt(const RunRecord& rec, int scan, const std::string& figure) {
  if (rec.scans.empty()) return kNaN;
  auto it = rec.scans.find(scan);
  if (it == rec.scans.end() && scan > rec.scans.rbegin()->first) it = std::prev(rec.scans.end());
  if (it == rec.scans.end()) return kNaN;
  const auto v = it->second.find(figure);
  return v == it->second.end() ? kNaN : v->second;
}

/// Robot time until the coverage first reaches `level`; +inf when it never does.
double timeTo(const RunRecord& rec, double level) {
  for (const auto& [scan, row] : rec.scans) {
    const auto c = row.find("coverage");
    if (c != row.end() && c->second >= level) return row.at("robot_time_s");
  }
  return kInf;
}

/// Per run and per configuration (medians): robot time to 90 % and 95 % coverage, coverage at
/// scans 10, 15 and 25, the whole path length and motion time, and planning time per scan; and
/// the median coverage over a grid of robot times (coverage_time.csv, for the report's plot).
void writeMilestones(const fs::path& out_dir, const std::vector<RunSpec>& runs,
                     const std::vector<RunRecord>& records, const std::vector<std::string>& params) {
  const std::vector<std::string> figures = {"robot_time_to_90_s", "robot_time_to_95_s", "coverage_at_10",
                                            "coverage_at_15",     "coverage_at_25",     "final_coverage",
                                            "scans",              "path_length_total",  "motion_time_total_s",
                                            "plan_time_mean_s",   "plan_time_max_s",    "robot_time_total_s"};
  std::map<std::string, std::vector<std::vector<double>>> by_config;  // config -> per run values
  std::map<std::string, std::vector<const RunRecord*>> recs_of;
  std::vector<std::string> header = {"id", "config", "seed"};
  header.insert(header.end(), params.begin(), params.end());
  header.insert(header.end(), figures.begin(), figures.end());
  std::string text = csvLine(header);
  for (const auto& rec : records) {
    double move = 0.0, plan_sum = 0.0, plan_max = 0.0;
    int planned = 0;
    for (const auto& [scan, row] : rec.scans) {
      const auto m = row.find("t_move_s");
      if (m != row.end() && !std::isnan(m->second)) move += m->second;
      const auto p = row.find("t_plan_s");
      if (scan > 1 && p != row.end() && !std::isnan(p->second)) {
        plan_sum += p->second;
        plan_max = std::max(plan_max, p->second);
        ++planned;
      }
    }
    const int last = rec.scans.empty() ? 0 : rec.scans.rbegin()->first;
    const std::vector<double> values = {timeTo(rec, 0.90),
                                        timeTo(rec, 0.95),
                                        valueAt(rec, 10, "coverage"),
                                        valueAt(rec, 15, "coverage"),
                                        valueAt(rec, 25, "coverage"),
                                        valueAt(rec, last, "coverage"),
                                        static_cast<double>(last),
                                        valueAt(rec, last, "cumulative_path_length"),
                                        move,
                                        planned ? plan_sum / planned : kNaN,
                                        plan_max,
                                        valueAt(rec, last, "robot_time_s")};
    std::vector<std::string> row = {rec.run->id, rec.run->config_id, std::to_string(rec.run->seed)};
    for (const auto& p : rec.run->params) row.push_back(p.value);
    for (double v : values) row.push_back(v == kInf ? "inf" : formatNumber(v));
    text += csvLine(row);
    by_config[rec.run->config_id].push_back(values);
    recs_of[rec.run->config_id].push_back(&rec);
  }
  writeFileAtomic(out_dir / "milestones.csv", text);

  // Medians per configuration (runs that never reach a level count as infinitely slow, so the
  // median is "inf" when fewer than half reach it), with how many reached 90 and 95 %.
  std::vector<std::string> sh = {"config"};
  sh.insert(sh.end(), params.begin(), params.end());
  sh.push_back("runs");
  sh.push_back("reached_90");
  sh.push_back("reached_95");
  for (const auto& f : figures) sh.push_back(f + "_median");
  std::string summary = csvLine(sh);
  std::string curve = csvLine([&] {
    std::vector<std::string> h = {"config"};
    h.insert(h.end(), params.begin(), params.end());
    for (const char* c : {"robot_time_s", "coverage_median", "coverage_q25", "coverage_q75", "runs"}) h.push_back(c);
    return h;
  }());
  std::vector<std::string> order;
  std::map<std::string, const RunSpec*> first_run;
  for (const auto& r : runs)
    if (!first_run.count(r.config_id)) {
      first_run[r.config_id] = &r;
      order.push_back(r.config_id);
    }
  double t_max = 0.0;
  for (const auto& rec : records) t_max = std::max(t_max, valueAt(rec, rec.scans.empty() ? 0 : rec.scans.rbegin()->first, "robot_time_s"));
  for (const auto& config : order) {
    const auto it = by_config.find(config);
    if (it == by_config.end()) continue;
    const auto& rows = it->second;
    std::vector<std::string> row = {config};
    for (const auto& p : first_run[config]->params) row.push_back(p.value);
    int r90 = 0, r95 = 0;
    for (const auto& v : rows) r90 += v[0] < kInf, r95 += v[1] < kInf;
    row.push_back(std::to_string(rows.size()));
    row.push_back(std::to_string(r90));
    row.push_back(std::to_string(r95));
    for (std::size_t f = 0; f < figures.size(); ++f) {
      std::vector<double> col;
      for (const auto& v : rows)
        if (!std::isnan(v[f])) col.push_back(v[f]);
      const double m = median(col);
      row.push_back(m == kInf ? "inf" : formatNumber(m));
    }
    summary += csvLine(row);
    // Coverage against robot time: at each time, each run's coverage after the last scan it
    // finished by then (0 before its first scan is integrated).
    const int steps = 120;
    for (int k = 0; k <= steps; ++k) {
      const double t = t_max * k / steps;
      std::vector<double> cov;
      for (const auto* rec : recs_of[config]) {
        double c = 0.0;
        for (const auto& [scan, r] : rec->scans)
          if (r.at("robot_time_s") <= t) c = r.count("coverage") ? r.at("coverage") : c;
        cov.push_back(c);
      }
      std::sort(cov.begin(), cov.end());
      const auto q = [&](double f) {
        const double pos = f * (cov.size() - 1);
        const std::size_t i = static_cast<std::size_t>(pos);
        return i + 1 < cov.size() ? cov[i] + (pos - i) * (cov[i + 1] - cov[i]) : cov.back();
      };
      std::vector<std::string> line = {config};
      for (const auto& p : first_run[config]->params) line.push_back(p.value);
      for (double v : {t, median(cov), q(0.25), q(0.75), static_cast<double>(cov.size())}) line.push_back(formatNumber(v));
      curve += csvLine(line);
    }
  }
  writeFileAtomic(out_dir / "milestones_summary.csv", summary);
  writeFileAtomic(out_dir / "coverage_time.csv", curve);
}

std::vector<std::string> paramHeader(const std::vector<RunSpec>& runs) {
  std::vector<std::string> h;
  if (!runs.empty())
    for (const auto& p : runs.front().params) h.push_back(p.key);
  return h;
}

}  // namespace

const std::vector<std::string>& documentedFigures() {
  static const std::vector<std::string> kFigures = {
      "coverage",   "coverage_increment", "voxel_coverage", "unknown_volume_m3", "t_plan_s",    "t_move_s",
      "t_update_s", "efficiency",         "path_length",    "best_utility",      "points_added",
      "cloud_accuracy", "scan_accuracy", "coverage_whole"};
  return kFigures;
}

bool carriedForward(const std::string& figure) {
  return figure == "coverage" || figure == "voxel_coverage" || figure == "unknown_volume_m3" ||
         figure == "cumulative_path_length" || figure == "cloud_accuracy" || figure == "coverage_whole" ||
         figure == "robot_time_s";
}

std::size_t writeFailures(const fs::path& out_dir, const std::vector<RunSpec>& runs) {
  std::vector<Problem> problems;
  for (const auto& r : runs) {
    const fs::path err = out_dir / "runs" / r.id / "error.txt";
    std::ifstream in(err, std::ios::binary);
    if (!in) continue;
    std::stringstream ss;
    ss << in.rdbuf();
    std::string msg = ss.str();
    while (!msg.empty() && (msg.back() == '\n' || msg.back() == '\r')) msg.pop_back();
    problems.push_back({&r, RunState::kFailed, msg});
  }
  writeFileAtomic(out_dir / "failures.csv", failuresText(runs, problems));
  return problems.size();
}

ResultsSummary writeResults(const fs::path& out_dir) {
  const fs::path spec_file = out_dir / "experiment.yaml";
  if (!fs::exists(spec_file))
    throw Error("'" + out_dir.string() + "' is not an experiment folder: experiment.yaml is missing");
  const ExperimentSpec spec = loadExperiment(spec_file);
  const std::vector<RunSpec> runs = expandRuns(spec);

  ResultsSummary summary;
  summary.runs = runs.size();
  std::set<std::string> seen_figures;
  std::vector<RunRecord> records;
  std::vector<Problem> problems;
  for (const auto& r : runs) {
    const fs::path dir = out_dir / "runs" / r.id;
    RunCheck check = inspectRun(r, dir);
    if (check.state == RunState::kFinished) {
      // A run.json whose iterations cannot be read is corrupt too: listed, not thrown.
      std::set<std::string> figures = seen_figures;
      try {
        records.push_back(readRun(r, dir / "run.json", figures));
        records.back().provenance = readProvenance(dir);
        seen_figures = std::move(figures);
        ++summary.finished;
        continue;
      } catch (const Error& e) {
        check = {RunState::kCorrupt, e.what()};
      }
    }
    problems.push_back({&r, check.state, check.detail});
    switch (check.state) {
      case RunState::kFailed: ++summary.failed; break;
      case RunState::kCorrupt: ++summary.corrupt; break;
      case RunState::kConfigDiffers: ++summary.config_differs; break;
      default: ++summary.missing; break;
    }
  }
  writeFileAtomic(out_dir / "failures.csv", failuresText(runs, problems));

  // Figure columns: the documented ones that occur, then the others in name order.
  std::vector<std::string> figures;
  for (const auto& f : documentedFigures())
    if (seen_figures.count(f)) figures.push_back(f);
  for (const auto& f : seen_figures)
    if (std::find(figures.begin(), figures.end(), f) == figures.end()) figures.push_back(f);
  figures.push_back("cumulative_path_length");
  figures.push_back("robot_time_s");

  const std::vector<std::string> params = paramHeader(runs);

  // runs.csv
  {
    std::vector<std::string> header = {"id", "config", "seed"};
    header.insert(header.end(), params.begin(), params.end());
    header.push_back("scan");
    header.insert(header.end(), figures.begin(), figures.end());
    header.push_back("vantage_version");
    header.push_back("vantage_commit");
    std::string text = csvLine(header);
    for (const auto& rec : records)
      for (const auto& [scan, values] : rec.scans) {
        std::vector<std::string> row = {rec.run->id, rec.run->config_id, std::to_string(rec.run->seed)};
        for (const auto& p : rec.run->params) row.push_back(p.value);
        row.push_back(std::to_string(scan));
        for (const auto& f : figures) {
          const auto v = values.find(f);
          row.push_back(formatNumber(v == values.end() ? kNaN : v->second));
        }
        row.push_back(rec.provenance.version);
        row.push_back(rec.provenance.commit);
        text += csvLine(row);
      }
    writeFileAtomic(out_dir / "runs.csv", text);
  }

  // summary.csv, configurations in run-list order.
  {
    std::vector<std::string> header = {"config"};
    header.insert(header.end(), params.begin(), params.end());
    header.push_back("scan");
    for (const auto& f : figures)
      for (const char* s : {"_n", "_mean", "_std", "_ci95", "_min", "_max", "_lo", "_hi"}) header.push_back(f + s);
    std::string text = csvLine(header);
    std::vector<std::string> order;
    std::map<std::string, std::vector<const RunRecord*>> by_config;
    std::map<std::string, const RunSpec*> first_run;
    for (const auto& r : runs)
      if (!first_run.count(r.config_id)) {
        first_run[r.config_id] = &r;
        order.push_back(r.config_id);
      }
    for (const auto& rec : records) by_config[rec.run->config_id].push_back(&rec);
    for (const auto& config : order) {
      const auto& recs = by_config[config];
      int last_scan = 0;
      for (const auto* rec : recs)
        if (!rec->scans.empty()) last_scan = std::max(last_scan, rec->scans.rbegin()->first);
      for (int scan = 1; scan <= last_scan; ++scan) {
        std::vector<std::string> row = {config};
        for (const auto& p : first_run[config]->params) row.push_back(p.value);
        row.push_back(std::to_string(scan));
        for (const auto& f : figures) {
          std::vector<double> values;
          for (const auto* rec : recs) {
            if (rec->scans.empty()) continue;
            auto it = rec->scans.find(scan);
            if (it == rec->scans.end() && carriedForward(f) && scan > rec->scans.rbegin()->first)
              it = std::prev(rec->scans.end());
            if (it == rec->scans.end()) continue;
            const auto v = it->second.find(f);
            if (v != it->second.end() && !std::isnan(v->second)) values.push_back(v->second);
          }
          const SampleStats s = sampleStats(values);
          const Band band = bandOf(s, physicalRange(f));
          row.push_back(std::to_string(s.n));
          row.push_back(formatNumber(s.mean));
          row.push_back(formatNumber(s.stddev));
          row.push_back(formatNumber(s.ci95));
          row.push_back(formatNumber(s.min));
          row.push_back(formatNumber(s.max));
          row.push_back(formatNumber(band.lo));
          row.push_back(formatNumber(band.hi));
        }
        text += csvLine(row);
      }
    }
    writeFileAtomic(out_dir / "summary.csv", text);
  }
  writeMilestones(out_dir, runs, records, params);
  return summary;
}

}  // namespace vantage::experiment
