// Untrusted config input (issue 14): strict integers, duplicate keys, one-line --set values,
// non-scalar values and keys, and the cost estimates that refuse runs the machine cannot hold.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "vantage_test/temp_dir.h"
#include "vantage/core/config.h"
#include "vantage/core/error.h"
#include "vantage/core/ply.h"

using vantage::Config;
using vantage::Error;

namespace {

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

std::filesystem::path tempFile(const std::string& name, const std::string& content) {
  static const std::filesystem::path dir = vantage::test::tempDir("vantage_robust", "files");
  const auto p = dir / name;
  std::ofstream(p, std::ios::binary) << content;
  return p;
}

}  // namespace

TEST(StrictConfig, IntegersAreDecimalDigits) {
  for (const char* seed : {"1e30", "1e3", "0x10", "1.0", "18446744073709551616", "-1", "1 2", "nan"}) {
    const std::string msg = errorOf([&] { (void)vantage::parseConfig(std::string("recon:\n  seed: ") + seed + "\n", "f.yaml"); });
    EXPECT_NE(msg.find("f.yaml: key 'recon.seed'"), std::string::npos) << seed << ": " << msg;
    EXPECT_NE(msg.find("whole number"), std::string::npos) << msg;
  }
  EXPECT_EQ(vantage::parseConfig("recon:\n  seed: 18446744073709551615\n", "f").recon.seed, 18446744073709551615ull);
  EXPECT_EQ(vantage::parseConfig("planner:\n  vertices: +5000\n", "f").planner.vertices, 5000);
  EXPECT_THROW((void)vantage::parseConfig("planner:\n  vertices: 99999999999\n", "f"), Error);
  EXPECT_THROW((void)vantage::parseConfig("planner:\n  step: 0x1p-2\n", "f"), Error);
  EXPECT_THROW((void)vantage::parseConfig("planner:\n  step: inf\n", "f"), Error);
}

TEST(StrictConfig, DuplicateKeysAndSectionsAreErrors) {
  EXPECT_NE(errorOf([] { (void)vantage::parseConfig("planner:\n  vertices: 1\n  vertices: 2\n", "d.yaml"); })
                .find("d.yaml: key 'planner.vertices' appears twice"),
            std::string::npos);
  EXPECT_NE(errorOf([] { (void)vantage::parseConfig("planner:\n  vertices: 1\nplanner:\n  step: 2\n", "d.yaml"); })
                .find("section 'planner' appears twice"),
            std::string::npos);
}

TEST(StrictConfig, NonScalarValuesAndKeysNameTheKey) {
  EXPECT_NE(errorOf([] { (void)vantage::parseConfig("scene:\n  object: {a: 1}\n", "m.yaml"); }).find("m.yaml: key 'scene.object'"),
            std::string::npos);
  EXPECT_NE(errorOf([] { (void)vantage::parseConfig("planner:\n  vertices: [1, 2]\n", "m.yaml"); }).find("planner.vertices"),
            std::string::npos);
  EXPECT_NE(errorOf([] { (void)vantage::parseConfig("{[a]: 1}\n", "k.yaml"); }).find("k.yaml"), std::string::npos);
  EXPECT_NE(errorOf([] { (void)vantage::parseConfig("planner:\n  {a: 1}: 2\n", "k.yaml"); }).find("not a plain name"), std::string::npos);
  EXPECT_THROW((void)vantage::parseConfig("map:\n  workspace: {min: [1, 2, 3], max: {a: 1}}\n", "w"), Error);
}

TEST(StrictConfig, SetValuesStayOnOneKey) {
  Config c;
  const std::string msg = errorOf([&] { vantage::applyOverride(c, "planner.step=0.2\nplanner:\n  vertices: 5"); });
  EXPECT_NE(msg.find("one line"), std::string::npos) << msg;
  EXPECT_EQ(msg.find('\n'), std::string::npos) << "the message stays on one line";
  EXPECT_EQ(c.planner.vertices, Config{}.planner.vertices);
  EXPECT_THROW(vantage::applyOverride(c, "planner.step=0.2\r"), Error);
  EXPECT_THROW(vantage::applyOverride(c, "planner.vertices={a: 1}"), Error);
  EXPECT_THROW(vantage::applyOverride(c, "recon.seed=0x10"), Error);
  vantage::applyOverride(c, "map.object_box={min: [-0.2, -0.2, 0.43], max: [0.2, 0.2, 0.8]}");
  EXPECT_DOUBLE_EQ(c.map.object_box.max.z(), 0.8);
  EXPECT_THROW(vantage::applyOverride(c, "scene.object=a: b"), Error);  // a map, not another key
  vantage::applyOverride(c, "scene.object=x # a comment");
  EXPECT_EQ(c.scene.object, "x");
}

