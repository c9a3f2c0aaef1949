// Plans with an installed Vantage, as a robot's own software would: a robot and a map from files,
// one planning call, and the returned path checked edge by edge.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vantage/core/config.h>
#include <vantage/core/error.h>
#include <vantage/core/paths.h>
#include <vantage/map/partial_model.h>
#include <vantage/nbv/view_planner.h>

namespace {
int fail(const char* what) {
  std::fprintf(stderr, "consumer: %s\n", what);
  return 1;
}
}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) return fail("usage: vantage_consumer MAP.ot (written, then read back)");
  try {
    vantage::Config config;
    config.robot.urdf = "free_flyer";  // from the installed data folder
    config.sensor.width = 60;
    config.sensor.height = 48;
    config.planner.vertices = 500;
    config.utility.min_overlap = 0.2;  // one small wall seen so far: little to register against
    const std::filesystem::path data = vantage::dataDir();
    if (!std::filesystem::is_regular_file(data / "robots" / "free_flyer.urdf")) return fail("no robots in dataDir()");

    // A map: a wall of points 5 cm behind the object box's centre plane, seen from the robot's start.
    vantage::nbv::ViewPlanner planner(config);
    const std::vector<double> start = planner.robot().defaultState();
    const vantage::Pose eye = planner.sensorPose(start);
    vantage::PointCloud wall;
    for (double y = -0.2; y <= 0.2; y += 0.01)
      for (double z = 0.5; z <= 0.9; z += 0.01) wall.emplace_back(0.05f, static_cast<float>(y), static_cast<float>(z));
    planner.integrate(eye.translation(), wall);
    planner.map().save(argv[1]);

    vantage::nbv::ViewPlanner reader(config);
    reader.loadMap(argv[1]);
    if (reader.map().counts().occupied != planner.map().counts().occupied) return fail("the map read back differs");
    const auto result = reader.plan(start, 42);
    if (result.status != vantage::planning::PlanStatus::kSuccess) {
      std::fprintf(stderr, "consumer: planning failed: %s\n", std::string(vantage::planning::toString(result.status)).c_str());
      return 1;
    }
    if (result.path.size() < 2 || result.path.front() != start || result.path.back() != result.best_state)
      return fail("the path does not run from the start to the chosen state");
    const auto& context = reader.context();
    for (std::size_t i = 0; i + 1 < result.path.size(); ++i)
      if (!context.isMotionValid(result.path[i].data(), result.path[i + 1].data())) return fail("an edge collides");
    if (!(result.best_score > 0)) return fail("the chosen state has no utility");
    std::printf("vantage %s from %s: path of %zu states checked, utility %.3f\n", vantage::version().c_str(),
                data.string().c_str(), result.path.size(), result.best_score);
    return 0;
  } catch (const vantage::Error& e) {
    std::fprintf(stderr, "consumer: %s\n", e.what());
    return 1;
  }
}
