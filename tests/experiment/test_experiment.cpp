#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <fstream>
#include <map>
#include <mutex>
#include <regex>
#include <set>
#include <sstream>

#include "vantage/core/error.h"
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

fs::path tempDir(const std::string& name) { return fake::tempDir("vantage_test_exp", name); }
using fake::readText;

ExperimentSpec parse(const std::string& yaml) {
  return parseExperiment(yaml, "test.yaml", fs::temp_directory_path());
}

std::string errorOf(const std::string& yaml) {
  try {
    parse(yaml);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

const char* kTwoAxes = R"(
name: two
base: {recon: {max_scans: 3}}
sweep:
  planner.planner: [ort, rs]
  planner.vertices: [2500, 5000]
seeds: {count: 2, first: 3}
)";

RunFunction fakeRun() {
  return [](const Config& c, const fs::path& dir) { fake::writeFakeRun(c, dir); };
}

const fs::path kSource = VANTAGE_SOURCE_DIR;

}  // namespace

TEST(Spec, ExpansionOrderIdsAndConfigs) {
  const auto spec = parse(kTwoAxes);
  const auto runs = expandRuns(spec);
  const std::vector<std::string> ids = {
      "planner=ort_vertices=2500_seed=3", "planner=ort_vertices=2500_seed=4",
      "planner=ort_vertices=5000_seed=3", "planner=ort_vertices=5000_seed=4",
      "planner=rs_vertices=2500_seed=3",  "planner=rs_vertices=2500_seed=4",
      "planner=rs_vertices=5000_seed=3",  "planner=rs_vertices=5000_seed=4"};
  ASSERT_EQ(runs.size(), ids.size());
  for (std::size_t i = 0; i < ids.size(); ++i) EXPECT_EQ(runs[i].id, ids[i]);
  EXPECT_EQ(runs[5].config_id, "planner=rs_vertices=2500");
  EXPECT_EQ(runs[5].config.planner.planner, "rs");
  EXPECT_EQ(runs[5].config.planner.vertices, 2500);
  EXPECT_EQ(runs[5].config.recon.seed, 4u);
  EXPECT_EQ(runs[5].config.recon.max_scans, 3);
  ASSERT_EQ(runs[5].params.size(), 2u);
  EXPECT_EQ(runs[5].params[1].key, "planner.vertices");
  EXPECT_EQ(runs[5].params[1].value, "2500");
  // No sweep: one configuration, ids from the seed only.
  const auto plain = expandRuns(parse("name: p\nseeds: [5, 7]\n"));
  ASSERT_EQ(plain.size(), 2u);
  EXPECT_EQ(plain[1].id, "seed=7");
  EXPECT_EQ(plain[1].config_id, "base");
}

