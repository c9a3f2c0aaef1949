// Resume checks, failures.csv for every absent run, bands at any n, provenance, --run and
// --config/--set (issue 17).
#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>

#include "vantage/core/error.h"
#include "vantage/core/paths.h"
#include "vantage/experiment/csv.h"
#include "vantage/experiment/report.h"
#include "vantage/experiment/results.h"
#include "vantage/experiment/runner.h"
#include "vantage/experiment/spec.h"
#include "vantage/experiment/stats.h"
#include "fake_run.h"

namespace fs = std::filesystem;
using namespace vantage;
using namespace vantage::experiment;

namespace {

fs::path tempDir(const std::string& name) { return fake::tempDir("vantage_test_rs", name); }
using fake::readText;

ExperimentSpec parse(const std::string& yaml) { return parseExperiment(yaml, "test.yaml", fs::temp_directory_path()); }

const char* kSweep = R"(
name: sweep
base: {recon: {max_scans: 2}}
sweep:
  planner.vertices: [2500, 5000]
seeds: [1, 2]
)";

RunFunction fakeRun(int* calls = nullptr) {
  return [calls](const Config& c, const fs::path& d) {
    if (calls) ++*calls;
    fake::writeFakeRun(c, d);
  };
}

std::string cell(const CsvTable& t, std::size_t row, const std::string& col) {
  const int c = t.column(col);
  EXPECT_GE(c, 0) << col;
  return c < 0 ? "" : t.rows[row][static_cast<std::size_t>(c)];
}

/// A run.json with one scan per value of `coverage` and `path` (the rest left out).
RunFunction handMade(const std::map<std::uint64_t, std::pair<double, double>>& by_seed) {
  return [by_seed](const Config& c, const fs::path& d) {
    const auto [cov, path] = by_seed.at(c.recon.seed);
    nlohmann::json j = {{"format", "vantage-run"},
                        {"version", 1},
                        {"config", nlohmann::json::parse(configToJson(c))},
                        {"iterations", {{{"scan", 1}, {"coverage", cov}, {"path_length", path}}}},
                        {"summary", {{"status", "max_scans"}}}};
    writeFileAtomic(d / "run.json", j.dump());
  };
}

}  // namespace

TEST(Resume, AFinishedFolderOfAnotherConfigIsAnErrorNamingTheRun) {
  const auto dir = tempDir("differs");
  const auto spec = parse(kSweep);
  runExperiment(spec, dir, {1, false}, fakeRun());
  // A K = 1,000, seed 2 run placed under another run's name.
  const fs::path victim = dir / "runs" / "vertices=5000_seed=1";
  fs::remove_all(victim);
  fs::create_directories(victim);
  Config other;
  other.planner.vertices = 1000;
  other.recon.seed = 2;
  other.recon.max_scans = 2;
  fake::writeFakeRun(other, victim);
  const std::string before = readText(victim / "run.json");
  int calls = 0;
  try {
    runExperiment(spec, dir, {1, false}, fakeRun(&calls));
    FAIL() << "resumed a run of another config";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("runs/vertices=5000_seed=1: planner.vertices is 1000 in the folder, 5000 in the spec"),
              std::string::npos)
        << m;
    EXPECT_EQ(m.find("vertices=2500"), std::string::npos) << m;  // only the offending run is named
  }
  EXPECT_EQ(calls, 0);                                 // nothing ran
  EXPECT_EQ(readText(victim / "run.json"), before);  // and nothing was deleted
  // runOne refuses it too, and the tables list it instead of using it.
  EXPECT_THROW(runOne(spec, dir, false, "vertices=5000_seed=1", fakeRun(&calls)), Error);
  const auto summary = writeResults(dir);
  EXPECT_EQ(summary.config_differs, 1u);
  EXPECT_EQ(summary.finished, 3u);
  const auto f = readCsv(dir / "failures.csv");
  ASSERT_EQ(f.rows.size(), 1u);
  EXPECT_EQ(cell(f, 0, "id"), "vertices=5000_seed=1");
  EXPECT_EQ(cell(f, 0, "status"), "config_differs");
  EXPECT_NE(cell(f, 0, "error").find("planner.vertices is 1000"), std::string::npos);
  EXPECT_EQ(readCsv(dir / "runs.csv").rows.size(), 3u * 2u);
}

