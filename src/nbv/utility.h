#pragma once
/// @file
/// The utility g(x) = p(x) r(x) d(x) I(x) of the paper's equation 1, evaluated in cascade, as the
/// planners' vertex evaluator.

#include <cstdint>
#include <memory>
#include <string>

#include "vantage/core/config.h"
#include "vantage/core/planning_context.h"
#include "vantage/map/dense_grid.h"
#include "vantage/metrics/metric.h"
#include "vantage/metrics/view_rays.h"

namespace vantage::nbv {

/// The factors of g for one view.
struct UtilityFactors {
  double registration = 0.0;       ///< r(x): 1 if overlap >= min_overlap, else 0
  double distance = 0.0;           ///< d(x)
  /// n(x) (utility.near_factor): the share of the view's rays that reach the grid and do not meet
  /// an occupied voxel nearer than the sensor's minimum range; 1 when the factor is off.
  double near = 1.0;
  /// I(x): the chosen metric, plus, with utility.unseen_faces, face_value per unseen face cell.
  double information = 0.0;
  /// Occupied voxels the view's rays enter through an unseen face (utility.unseen_faces;
  /// metrics::ViewStats::unseen_faces), each worth what the metric gives one unknown voxel.
  std::int64_t unseen_faces = 0;
  double overlap = 0.0;            ///< occupied / (occupied + visible unknown) among the touched voxels
  double utility = 0.0;            ///< g(x)
  std::int64_t unknown_cells = 0;  ///< unknown voxels the view would touch
};

/// d(x) for a path of `path_length` (weighted state distance) and `motion_time` (seconds): 1
/// ("none"), 1 / (1 + lambda L) ("inverse"), exp(-lambda L) ("exp"), or t_scan / (t_scan + t)
/// ("time", t_scan = scan_time): then g = t_scan I / (t_scan + t), expected information per
/// second of the robot's time (motion plus a fixed cost per scan), scaled to I at t = 0.
double distanceFactor(const UtilityConfig& config, double path_length, double motion_time = 0.0);

/// n(x) (utility.near_factor): the share of a view's `rays_in_grid` rays (ViewStats::rays_in_grid)
/// that are not among the `blocked` ones (metrics::nearBlockedRays); 1 when no ray reaches the grid.
double nearFactor(std::int64_t blocked, std::int64_t rays_in_grid);

/// What `metric` gives one unknown voxel (H = ln 2) that one ray of a full-density trace touches,
/// first and visible: the worth of one unseen face in I(x) (utility.unseen_faces).
double unknownVoxelValue(const metrics::InformationMetric& metric);

/// Scores views against one snapshot of the partial model. p(x) is 1 for every vertex a planner
/// asks about (the ORT and RS only ask about valid states reached along valid edges). Thread
/// safe; evaluate() runs the batch in parallel and its scores do not depend on the thread count.
class UtilityEvaluator final : public VertexEvaluator {
 public:
  UtilityEvaluator(std::shared_ptr<const map::DenseGrid> grid, const SensorConfig& sensor,
                   const UtilityConfig& utility, double max_range);
  ~UtilityEvaluator() override;

  /// g of each view. Traced with every sensor ray when utility.full_rays or when screening (the
  /// planners then evaluate only the candidates the screening pass picked); otherwise with the
  /// distance-adapted rays, re-traced with every ray near the overlap threshold.
  void evaluate(std::span<const VertexQuery> queries, std::span<double> scores) const override;
  /// On unless utility.full_rays or utility.screen_spacing = 0.
  [[nodiscard]] bool screens() const override { return screen_rays_ != nullptr; }
  /// g traced with rays utility.screen_spacing voxels apart at the far side of W_box, with an
  /// optimistic registration factor (r = 1 from min_overlap - 0.25 up, so a view the sparse rays
  /// put just below the threshold is still a candidate).
  void screen(std::span<const VertexQuery> queries, std::span<double> estimates) const override;

  /// False for utility.distance "none" (d = 1): scores then ignore the path.
  [[nodiscard]] bool dependsOnPath() const override { return config_.distance != "none"; }

  /// Every factor for one view, traced as evaluate() traces it (for records and tests).
  [[nodiscard]] UtilityFactors factors(const Pose& sensor_pose, double path_length,
                                       double motion_time = 0.0) const;
  [[nodiscard]] const metrics::InformationMetric& metric() const { return *metric_; }

 private:
  /// The trace evaluate() scores: every ray when full_rays or screening, else the
  /// distance-adapted rays, re-traced with every ray near the overlap threshold.
  metrics::ViewStats traceFull(const Pose& pose, metrics::TraceScratch& scratch,
                               metrics::TraceFields fields) const;
  /// The rays of the trace that gave `stats` that meet an occupied voxel nearer than min_range_.
  [[nodiscard]] std::int64_t nearBlocked(const Pose& pose, const metrics::ViewStats& stats) const;

  std::shared_ptr<const map::DenseGrid> grid_;
  metrics::ViewRays rays_;
  std::unique_ptr<metrics::ViewRays> screen_rays_;  ///< null: no screening
  UtilityConfig config_;
  double max_range_;
  double min_range_;  ///< the sensor's minimum range, for n(x)
  Aabb occupied_;     ///< the grid's occupied cells (metrics::occupiedBounds), for n(x)
  double face_value_ = 0.0;  ///< unknownVoxelValue(metric), for utility.unseen_faces
  std::unique_ptr<metrics::InformationMetric> metric_;
};

}  // namespace vantage::nbv