TEST(Spec, ErrorsNameTheFileAndKey) {
  std::string e = errorOf("name: x\nsweep: {planner.vertcies: [1, 2]}\nseeds: [1]\n");
  EXPECT_NE(e.find("test.yaml"), std::string::npos) << e;
  EXPECT_NE(e.find("planner.vertcies"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown key"), std::string::npos) << e;
  e = errorOf("name: x\nsweep: {planner.vertices: []}\nseeds: [1]\n");
  EXPECT_NE(e.find("planner.vertices"), std::string::npos) << e;
  EXPECT_NE(e.find("empty"), std::string::npos) << e;
  e = errorOf("name: x\nsweep: {planner.vertices: [100, abc]}\nseeds: [1]\n");
  EXPECT_NE(e.find("abc"), std::string::npos) << e;
  e = errorOf("name: x\nseeds: []\n");
  EXPECT_NE(e.find("'seeds'"), std::string::npos) << e;
  e = errorOf("name: x\n");
  EXPECT_NE(e.find("seeds"), std::string::npos) << e;
  e = errorOf("name: x\nseeds: [1, 1]\n");
  EXPECT_NE(e.find("twice"), std::string::npos) << e;
  e = errorOf("name: x\nseeds: {first: 2}\n");
  EXPECT_NE(e.find("count"), std::string::npos) << e;
  e = errorOf("name: x\nsweeps: {}\nseeds: [1]\n");
  EXPECT_NE(e.find("unknown key 'sweeps'"), std::string::npos) << e;
  e = errorOf("name: x\nsweep: {recon.seed: [1, 2]}\nseeds: [1]\n");
  EXPECT_NE(e.find("recon.seed"), std::string::npos) << e;
  e = errorOf("name: x\nsweep: {planner.vertices: 5}\nseeds: [1]\n");
  EXPECT_NE(e.find("expected a list"), std::string::npos) << e;
  e = errorOf("name: x\nbase_config: no-such-file.yaml\nseeds: [1]\n");
  EXPECT_NE(e.find("no-such-file.yaml"), std::string::npos) << e;
  e = errorOf("name: x\nbase: {planner: {vertices: -3}}\nseeds: [1]\n");
  EXPECT_NE(e.find("planner.vertices"), std::string::npos) << e;
  e = errorOf(
      "name: x\nsweep: {planner.vertices: [10, 20]}\nseeds: [1]\nquick: {set: {planner.vertices: 5}}\n");
  EXPECT_NE(e.find("quick.set.planner.vertices"), std::string::npos) << e;
  e = errorOf("name: x\nseeds: [1]\nquick: {set: {planner.nope: 5}}\n");
  EXPECT_NE(e.find("planner.nope"), std::string::npos) << e;
}

TEST(Spec, BaseConfigIsRelativeToTheExperimentFile) {
  const auto dir = tempDir("baseconfig");
  fs::create_directories(dir / "configs");
  std::ofstream(dir / "configs" / "c.yaml") << "planner: {vertices: 1234}\nutility: {metric: sig}\n";
  std::ofstream(dir / "e.yaml")
      << "name: e\nbase_config: configs/c.yaml\nbase: {utility: {metric: rsv}}\nseeds: [1]\n";
  const auto spec = loadExperiment(dir / "e.yaml");
  EXPECT_EQ(spec.base.planner.vertices, 1234);
  EXPECT_EQ(spec.base.utility.metric, "rsv");  // base is applied over base_config
}

TEST(Spec, QuickScalesVerticesCapsScansAndKeepsFirstSeeds) {
  const auto spec = loadExperiment(kSource / "experiments" / "paper-tree-size.yaml");
  const auto runs = expandRuns(resolveSpec(spec, true));
  ASSERT_EQ(runs.size(), 10u);  // 5 K x 2 seeds
  std::vector<int> ks;
  for (const auto& r : runs) {
    EXPECT_EQ(r.config.recon.max_scans, 4);
    EXPECT_TRUE(r.seed == 1 || r.seed == 2);
    if (r.seed == 1) ks.push_back(r.config.planner.vertices);
  }
  // One factor 1000 / 40000 keeps the ratios: 2500 -> 62.5 -> 63.
  EXPECT_EQ(ks, (std::vector<int>{63, 125, 250, 500, 1000}));
  EXPECT_EQ(runs[0].id, "vertices=63_seed=1");

  // Defaults when quick is absent, a set override, a base K below the cap is left alone.
  auto s2 = parse("name: q\nbase: {planner: {vertices: 800}, recon: {max_scans: 3}}\nseeds: {count: 5}\n");
  auto r2 = expandRuns(resolveSpec(s2, true));
  ASSERT_EQ(r2.size(), 2u);
  EXPECT_EQ(r2[0].config.planner.vertices, 800);
  EXPECT_EQ(r2[0].config.recon.max_scans, 3);
  auto s3 = parse(
      "name: q\nbase: {planner: {vertices: 20000}}\nseeds: [4, 5, 6]\nquick: {seeds: 1, set: {planner.step: "
      "0.5}}\n");
  auto r3 = expandRuns(resolveSpec(s3, true));
  ASSERT_EQ(r3.size(), 1u);
  EXPECT_EQ(r3[0].seed, 4u);
  EXPECT_EQ(r3[0].config.planner.vertices, 1000);
  EXPECT_EQ(r3[0].config.planner.step, 0.5);
  EXPECT_EQ(r3[0].config.recon.max_scans, 4);
  // Without quick nothing changes.
  EXPECT_EQ(expandRuns(resolveSpec(s3, false)).size(), 3u);
}

TEST(Spec, PaperStudies) {
  const auto tree = expandRuns(loadExperiment(kSource / "experiments" / "paper-tree-size.yaml"));
  ASSERT_EQ(tree.size(), 50u);
  std::set<int> ks;
  for (const auto& r : tree) {
    ks.insert(r.config.planner.vertices);
    EXPECT_EQ(r.config.planner.planner, "ort");
    EXPECT_EQ(r.config.utility.metric, "vuv");
    EXPECT_EQ(r.config.utility.distance, "none");
    EXPECT_EQ(r.config.recon.max_scans, 25);
  }
  EXPECT_EQ(ks, (std::set<int>{2500, 5000, 10000, 20000, 40000}));
  EXPECT_EQ(tree.back().seed, 10u);
  const auto rs = expandRuns(loadExperiment(kSource / "experiments" / "paper-ort-vs-rs.yaml"));
  ASSERT_EQ(rs.size(), 20u);
  EXPECT_EQ(rs[0].config.planner.planner, "ort");
  EXPECT_EQ(rs[10].config.planner.planner, "rs");
  for (const auto& r : rs) EXPECT_EQ(r.config.planner.vertices, 20000);
  for (const auto& r : rs) EXPECT_EQ(r.config.utility.metric, "vuv");
  const auto metrics = expandRuns(loadExperiment(kSource / "experiments" / "paper-metrics.yaml"));
  ASSERT_EQ(metrics.size(), 40u);
  std::vector<std::string> ms;
  for (std::size_t i = 0; i < metrics.size(); i += 10) ms.push_back(metrics[i].config.utility.metric);
  EXPECT_EQ(ms, (std::vector<std::string>{"fig", "vuv", "sig", "rsv"}));
  for (const auto& r : metrics) EXPECT_EQ(r.config.planner.vertices, 20000);
}

TEST(Spec, LinkedKeysTakeTheirValuesTogether) {
  const auto spec = parse(
      "name: x\nsweep:\n  robot.translation_error, robot.rotation_error: [[0, 0], [0.002, 0.003]]\n"
      "  registration.enabled: [true, false]\nseeds: [1, 2]\n");
  const auto runs = expandRuns(spec);
  ASSERT_EQ(runs.size(), 8u);  // 2 linked values x 2 x 2 seeds, not 2 x 2 x 2 x 2 seeds
  EXPECT_EQ(runs[4].id, "translation-error+rotation-error=0.002+0.003_enabled=true_seed=1");
  EXPECT_DOUBLE_EQ(runs[4].config.robot.translation_error, 0.002);
  EXPECT_DOUBLE_EQ(runs[4].config.robot.rotation_error, 0.003);
  EXPECT_DOUBLE_EQ(runs[0].config.robot.rotation_error, 0.0);
  EXPECT_EQ(runs[4].params[0].value, "[0.002, 0.003]");
  // Round trip through the resolved file.
  const auto again = expandRuns(parse(specToYaml(spec)));
  ASSERT_EQ(again.size(), runs.size());
  for (std::size_t i = 0; i < runs.size(); ++i) EXPECT_EQ(again[i].id, runs[i].id);
  // Errors: a value of the wrong length, a key swept twice, a --set of a linked key.
  std::string e = errorOf("name: x\nsweep: {\"robot.translation_error, robot.rotation_error\": [[0.1]]}\nseeds: [1]\n");
  EXPECT_NE(e.find("expected a list of 2 values"), std::string::npos) << e;
  e = errorOf("name: x\nsweep: {\"robot.translation_error, robot.rotation_error\": [[0, 0]], robot.rotation_error: [0]}\nseeds: [1]\n");
  EXPECT_NE(e.find("already swept"), std::string::npos) << e;
  e = errorOf("name: x\nsweep: {\"robot.translation_error, robot.rotation_errr\": [[0, 0]]}\nseeds: [1]\n");
  EXPECT_NE(e.find("rotation_errr"), std::string::npos) << e;
  EXPECT_THROW(withBaseOverrides(spec, {}, {"robot.rotation_error=0.1"}), Error);
}

TEST(Spec, ResolvedSpecRoundTrips) {
  const auto spec = resolveSpec(loadExperiment(kSource / "experiments" / "paper-tree-size.yaml"), true);
  const auto again = parse(specToYaml(spec));
  const auto a = expandRuns(spec), b = expandRuns(again);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].id, b[i].id);
    EXPECT_EQ(configToYaml(a[i].config), configToYaml(b[i].config));
  }
}

