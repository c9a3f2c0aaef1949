#pragma once
/// @file
/// One observation step of the paper's Algorithm 1 as the simulated loop runs it: Positioning
/// (with the robot's positioning error), Observation (a simulated scan), RegisterTo (ICP of the
/// scan's object points to P_obj) and UpdatePartialModel (the registered scan into the planner's
/// map). The reconstruction loop and `vantage bench` both run exactly this.

#include <string>
#include <vector>

#include "vantage/core/config.h"
#include "vantage/core/rng.h"
#include "vantage/core/types.h"
#include "vantage/map/partial_model.h"
#include "vantage/nbv/view_planner.h"
#include "vantage/registration/icp.h"
#include "vantage/registration/object_cloud.h"
#include "vantage/registration/support_plane.h"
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
  /// What registration decided: "accepted"; "rejected_icp" (ICP did not settle, fit too few
  /// points or did not improve the alignment by kMinImprovement); "rejected_gate" (the
  /// correction is not consistent with the configured positioning error); "off"
  /// (registration.enabled false); "first_scan" (P_obj is still empty); "no_points".
  std::string registration_outcome = "off";
  /// The correction applied (the table's levelling and an accepted ICP correction) as a sensor
  /// displacement (metres) and rotation angle (radians), and its Mahalanobis distance under the
  /// positioning error (see registration.gate).
  double correction_translation = 0.0;
  double correction_rotation = 0.0;
  double correction_sigmas = 0.0;
  /// The simulator's truth: the sensor pose error before registration (believed vs actual) and
  /// after it (registered vs actual), metres and radians.
  double error_translation_before = 0.0, error_rotation_before = 0.0;
  double error_translation_after = 0.0, error_rotation_after = 0.0;
  /// The table top fitted in this scan (registration::fitSupportPlane), in the registered frame;
  /// with exact poses the known plane z = scene.table_height (fitted = false).
  registration::SupportPlane table;
  bool appended_to_target = false;  ///< the object points joined P_obj (its pose is trusted)
  bool planar = false;              ///< the table fixed tilt and height; ICP moved only x, y and yaw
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

/// The rigid motion that levels a scan on the table: a rotation about the sensor at `origin`
/// that makes the fitted `plane` level, then a vertical shift that puts it at `table_height`.
Pose tableLevelling(const registration::SupportPlane& plane, const Vec3& origin, double table_height);

/// The Mahalanobis distance of `correction` (world frame) under the positioning error: the
/// sensor at `origin` moves by d and turns by a, sqrt((|d| / s_t)^2 + (a / s_r)^2) with the
/// sigmas of registration.gate.
double correctionSigmas(const Config& config, const Pose& correction, const Vec3& origin);

/// One registration of a scan's object points (already moved by `prior`) to P_obj.
struct ModelRegistration {
  registration::IcpResult icp;
  Pose correction = Pose::Identity();  ///< icp.transform * prior
  bool accepted = false;               ///< ICP accepted it and `correction` is within the gate
  std::string outcome;                 ///< "accepted", "rejected_icp", "rejected_gate" or "no_points"
};
/// ICP of `object_points` to `object_cloud`, starting at the distance the gate allows and
/// planar when `planar`, then the gate on the whole correction of the sensor at `origin`.
ModelRegistration registerToModel(const Config& config, const PointCloud& object_points, const Vec3& origin,
                                  const Pose& prior, bool planar, const registration::ObjectCloud& object_cloud);

/// A scan whose registration was not accepted (its pose not trusted): kept out of P_obj and
/// registered again as P_obj grows.
struct PendingScan {
  int scan = 0;
  PointCloud object_points;              ///< moved by `correction`
  Vec3 origin = Vec3::Zero();            ///< the believed sensor position
  Pose correction = Pose::Identity();    ///< applied so far (the table's levelling)
  bool planar = false;
  bool registered = false;               ///< accepted by a later retry
};
/// Registers every pending scan not yet registered against `object_cloud` once more, in order;
/// those accepted move by their correction, join P_obj (so later ones can use them) and are
/// marked registered. Returns their indices in `pending`.
std::vector<std::size_t> retryPending(const Config& config, std::vector<PendingScan>& pending,
                                      registration::ObjectCloud& object_cloud);

/// The table plane's search band for `config`: a scan's table points lie within it of the
/// table height (4 sigma of the vertical error the positioning error gives at map.max_range,
/// plus 4 sigma of the range noise), metres.
double tableBand(const Config& config);

/// One scan as the loop takes it: the robot's state when it scanned and the sensor's rays.
/// simulateCapture() makes one; a real sensor's scan is one too (the configured sensor's rays, its
/// pose the believed one).
struct Capture {
  std::vector<double> state;            ///< the robot's joint values when it scanned
  Pose believed = Pose::Identity();     ///< the sensor pose at `state` (forward kinematics)
  Pose actual = Pose::Identity();       ///< where the sensor really was (simulator truth; else `believed`)
  /// The rays, taken from `actual` (scan.sensor_pose). A simulated scan has every ray of the
  /// configured sensor (range, status); a real sensor's cloud only its points (points_sensor and
  /// points_world, `status` empty), its rays without a return in `misses`.
  sensor::Scan scan;
  /// Sensor frame: a point along each ray without a return (simulated: at sensor.max_range).
  PointCloud misses;
  double seconds = 0.0;                 ///< taking it (Observation::scan_s)
};

/// A real sensor's cloud as a Capture at `state` (its pose the believed one, `believed`):
/// `points` and `misses` in the sensor frame (+x forward), metres; non-finite points are dropped.
Capture cloudCapture(const std::vector<double>& state, const Pose& believed, const PointCloud& points,
                     const PointCloud& misses);

/// Positioning and Observation at the state `x`: the pose the robot reaches (with the positioning
/// error unless `moved` is false) and the simulated scan from there. Draws from `rng` in that order.
Capture simulateCapture(const World& world, const nbv::ViewPlanner& planner, const std::vector<double>& x, Rng& rng,
                        bool moved = true);

/// RegisterTo and UpdatePartialModel for `capture` (see observe()); `moved` as there. Draws nothing.
Observation observeCapture(const World& world, nbv::ViewPlanner& planner, registration::ObjectCloud& object_cloud,
                           const Capture& capture, bool moved = true);

/// Positioning, Observation, RegisterTo and UpdatePartialModel at the state `x`: scans from the
/// perturbed pose (unless `moved` is false: the robot is still where it started, so the first
/// scan defines the model's frame exactly), expresses the scan at the believed pose, removes the
/// table by a plane fitted within tableBand() (with exact poses: the known table top),
/// registers its object points to `object_cloud` (when config.registration.enabled and the
/// cloud is not empty; the correction is applied only when ICP accepts it and it lies within
/// registration.gate sigma of the positioning error), appends them to it, and integrates the
/// registered scan into `planner`'s map. Draws from `rng` in that order. The same as
/// observeCapture(simulateCapture(...)).
Observation observe(const World& world, nbv::ViewPlanner& planner, registration::ObjectCloud& object_cloud,
                    const std::vector<double>& x, Rng& rng, bool moved = true);

}  // namespace vantage::recon
