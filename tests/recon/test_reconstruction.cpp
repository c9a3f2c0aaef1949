#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <unistd.h>

#include "vantage_test/temp_dir.h"
#include "vantage/core/config.h"
#include "vantage/core/error.h"
#include "vantage/core/paths.h"
#include "vantage/core/provenance.h"
#include "vantage/map/partial_model.h"
#include "vantage/recon/reconstruction.h"
#include "vantage/recon/world.h"
#include "vantage/robot/robot_context.h"
#include "vantage/robot/robot_model.h"

namespace vantage::recon {
namespace {

namespace fs = std::filesystem;

// A small, fast run: a sphere, a 40 x 30 sensor, K = 300, 3 scans, a sparse ground truth.
Config tinyConfig() {
  Config c;
  applyOverride(c, "scene.object=sphere");
  applyOverride(c, "scene.object_height=0.25");
  applyOverride(c, "sensor.width=40");
  applyOverride(c, "sensor.height=30");
  applyOverride(c, "planner.adaptive=false");  // a fixed tree of 300 vertices
  applyOverride(c, "planner.vertices=300");
  applyOverride(c, "recon.max_scans=3");
  applyOverride(c, "eval.gt_density=20000");
  // The first scan of so small a sensor sees about 70 points: with the registration factor
  // (overlap >= 0.5) nearly every vertex scores 0 and, depending on the tree, the run may stop
  // after one scan. These tests check the run's invariants, so the factor is switched off.
  applyOverride(c, "utility.min_overlap=0");
  return c;
}

// Per process: CTest runs the tests of this file in parallel processes.
// The path of a folder that does not exist yet (the run creates it); removed at exit.
fs::path freshDir(const std::string& name) {
  const fs::path dir = vantage::test::tempDir("vantage_test_recon", name);
  fs::remove_all(dir);
  return dir;
}

nlohmann::json readJson(const fs::path& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

// The tree of scans/NNN/tree.vtre: vertex states and parents, and the chosen vertex.
struct Tree {
  int dim = 0, best = -1;
  std::vector<std::vector<double>> states;
  std::vector<int> parent;
  /// States from the root to the best vertex.
  [[nodiscard]] std::vector<std::vector<double>> path() const {
    std::vector<std::vector<double>> p;
    for (int v = best; v >= 0; v = parent[static_cast<std::size_t>(v)]) p.insert(p.begin(), states[static_cast<std::size_t>(v)]);
    return p;
  }
};

template <class T>
T get(std::ifstream& in) {
  T v{};
  in.read(reinterpret_cast<char*>(&v), sizeof(T));
  return v;
}

Tree readTree(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  char magic[4];
  in.read(magic, 4);
  EXPECT_EQ(std::string(magic, 4), "VTRE");
  (void)get<std::uint32_t>(in);
  const auto n = get<std::uint32_t>(in);
  Tree t;
  t.dim = static_cast<int>(get<std::uint32_t>(in));
  t.best = get<std::int32_t>(in);
  const auto m = get<std::uint32_t>(in);
  in.seekg(static_cast<std::streamoff>(n) * 12 + static_cast<std::streamoff>(n) * 4, std::ios::cur);  // positions, scores
  for (std::uint32_t i = 0; i < n; ++i) t.parent.push_back(get<std::int32_t>(in));
  in.seekg(static_cast<std::streamoff>(m) * 12, std::ios::cur);  // path sensor positions
  for (std::uint32_t i = 0; i < n; ++i) {
    std::vector<double> s(static_cast<std::size_t>(t.dim));
    for (auto& v : s) v = get<float>(in);
    t.states.push_back(s);
  }
  EXPECT_TRUE(in.good()) << path;
  return t;
}

// One run shared by the invariant tests (the slow part).
struct TinyRun {
  Config config = tinyConfig();
  fs::path dir = freshDir("tiny");
  std::vector<IterationRecord> records;
  RunSummary summary;
  TinyRun() {
    Reconstruction r(config, RunOptions{dir, true, {}, false});
    summary = r.run();
    records = r.iterations();
    config = r.config();
  }
  ~TinyRun() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
  static const TinyRun& get() {
    static const TinyRun run;
    return run;
  }
};

TEST(Reconstruction, CoverageInUnitIntervalAndNonDecreasing) {
  const auto& run = TinyRun::get();
  ASSERT_EQ(run.records.size(), 3u);
  EXPECT_EQ(run.summary.reason, StopReason::kMaxScans);
  double last = 0.0;
  for (const auto& r : run.records) {
    EXPECT_GE(r.coverage, 0.0);
    EXPECT_LE(r.coverage, 1.0);
    EXPECT_GE(r.coverage, last) << "scan " << r.scan;
    EXPECT_NEAR(r.coverage_increment, r.coverage - last, 1e-12);
    EXPECT_GE(r.voxel_coverage, 0.0);
    EXPECT_LE(r.voxel_coverage, 1.0);
    last = r.coverage;
  }
  EXPECT_GT(run.records.back().coverage, run.records.front().coverage);  // later views add surface
  EXPECT_DOUBLE_EQ(run.summary.final_coverage, run.records.back().coverage);
}

// Re-checks every edge of every planned path with a fresh robot context checking discrete
// states every `resolution` metres of link motion (independent of the planner's continuous check).
void revalidatePaths(double resolution) {
  const auto& run = TinyRun::get();
  const World world(run.config, dataDir());
  RobotConfig fine = run.config.robot;
  fine.collision_check = "discrete";
  fine.collision_resolution = resolution;
  const robot::RobotModel model = robot::loadRobot(run.config.robot.urdf, dataDir());
  robot::RobotPlanningContext context(model, fine, knownObstacles(run.config.scene), run.config.scene.floor);
  ASSERT_EQ(run.records.size(), 3u);  // two planned paths to re-check
  for (std::size_t s = 2; s <= run.records.size(); ++s) {
    char name[16];
    std::snprintf(name, sizeof name, "%03zu", s);
    char prev[16];
    std::snprintf(prev, sizeof prev, "%03zu", s - 1);
    // The path to scan s was planned on the map after scan s - 1.
    context.setMap(map::readGridFile(run.dir / "scans" / prev / "grid.vgrd"));
    const Tree tree = readTree(run.dir / "scans" / name / "tree.vtre");
    ASSERT_EQ(tree.dim, context.dimension());
    const auto path = tree.path();
    ASSERT_GE(path.size(), 2u) << "scan " << s;
    // It starts at the previous state and ends at this scan's state (stored as float).
    for (int i = 0; i < tree.dim; ++i) {
      EXPECT_NEAR(path.front()[static_cast<std::size_t>(i)], run.records[s - 2].state[static_cast<std::size_t>(i)], 1e-5);
      EXPECT_NEAR(path.back()[static_cast<std::size_t>(i)], run.records[s - 1].state[static_cast<std::size_t>(i)], 1e-5);
    }
    for (std::size_t k = 0; k < path.size(); ++k) {
      EXPECT_TRUE(context.stateSpace().satisfiesBounds(path[k].data())) << "scan " << s << " vertex " << k;
      EXPECT_TRUE(context.isStateValid(path[k].data())) << "scan " << s << " vertex " << k;
      if (k > 0) {
        EXPECT_TRUE(context.isMotionValid(path[k - 1].data(), path[k].data())) << "scan " << s << " edge " << k;
      }
    }
  }
}

TEST(Reconstruction, PlannedPathsRevalidatedEdgeByEdge) {
  // Discrete re-checks at the default resolution (2 cm) and twice as fine.
  revalidatePaths(tinyConfig().robot.collision_resolution);
  revalidatePaths(tinyConfig().robot.collision_resolution / 2);
}

// The planner's continuous check keeps its edges clear, so even a fine discrete re-check (which
// a 2 cm discrete planner check failed) accepts them.
TEST(Reconstruction, PlannedPathsValidAtFiveMillimetres) {
  revalidatePaths(0.005);
  revalidatePaths(0.0005);  // and at half a millimetre
}

TEST(Reconstruction, RunFolderComplete) {
  const auto& run = TinyRun::get();
  for (const char* f : {"run.json", "cloud.ply", "map.ot", "map.bt"}) EXPECT_TRUE(fs::exists(run.dir / f)) << f;
  for (const char* s : {"001", "002", "003"}) {
    EXPECT_TRUE(fs::exists(run.dir / "scans" / s / "grid.vgrd")) << s;
    EXPECT_TRUE(fs::exists(run.dir / "scans" / s / "points.ply")) << s;
  }
  EXPECT_TRUE(fs::exists(run.dir / "scans" / "002" / "tree.vtre"));
  const auto j = readJson(run.dir / "run.json");
  EXPECT_EQ(j.at("state"), "finished");
  EXPECT_EQ(j.at("format"), "vantage-run");
}

// Each scan's record says where the sensor was and how many object points it gave P_obj: with
// exact poses, the sensor pose of the recorded state, and the points of scans/NNN/points.ply.
TEST(Reconstruction, RecordsGiveTheSensorPoseAndThePointsAdded) {
  const auto& run = TinyRun::get();
  const robot::RobotModel robot = robot::loadRobot(run.config.robot, dataDir());
  const auto j = readJson(run.dir / "run.json");
  ASSERT_EQ(j.at("iterations").size(), run.records.size());
  for (std::size_t s = 0; s < run.records.size(); ++s) {
    const IterationRecord& r = run.records[s];
    const Pose expected = robot.sensorPose(r.state.data());
    EXPECT_LT((r.sensor_pose.matrix() - expected.matrix()).cwiseAbs().maxCoeff(), 1e-12) << "scan " << r.scan;
    const auto& pose = j.at("iterations")[s].at("sensor_pose");  // x, y, z, qx, qy, qz, qw
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(pose[a].get<double>(), expected.translation()[a], 1e-9);
    char name[8];
    std::snprintf(name, sizeof name, "%03d", r.scan);
    std::ifstream ply(run.dir / "scans" / name / "points.ply", std::ios::binary);
    std::size_t vertices = 0;
    for (std::string line; std::getline(ply, line) && line != "end_header";)
      if (line.rfind("element vertex ", 0) == 0) vertices = std::stoul(line.substr(15));
    EXPECT_GT(r.points_added, 0u) << "scan " << r.scan;
    EXPECT_EQ(r.points_added, vertices) << "scan " << r.scan;
    EXPECT_EQ(j.at("iterations")[s].at("points_added").get<std::size_t>(), vertices);
  }
}

TEST(Reconstruction, RunJsonRecordsWhatMadeIt) {
  const auto& run = TinyRun::get();
  const auto j = readJson(run.dir / "run.json");
  const auto& p = j.at("provenance");
  EXPECT_EQ(p.at("vantage_version"), vantage::version());
  EXPECT_EQ(p.at("vantage_commit"), currentProvenance().commit);
  EXPECT_NE(p.at("host").get<std::string>(), "");
  EXPECT_EQ(p.at("host"), currentProvenance().host);
  // UTC, ISO 8601 to the second: YYYY-MM-DDTHH:MM:SSZ.
  const std::string date = p.at("date");
  ASSERT_EQ(date.size(), 20u) << date;
  EXPECT_EQ(date[4], '-');
  EXPECT_EQ(date[10], 'T');
  EXPECT_EQ(date.back(), 'Z');
  EXPECT_LE(date, utcNowIso8601());
  EXPECT_GE(date.substr(0, 4), "2024");
  // In a git checkout (as the test build is, unless exported), the commit is its HEAD.
  if (currentProvenance().commit != "unknown") {
    EXPECT_GE(currentProvenance().commit.size(), 40u) << currentProvenance().commit;
  }
}

TEST(Reconstruction, SameSeedSameRecordsForOneAndTwoThreads) {
  std::vector<IterationRecord> a, b;
  for (int threads : {1, 2}) {
    Config c = tinyConfig();
    c.recon.threads = threads;
    c.recon.max_scans = 2;
    Reconstruction r(c, RunOptions{});
    r.run();
    (threads == 1 ? a : b) = r.iterations();
  }
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].state, b[i].state) << "scan " << i + 1;
    EXPECT_EQ(a[i].coverage, b[i].coverage) << "scan " << i + 1;
    EXPECT_EQ(a[i].occupied_voxels, b[i].occupied_voxels) << "scan " << i + 1;
    EXPECT_TRUE(a[i].sensor_pose.isApprox(b[i].sensor_pose, 0.0)) << "scan " << i + 1;
  }
}