TEST(Stats, StudentTQuantilesAndThreeValues) {
  EXPECT_NEAR(studentTQuantile(0.975, 1), 12.706204736174707, 1e-9);
  EXPECT_NEAR(studentTQuantile(0.975, 2), 4.302652729911275, 1e-9);
  EXPECT_NEAR(studentTQuantile(0.975, 9), 2.2621571627409915, 1e-9);
  EXPECT_NEAR(studentTQuantile(0.975, 30), 2.0422724563012373, 1e-9);
  EXPECT_NEAR(studentTCdf(0.0, 5), 0.5, 1e-15);
  // 1, 2, 4: mean 7/3, variance ((4/3)^2 + (1/3)^2 + (5/3)^2) / 2 = 7/3, CI 4.302653 sqrt(7/3) / sqrt(3).
  const auto s = sampleStats({1.0, 2.0, 4.0});
  EXPECT_EQ(s.n, 3);
  EXPECT_NEAR(s.mean, 7.0 / 3.0, 1e-15);
  EXPECT_NEAR(s.stddev, std::sqrt(7.0 / 3.0), 1e-14);
  EXPECT_NEAR(s.ci95, 4.302652729911275 * std::sqrt(7.0 / 3.0) / std::sqrt(3.0), 1e-9);
  const auto one = sampleStats({5.0});
  EXPECT_EQ(one.n, 1);
  EXPECT_EQ(one.mean, 5.0);
  EXPECT_TRUE(std::isnan(one.stddev));
  EXPECT_TRUE(std::isnan(one.ci95));
}

