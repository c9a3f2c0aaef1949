#include "vantage/map/environment_map.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "vantage/core/error.h"
#include "vantage/core/format.h"
#include "vantage/map/detail/grid_walk.h"

namespace vantage::map {
namespace {

float logit(double p) { return static_cast<float>(std::log(p / (1.0 - p))); }

double squaredDistanceToBox(const Vec3& p, const Aabb& box) {
  return (p - p.cwiseMax(box.min).cwiseMin(box.max)).squaredNorm();
}

}  // namespace

EnvironmentMap::EnvironmentMap(const MapConfig& config) : cfg_(config), res_(config.environment_resolution) {
  if (!(res_ > 0.0)) return;
  const Aabb& box = config.environment_box;
  if (!box.valid()) throw Error("map.environment_box must have max > min on every axis (metres)");
  i0_ = static_cast<int>(std::floor(box.min.x() / res_));
  j0_ = static_cast<int>(std::floor(box.min.y() / res_));
  k0_ = static_cast<int>(std::floor(box.min.z() / res_));
  nx_ = static_cast<int>(std::ceil(box.max.x() / res_)) - i0_;
  ny_ = static_cast<int>(std::ceil(box.max.y() / res_)) - j0_;
  nz_ = static_cast<int>(std::ceil(box.max.z() / res_)) - k0_;
  constexpr long long kReach = 32767;  // the octree's keys (MAP.env.ot) reach this many cells from the origin
  for (const long long v : {static_cast<long long>(i0_), static_cast<long long>(j0_), static_cast<long long>(k0_),
                            static_cast<long long>(i0_) + nx_, static_cast<long long>(j0_) + ny_,
                            static_cast<long long>(k0_) + nz_})
    if (std::abs(v) >= kReach)
      throw Error("map.environment_box lies beyond the octree's reach (32768 cells of map.environment_resolution " +
                  formatShortest(res_) + " m from the origin per axis)");
  hit_ = logit(config.prob_hit);
  miss_ = logit(config.prob_miss);
  lo_ = logit(config.clamp_min);
  hi_ = logit(config.clamp_max);
  free_below_ = logit(config.unknown_min);
  occupied_above_ = logit(config.unknown_max);
  logodds_.assign(static_cast<std::size_t>(nx_) * ny_ * nz_, 0.0f);
  marks_.assign(logodds_.size(), 0);
}

std::size_t EnvironmentMap::integrate(const Vec3& sensor, const PointCloud& endpoints, const std::vector<std::uint8_t>& hit,
                                      const Aabb& object_box, const std::vector<Aabb>& known) {
  if (!enabled()) return 0;
  const Vec3 o = origin();
  const double inv = 1.0 / res_;
  const Vec3 a = (sensor - o) * inv;  // the sensor, in cells
  const double tol = cfg_.environment_known_tolerance;
  const int lim[3] = {nx_, ny_, nz_};
  const std::ptrdiff_t stride[3] = {1, nx_, static_cast<std::ptrdiff_t>(nx_) * ny_};
  std::ptrdiff_t first = std::numeric_limits<std::ptrdiff_t>::max(), last = -1;  // the marked range
  const auto mark = [&](std::ptrdiff_t idx, std::uint8_t m) {
    marks_[idx] |= m;
    first = std::min(first, idx);
    last = std::max(last, idx);
  };
  for (std::size_t r = 0; r < endpoints.size(); ++r) {
    Vec3 end = endpoints[r].cast<double>();
    bool is_hit = hit[r] != 0;
    const Vec3 ray = end - sensor;
    const double length = ray.norm();
    if (!end.allFinite() || !(length > 0.0)) continue;
    if (length > cfg_.max_range) {  // as the partial model: a miss cut at max_range
      end = sensor + ray * (cfg_.max_range / length);
      is_hit = false;
    }
    if (!is_hit && !cfg_.integrate_misses) continue;
    // What the end cell gets: 2 (occupied) for a hit nothing known explains, 1 (cleared) for a
    // miss or an explained hit, 0 (left alone) for a hit inside W_box.
    std::uint8_t end_mark = 1;
    if (is_hit) {
      if (object_box.contains(end)) {
        end_mark = 0;
      } else {
        bool explained = end.z() <= tol;
        for (const Aabb& k : known) explained = explained || squaredDistanceToBox(end, k) <= tol * tol;
        end_mark = explained ? 1 : 2;
      }
    }
    // Every cell the segment crosses; the end cell (where the end lies inside the grid) gets end_mark.
    const Vec3 b = (end - o) * inv;
    detail::GridWalk walk;
    if (!walk.start(a, b, lim, stride)) continue;
    const bool end_inside = walk.t_out >= 1.0 && (b.array() >= 0.0).all() && b.x() < nx_ && b.y() < ny_ && b.z() < nz_;
    for (int n = walk.steps();; --n) {
      if (n > 0 || !end_inside) {
        mark(walk.idx, 1);
      } else if (end_mark != 0) {
        mark(walk.idx, end_mark);
      }
      if (n == 0) break;
      walk.next();
    }
  }
  std::size_t occupied = 0;
  for (std::ptrdiff_t c = first; c <= last; ++c) {
    const std::uint8_t m = marks_[c];
    if (m == 0) continue;
    marks_[c] = 0;
    const float add = (m & 2) ? hit_ : miss_;
    occupied += (m & 2) ? 1 : 0;
    logodds_[c] = std::clamp(logodds_[c] + add, lo_, hi_);
  }
  return occupied;
}

VoxelClass EnvironmentMap::classAt(std::size_t index) const {
  // The classes by log-odds: p < unknown_min is l < logit(unknown_min), p > unknown_max is
  // l > logit(unknown_max) (no exp per cell); 0 is never observed.
  const float l = logodds_[index];
  if (l == 0.0f) return VoxelClass::kUnknown;
  if (l < free_below_) return VoxelClass::kFree;
  if (l > occupied_above_) return VoxelClass::kOccupied;
  return VoxelClass::kUnknown;
}

std::ptrdiff_t EnvironmentMap::cellIndex(const Vec3& p) const {
  if (!enabled()) return -1;
  const Vec3 c = (p - origin()) / res_;
  const int i = static_cast<int>(std::floor(c.x())), j = static_cast<int>(std::floor(c.y())),
            k = static_cast<int>(std::floor(c.z()));
  if (i < 0 || j < 0 || k < 0 || i >= nx_ || j >= ny_ || k >= nz_) return -1;
  return static_cast<std::ptrdiff_t>(index(i, j, k));
}

double EnvironmentMap::probability(const Vec3& p) const {
  const std::ptrdiff_t c = cellIndex(p);
  return c < 0 ? 0.5 : 1.0 - 1.0 / (1.0 + std::exp(static_cast<double>(logodds_[c])));
}

VoxelClass EnvironmentMap::classify(const Vec3& p) const {
  const std::ptrdiff_t c = cellIndex(p);
  return c < 0 ? VoxelClass::kUnknown : classAt(static_cast<std::size_t>(c));
}

std::size_t EnvironmentMap::count(VoxelClass cls) const {
  std::size_t n = 0;
  for (std::size_t c = 0; c < logodds_.size(); ++c) n += classAt(c) == cls ? 1 : 0;
  return n;
}

void EnvironmentMap::setLogOdds(int gi, int gj, int gk, float value) {
  const int i = gi - i0_, j = gj - j0_, k = gk - k0_;
  if (!enabled() || i < 0 || j < 0 || k < 0 || i >= nx_ || j >= ny_ || k >= nz_ || !std::isfinite(value)) return;
  logodds_[index(i, j, k)] = value == 0.0f ? 0.0f : std::clamp(value, lo_, hi_);
}

}  // namespace vantage::map