TEST(Resume, TheThreadCountIsNotADifference) {
  const auto dir = tempDir("threads");
  const auto spec = parse(kSweep);
  runExperiment(spec, dir, {1, false}, [](const Config& c, const fs::path& d) {
    Config t = c;
    t.recon.threads = 7;  // as the CLI sets it per run
    fake::writeFakeRun(t, d);
  });
  int calls = 0;
  const auto r = runExperiment(spec, dir, {1, false}, fakeRun(&calls));
  EXPECT_EQ(calls, 0);
  EXPECT_EQ(r.resumed, 4u);
  Config a, b;
  b.recon.threads = 3;
  EXPECT_EQ(configDifference(a, b), "");
  b.map.resolution = 0.05;
  EXPECT_EQ(configDifference(a, b), "map.resolution is 0.05 in the folder, 0.02 in the spec");
}

TEST(Report, CorruptAndMissingRunsAreListedNotDropped) {
  const auto dir = tempDir("absent");
  const auto spec = parse(kSweep);
  runExperiment(spec, dir, {1, false}, [](const Config& c, const fs::path& d) {
    if (c.planner.vertices == 5000 && c.recon.seed == 2) throw Error("planner exploded");
    fake::writeFakeRun(c, d);
  });
  std::ofstream(dir / "runs" / "vertices=2500_seed=2" / "run.json") << "{ not json";
  fs::remove_all(dir / "runs" / "vertices=5000_seed=1");
  const auto s = writeResults(dir);
  EXPECT_EQ(s.finished, 1u);
  EXPECT_EQ(s.failed, 1u);
  EXPECT_EQ(s.corrupt, 1u);
  EXPECT_EQ(s.missing, 1u);
  const auto f = readCsv(dir / "failures.csv");
  ASSERT_EQ(f.rows.size(), 3u);
  std::map<std::string, std::string> status;
  for (std::size_t i = 0; i < f.rows.size(); ++i) status[cell(f, i, "id")] = cell(f, i, "status");
  EXPECT_EQ(status, (std::map<std::string, std::string>{{"vertices=2500_seed=2", "corrupt"},
                                                        {"vertices=5000_seed=1", "missing"},
                                                        {"vertices=5000_seed=2", "failed"}}));
  writeReport(dir);
  const std::string html = readText(dir / "report.html");
  for (const char* row : {"data-status=\"corrupt\"><td>vertices=2500_seed=2</td>",
                          "data-status=\"missing\"><td>vertices=5000_seed=1</td>",
                          "data-status=\"failed\"><td>vertices=5000_seed=2</td>"})
    EXPECT_NE(html.find(row), std::string::npos) << row;
  EXPECT_NE(html.find("planner exploded"), std::string::npos);
  EXPECT_NE(html.find("corrupt runs: 1"), std::string::npos);
  EXPECT_NE(html.find("missing runs: 1"), std::string::npos);
}

TEST(Stats, BandsAreClippedIntervalsFromFiveRunsAndMinMaxBelow) {
  const PhysicalRange unit = physicalRange("coverage");
  EXPECT_EQ(unit.lo, 0.0);
  EXPECT_EQ(unit.hi, 1.0);
  EXPECT_EQ(physicalRange("t_plan_s").lo, 0.0);
  EXPECT_EQ(physicalRange("cumulative_path_length").lo, 0.0);
  EXPECT_TRUE(std::isinf(physicalRange("t_plan_s").hi));
  EXPECT_TRUE(std::isinf(physicalRange("something_new").lo));
  // n = 2: min-max, however wide the t interval (t = 12.7).
  Band b = bandOf(sampleStats({0.90, 0.98}), unit);
  EXPECT_FALSE(b.interval);
  EXPECT_EQ(b.lo, 0.90);
  EXPECT_EQ(b.hi, 0.98);
  // n = 5 near 1: the interval, its top clipped to exactly 1.
  const auto s5 = sampleStats({0.90, 0.95, 0.99, 1.0, 0.96});
  b = bandOf(s5, unit);
  EXPECT_TRUE(b.interval);
  EXPECT_EQ(b.hi, 1.0);
  EXPECT_DOUBLE_EQ(b.lo, s5.mean - s5.ci95);
  // n = 5 lengths near 0: the bottom clipped to exactly 0.
  b = bandOf(sampleStats({0.0, 0.0, 0.0, 0.0, 1.0}), physicalRange("path_length"));
  EXPECT_EQ(b.lo, 0.0);
  EXPECT_GT(b.hi, 0.2);
  EXPECT_TRUE(std::isnan(bandOf(sampleStats({}), unit).lo));
}

