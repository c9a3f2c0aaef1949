#include <gtest/gtest.h>

#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <regex>
#include <string>

#include <nlohmann/json.hpp>

#include "vantage/core/config.h"
#include "vantage/core/format.h"

using vantage::formatShortest;

namespace {

/// The double that `text` reads back to, by the same routine every reader of Vantage's files uses.
double readBack(const std::string& text) {
  double v = 0;
  const auto r = std::from_chars(text.data(), text.data() + text.size(), v);
  EXPECT_EQ(r.ec, std::errc()) << text;
  EXPECT_EQ(r.ptr, text.data() + text.size()) << text;
  return v;
}

std::uint64_t bits(double v) {
  return std::bit_cast<std::uint64_t>(v);
}

}  // namespace

TEST(FormatShortest, ShortestPlainForms) {
  EXPECT_EQ(formatShortest(0.3), "0.3");
  EXPECT_EQ(formatShortest(0.1 + 0.2), "0.30000000000000004");  // a different double, so more digits
  EXPECT_EQ(formatShortest(0.77), "0.77");
  EXPECT_EQ(formatShortest(0.003), "0.003");
  EXPECT_EQ(formatShortest(400000.0), "400000");
  EXPECT_EQ(formatShortest(-1.8), "-1.8");
  EXPECT_EQ(formatShortest(0.0), "0");
  EXPECT_EQ(formatShortest(-0.0), "-0");
  EXPECT_EQ(formatShortest(1.3089969389957472), "1.3089969389957472");
}

TEST(FormatShortest, ScientificOnlyWhereThePlainFormIsAllZeros) {
  EXPECT_EQ(formatShortest(1e-9), "1e-09");
  EXPECT_EQ(formatShortest(1e300), "1e+300");
  EXPECT_EQ(formatShortest(std::numeric_limits<double>::max()), "1.7976931348623157e+308");
  EXPECT_EQ(formatShortest(1e9), "1000000000");
  EXPECT_EQ(formatShortest(1e10), "1e+10");
  EXPECT_EQ(formatShortest(1e-5), "0.00001");
  EXPECT_EQ(formatShortest(1.5e-6), "1.5e-06");
  EXPECT_EQ(formatShortest(-4.0168703003123375e+24), "-4.0168703003123375e+24");  // not 26 integer digits
  EXPECT_EQ(formatShortest(std::numeric_limits<double>::infinity()), "inf");
}

TEST(FormatShortest, EveryDoubleReadsBackBitIdentical) {
  std::mt19937_64 gen(18);
  for (int i = 0; i < 200000; ++i) {
    // Random bit patterns cover every exponent; skip NaN and the infinities.
    const double v = std::bit_cast<double>(gen());
    if (!std::isfinite(v)) continue;
    const std::string text = formatShortest(v);
    ASSERT_EQ(bits(readBack(text)), bits(v)) << text;
    ASSERT_LE(text.size(), 24u) << text;  // never the 300-digit plain form
  }
  for (double v : {std::numeric_limits<double>::min(), std::numeric_limits<double>::denorm_min(),
                   std::numeric_limits<double>::lowest(), 0.1, 1.0 / 3.0, std::nextafter(0.3, 1.0)})
    EXPECT_EQ(bits(readBack(formatShortest(v))), bits(v)) << formatShortest(v);
}

TEST(ConfigYaml, DefaultsAreWrittenInTheirShortForm) {
  const std::string yaml = vantage::configToYaml(vantage::Config{});
  EXPECT_NE(yaml.find("object_height: 0.3\n"), std::string::npos) << yaml;
  EXPECT_NE(yaml.find("fov_h: 0.77\n"), std::string::npos) << yaml;
  EXPECT_NE(yaml.find("object_box: {min: [-0.4, -0.4, 0.43], max: [0.4, 0.4, 0.95]}"), std::string::npos)
      << yaml;
  // No default carries the 17-digit noise of a double written with precision 17.
  EXPECT_FALSE(std::regex_search(yaml, std::regex("[0-9](99999|00000)[0-9]"))) << yaml;
}

TEST(ConfigYaml, EveryNumberReadsBackBitIdentical) {
  vantage::Config c;
  c.scene.object_height = 0.1 + 0.2;  // 0.30000000000000004: needs all 17 digits
  c.scene.object_yaw = 1.0 / 3.0;
  c.sensor.fov_h = std::nextafter(0.77, 1.0);
  c.map.workspace.min.x() = std::nextafter(-1.8, -2.0);
  c.utility.distance_lambda = 1e-7;  // written in scientific notation
  c.eval.gt_density = 123456.789;
  c.robot.initial_state = {-1.7, 1.0 / 3.0, 1e-9, 0.0, 1.57, -1.57, 0.1, 2.0 / 3.0};
  const std::string yaml = vantage::configToYaml(c);
  const vantage::Config back = vantage::parseConfig(yaml, "written.yaml");
  EXPECT_EQ(bits(back.scene.object_height), bits(c.scene.object_height)) << yaml;
  EXPECT_EQ(bits(back.scene.object_yaw), bits(c.scene.object_yaw));
  EXPECT_EQ(bits(back.sensor.fov_h), bits(c.sensor.fov_h));
  EXPECT_EQ(bits(back.map.workspace.min.x()), bits(c.map.workspace.min.x()));
  EXPECT_EQ(bits(back.utility.distance_lambda), bits(c.utility.distance_lambda));
  EXPECT_EQ(bits(back.eval.gt_density), bits(c.eval.gt_density));
  ASSERT_EQ(back.robot.initial_state.size(), c.robot.initial_state.size());
  for (std::size_t i = 0; i < c.robot.initial_state.size(); ++i)
    EXPECT_EQ(bits(back.robot.initial_state[i]), bits(c.robot.initial_state[i])) << i;
  // Every other key too: the shortest form is unique to its double, so equal text is equal bits.
  EXPECT_EQ(vantage::configToYaml(back), yaml);
  EXPECT_EQ(vantage::configToYaml(vantage::parseConfig(vantage::configToYaml({}), "defaults.yaml")),
            vantage::configToYaml({}));
}

TEST(ConfigJson, NumbersAreShortAndReadBackBitIdentical) {
  vantage::Config c;
  c.scene.object_yaw = 1.0 / 3.0;
  const std::string text = vantage::configToJson(c);
  EXPECT_EQ(text.find("0.29999"), std::string::npos) << text;
  EXPECT_NE(text.find("\"object_height\":0.3,"), std::string::npos) << text;
  const auto j = nlohmann::json::parse(text);
  EXPECT_EQ(bits(j["scene"]["object_height"].get<double>()), bits(0.3));
  EXPECT_EQ(bits(j["scene"]["object_yaw"].get<double>()), bits(1.0 / 3.0));
  EXPECT_EQ(bits(j["map"]["object_box"]["max"][2].get<double>()), bits(0.95));
}
