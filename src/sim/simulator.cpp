#include "vantage/sim/simulator.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace vantage::sim {
namespace {

// Noise is drawn per block of rays from its own stream, so the draws do not depend on how
// TBB splits the work.
constexpr std::size_t kNoiseBlock = 1024;

}  // namespace

Simulator::Simulator(const Scene& scene, const SensorConfig& sensor)
    : sensor_(sensor), caster_({&scene.object, &scene.table, scene.floor ? &scene.floor_mesh : nullptr}) {}

sensor::Scan Simulator::scan(const Pose& sensor_pose, Rng& rng) const {
  using sensor::RayStatus;
  const auto n = static_cast<std::size_t>(sensor_.rayCount());
  const SensorConfig& config = sensor_.config();
  sensor::Scan scan;
  scan.sensor_pose = sensor_pose;
  scan.range.resize(n);
  scan.status.resize(n);
  std::vector<std::uint8_t> geometry(n);

  // tnear = 0: a surface in front of min_range must block the ray (kTooNear), not be skipped.
  CastRequest request;
  request.frame = sensor_pose;
  request.directions = sensor_.directions();
  request.near = 0.0;
  request.far = config.max_range;
  caster_.cast(request, scan.range, geometry);

  const double sigma = config.noise_sigma;
  const Rng noise_base(sigma > 0.0 ? rng.next() : 0);
  const auto min_range = static_cast<float>(config.min_range);
  const auto max_range = static_cast<float>(config.max_range);
  constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
  const std::size_t blocks = (n + kNoiseBlock - 1) / kNoiseBlock;
  std::vector<std::size_t> block_hits(blocks + 1, 0);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, blocks), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t b = r.begin(); b < r.end(); ++b) {
      Rng noise = noise_base.split(b);
      const std::size_t end = std::min(n, (b + 1) * kNoiseBlock);
      std::size_t hits = 0;
      for (std::size_t i = b * kNoiseBlock; i < end; ++i) {
        const float t = scan.range[i];
        if (!(t <= max_range)) {
          scan.status[i] = RayStatus::kNoReturn;
          scan.range[i] = kNaN;
        } else if (t < min_range) {
          scan.status[i] = RayStatus::kTooNear;
          scan.range[i] = kNaN;
        } else {
          scan.status[i] = RayStatus::kHit;
          if (sigma > 0.0) scan.range[i] = static_cast<float>(std::max(0.0, t + sigma * noise.normal()));
          ++hits;
        }
      }
      block_hits[b + 1] = hits;
    }
  });

  // Points in ray order: block b writes from the number of hits in blocks before it.
  for (std::size_t b = 0; b < blocks; ++b) block_hits[b + 1] += block_hits[b];
  const std::size_t hits = block_hits[blocks];
  scan.points_world.resize(hits);
  scan.points_sensor.resize(hits);
  scan.ray_of_point.resize(hits);
  scan.geometry_of_point.resize(hits);
  const Eigen::Matrix3d rotation = sensor_pose.linear();
  const Vec3 origin = sensor_pose.translation();
  const auto& dirs = sensor_.directions();
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, blocks), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t b = r.begin(); b < r.end(); ++b) {
      std::size_t p = block_hits[b];
      const std::size_t end = std::min(n, (b + 1) * kNoiseBlock);
      for (std::size_t i = b * kNoiseBlock; i < end; ++i) {
        if (scan.status[i] != RayStatus::kHit) continue;
        const Vec3 q = dirs[i].cast<double>() * static_cast<double>(scan.range[i]);
        scan.points_sensor[p] = q.cast<float>();
        scan.points_world[p] = (origin + rotation * q).cast<float>();
        scan.ray_of_point[p] = static_cast<int>(i);
        scan.geometry_of_point[p] = geometry[i];
        ++p;
      }
    }
  });
  return scan;
}

}  // namespace vantage::sim