std::string errorOf(const Config& c) {
  try {
    Reconstruction r(c, RunOptions{});
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(Reconstruction, UnknownNamesListTheValidOnes) {
  Config c = tinyConfig();
  c.utility.metric = "entropy_of_doom";
  const std::string m = errorOf(c);
  EXPECT_NE(m.find("entropy_of_doom"), std::string::npos) << m;
  for (const char* name : {"fig", "sig", "vuv", "rsv"}) EXPECT_NE(m.find(name), std::string::npos) << m;
  c = tinyConfig();
  c.planner.planner = "astar";
  const std::string p = errorOf(c);
  EXPECT_NE(p.find("astar"), std::string::npos) << p;
  for (const char* name : {"ort", "rs"}) EXPECT_NE(p.find(name), std::string::npos) << p;
}

TEST(Reconstruction, BadInitialStates) {
  // The mobile manipulator: (x, y, theta, five arm joints); the default looks at the object.
  Config c = tinyConfig();
  c.robot.initial_state = {-1.7, 0, 0, 0, 1.57, -1.57, 0, 0};
  EXPECT_EQ(errorOf(c), "");
  c.robot.initial_state = {-1.7, 0, 0, 2.0, 1.57, -1.57, 0, 0};  // joint 1 limit is 1.57
  EXPECT_NE(errorOf(c).find("outside its limits"), std::string::npos) << errorOf(c);
  c.robot.initial_state = {-1.7, 0, 0, 0, 1.57, -1.57, 0};
  EXPECT_NE(errorOf(c).find("7 values"), std::string::npos) << errorOf(c);
  // A given state is where the robot stands: never replaced, but the error names the cause and
  // a state that would do.
  c.robot.initial_state = {0.0, 0.0, 0, 0, 1.57, -1.57, 0, 0};  // the base inside the table
  EXPECT_NE(errorOf(c).find("robot.initial_state is in collision with the table; e.g. [-1.7, 0, 0, 0, 1.57, -1.57, 0, 0] "
                            "is valid and sees the object box"),
            std::string::npos)
      << errorOf(c);
  c.robot.initial_state = {-1.7, 0, 3.14159, 0, 1.57, -1.57, 0, 0};  // facing away
  EXPECT_NE(errorOf(c).find("does not see the object box"), std::string::npos) << errorOf(c);
  EXPECT_NE(errorOf(c).find("leave robot.initial_state out"), std::string::npos) << errorOf(c);
}

TEST(Reconstruction, AnUnusableDefaultStateIsReplacedByAFoundOne) {
  // The root 1.7 m along x puts the default base position (-1.7, 0) in the table's centre.
  Config c = tinyConfig();
  c.robot.base_pose = {1.7, 0, 0, 0, 0, 0};
  Reconstruction r(c, RunOptions{});
  const std::vector<double>& x = r.config().robot.initial_state;
  ASSERT_EQ(x.size(), 8u);
  EXPECT_NE(x, (std::vector<double>{-1.7, 0, 0, 0, 1.57, -1.57, 0, 0}));
  // Given, the found state is accepted as it is; the same config finds it again.
  Config given = c;
  given.robot.initial_state = x;
  EXPECT_EQ(errorOf(given), "");
  EXPECT_EQ(Reconstruction(c, RunOptions{}).config().robot.initial_state, x);
  // The default kept: the config gets it unchanged.
  EXPECT_EQ(Reconstruction(tinyConfig(), RunOptions{}).config().robot.initial_state,
            (std::vector<double>{-1.7, 0, 0, 0, 1.57, -1.57, 0, 0}));
  // Nothing found: the error names what rejected the states.
  c.robot.base_pose = {0, 0, -5, 0, 0, 0};
  const std::string m = errorOf(c);
  EXPECT_NE(m.find("no valid state that sees the object box among 20000 random states of robot "
                   "'mobile_manipulator': most were rejected by the floor 20000"),
            std::string::npos)
      << m;
}

TEST(Reconstruction, PlannerWithoutInformationEndsRunAndSavesResults) {
  // min_overlap = 1: no view may touch a visible unknown voxel, which every view does.
  Config c = tinyConfig();
  c.utility.min_overlap = 1.0;
  c.recon.stall_scans = 2;
  const fs::path dir = freshDir("noinfo");
  Reconstruction r(c, RunOptions{dir, false, {}, false});
  const RunSummary s = r.run();
  EXPECT_EQ(s.reason, StopReason::kNoInformation);
  ASSERT_EQ(r.iterations().size(), 1u);
  EXPECT_GT(r.iterations()[0].coverage, 0.0);
  const auto j = readJson(dir / "run.json");
  EXPECT_EQ(j.at("state"), "finished");
  EXPECT_EQ(j.at("summary").at("status"), "no_information");
  EXPECT_EQ(j.at("summary").at("scans"), 1);
  // The failed planning call is recorded: it grew the whole tree and found nothing positive.
  const auto& f = j.at("summary").at("failed_plan");
  EXPECT_EQ(f.at("status"), "no_information");
  EXPECT_EQ(f.at("vertices"), c.planner.vertices);
  EXPECT_GE(f.at("attempts").get<long long>(), c.planner.vertices);
  EXPECT_EQ(f.at("best_score").get<double>(), 0.0);
  EXPECT_GT(f.at("seconds").get<double>(), 0.0);
  EXPECT_EQ(s.failed_plan.status, "no_information");
  EXPECT_TRUE(fs::exists(dir / "cloud.ply"));
  // Before stopping it tried once more with 4 K vertices (recon.stall_*), in vain; and the run
  // says what the model still had to see: the stop came from the utility, not from the model.
  EXPECT_EQ(s.escalations, 1);
  EXPECT_EQ(s.escalations_used, 0);
  const auto& sj = j.at("summary");
  EXPECT_EQ(sj.at("escalations"), 1);
  EXPECT_GT(sj.at("unknown_voxels").get<long long>(), 0);
  EXPECT_GT(sj.at("object_region_unknown_voxels").get<long long>(), 0);
  EXPECT_LE(sj.at("object_region_unknown_voxels").get<long long>(), sj.at("unknown_voxels").get<long long>());
  EXPECT_NEAR(sj.at("unknown_volume_m3").get<double>(), sj.at("unknown_voxels").get<double>() * 8e-6, 1e-12);
  EXPECT_EQ(sj.at("unknown_voxels").get<std::size_t>(), r.iterations().back().unknown_voxels);
  fs::remove_all(dir);
}

TEST(Reconstruction, TinyGainsMakeThePlannerTryHarderDeterministically) {
  // stall_gain = 1: every plan below the best so far is tiny; after one such plan the next one is
  // planned again with min(4 K, 1000) vertices, a step of 2 x 0.3 and its own seed stream.
  Config c = tinyConfig();
  c.recon.max_scans = 6;
  c.recon.stall_scans = 1;
  c.recon.stall_gain = 1.0;
  c.recon.stall_max_vertices = 1000;
  const auto runOnce = [&](const std::string& name, int threads) {
    Config cc = c;
    cc.recon.threads = threads;
    const fs::path dir = freshDir(name);
    Reconstruction r(cc, RunOptions{dir, false, {}, false});
    const RunSummary s = r.run();
    auto j = readJson(dir / "run.json");
    fs::remove_all(dir);
    return std::make_pair(s, j);
  };
  const auto [s, j] = runOnce("stall1", 1);
  ASSERT_GT(s.escalations, 0);
  int seen = 0;
  for (const auto& it : j.at("iterations")) {
    if (!it.contains("escalation")) continue;
    ++seen;
    const auto& e = it.at("escalation");
    EXPECT_TRUE(e.at("reason") == "stall" || e.at("reason") == "no_information");
    EXPECT_EQ(e.at("vertices"), 1000);
    // The kept plan is the better one.
    const double kept = it.at("best_utility").get<double>();
    EXPECT_EQ(kept, std::max(e.at("first_score").get<double>(), e.at("score").get<double>()));
    EXPECT_EQ(e.at("used").get<bool>(), e.at("score").get<double>() > e.at("first_score").get<double>());
  }
  // The last plan's escalation has no scan to record it when the run stops after planning.
  EXPECT_GE(seen, s.escalations - 1);
  const auto [s2, j2] = runOnce("stall2", 2);
  ASSERT_EQ(j.at("iterations").size(), j2.at("iterations").size());
  for (std::size_t i = 0; i < j.at("iterations").size(); ++i) {
    EXPECT_EQ(j.at("iterations")[i].at("state"), j2.at("iterations")[i].at("state")) << i;
    EXPECT_EQ(j.at("iterations")[i].value("escalation", nlohmann::json()), j2.at("iterations")[i].value("escalation", nlohmann::json())) << i;
  }
  EXPECT_EQ(s.escalations, s2.escalations);
}

}  // namespace
}  // namespace vantage::recon
