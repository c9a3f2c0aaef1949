#include "vantage/nbv/utility.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "vantage/core/error.h"
#include "vantage/map/thin_parts.h"
#include "vantage/metrics/near_range.h"
#include "vantage/metrics/trace.h"

namespace vantage::nbv {

double distanceFactor(const UtilityConfig& config, double path_length, double motion_time) {
  if (config.distance == "none") return 1.0;
  if (config.distance == "inverse") return 1.0 / (1.0 + config.distance_lambda * path_length);
  if (config.distance == "exp") return std::exp(-config.distance_lambda * path_length);
  if (config.distance == "time") return config.scan_time / (config.scan_time + motion_time);
  throw Error("utility.distance: got '" + config.distance + "', expected one of: none, inverse, exp, time");
}

double nearFactor(std::int64_t blocked, std::int64_t rays_in_grid) {
  if (rays_in_grid <= 0) return 1.0;
  return std::max(0.0, 1.0 - static_cast<double>(blocked) / static_cast<double>(rays_in_grid));
}

double unknownVoxelValue(const metrics::InformationMetric& metric) {
  metrics::ViewStats one;
  const double h = std::log(2.0);
  one.fig = one.sig = one.occlusion_aware = h;
  one.vuv = one.rsv = one.unknown = one.touched = 1;
  one.unobserved_voxel = 1.0;
  one.rays = one.rays_in_grid = one.steps = one.visits = 1;
  one.ray_weight = 1.0;
  return metric.value(one);
}

namespace {

/// g = p r d n I in cascade: r first (a view that cannot be registered is worth nothing), then d,
/// then n (utility.near_factor), then I. p = 1 for every vertex a planner asks about.
/// `near_blocked`: the rays of the trace that meet an occupied voxel within the sensor's minimum
/// range (a callable, so that it runs only when the cascade gets that far and n(x) is on).
/// I(x): the metric plus the unseen faces' worth.
double information(const metrics::ViewStats& stats, const metrics::InformationMetric& metric, double face_value) {
  const double i = metric.value(stats);
  return stats.unseen_faces > 0 && face_value > 0.0 ? i + face_value * static_cast<double>(stats.unseen_faces) : i;
}

/// `face_value`: the worth of one unseen face in I (unknownVoxelValue; ViewStats::unseen_faces is
/// 0 unless the grid marks such faces).
template <class NearBlocked>
UtilityFactors cascade(const metrics::ViewStats& stats, const metrics::InformationMetric& metric,
                       const UtilityConfig& config, const VertexQuery& q, double face_value,
                       NearBlocked&& near_blocked, double overlap_slack = 0.0) {
  UtilityFactors f;
  f.overlap = metrics::overlap(stats);
  f.registration = f.overlap >= config.min_overlap - overlap_slack ? 1.0 : 0.0;
  if (f.registration == 0.0) return f;
  f.distance = distanceFactor(config, q.path_length, q.motion_time);
  if (f.distance == 0.0) return f;
  if (config.near_factor && stats.rays_in_grid > 0) {
    f.near = nearFactor(near_blocked(), stats.rays_in_grid);
    if (f.near == 0.0) return f;
  }
  f.unseen_faces = stats.unseen_faces;
  f.information = information(stats, metric, face_value);
  f.utility = f.registration * f.distance * f.near * f.information;
  return f;
}

/// Views whose fast-path overlap lies this close to min_overlap are traced again with every ray:
/// the sparser ray set can put them on the wrong side of the registration threshold, and r(x)
/// is a step, so a small overlap error would flip the whole score (about 0.5 % of vertices).
constexpr double kOverlapRefineBand = 0.05;
/// The screening pass lets views this far below min_overlap through: its sparse rays hit fewer
/// distinct occupied voxels, so its overlap runs low (on the default scene by 0.17 +- 0.09 for
/// the views whose full-ray overlap passes; see docs/performance.md).
constexpr double kScreenOverlapSlack = 0.25;

/// Runs `score(query, scratch)` for every query in parallel (one trace scratch per thread) into
/// `out`; results do not depend on the thread count.
template <class Score>
void scoreAll(std::span<const VertexQuery> queries, std::span<double> out, const char* who, Score&& score) {
  if (out.size() != queries.size())
    throw Error(std::string("UtilityEvaluator::") + who + ": output and queries differ in size");
  tbb::enumerable_thread_specific<metrics::TraceScratch> scratch;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, queries.size(), 8),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                      auto& s = scratch.local();
                      for (std::size_t i = r.begin(); i < r.end(); ++i) out[i] = score(queries[i], s);
                    });
}

}  // namespace

