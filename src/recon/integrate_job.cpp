#include "vantage/recon/integrate_job.h"

#include <cmath>

#include "vantage/core/error.h"
#include "vantage/core/paths.h"
#include "vantage/core/ply.h"
#include "vantage/nbv/state_check.h"
#include "vantage/nbv/view_planner.h"
#include "vantage/sim/scene.h"

namespace vantage::recon {
namespace fs = std::filesystem;

Pose poseFromXyzQuaternion(const std::vector<double>& v, const std::string& what) {
  if (v.size() != 7)
    throw Error(what + ": expected 7 numbers \"x y z qx qy qz qw\" (metres; the sensor frame's orientation as a "
                "quaternion), got " + std::to_string(v.size()));
  for (double x : v)
    if (!std::isfinite(x)) throw Error(what + ": every value must be a finite number");
  const Eigen::Quaterniond q(v[6], v[3], v[4], v[5]);
  if (!(q.norm() > 1e-9)) throw Error(what + ": the quaternion (qx qy qz qw) has norm 0; it must describe a rotation");
  Pose p = Pose::Identity();
  p.linear() = q.normalized().toRotationMatrix();
  p.translation() = Vec3(v[0], v[1], v[2]);
  return p;
}

Config settledConfig(const Config& config, const fs::path& data_dir) {
  if (!config.map.object_box_auto) return config;
  return sim::resolveObjectBox(config, sim::buildScene(config, data_dir));
}

namespace {

PointCloud readCloud(const fs::path& path, const std::string& option) {
  try {
    return readPointCloudPly(path);
  } catch (const Error& e) {
    throw Error(option + ": " + e.what());
  }
}

}  // namespace

IntegrateResult runIntegrateJob(const Config& given, const IntegrateRequest& request) {
  validateConfig(given);
  if (request.out.empty()) throw Error("--out: give the file the updated map goes to (.ot or .bt)");
  const std::string out_ext = request.out.extension().string();
  if (out_ext != ".ot" && out_ext != ".bt")
    throw Error("--out: '" + request.out.string() + "' must end in .ot (full probabilities) or .bt (compact)");
  if (request.cloud.empty() == request.depth.empty())
    throw Error("give exactly one of --cloud SCAN.ply (a point cloud) and --depth D.png (a 16-bit depth image)");
  if (!request.depth.empty() && request.frame == CloudFrame::kWorld)
    throw Error("--frame world: a depth image (--depth) is always in the sensor frame");
  if (request.sensor_pose.empty() == request.state.empty())
    throw Error("give exactly one of --sensor-pose \"x y z qx qy qz qw\" and --state \"q1 q2 ...\" (where the sensor was)");

  const Config config = settledConfig(given, dataDir());
  nbv::ViewPlanner planner(config);
  IntegrateResult result;
  if (!request.sensor_pose.empty()) {
    result.sensor_pose = poseFromXyzQuaternion(request.sensor_pose, "--sensor-pose");
    if (request.frame == CloudFrame::kOptical) result.sensor_pose = sensorPoseOfOptical(result.sensor_pose);
  } else {
    nbv::checkStateAgainstLimits(planner.robot(), request.state, "--state");
    result.sensor_pose = planner.sensorPose(request.state);
  }
  std::error_code ec;
  if (!request.map.empty() && fs::exists(request.map, ec)) {
    try {
      planner.loadMap(request.map);
    } catch (const Error& e) {
      throw Error(std::string("--map: ") + e.what());
    }
  } else {
    result.new_map = true;
  }

  PointCloud endpoints;
  if (!request.depth.empty()) {
    try {
      endpoints = readDepthPng(request.depth, request.intrinsics, request.depth_scale);
    } catch (const Error& e) {
      throw Error(std::string("--depth: ") + e.what());
    }
  } else {
    endpoints = readCloud(request.cloud, "--cloud");
  }
  result.points = endpoints.size();
  std::vector<std::uint8_t> hit(endpoints.size(), 1);
  if (!request.misses.empty()) {
    const PointCloud misses = readCloud(request.misses, "--misses");
    result.misses = misses.size();
    endpoints.insert(endpoints.end(), misses.begin(), misses.end());
    hit.resize(endpoints.size(), 0);
  }
  if (request.frame != CloudFrame::kWorld) {
    // As Vantage's loop expresses a scan at the pose the robot believes (recon::observe). A depth
    // image's points are in the sensor frame whatever --frame says.
    const Pose frame_pose = request.frame == CloudFrame::kOptical ? opticalPose(result.sensor_pose) : result.sensor_pose;
    const std::size_t depth_points = request.depth.empty() ? 0 : result.points;
    for (std::size_t i = 0; i < endpoints.size(); ++i) {
      const Vec3 p = endpoints[i].cast<double>();
      endpoints[i] = (i < depth_points ? result.sensor_pose * p : frame_pose * p).cast<float>();
    }
  }
  result.stats = planner.integrate(result.sensor_pose.translation(), endpoints, hit);
  result.counts = planner.map().counts();
  try {
    planner.map().save(request.out);
  } catch (const Error& e) {
    throw Error(std::string("--out: ") + e.what());
  }
  return result;
}

}  // namespace vantage::recon
