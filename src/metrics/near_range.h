#pragma once
/// @file
/// The sensor's minimum range in a view's evaluation: which rays of a view meet a surface nearer
/// than the sensor can measure (the near factor n(x) of nbv::UtilityEvaluator, utility.near_factor).

#include <cstdint>

#include "vantage/core/types.h"
#include "vantage/map/dense_grid.h"
#include "vantage/metrics/trace.h"
#include "vantage/metrics/view_rays.h"

namespace vantage::metrics {

/// The box of the occupied cells of `grid` (their outer faces); an empty box (min > max) when
/// there is none. One pass over the cells.
Aabb occupiedBounds(const map::DenseGrid& grid);

/// Rays of `rays` (sensor frame) that meet an occupied cell of `grid` nearer than `near_range`
/// metres from the sensor at `sensor_pose`. A range sensor returns nothing for a surface closer
/// than its minimum range (SensorConfig::min_range), so such a ray adds no information however
/// many unknown cells lie in front of the surface. `occupied` must hold every occupied cell
/// (occupiedBounds(grid), computed once per grid): only the rays that can reach it within
/// near_range are walked, over [0, near_range] (detail::walkRay). 0 when near_range <= 0 or the
/// box lies farther than that. Throws vantage::Error as trace() does on a malformed grid.
std::int64_t nearBlockedRays(const map::DenseGrid& grid, const Pose& sensor_pose, const RaySet& rays,
                             double near_range, const Aabb& occupied);

/// nearBlockedRays() with the ray set trace() takes for this view and `choice`.
std::int64_t nearBlockedRays(const map::DenseGrid& grid, const Pose& sensor_pose, const ViewRays& rays,
                             double max_range, double near_range, const Aabb& occupied,
                             RayChoice choice = RayChoice::kAdaptive);

}  // namespace vantage::metrics
