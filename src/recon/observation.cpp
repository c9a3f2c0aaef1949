#include "vantage/recon/observation.h"

#include <Eigen/Geometry>

#include "vantage/core/timer.h"
#include "vantage/recon/world.h"

namespace vantage::recon {

Pose applyPositioningError(const Pose& pose, const RobotConfig& config, Rng& rng) {
  if (config.translation_error <= 0.0 && config.rotation_error <= 0.0) return pose;
  Pose out = pose;
  const Vec3 dt(rng.normal(0, config.translation_error), rng.normal(0, config.translation_error),
                rng.normal(0, config.translation_error));
  const Vec3 dr(rng.normal(0, config.rotation_error), rng.normal(0, config.rotation_error),
                rng.normal(0, config.rotation_error));
  out.translation() += dt;
  if (dr.norm() > 0)
    out.linear() = Eigen::AngleAxisd(dr.norm(), dr.normalized()).toRotationMatrix() * pose.linear();
  return out;
}

Observation observe(const World& world, nbv::ViewPlanner& planner, registration::ObjectCloud& object_cloud,
                    const std::vector<double>& x, Rng& rng) {
  const Config& config = world.config;
  Observation obs;
  Stopwatch clock;
  obs.believed = planner.sensorPose(x);
  obs.actual = applyPositioningError(obs.believed, config.robot, rng);
  const sensor::Scan z = world.simulator->scan(obs.actual, rng);
  obs.hits = z.points_world.size();
  obs.scan_s = clock.seconds();

  // The robot only knows the believed pose: express the scan there, then let ICP correct it.
  clock = Stopwatch();
  PointCloud points(z.points_sensor.size());
  for (std::size_t i = 0; i < points.size(); ++i)
    points[i] = (obs.believed * z.points_sensor[i].cast<double>()).cast<float>();
  Pose correction = Pose::Identity();
  obs.object_points = world.objectPoints(points);
  if (config.registration.enabled && object_cloud.size() > 0 && !obs.object_points.empty()) {
    obs.icp = registration::registerPointToPlane(obs.object_points, object_cloud, Pose::Identity(),
                                                 config.registration);
    obs.registration_ran = true;
    if (obs.icp.converged && obs.icp.fitness >= config.registration.min_fitness)
      correction = obs.icp.transform;
  }
  obs.registered = correction * obs.believed;
  if (!correction.matrix().isIdentity(0)) {
    obs.correction_applied = true;
    for (auto& p : points) p = (correction * p.cast<double>()).cast<float>();
    obs.object_points = world.objectPoints(points);
  }
  object_cloud.append(obs.object_points, obs.registered.translation());
  obs.registration_s = clock.seconds();

  // UpdatePartialModel with the registered scan.
  clock = Stopwatch();
  sensor::Scan registered = z;
  registered.sensor_pose = obs.registered;
  registered.points_world = std::move(points);
  const auto rays = world.integrationRays(registered);
  obs.integration = planner.integrate(rays.origin, rays.endpoints, rays.hit);
  obs.map_update_s = clock.seconds();
  return obs;
}

}  // namespace vantage::recon