TEST(Csv, QuotingAndNumbersRoundTrip) {
  const std::string line = csvLine({"a", "b,c", "say \"hi\"", ""});
  EXPECT_EQ(line, "a,\"b,c\",\"say \"\"hi\"\"\",\n");
  const auto t = parseCsv("x,y,z,w\n" + line, "t");
  ASSERT_EQ(t.rows.size(), 1u);
  EXPECT_EQ(t.rows[0][1], "b,c");
  EXPECT_EQ(t.rows[0][2], "say \"hi\"");
  EXPECT_EQ(t.rows[0][3], "");
  const double v = 0.1 + 0.2;
  EXPECT_EQ(parseNumber(formatNumber(v)), v);
  EXPECT_EQ(formatNumber(0.25), "0.25");
  EXPECT_TRUE(std::isnan(parseNumber("")));
  EXPECT_THROW(parseCsv("a,b\n1\n", "t"), Error);
}

TEST(Runner, RunsEveryRunAndWritesTables) {
  const auto dir = tempDir("all");
  std::atomic<int> calls{0};
  std::vector<Progress> seen;  // the callback is serialised by the runner
  const auto r = runExperiment(
      parse(kTwoAxes), dir, {2, false},
      [&](const Config& c, const fs::path& d) {
        ++calls;
        fake::writeFakeRun(c, d);
      },
      [&](const Progress& p) { seen.push_back(p); });
  EXPECT_EQ(calls, 8);
  ASSERT_FALSE(seen.empty());
  EXPECT_EQ(seen.front().done, 0u);
  EXPECT_TRUE(seen.back().finished);
  EXPECT_EQ(seen.back().done, 8u);
  EXPECT_EQ(seen.back().running, 0u);
  EXPECT_EQ(seen.back().eta_s, 0.0);
  std::size_t max_running = 0;
  for (const auto& p : seen) max_running = std::max(max_running, p.running);
  EXPECT_GE(max_running, 1u);
  EXPECT_LE(max_running, 2u);
  EXPECT_EQ(r.finished, 8u);
  EXPECT_EQ(r.failed, 0u);
  EXPECT_TRUE(fs::exists(dir / "experiment.yaml"));
  const auto runs = readCsv(dir / "runs.csv");
  EXPECT_EQ(runs.rows.size(), 8u * 3u);
  for (const char* col : {"id", "seed", "planner.planner", "planner.vertices", "scan", "coverage",
                          "coverage_increment", "voxel_coverage", "unknown_volume_m3", "t_plan_s", "t_move_s",
                          "t_update_s", "efficiency", "path_length", "best_utility", "points_added",
                          "cumulative_path_length", "planner_vertices", "registration_fitness"})
    EXPECT_GE(runs.column(col), 0) << col;
  const auto summary = readCsv(dir / "summary.csv");
  EXPECT_EQ(summary.rows.size(), 4u * 3u);  // 4 configurations x 3 scans
  // A cell against the fake's formula: seeds 3 and 4 at scan 2 of ort, K = 5000.
  Config c;
  c.planner.vertices = 5000;
  c.recon.seed = 3;
  const double a = fake::fakeCoverage(c, 2);
  c.recon.seed = 4;
  const double b = fake::fakeCoverage(c, 2);
  const auto row = summary.rows[1 * 3 + 1];
  EXPECT_EQ(row[0], "planner=ort_vertices=5000");
  EXPECT_EQ(row[static_cast<std::size_t>(summary.column("scan"))], "2");
  EXPECT_EQ(row[static_cast<std::size_t>(summary.column("coverage_n"))], "2");
  EXPECT_NEAR(parseNumber(row[static_cast<std::size_t>(summary.column("coverage_mean"))]), (a + b) / 2,
              1e-15);
  EXPECT_NEAR(parseNumber(row[static_cast<std::size_t>(summary.column("coverage_std"))]),
              std::abs(a - b) / std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(parseNumber(row[static_cast<std::size_t>(summary.column("coverage_ci95"))]),
              12.706204736174707 * std::abs(a - b) / 2.0, 1e-9);
  // Cumulative path length at scan 3 = 2 planned moves of 0.5 + K / 20000.
  EXPECT_NEAR(
      parseNumber(
          summary.rows[1 * 3 + 2][static_cast<std::size_t>(summary.column("cumulative_path_length_mean"))]),
      2 * (0.5 + 0.25), 1e-12);
  // A different experiment in the same folder is refused.
  EXPECT_THROW(runExperiment(parse("name: other\nseeds: [1]\n"), dir, {1, false}, fakeRun()), Error);
}

TEST(Runner, SummaryStatisticsOfThreeSeeds) {
  // Three seeds with coverages at scan 1 chosen as 0.1, 0.2, 0.4 (hand-computed stats above).
  const auto dir = tempDir("three");
  const std::map<std::uint64_t, double> cov = {{1, 0.1}, {2, 0.2}, {3, 0.4}};
  runExperiment(parse("name: t\nbase: {recon: {max_scans: 1}}\nseeds: [1, 2, 3]\n"), dir, {1, false},
                [&](const Config& c, const fs::path& d) {
                  nlohmann::json j = {{"format", "vantage-run"},
                                      {"version", 1},
                                      {"config", nlohmann::json::parse(configToJson(c))},
                                      {"iterations", {{{"scan", 1}, {"coverage", cov.at(c.recon.seed)}}}},
                                      {"summary", {{"status", "max_scans"}}}};
                  writeFileAtomic(d / "run.json", j.dump());
                });
  const auto s = readCsv(dir / "summary.csv");
  ASSERT_EQ(s.rows.size(), 1u);
  const auto& row = s.rows[0];
  EXPECT_EQ(row[static_cast<std::size_t>(s.column("coverage_n"))], "3");
  const double mean = (0.1 + 0.2 + 0.4) / 3, sd = std::sqrt(7.0 / 3.0) / 10.0;
  EXPECT_NEAR(parseNumber(row[static_cast<std::size_t>(s.column("coverage_mean"))]), mean, 1e-15);
  EXPECT_NEAR(parseNumber(row[static_cast<std::size_t>(s.column("coverage_std"))]), sd, 1e-14);
  EXPECT_NEAR(parseNumber(row[static_cast<std::size_t>(s.column("coverage_ci95"))]),
              4.302652729911275 * sd / std::sqrt(3.0), 1e-9);
}

TEST(Runner, MilestonesGiveRobotTimeToCoverageAndMedians) {
  // Three seeds, three scans each, hand-made: coverage and times per scan.
  const auto dir = tempDir("milestones");
  const std::map<std::uint64_t, std::vector<double>> cov = {
      {1, {0.5, 0.92, 0.96}}, {2, {0.5, 0.85, 0.91}}, {3, {0.5, 0.95, 0.97}}};
  runExperiment(parse("name: t\nbase: {recon: {max_scans: 3}}\nseeds: [1, 2, 3]\n"), dir, {1, false},
                [&](const Config& c, const fs::path& d) {
                  nlohmann::json its = nlohmann::json::array();
                  for (int i = 0; i < 3; ++i)
                    its.push_back({{"scan", i + 1},
                                   {"coverage", cov.at(c.recon.seed)[static_cast<std::size_t>(i)]},
                                   {"t_plan_s", i == 0 ? 0.0 : 0.5},
                                   {"t_move_s", i == 0 ? 0.0 : 10.0 * static_cast<double>(c.recon.seed)},
                                   {"t_update_s", 0.25},
                                   {"path_length", i == 0 ? 0.0 : 2.0}});
                  nlohmann::json j = {{"format", "vantage-run"},
                                      {"version", 1},
                                      {"config", nlohmann::json::parse(configToJson(c))},
                                      {"iterations", its},
                                      {"summary", {{"status", "max_scans"}}}};
                  writeFileAtomic(d / "run.json", j.dump());
                });
  // Robot time after scan k: 0.25 + (k - 1) (0.75 + 10 seed).
  const auto m = readCsv(dir / "milestones.csv");
  ASSERT_EQ(m.rows.size(), 3u);
  const auto at = [&](std::size_t r, const char* c) { return m.rows[r][static_cast<std::size_t>(m.column(c))]; };
  EXPECT_DOUBLE_EQ(parseNumber(at(0, "robot_time_to_90_s")), 0.25 + 10.75);      // seed 1: scan 2
  EXPECT_DOUBLE_EQ(parseNumber(at(0, "robot_time_to_95_s")), 0.25 + 2 * 10.75);  // scan 3
  EXPECT_DOUBLE_EQ(parseNumber(at(1, "robot_time_to_90_s")), 0.25 + 2 * 20.75);  // seed 2: scan 3
  EXPECT_EQ(at(1, "robot_time_to_95_s"), "inf");                                // never
  EXPECT_DOUBLE_EQ(parseNumber(at(2, "robot_time_to_95_s")), 0.25 + 30.75);      // seed 3: scan 2
  EXPECT_DOUBLE_EQ(parseNumber(at(0, "path_length_total")), 4.0);
  EXPECT_DOUBLE_EQ(parseNumber(at(0, "plan_time_mean_s")), 0.5);
  // Medians: 95 % is reached by 2 of 3 runs, so the median is the larger finite one.
  const auto s = readCsv(dir / "milestones_summary.csv");
  ASSERT_EQ(s.rows.size(), 1u);
  const auto med = [&](const char* c) { return s.rows[0][static_cast<std::size_t>(s.column(c))]; };
  EXPECT_EQ(med("reached_95"), "2");
  EXPECT_DOUBLE_EQ(parseNumber(med("robot_time_to_95_s_median")), 0.25 + 30.75);  // of 21.75, 31, inf
  EXPECT_DOUBLE_EQ(parseNumber(med("robot_time_to_90_s_median")), 0.25 + 30.75);  // of 11, 31, 41.75
  // runs.csv has the cumulative robot time, and the curve starts at zero coverage.
  const auto runs = readCsv(dir / "runs.csv");
  EXPECT_DOUBLE_EQ(parseNumber(runs.rows[2][static_cast<std::size_t>(runs.column("robot_time_s"))]), 0.25 + 2 * 10.75);
  const auto curve = readCsv(dir / "coverage_time.csv");
  EXPECT_EQ(curve.rows.size(), 121u);
  EXPECT_DOUBLE_EQ(parseNumber(curve.rows[0][static_cast<std::size_t>(curve.column("coverage_median"))]), 0.0);
  EXPECT_DOUBLE_EQ(parseNumber(curve.rows.back()[static_cast<std::size_t>(curve.column("coverage_median"))]), 0.96);
}

TEST(Runner, EarlyStopCarriesCoverageForwardAndExcludesPerScanFigures) {
  const auto dir = tempDir("early");
  runExperiment(parse("name: t\nbase: {recon: {max_scans: 4}}\nseeds: [1, 2, 3]\n"), dir, {1, false},
                [](const Config& c, const fs::path& d) {
                  fake::writeFakeRun(c, d, c.recon.seed == 2 ? 2 : -1, "no_gain");
                });
  const auto s = readCsv(dir / "summary.csv");
  ASSERT_EQ(s.rows.size(), 4u);
  auto cell = [&](int scan, const std::string& col) {
    return s.rows[static_cast<std::size_t>(scan - 1)][static_cast<std::size_t>(s.column(col))];
  };
  EXPECT_EQ(cell(3, "coverage_n"), "3");
  EXPECT_EQ(cell(3, "unknown_volume_m3_n"), "3");
  EXPECT_EQ(cell(3, "cumulative_path_length_n"), "3");
  EXPECT_EQ(cell(3, "efficiency_n"), "2");
  EXPECT_EQ(cell(3, "t_plan_s_n"), "2");
  EXPECT_EQ(cell(2, "efficiency_n"), "3");
  Config c;
  double expect = 0;
  for (std::uint64_t seed : {1, 2, 3}) {
    c.recon.seed = seed;
    expect += fake::fakeCoverage(c, seed == 2 ? 2 : 4);
  }
  EXPECT_NEAR(parseNumber(cell(4, "coverage_mean")), expect / 3, 1e-15);
}

TEST(Runner, FailuresAreRecordedAndOthersContinue) {
  const auto dir = tempDir("fail");
  std::atomic<int> calls{0};
  const auto r = runExperiment(parse(kTwoAxes), dir, {3, false}, [&](const Config& c, const fs::path& d) {
    ++calls;
    if (c.planner.planner == "rs" && c.planner.vertices == 5000 && c.recon.seed == 3)
      throw Error("simulated failure, seed 3");
    fake::writeFakeRun(c, d);
  });
  EXPECT_EQ(calls, 8);
  EXPECT_EQ(r.failed, 1u);
  EXPECT_EQ(r.finished, 7u);
  EXPECT_EQ(r.runs[6].status, RunStatus::kFailed);
  EXPECT_EQ(r.runs[6].error, "simulated failure, seed 3");
  EXPECT_EQ(readText(dir / "runs" / "planner=rs_vertices=5000_seed=3" / "error.txt"),
            "simulated failure, seed 3\n");
  const auto f = readCsv(dir / "failures.csv");
  ASSERT_EQ(f.rows.size(), 1u);
  EXPECT_EQ(f.rows[0][0], "planner=rs_vertices=5000_seed=3");
  EXPECT_EQ(f.rows[0][static_cast<std::size_t>(f.column("error"))], "simulated failure, seed 3");
  EXPECT_EQ(readCsv(dir / "runs.csv").rows.size(), 7u * 3u);
  const auto s = readCsv(dir / "summary.csv");
  EXPECT_EQ(s.rows[3 * 3][static_cast<std::size_t>(s.column("coverage_n"))], "1");
}

TEST(Runner, ResumeLosesNothingAndRepeatsNothing) {
  const auto dir = tempDir("resume");
  const auto spec = parse(kTwoAxes);
  std::mutex m;
  std::map<std::string, int> calls, successes;
  auto id = [](const fs::path& d) { return d.filename().string(); };
  // First attempt: two runs die after their first scan (one throws, one returns with a running
  // run.json), one more run is left behind as if the process was killed (partial folder).
  runExperiment(spec, dir, {2, false}, [&](const Config& c, const fs::path& d) {
    {
      std::lock_guard l(m);
      ++calls[id(d)];
    }
    if (id(d) == "planner=ort_vertices=5000_seed=4") {
      fake::writeFakeRun(c, d, 1, "running");
      throw std::runtime_error("killed mid-way");
    }
    if (id(d) == "planner=rs_vertices=2500_seed=3") {
      fake::writeFakeRun(c, d, 2, "running");
      return;
    }
    fake::writeFakeRun(c, d);
    std::lock_guard l(m);
    ++successes[id(d)];
  });
  EXPECT_EQ(readCsv(dir / "failures.csv").rows.size(), 2u);
  // The killed run: a finished run rolled back to a partial one with a stray file.
  const fs::path killed = dir / "runs" / "planner=rs_vertices=5000_seed=4";
  {
    Config c;
    c.planner.planner = "rs";
    c.planner.vertices = 5000;
    c.recon.seed = 4;
    c.recon.max_scans = 3;
    fs::remove_all(killed);
    fs::create_directories(killed);
    fake::writeFakeRun(c, killed, 2, "running");
    std::ofstream(killed / "stray.tmp") << "x";
    --successes["planner=rs_vertices=5000_seed=4"];
  }
  std::map<std::string, int> second_calls;
  const auto r = runExperiment(spec, dir, {2, false}, [&](const Config& c, const fs::path& d) {
    std::lock_guard l(m);
    EXPECT_FALSE(fs::exists(d / "run.json"));  // the partial folder was cleared
    EXPECT_FALSE(fs::exists(d / "stray.tmp"));
    ++second_calls[id(d)];
    ++successes[id(d)];
    fake::writeFakeRun(c, d);
  });
  EXPECT_EQ(second_calls, (std::map<std::string, int>{{"planner=ort_vertices=5000_seed=4", 1},
                                                      {"planner=rs_vertices=2500_seed=3", 1},
                                                      {"planner=rs_vertices=5000_seed=4", 1}}));
  EXPECT_EQ(r.resumed, 5u);
  EXPECT_EQ(r.finished, 3u);
  for (const auto& run : expandRuns(spec)) EXPECT_EQ(successes[run.id], 1) << run.id;
  EXPECT_EQ(readCsv(dir / "failures.csv").rows.size(), 0u);
  EXPECT_EQ(readCsv(dir / "runs.csv").rows.size(), 8u * 3u);
  // A third invocation runs nothing.
  const auto again = runExperiment(spec, dir, {2, false},
                                   [&](const Config&, const fs::path&) { ADD_FAILURE() << "ran again"; });
  EXPECT_EQ(again.resumed, 8u);
}

TEST(Runner, OneAndFourJobsGiveIdenticalTables) {
  const auto d1 = tempDir("jobs1"), d4 = tempDir("jobs4");
  const auto spec = parse(kTwoAxes);
  runExperiment(spec, d1, {1, false}, fakeRun());
  runExperiment(spec, d4, {4, false}, fakeRun());
  EXPECT_EQ(readText(d1 / "runs.csv"), readText(d4 / "runs.csv"));
  EXPECT_EQ(readText(d1 / "summary.csv"), readText(d4 / "summary.csv"));
  EXPECT_FALSE(readText(d1 / "summary.csv").empty());
  // writeResults is re-runnable and gives the same tables.
  const std::string before = readText(d4 / "summary.csv");
  writeResults(d4);
  EXPECT_EQ(readText(d4 / "summary.csv"), before);
}

TEST(Runner, QuickRunsTheScaledRuns) {
  const auto dir = tempDir("quick");
  std::mutex m;
  std::set<int> ks;
  std::set<int> scans;
  const auto r = runExperiment(loadExperiment(kSource / "experiments" / "paper-tree-size.yaml"), dir,
                               {2, true}, [&](const Config& c, const fs::path& d) {
                                 {
                                   std::lock_guard l(m);
                                   ks.insert(c.planner.vertices);
                                   scans.insert(c.recon.max_scans);
                                 }
                                 fake::writeFakeRun(c, d);
                               });
  EXPECT_EQ(r.runs.size(), 10u);
  EXPECT_EQ(ks, (std::set<int>{63, 125, 250, 500, 1000}));
  EXPECT_EQ(scans, (std::set<int>{4}));
  EXPECT_TRUE(fs::exists(dir / "runs" / "vertices=1000_seed=2" / "run.json"));
}

TEST(Progress, TerminalRedrawsAndPlainPrintsLines) {
  Progress p;
  p.total = 10;
  p.done = 3;
  p.resumed = 1;
  p.running = 2;
  p.failed = 1;
  p.elapsed_s = 65;
  p.eta_s = 3725;
  EXPECT_EQ(ProgressBar::format(p),
            "[#########...............] 3/10 done (1 resumed), 2 running, 1 failed, 00:01:05 elapsed, "
            "01:02:05 left");
  std::ostringstream tty, plain;
  ProgressBar bt(tty, true), bp(plain, false);
  for (ProgressBar* b : {&bt, &bp}) {
    Progress q = p;
    (*b)(q);
    q.running = 3;  // a run started: no new plain line
    (*b)(q);
    q.done = 4;
    (*b)(q);
    q.finished = true;
    (*b)(q);
  }
  const std::string t = tty.str(), l = plain.str();
  EXPECT_EQ(std::count(t.begin(), t.end(), '\r'), 4);
  EXPECT_EQ(std::count(t.begin(), t.end(), '\n'), 1);
  EXPECT_EQ(l.find('\r'), std::string::npos);
  EXPECT_EQ(std::count(l.begin(), l.end(), '\n'), 2);
  p.eta_s = -1;
  EXPECT_NE(ProgressBar::format(p).find("--:--:-- left"), std::string::npos);
}

TEST(Runner, ARunThatThrowsAfterAFinishedRunJsonCountsAsFailedAndIsRepeated) {
  const auto dir = tempDir("throwlate");
  const auto spec = parse("name: t\nbase: {recon: {max_scans: 2}}\nseeds: [1, 2]\n");
  auto r = runExperiment(spec, dir, {1, false}, [](const Config& c, const fs::path& d) {
    fake::writeFakeRun(c, d);
    if (c.recon.seed == 2) throw Error("failed while writing the last files");
  });
  EXPECT_EQ(r.failed, 1u);
  EXPECT_EQ(runFolderState(dir / "runs" / "seed=2"), RunFolderState::kUnfinished);
  EXPECT_EQ(readCsv(dir / "runs.csv").rows.size(), 2u);  // seed 1 only
  int calls = 0;
  r = runExperiment(spec, dir, {1, false}, [&](const Config& c, const fs::path& d) {
    ++calls;
    fake::writeFakeRun(c, d);
  });
  EXPECT_EQ(calls, 1);
  EXPECT_EQ(r.resumed, 1u);
  EXPECT_EQ(readCsv(dir / "runs.csv").rows.size(), 4u);
}
