#include <gtest/gtest.h>

#include <set>
#include <string>

#include "vantage/core/error.h"
#include "vantage/metrics/metric.h"

namespace vantage::metrics {
namespace {

TEST(MetricRegistry, EveryNameMakesItsMetric) {
  const std::vector<std::string> all = metricNames();
  ASSERT_GE(all.size(), 6u);
  const std::vector<std::string> names(all.begin(), all.begin() + 6);  // the built-in ones first
  const std::vector<std::string> expected = {
      "fig", "sig", "vuv", "rsv", "occlusion_aware", "unobserved_voxel"};
  EXPECT_EQ(names, expected);
  for (const std::string& n : names) {
    const auto m = makeMetric(n);
    ASSERT_NE(m, nullptr);
    EXPECT_EQ(m->name(), n);
    EXPECT_FALSE(m->description().empty());
  }
}

/// A metric of one's own: the number of unique unknown cells a view touches.
class UnknownCount final : public InformationMetric {
 public:
  [[nodiscard]] std::string_view name() const override { return "test_unknown_count"; }
  [[nodiscard]] std::string_view description() const override { return "unique unknown cells"; }
  [[nodiscard]] double value(const ViewStats& s) const override { return static_cast<double>(s.unknown); }
  [[nodiscard]] TraceFields fields() const override { return TraceFields::kUniqueCells; }
};

TEST(MetricRegistry, AMetricRegisteredAtRunTimeIsSelectableByName) {
  registerMetric("test_unknown_count", [] { return std::make_unique<UnknownCount>(); });
  EXPECT_EQ(metricNames().back(), "test_unknown_count");
  const auto m = makeMetric("test_unknown_count");
  ViewStats s;
  s.unknown = 17;
  EXPECT_EQ(m->value(s), 17.0);
  EXPECT_THROW(registerMetric("test_unknown_count", [] { return std::make_unique<UnknownCount>(); }), Error);
  EXPECT_THROW(registerMetric("fig", [] { return std::make_unique<UnknownCount>(); }), Error);
  EXPECT_THROW(registerMetric("", [] { return std::make_unique<UnknownCount>(); }), Error);
  EXPECT_THROW(registerMetric("no_factory", MetricFactory{}), Error);
}

TEST(MetricRegistry, UnknownNameListsTheValidOnes) {
  try {
    (void)makeMetric("FIG2");
    FAIL() << "expected vantage::Error";
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("'FIG2'"), std::string::npos) << msg;
    for (const std::string& n : metricNames()) EXPECT_NE(msg.find(n), std::string::npos) << n;
  }
  EXPECT_THROW((void)makeMetric(""), Error);
  EXPECT_THROW((void)makeMetric("Fig"), Error);  // names are case-sensitive
}

TEST(MetricRegistry, EachMetricReadsItsOwnField) {
  ViewStats s;
  s.fig = 1.5;
  s.sig = 2.5;
  s.vuv = 7;
  s.rsv = 11;
  s.occlusion_aware = 0.25;
  s.unobserved_voxel = 0.75;
  EXPECT_EQ(makeMetric("fig")->value(s), 1.5);
  EXPECT_EQ(makeMetric("sig")->value(s), 2.5);
  EXPECT_EQ(makeMetric("vuv")->value(s), 7.0);
  EXPECT_EQ(makeMetric("rsv")->value(s), 11.0);
  EXPECT_EQ(makeMetric("occlusion_aware")->value(s), 0.25);
  EXPECT_EQ(makeMetric("unobserved_voxel")->value(s), 0.75);
}

TEST(MetricRegistry, MetricsOfUniqueCellsAskForTheCheaperTrace) {
  // FIG, VUV and RSV read only unique-cell counts and rsv; the others need the per-ray sums (and
  // none needs `touched`, which only kAll gathers).
  for (const char* name : {"fig", "vuv", "rsv"})
    EXPECT_EQ(makeMetric(name)->fields(), TraceFields::kUniqueCells) << name;
  for (const char* name : {"sig", "occlusion_aware", "unobserved_voxel"})
    EXPECT_EQ(makeMetric(name)->fields(), TraceFields::kPerRaySums) << name;
  // Every registered metric gives the same value from either trace of the same view.
  ViewStats all, unique = all;
  all.fig = unique.fig = 3.0;
  all.vuv = unique.vuv = 4;
  all.rsv = unique.rsv = 5;
  all.sig = 6.0;
  all.occlusion_aware = 0.5;
  all.unobserved_voxel = 1.5;
  for (const auto& name : metricNames()) {
    const auto m = makeMetric(name);
    if (m->fields() == TraceFields::kUniqueCells) {
      EXPECT_EQ(m->value(unique), m->value(all)) << name;
    }
  }
}

}  // namespace
}  // namespace vantage::metrics
