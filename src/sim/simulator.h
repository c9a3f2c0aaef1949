#pragma once
/// @file
/// The simulated range sensor: ray casts the ground-truth scene from a sensor pose.

#include "vantage/core/config.h"
#include "vantage/core/rng.h"
#include "vantage/core/types.h"
#include "vantage/sensor/range_sensor.h"
#include "vantage/sensor/scan.h"
#include "vantage/sim/ray_caster.h"
#include "vantage/sim/scene.h"

namespace vantage::sim {

/// Takes scans of a Scene with a RangeSensor (SPEC section 3).
class Simulator {
 public:
  /// Builds the ray caster over the scene's object (geometry 0), table (1) and floor (2).
  /// Throws vantage::Error for a bad sensor config.
  Simulator(const Scene& scene, const SensorConfig& sensor);

  [[nodiscard]] const sensor::RangeSensor& sensor() const { return sensor_; }
  [[nodiscard]] const RayCaster& caster() const { return caster_; }

  /// One scan from `sensor_pose` (sensor frame -> world). Per ray: the first surface met closer
  /// than min_range gives kTooNear; none within max_range gives kNoReturn; otherwise kHit with the
  /// range plus Gaussian noise of sigma noise_sigma along the ray (exact if 0). Takes exactly one
  /// draw from `rng` per scan (when sigma > 0), so the scan is the same for a seed whatever the
  /// thread count.
  [[nodiscard]] sensor::Scan scan(const Pose& sensor_pose, Rng& rng) const;

 private:
  sensor::RangeSensor sensor_;
  RayCaster caster_;
};

}  // namespace vantage::sim