TEST(StrictConfig, ConfigFilesMustBeSmallRegularFiles) {
  EXPECT_NE(errorOf([] { (void)vantage::loadConfig("/dev/zero"); }).find("not a regular file"), std::string::npos);
  const auto big = tempFile("big.yaml", std::string(2 << 20, '#'));
  EXPECT_NE(errorOf([&] { (void)vantage::loadConfig(big); }).find("larger than 1 MB"), std::string::npos);
  std::filesystem::remove(big);
}

TEST(CostEstimates, DefaultsPassAndEachLimitIsNamed) {
  Config c;
  EXPECT_NO_THROW(vantage::checkCosts(c, false, 0.1));
  struct Case {
    const char* set;
    const char* named;
  };
  for (const Case& k : {Case{"map.resolution=0.001", "grid cells of W_box"},
                        Case{"sensor.width=4096", "ray-cell updates per scan"},
                        Case{"planner.max_vertices=10000000", "tree vertices"},
                        Case{"eval.gt_density=1e9", "ground-truth points"}}) {
    Config d;
    if (std::string(k.set) == "sensor.width=4096") vantage::applyOverride(d, "sensor.height=4096");
    vantage::applyOverride(d, k.set);
    const std::string msg = errorOf([&] { vantage::checkCosts(d, false, 0.28, "cmd"); });
    EXPECT_NE(msg.find(k.named), std::string::npos) << k.set << ": " << msg;
    // The key named is the one that was set (with the adaptive size, the default, the tree's
    // bound is planner.max_vertices).
    const std::string key = std::string(k.set).substr(0, std::string(k.set).find('='));
    EXPECT_NE(msg.find(key), std::string::npos) << k.set << ": " << msg;
    EXPECT_NE(msg.find("--force"), std::string::npos) << msg;
    EXPECT_NO_THROW(vantage::checkCosts(d, true, 0.28, "cmd"));
  }
  // A fixed tree is bounded by planner.vertices.
  Config fixed;
  vantage::applyOverride(fixed, "planner.adaptive=false");
  vantage::applyOverride(fixed, "planner.vertices=10000000");
  const std::string msg = errorOf([&] { vantage::checkCosts(fixed, false, 0.28, "cmd"); });
  EXPECT_NE(msg.find("tree vertices"), std::string::npos) << msg;
  EXPECT_NE(msg.find("planner.vertices"), std::string::npos) << msg;
}

TEST(CostEstimates, ObjectBoxWithinTheOctreeKeys) {
  Config c;
  vantage::applyOverride(c, "map.workspace={min: [-2000, -2000, 0], max: [2000, 2000, 2]}");
  vantage::applyOverride(c, "map.object_box={min: [1000, 1000, 0.43], max: [1000.5, 1000.5, 0.9]}");
  EXPECT_THROW(vantage::validateConfig(c), Error);
}

TEST(StrictPly, CountsAreCheckedBeforeAllocating) {
  const auto huge = tempFile("huge.ply", "ply\nformat ascii 1.0\nelement vertex 1000000000000\nproperty float x\nproperty float y\n"
                                         "property float z\nend_header\n0 0 0\n");
  EXPECT_NE(errorOf([&] { (void)vantage::readPointCloudPly(huge); }).find("1000000000000 vertices"), std::string::npos);
  const auto neg = tempFile("neg.ply", "ply\nformat ascii 1.0\nelement vertex -3\nproperty float x\nend_header\n");
  EXPECT_THROW((void)vantage::readPointCloudPly(neg), Error);
  const auto cut = tempFile("cut.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty flo");
  EXPECT_NE(errorOf([&] { (void)vantage::readPointCloudPly(cut); }).find("end_header"), std::string::npos);
  for (const auto& p : {huge, neg, cut}) std::filesystem::remove(p);
}
