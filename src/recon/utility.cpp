#include "recon/utility.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <cmath>

#include "core/error.h"
#include "metrics/trace.h"

namespace vantage::recon {

double distanceFactor(const UtilityConfig& config, double path_length) {
  if (config.distance == "none") return 1.0;
  if (config.distance == "inverse") return 1.0 / (1.0 + config.distance_lambda * path_length);
  if (config.distance == "exp") return std::exp(-config.distance_lambda * path_length);
  throw Error("utility.distance: got '" + config.distance + "', expected one of: none, inverse, exp");
}

namespace {

/// g = p r d I in cascade: r first (a view that cannot be registered is worth nothing), then d,
/// then I. p = 1 for every vertex a planner asks about.
UtilityFactors cascade(const metrics::ViewStats& stats, const metrics::InformationMetric& metric,
                       const UtilityConfig& config, double path_length, double overlap_slack = 0.0) {
  UtilityFactors f;
  f.overlap = metrics::overlap(stats);
  f.registration = f.overlap >= config.min_overlap - overlap_slack ? 1.0 : 0.0;
  if (f.registration == 0.0) return f;
  f.distance = distanceFactor(config, path_length);
  if (f.distance == 0.0) return f;
  f.information = metric.value(stats);
  f.utility = f.registration * f.distance * f.information;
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

metrics::ViewStats traceView(const map::DenseGrid& grid, const Pose& pose, const metrics::ViewRays& rays,
                             double max_range, metrics::TraceScratch& scratch, const UtilityConfig& config,
                             metrics::TraceFields fields) {
  using metrics::RayChoice;
  if (config.full_rays) return metrics::trace(grid, pose, rays, max_range, scratch, RayChoice::kFull, fields);
  metrics::ViewStats stats = metrics::trace(grid, pose, rays, max_range, scratch, RayChoice::kAdaptive, fields);
  if (stats.ray_weight > 1.0 && std::abs(metrics::overlap(stats) - config.min_overlap) < kOverlapRefineBand)
    stats = metrics::trace(grid, pose, rays, max_range, scratch, RayChoice::kFull, fields);
  return stats;
}

}  // namespace

UtilityEvaluator::UtilityEvaluator(std::shared_ptr<const map::DenseGrid> grid, const SensorConfig& sensor,
                                   const UtilityConfig& utility, double max_range)
    : grid_(std::move(grid)),
      rays_(sensor),
      config_(utility),
      max_range_(max_range),
      metric_(metrics::makeMetric(utility.metric)) {
  (void)distanceFactor(config_, 0.0);  // rejects an unknown distance factor now, not mid-plan
  if (!config_.full_rays && config_.screen_spacing > 0.0) {
    screen_rays_ = std::make_unique<metrics::ViewRays>(sensor, config_.screen_spacing);
  }
}

UtilityEvaluator::~UtilityEvaluator() = default;

void UtilityEvaluator::evaluate(std::span<const VertexQuery> queries, std::span<double> scores) const {
  if (scores.size() != queries.size()) throw Error("UtilityEvaluator::evaluate: scores and queries differ in size");
  tbb::enumerable_thread_specific<metrics::TraceScratch> scratch;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, queries.size(), 8), [&](const tbb::blocked_range<std::size_t>& r) {
    auto& s = scratch.local();
    for (std::size_t i = r.begin(); i < r.end(); ++i) {
      // With screening only the candidates come here: they get every sensor ray.
      const auto stats = screen_rays_ ? metrics::trace(*grid_, queries[i].sensor_pose, rays_, max_range_, s,
                                                       metrics::RayChoice::kFull, metric_->fields())
                                      : traceView(*grid_, queries[i].sensor_pose, rays_, max_range_, s, config_,
                                                  metric_->fields());
      scores[i] = cascade(stats, *metric_, config_, queries[i].path_length).utility;
    }
  });
}

void UtilityEvaluator::screen(std::span<const VertexQuery> queries, std::span<double> estimates) const {
  if (!screen_rays_) {
    evaluate(queries, estimates);
    return;
  }
  if (estimates.size() != queries.size()) throw Error("UtilityEvaluator::screen: estimates and queries differ in size");
  tbb::enumerable_thread_specific<metrics::TraceScratch> scratch;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, queries.size(), 16), [&](const tbb::blocked_range<std::size_t>& r) {
    auto& s = scratch.local();
    for (std::size_t i = r.begin(); i < r.end(); ++i) {
      const auto stats = metrics::trace(*grid_, queries[i].sensor_pose, *screen_rays_, max_range_, s,
                                        metrics::RayChoice::kAdaptive, metric_->fields());
      estimates[i] = cascade(stats, *metric_, config_, queries[i].path_length, kScreenOverlapSlack).utility;
    }
  });
}

UtilityFactors UtilityEvaluator::factors(const Pose& sensor_pose, double path_length) const {
  metrics::TraceScratch scratch;
  const auto stats = traceView(*grid_, sensor_pose, rays_, max_range_, scratch, config_, metrics::TraceFields::kAll);
  UtilityFactors f = cascade(stats, *metric_, config_, path_length);
  f.unknown_cells = stats.unknown;
  if (f.registration == 0.0) f.information = metric_->value(stats);  // reported even where r = 0
  return f;
}

}  // namespace vantage::recon
