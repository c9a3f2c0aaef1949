// The benchmark report's invariants on a tiny quick run (no timing assertions).
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "vantage/core/error.h"
#include "vantage/experiment/benchmark.h"

namespace vantage::experiment {
namespace {

TEST(Benchmark, QuickRunReportHoldsItsInvariants) {
  BenchOptions opt;
  opt.quick = true;
  opt.vertices = {60};
  opt.full_rays_vertices = {60};
  opt.setup_vertices = 60;
  opt.views = 3;
  opt.baseline_views = 1;
  opt.threads = 2;
  const BenchReport r = runBenchmark(opt);
  ASSERT_EQ(r.planning.size(), 1u);
  ASSERT_EQ(r.planning_full_rays.size(), 1u);
  EXPECT_EQ(r.planning[0].vertices, 60);
  EXPECT_GT(r.planning[0].median_s, 0.0);
  EXPECT_GT(r.planning_full_rays[0].median_s, 0.0);
  EXPECT_LE(r.planning[0].min_s, r.planning[0].median_s);
  EXPECT_GE(r.planning[0].max_s, r.planning[0].median_s);
  EXPECT_EQ(r.scans_before, 2);  // the initial scan and one planned scan
  EXPECT_GE(r.nbvs_agreement, 0.0);
  EXPECT_LE(r.nbvs_agreement, 1.0);
  EXPECT_GE(r.fast_path_mean_error, 0.0);
  EXPECT_LE(r.fast_path_mean_error, r.fast_path_max_error + 1e-12);
  EXPECT_GE(r.rank_correlation, -1.0);
  EXPECT_LE(r.rank_correlation, 1.0);
  ASSERT_FALSE(r.calls.empty());
  for (const auto& c : r.calls) {
    EXPECT_GE(c.ratio, 0.0);
    EXPECT_LE(c.ratio, 1.0 + 1e-12);  // the best full-ray score bounds the chosen one
    EXPECT_EQ(c.met, c.ratio >= 0.98);
    // Screening is on by default: some vertices, at most screen_max, were scored in full.
    EXPECT_GE(c.candidates, 1);
    EXPECT_LE(c.candidates, opt.config.planner.screen_max);
    EXPECT_LT(c.candidates, c.vertices);
  }
  EXPECT_GT(r.planning[0].screened, 0);
  EXPECT_GE(r.screen_recall, 0.0);
  EXPECT_LE(r.screen_recall, 1.0);
  EXPECT_EQ(r.per_scan.size(), 5u);
  for (const auto& s : r.per_scan) {
    EXPECT_GT(s.median_s, 0.0) << s.stage;
    EXPECT_GE(s.max_s, s.median_s) << s.stage;
  }
  EXPECT_GE(r.per_view.size(), 4u);  // every registered metric
  if (r.timed_views > 0) {
    EXPECT_GT(r.baseline_us, 0.0);
    EXPECT_GT(r.speedup_vs_baseline, 0.0);
    EXPECT_LE(r.fast_rays_per_view, r.sensor_rays);
  }

  const auto j = nlohmann::json::parse(benchReportJson(r));
  for (const char* key : {"planning", "planning_full_rays", "speedup_vs_baseline", "nbvs_agreement",
                          "fast_path_mean_error", "per_view", "per_scan", "machine", "baseline"})
    EXPECT_TRUE(j.contains(key)) << key;
  ASSERT_TRUE(j["planning"].is_array());
  EXPECT_EQ(j["planning"][0]["vertices"], 60);
  EXPECT_GT(j["planning"][0]["median_s"].get<double>(), 0.0);
  EXPECT_DOUBLE_EQ(j["nbvs_agreement"].get<double>(), r.nbvs_agreement);
  const std::string table = benchReportTable(r);
  EXPECT_NE(table.find("nbvs_agreement"), std::string::npos);
  EXPECT_NE(table.find("speedup"), std::string::npos);
}

TEST(Benchmark, WithoutScreeningNoCallReportsCandidates) {
  BenchOptions opt;
  opt.quick = true;
  opt.vertices = {40};
  opt.full_rays_vertices = {40};
  opt.setup_vertices = 40;
  opt.views = 1;
  opt.baseline_views = 1;
  opt.config.planner.screen = false;
  const BenchReport r = runBenchmark(opt);
  ASSERT_FALSE(r.calls.empty());
  for (const auto& c : r.calls) EXPECT_EQ(c.candidates, 0) << c.source;
  EXPECT_EQ(r.planning[0].screened, 0);
  EXPECT_EQ(r.planning[0].evaluated, 40);  // every vertex scored by evaluate()
  EXPECT_EQ(r.screen_recall, 0.0);
}

TEST(Benchmark, RejectsNonPositiveCounts) {
  BenchOptions opt;
  opt.quick = true;
  opt.vertices = {0};
  EXPECT_THROW(runBenchmark(opt), Error);
  opt.vertices = {};
  opt.repeats = -1;
  EXPECT_THROW(runBenchmark(opt), Error);
}

}  // namespace
}  // namespace vantage::experiment
