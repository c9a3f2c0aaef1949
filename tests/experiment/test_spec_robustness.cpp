// Untrusted experiment specs (issue 14): strict seeds, duplicate keys, run counts estimated and
// refused before any work.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>

#include "vantage/core/error.h"
#include "vantage/experiment/spec.h"

namespace vantage::experiment {
namespace {

ExperimentSpec parse(const std::string& yaml) { return parseExperiment(yaml, "e.yaml", std::filesystem::temp_directory_path()); }

std::string errorOf(const std::string& yaml) {
  try {
    (void)parse(yaml);
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(SpecRobustness, SeedsAreStrictIntegers) {
  for (const char* seeds : {"[1e30]", "[1e3]", "[0x10]", "[1.0]", "{count: 1e12}", "{count: 5, first: 1e3}", "[99999999999999999999]"}) {
    const std::string msg = errorOf(std::string("name: x\nseeds: ") + seeds + "\n");
    EXPECT_NE(msg.find("e.yaml: key 'seeds"), std::string::npos) << seeds << ": " << msg;
  }
  EXPECT_EQ(parse("name: x\nseeds: [3, 5]\n").seeds, (std::vector<std::uint64_t>{3, 5}));
}

TEST(SpecRobustness, HugeCountsFailAtOnce) {
  const auto start = std::chrono::steady_clock::now();
  EXPECT_NE(errorOf("name: x\nseeds: {count: 1000000000000, first: 1}\n").find("seeds.count"), std::string::npos);
  EXPECT_NE(errorOf("name: x\nsweep:\n  planner.vertices: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]\nseeds: {count: 200000}\n").find("runs"),
            std::string::npos);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 5.0);
}

TEST(SpecRobustness, ManyRunsNeedForce) {
  const ExperimentSpec spec = parse("name: x\nseeds: {count: 1000000}\n");  // 10^6 seeds: listed, not run
  try {
    checkExperimentCosts(spec, false);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("1000000 runs"), std::string::npos) << msg;
    EXPECT_NE(msg.find("--force"), std::string::npos) << msg;
  }
  EXPECT_NO_THROW(checkExperimentCosts(spec, true));
  EXPECT_NO_THROW(checkExperimentCosts(parse("name: x\nbase: {scene: {object: sphere}}\nseeds: [1, 2]\n"), false));
}

TEST(SpecRobustness, ConfigsOverTheLimitsNeedForce) {
  const ExperimentSpec spec = parse("name: x\nbase: {scene: {object: sphere}}\nsweep:\n  eval.gt_density: [1000, 1e9]\nseeds: [1]\n");
  try {
    checkExperimentCosts(spec, false);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("ground-truth points"), std::string::npos) << e.what();
  }
}

TEST(SpecRobustness, DuplicateAndNonScalarKeys) {
  EXPECT_NE(errorOf("name: a\nname: b\nseeds: [1]\n").find("appears twice"), std::string::npos);
  EXPECT_NE(errorOf("name: a\nseeds: {count: 2, count: 3}\n").find("appears twice"), std::string::npos);
  EXPECT_NE(errorOf("name: a\nseeds: [1]\nquick: {seeds: 1, seeds: 2}\n").find("appears twice"), std::string::npos);
  EXPECT_NE(errorOf("{[a]: 1}\n").find("e.yaml"), std::string::npos);
  EXPECT_NE(errorOf("name: a\nsweep: {[x]: [1]}\nseeds: [1]\n").find("not a plain name"), std::string::npos);
  EXPECT_NE(errorOf("name: a\nbase: {planner: {vertices: {a: 1}}}\nseeds: [1]\n").find("planner.vertices"), std::string::npos);
  EXPECT_NE(errorOf("name: a\nbase_config: /dev/zero\nseeds: [1]\n").find("not a regular file"), std::string::npos);
}

}  // namespace
}  // namespace vantage::experiment
