#pragma once
/// @file
/// The environment map: what the scans see outside the object box W_box, as a dense occupancy
/// grid coarser than the partial model (map.environment_resolution over map.environment_box), so
/// that the robot's collision model holds everything the sensor has seen (a wall, a shelf) and not
/// only the table and the floor. PartialModel owns one and fills it from every scan it integrates.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "vantage/core/config.h"
#include "vantage/core/types.h"
#include "vantage/map/dense_grid.h"

namespace vantage::map {

/// Cells of edge `resolution` aligned to multiples of it (as the octree's keys), covering the
/// configured box; log-odds per cell with the partial model's sensor model (prob_hit, prob_miss,
/// clamping) and classes (unknown_min, unknown_max). A cell never observed is unknown.
class EnvironmentMap {
 public:
  /// No environment map (enabled() is false).
  EnvironmentMap() = default;
  /// An all-unknown map of config.environment_box at config.environment_resolution (0: none).
  /// Throws vantage::Error when the box is invalid or beyond the octree's 32768 cells per axis.
  explicit EnvironmentMap(const MapConfig& config);

  [[nodiscard]] bool enabled() const { return !logodds_.empty(); }
  [[nodiscard]] double resolution() const { return res_; }
  [[nodiscard]] int nx() const { return nx_; }
  [[nodiscard]] int ny() const { return ny_; }
  [[nodiscard]] int nz() const { return nz_; }
  [[nodiscard]] std::size_t size() const { return logodds_.size(); }
  /// The global cell index (floor(x / resolution)) of cell (0, 0, 0), per axis.
  [[nodiscard]] int i0() const { return i0_; }
  [[nodiscard]] int j0() const { return j0_; }
  [[nodiscard]] int k0() const { return k0_; }
  /// World position of the min corner of cell (0, 0, 0), metres.
  [[nodiscard]] Vec3 origin() const { return res_ * Vec3(i0_, j0_, k0_); }
  [[nodiscard]] Aabb bounds() const { return {origin(), origin() + res_ * Vec3(nx_, ny_, nz_)}; }
  [[nodiscard]] std::size_t index(int i, int j, int k) const {
    return static_cast<std::size_t>(i) + static_cast<std::size_t>(nx_) * (static_cast<std::size_t>(j) + static_cast<std::size_t>(ny_) * k);
  }

  /// Integrates one scan as PartialModel::integrate does (same rays, range limit and misses):
  /// each ray clears the cells it crosses; a hit marks its cell occupied unless it lies inside
  /// `object_box` (the partial model's business: its cell is left alone) or within
  /// map.environment_known_tolerance of a `known` box or of the floor plane z = 0 (explained by
  /// the known model: its cell is cleared like the crossed ones). Within one scan each cell is
  /// updated once and occupied wins. Returns the number of cells updated as occupied.
  std::size_t integrate(const Vec3& sensor, const PointCloud& endpoints, const std::vector<std::uint8_t>& hit,
                        const Aabb& object_box, const std::vector<Aabb>& known);

  /// Class of the cell holding p; kUnknown outside the box or without a map.
  [[nodiscard]] VoxelClass classify(const Vec3& p) const;
  /// Occupancy probability of the cell holding p (0.5 outside the box or without a map).
  [[nodiscard]] double probability(const Vec3& p) const;
  /// Class of cell `index`.
  [[nodiscard]] VoxelClass classAt(std::size_t index) const;
  /// Counts of the cells by class.
  [[nodiscard]] std::size_t count(VoxelClass c) const;

  /// The log-odds per cell (x fastest; 0: never observed), for saving.
  [[nodiscard]] const std::vector<float>& logOdds() const { return logodds_; }
  /// Sets the log-odds of a cell by its global index (load), clamped to the sensor model;
  /// cells outside the box are ignored.
  void setLogOdds(int gi, int gj, int gk, float value);
  /// Index of the cell holding p, -1 outside the box or without a map.
  [[nodiscard]] std::ptrdiff_t cellIndex(const Vec3& p) const;

 private:
  MapConfig cfg_;
  double res_ = 0.0;
  int i0_ = 0, j0_ = 0, k0_ = 0;
  int nx_ = 0, ny_ = 0, nz_ = 0;
  float hit_ = 0.0f, miss_ = 0.0f, lo_ = 0.0f, hi_ = 0.0f;  ///< log-odds of the sensor model
  float free_below_ = 0.0f, occupied_above_ = 0.0f;          ///< log-odds of unknown_min, unknown_max
  std::vector<float> logodds_;
  std::vector<std::uint8_t> marks_;  ///< per-scan scratch: 1 crossed, 2 hit
};

}  // namespace vantage::map