TEST(Stats, SummaryCsvCarriesTheClippedBands) {
  // Two seeds (as --quick): min-max; five seeds: the interval clipped to [0, 1] and [0, inf).
  const auto d2 = tempDir("band2"), d5 = tempDir("band5");
  runExperiment(parse("name: t\nbase: {recon: {max_scans: 1}}\nseeds: [1, 2]\n"), d2, {1, false},
                handMade({{1, {0.9, 0.0}}, {2, {0.99, 0.4}}}));
  const auto s2 = readCsv(d2 / "summary.csv");
  EXPECT_EQ(cell(s2, 0, "coverage_lo"), "0.9");
  EXPECT_EQ(cell(s2, 0, "coverage_hi"), "0.99");
  EXPECT_EQ(cell(s2, 0, "path_length_lo"), "0");
  EXPECT_EQ(cell(s2, 0, "path_length_hi"), "0.4");
  // The unclipped interval is still there for whoever wants it: 12.706 * 0.045 runs past 1.
  EXPECT_GT(parseNumber(cell(s2, 0, "coverage_mean")) + parseNumber(cell(s2, 0, "coverage_ci95")), 1.0);

  runExperiment(parse("name: t\nbase: {recon: {max_scans: 1}}\nseeds: [1, 2, 3, 4, 5]\n"), d5, {1, false},
                handMade({{1, {0.9, 0.0}}, {2, {0.95, 0.0}}, {3, {0.99, 0.0}}, {4, {1.0, 0.0}}, {5, {0.96, 1.0}}}));
  const auto s5 = readCsv(d5 / "summary.csv");
  const auto cov = sampleStats({0.9, 0.95, 0.99, 1.0, 0.96});
  EXPECT_EQ(cell(s5, 0, "coverage_hi"), "1");
  EXPECT_EQ(parseNumber(cell(s5, 0, "coverage_lo")), cov.mean - cov.ci95);
  EXPECT_EQ(cell(s5, 0, "path_length_lo"), "0");
  EXPECT_EQ(cell(s5, 0, "coverage_min"), "0.9");
  EXPECT_EQ(cell(s5, 0, "coverage_max"), "1");
  // The report draws exactly these bands: min-max dashed for n = 2, intervals for n = 5.
  writeReport(d2);
  writeReport(d5);
  EXPECT_NE(readText(d2 / "plots" / "coverage.svg").find("data-band=\"minmax\""), std::string::npos);
  EXPECT_EQ(readText(d2 / "plots" / "coverage.svg").find("data-band=\"ci95\""), std::string::npos);
  EXPECT_NE(readText(d5 / "plots" / "coverage.svg").find("data-band=\"ci95\""), std::string::npos);
}

TEST(Claims, TooFewRunsSaySoInsteadOfAVerdict) {
  auto table = [](const std::string& n) {
    std::string text = csvLine({"config", "planner.planner", "scan", "coverage_n", "coverage_mean", "coverage_ci95"});
    text += csvLine({"planner=ort", "ort", "1", n, "0.80", "0.01"});
    text += csvLine({"planner=rs", "rs", "1", n, "0.90", "0.01"});
    return parseCsv(text, "summary");
  };
  for (const char* n : {"2", "4"}) {
    const auto claims = evaluateClaims(table(n));
    const auto& c = claims[2];
    ASSERT_EQ(c.id, "c");
    EXPECT_EQ(c.verdict, Verdict::kTooFewRuns) << n;
    EXPECT_NE(c.reason.find(std::string("too few runs to decide: n = ") + n), std::string::npos) << c.reason;
    EXPECT_NE(c.reason.find("it would not hold"), std::string::npos) << c.reason;
  }
  EXPECT_EQ(evaluateClaims(table("5"))[2].verdict, Verdict::kFails);
}

