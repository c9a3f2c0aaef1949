#pragma once
/// @file
/// One observation step of the paper's Algorithm 1 as the simulated loop runs it: Positioning
/// (with the robot's positioning error), Observation (a simulated scan), RegisterTo (ICP of the
/// scan's object points to P_obj) and UpdatePartialModel (the registered scan into the planner's
/// map). The reconstruction loop and `vantage bench` both run exactly this.

#include <vector>

#include "vantage/core/config.h"
#include "vantage/core/rng.h"
#include "vantage/core/types.h"
#include "vantage/map/partial_model.h"
#include "vantage/nbv/view_planner.h"
#include "vantage/registration/icp.h"
#include "vantage/registration/object_cloud.h"
#include "vantage/sensor/scan.h"

namespace vantage::recon {

struct World;

/// What one observation did, with the wall time of each stage.
struct Observation {
  Pose believed = Pose::Identity();    ///< where the planner believes the sensor is
  Pose actual = Pose::Identity();      ///< where the simulated robot put it (positioning error)
  Pose registered = Pose::Identity();  ///< believed pose corrected by the accepted registration
  bool registration_ran = false;    ///< ICP was run (enabled, P_obj and the scan's object points not empty)
  registration::IcpResult icp;      ///< its result (when it ran)
  bool correction_applied = false;  ///< the correction passed the checks and moved the scan
  PointCloud object_points;         ///< the registered scan's points on the object (W_box, above the table)
  std::size_t hits = 0;             ///< points of the scan
  map::IntegrationStats integration;
  double scan_s = 0.0;          ///< simulated scan
  double registration_s = 0.0;  ///< frame change, object points, ICP, P_obj update
  double map_update_s = 0.0;    ///< integration into the partial model
};

/// The sensor pose the robot really reaches when it is sent to `pose`: translation and rotation
/// errors drawn from N(0, config.translation_error) per axis and N(0, config.rotation_error) per
/// axis of a rotation vector. No draw at all when both are 0.
Pose applyPositioningError(const Pose& pose, const RobotConfig& config, Rng& rng);

/// Positioning, Observation, RegisterTo and UpdatePartialModel at the state `x`: scans from the
/// perturbed pose, expresses the scan at the believed pose, registers its object points to
/// `object_cloud` (when config.registration.enabled and the cloud is not empty), appends them to
/// it, and integrates the registered scan into `planner`'s map. Draws from `rng` in that order.
Observation observe(const World& world, nbv::ViewPlanner& planner, registration::ObjectCloud& object_cloud,
                    const std::vector<double>& x, Rng& rng);

}  // namespace vantage::recon