UtilityEvaluator::UtilityEvaluator(std::shared_ptr<const map::DenseGrid> grid, const SensorConfig& sensor,
                                   const UtilityConfig& utility, double max_range)
    : grid_(std::move(grid)),
      rays_(sensor, utility.ray_spacing),
      config_(utility),
      max_range_(max_range),
      min_range_(sensor.min_range),
      metric_(metrics::makeMetric(utility.metric)) {
  (void)distanceFactor(config_, 0.0);  // rejects an unknown distance factor now, not mid-plan
  if (config_.near_factor && grid_) occupied_ = metrics::occupiedBounds(*grid_);
  (void)map::parseUnseenFaces(config_.unseen_faces);  // rejects an unknown rule now
  // The grid's unseen faces count only with the rule on (the ViewPlanner marks them by it).
  face_value_ = config_.unseen_faces == "none" ? 0.0 : unknownVoxelValue(*metric_);
  if (!config_.full_rays && config_.screen_spacing > 0.0) {
    screen_rays_ = std::make_unique<metrics::ViewRays>(sensor, config_.screen_spacing);
  }
}

UtilityEvaluator::~UtilityEvaluator() = default;

metrics::ViewStats UtilityEvaluator::traceFull(const Pose& pose, metrics::TraceScratch& scratch,
                                               metrics::TraceFields fields) const {
  using metrics::RayChoice;
  // With screening only the candidates are evaluated: they get every sensor ray, as with full_rays.
  if (config_.full_rays || screen_rays_)
    return metrics::trace(*grid_, pose, rays_, max_range_, scratch, RayChoice::kFull, fields);
  metrics::ViewStats stats =
      metrics::trace(*grid_, pose, rays_, max_range_, scratch, RayChoice::kAdaptive, fields);
  if (stats.ray_weight > 1.0 && std::abs(metrics::overlap(stats) - config_.min_overlap) < kOverlapRefineBand)
    stats = metrics::trace(*grid_, pose, rays_, max_range_, scratch, RayChoice::kFull, fields);
  return stats;
}

std::int64_t UtilityEvaluator::nearBlocked(const Pose& pose, const metrics::ViewStats& stats) const {
  // The same rays as the trace that gave `stats` (traceFull: every ray, or the adaptive subset).
  const auto choice = stats.ray_weight > 1.0 ? metrics::RayChoice::kAdaptive : metrics::RayChoice::kFull;
  return metrics::nearBlockedRays(*grid_, pose, rays_, max_range_, min_range_, occupied_, choice);
}

void UtilityEvaluator::evaluate(std::span<const VertexQuery> queries, std::span<double> scores) const {
  scoreAll(queries, scores, "evaluate", [&](const VertexQuery& q, metrics::TraceScratch& s) {
    const metrics::ViewStats stats = traceFull(q.sensor_pose, s, metric_->fields());
    return cascade(stats, *metric_, config_, q, face_value_, [&] { return nearBlocked(q.sensor_pose, stats); }).utility;
  });
}

void UtilityEvaluator::screen(std::span<const VertexQuery> queries, std::span<double> estimates) const {
  if (!screen_rays_) {
    evaluate(queries, estimates);
    return;
  }
  scoreAll(queries, estimates, "screen", [&](const VertexQuery& q, metrics::TraceScratch& s) {
    const auto stats = metrics::trace(*grid_, q.sensor_pose, *screen_rays_, max_range_, s,
                                      metrics::RayChoice::kAdaptive, metric_->fields());
    const auto near = [&] {
      return metrics::nearBlockedRays(*grid_, q.sensor_pose, *screen_rays_, max_range_, min_range_, occupied_);
    };
    return cascade(stats, *metric_, config_, q, face_value_, near, kScreenOverlapSlack).utility;
  });
}

UtilityFactors UtilityEvaluator::factors(const Pose& sensor_pose, double path_length, double motion_time) const {
  metrics::TraceScratch scratch;
  const auto stats = traceFull(sensor_pose, scratch, metrics::TraceFields::kAll);
  VertexQuery q;
  q.sensor_pose = sensor_pose;
  q.path_length = path_length;
  q.motion_time = motion_time;
  UtilityFactors f = cascade(stats, *metric_, config_, q, face_value_, [&] { return nearBlocked(sensor_pose, stats); });
  f.unknown_cells = stats.unknown;
  f.unseen_faces = stats.unseen_faces;
  // I is reported even where r = 0 or n = 0.
  if (f.registration == 0.0 || f.near == 0.0) f.information = information(stats, *metric_, face_value_);
  return f;
}

}  // namespace vantage::nbv