TEST(Provenance, RunsCsvRecordsTheVersionAndTheCommit) {
  const auto dir = tempDir("prov");
  runExperiment(parse(kSweep), dir, {1, false}, fakeRun());
  const auto runs = readCsv(dir / "runs.csv");
  EXPECT_EQ(cell(runs, 0, "vantage_version"), vantage::version());
  // The test binary lies in a build tree inside the checkout: the commit is that checkout's HEAD.
  std::string head;
  if (std::FILE* p = ::popen(("git -C '" + std::string(VANTAGE_SOURCE_DIR) + "' rev-parse HEAD 2>/dev/null").c_str(), "r")) {
    std::array<char, 128> buf{};
    while (std::fgets(buf.data(), buf.size(), p)) head += buf.data();
    if (::pclose(p) != 0) head.clear();
  }
  while (!head.empty() && head.back() == '\n') head.pop_back();
  const std::string commit = cell(runs, 0, "vantage_commit");
  if (head.empty())
    EXPECT_EQ(commit, "unknown");
  else
    EXPECT_TRUE(commit == head || commit == head + "-dirty") << commit << " vs " << head;
  writeReport(dir);
  EXPECT_NE(readText(dir / "report.html").find("Vantage " + vantage::version() + ", commit " + commit),
            std::string::npos);
}

TEST(RunOne, RunsExactlyThatRunAndNamesAnUnknownOne) {
  const auto dir = tempDir("runone");
  const auto spec = parse(kSweep);
  int calls = 0;
  auto o = runOne(spec, dir, false, "vertices=5000_seed=2", fakeRun(&calls));
  EXPECT_EQ(o.status, RunStatus::kFinished);
  EXPECT_EQ(calls, 1);
  EXPECT_TRUE(fs::exists(dir / "experiment.yaml"));
  EXPECT_TRUE(fs::exists(dir / "runs" / "vertices=5000_seed=2" / "provenance.json"));
  EXPECT_EQ(std::distance(fs::directory_iterator(dir / "runs"), fs::directory_iterator()), 1);
  o = runOne(spec, dir, false, "vertices=5000_seed=2", fakeRun(&calls));
  EXPECT_EQ(o.status, RunStatus::kResumed);
  EXPECT_EQ(calls, 1);
  try {
    runOne(spec, dir, false, "vertices=7_seed=2", fakeRun(&calls));
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("has no run 'vertices=7_seed=2'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("--list-runs"), std::string::npos) << e.what();
  }
  // A run that throws leaves error.txt, and the local runner then reruns only it.
  o = runOne(spec, dir, false, "vertices=2500_seed=1", [](const Config&, const fs::path&) { throw Error("boom"); });
  EXPECT_EQ(o.status, RunStatus::kFailed);
  EXPECT_EQ(readText(dir / "runs" / "vertices=2500_seed=1" / "error.txt"), "boom\n");
  const auto r = runExperiment(spec, dir, {1, false}, fakeRun(&calls));
  EXPECT_EQ(r.resumed, 1u);
  EXPECT_EQ(r.finished, 3u);
}

TEST(Spec, ConfigAndSetApplyToTheBaseAndRefuseSweptKeys) {
  const auto dir = tempDir("overrides");
  std::ofstream(dir / "c.yaml") << "map: {resolution: 0.04}\nplanner: {step: 0.4}\n";
  const auto spec = withBaseOverrides(parse(kSweep), dir / "c.yaml", {"planner.step=0.2", "utility.metric=vuv"});
  EXPECT_EQ(spec.base.map.resolution, 0.04);
  EXPECT_EQ(spec.base.planner.step, 0.2);  // --set after --config
  EXPECT_EQ(spec.base.utility.metric, "vuv");
  EXPECT_EQ(spec.base.recon.max_scans, 2);  // the experiment's own base stays
  for (const auto& r : expandRuns(spec)) EXPECT_EQ(r.config.map.resolution, 0.04);
  auto error = [&](const std::vector<std::string>& sets) -> std::string {
    try {
      withBaseOverrides(parse(kSweep), {}, sets);
    } catch (const Error& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_NE(error({"planner.vertices=10"}).find("--set planner.vertices=10: 'planner.vertices' is swept"),
            std::string::npos);
  EXPECT_NE(error({"recon.seed=3"}).find("--set recon.seed=3: seeds come from"), std::string::npos);
  EXPECT_NE(error({"planner.nope=3"}).find("--set planner.nope=3"), std::string::npos);
  EXPECT_THROW(withBaseOverrides(parse(kSweep), dir / "absent.yaml", {}), Error);
}
