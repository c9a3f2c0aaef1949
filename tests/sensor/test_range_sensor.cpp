#include <gtest/gtest.h>

#include <cmath>

#include "vantage/core/error.h"
#include "vantage/sensor/range_sensor.h"

namespace vantage::sensor {
namespace {

void expectDir(const Vec3f& got, const Vec3& want) {
  const Vec3 w = want.normalized();
  EXPECT_NEAR(got.x(), w.x(), 1e-6);
  EXPECT_NEAR(got.y(), w.y(), 1e-6);
  EXPECT_NEAR(got.z(), w.z(), 1e-6);
}

TEST(RangeSensor, DefaultRayCountAndCornerDirections) {
  const SensorConfig config;
  const RangeSensor sensor(config);
  EXPECT_EQ(sensor.width(), 176);
  EXPECT_EQ(sensor.height(), 144);
  EXPECT_EQ(sensor.rayCount(), 176 * 144);
  ASSERT_EQ(sensor.directions().size(), 176u * 144u);
  const double th = std::tan(config.fov_h / 2);
  const double tv = std::tan(config.fov_v / 2);
  expectDir(sensor.direction(sensor.rayIndex(0, 0)), Vec3(1, th, tv));          // top left
  expectDir(sensor.direction(sensor.rayIndex(175, 0)), Vec3(1, -th, tv));       // top right
  expectDir(sensor.direction(sensor.rayIndex(0, 143)), Vec3(1, th, -tv));       // bottom left
  expectDir(sensor.direction(sensor.rayIndex(175, 143)), Vec3(1, -th, -tv));    // bottom right
  EXPECT_EQ(sensor.rayIndex(175, 143), 176 * 144 - 1);
  EXPECT_EQ(sensor.colOf(sensor.rayIndex(17, 33)), 17);
  EXPECT_EQ(sensor.rowOf(sensor.rayIndex(17, 33)), 33);
  // The corner rays lie exactly on the field-of-view edges.
  const Vec3f& tl = sensor.direction(0);
  EXPECT_NEAR(std::atan2(tl.y(), tl.x()), config.fov_h / 2, 1e-6);
  EXPECT_NEAR(std::atan2(tl.z(), tl.x()), config.fov_v / 2, 1e-6);
  for (const Vec3f& d : sensor.directions()) EXPECT_NEAR(d.norm(), 1.0f, 1e-6f);
}

TEST(RangeSensor, TheArticlesResolutionIsAConfigChange) {
  SensorConfig config;
  config.height = 174;
  EXPECT_EQ(RangeSensor(config).rayCount(), 176 * 174);
}

TEST(RangeSensor, SingleRayIsCentred) {
  SensorConfig config;
  config.width = 1;
  config.height = 1;
  const RangeSensor sensor(config);
  ASSERT_EQ(sensor.rayCount(), 1);
  expectDir(sensor.direction(0), Vec3(1, 0, 0));
  EXPECT_EQ(sensor.maxAngularSpacing(), 0.0);

  config.height = 3;  // a single column: centred horizontally, spans fov_v
  const RangeSensor column(config);
  expectDir(column.direction(0), Vec3(1, 0, std::tan(config.fov_v / 2)));
  expectDir(column.direction(1), Vec3(1, 0, 0));
  expectDir(column.direction(2), Vec3(1, 0, -std::tan(config.fov_v / 2)));
}

TEST(RangeSensor, AngularSpacingClosedForm) {
  // 3 x 3 grid: tangents (t, 0, -t); the largest neighbour angle is at the centre row/column,
  // between (1, t, 0) and (1, 0, 0): atan(tan(fov/2)) = fov/2.
  SensorConfig config;
  config.width = 3;
  config.height = 3;
  config.fov_h = 0.8;
  config.fov_v = 0.6;
  const RangeSensor sensor(config);
  EXPECT_NEAR(sensor.maxHorizontalSpacing(), 0.4, 1e-12);
  EXPECT_NEAR(sensor.maxVerticalSpacing(), 0.3, 1e-12);
  EXPECT_NEAR(sensor.maxAngularSpacing(), 0.4, 1e-12);
  // The smallest: vertical neighbours in a corner column, between (1, t, s) and (1, t, 0).
  const double t = std::tan(0.4), s = std::tan(0.3);
  const Vec3 a(1, t, s), b(1, t, 0);
  EXPECT_NEAR(sensor.minAngularSpacing(), std::atan2(a.cross(b).norm(), a.dot(b)), 1e-12);
  EXPECT_NEAR(sensor.maxFootprintSpacing(2.0), 4.0 * std::sin(0.2), 1e-12);

  // Default sensor: the centre spacing is about fov / (n - 1) (uniform in tan, largest at the centre).
  const RangeSensor def{SensorConfig{}};
  const double th = std::tan(0.77 / 2);
  // Nearest pair to the centre: tangents th (1 - 2*87/175) = th/175 and -th/175, in the rows
  // nearest the centre, at vertical tangent tv (1 - 2*71/143) = tv/143.
  const double tv = std::tan(0.61 / 2);
  const Vec3 c1(1, th / 175.0, tv / 143.0), c2(1, -th / 175.0, tv / 143.0);
  EXPECT_NEAR(def.maxHorizontalSpacing(), std::atan2(c1.cross(c2).norm(), c1.dot(c2)), 1e-9);
  EXPECT_GT(def.maxHorizontalSpacing(), 0.77 / 175.0);  // above the mean spacing
  EXPECT_GT(def.maxAngularSpacing(), def.minAngularSpacing());
}

TEST(RangeSensor, StrideSubsetSpansTheGrid) {
  SensorConfig config;
  config.width = 5;
  config.height = 4;
  const RangeSensor sensor(config);
  // stride 2: cols 0 2 4, rows 0 2 3.
  const std::vector<int> expected = {0, 2, 4, 10, 12, 14, 15, 17, 19};
  EXPECT_EQ(sensor.strideSubset(2), expected);
  EXPECT_EQ(sensor.strideSubset(1).size(), 20u);
  EXPECT_THROW((void)sensor.strideSubset(0), Error);
}

TEST(RangeSensor, RejectsBadConfig) {
  auto expectError = [](SensorConfig c, const std::string& key) {
    try {
      RangeSensor s(c);
      ADD_FAILURE() << "no error for " << key;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
    }
  };
  SensorConfig c;
  c.width = 0;
  expectError(c, "sensor.width");
  c = {};
  c.height = -3;
  expectError(c, "sensor.height");
  c = {};
  c.fov_h = 3.2;
  expectError(c, "sensor.fov_h");
  c = {};
  c.fov_v = 0.0;
  expectError(c, "sensor.fov_v");
  c = {};
  c.min_range = -1;
  expectError(c, "sensor.min_range");
  c = {};
  c.max_range = 0.3;
  expectError(c, "sensor.max_range");
  c = {};
  c.noise_sigma = -0.1;
  expectError(c, "sensor.noise_sigma");
}

}  // namespace
}  // namespace vantage::sensor
