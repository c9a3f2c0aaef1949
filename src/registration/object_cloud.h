#pragma once
/// @file
/// P_obj of the paper's Algorithm 1: the growing object point cloud to which each scan is
/// registered (RegisterTo) and then appended. Holds points, PCA normals and a k-d tree.

#include <cstdint>
#include <memory>
#include <optional>
#include <unordered_set>
#include <vector>

#include "vantage/core/types.h"

namespace vantage::registration {

/// Points (world frame, metres) with unit normals and a nearest-neighbour index.
class ObjectCloud {
 public:
  /// `voxel_size` (metres, > 0): a new point is dropped when a stored point already lies in its
  /// voxel of this edge, so overlapping scans do not grow the cloud without bound.
  /// `normal_neighbors` (>= 3): k of the PCA normal estimate.
  explicit ObjectCloud(double voxel_size = 0.001, int normal_neighbors = 10);
  ~ObjectCloud();
  ObjectCloud(ObjectCloud&&) noexcept;
  ObjectCloud& operator=(ObjectCloud&&) noexcept;
  ObjectCloud(const ObjectCloud&) = delete;
  ObjectCloud& operator=(const ObjectCloud&) = delete;

  /// Appends the points of `cloud` (world frame) that fall in unoccupied voxels (non-finite
  /// points are skipped), then estimates the new points' normals by PCA over their
  /// normal_neighbors nearest points in the whole cloud (the eigenvector of the smallest
  /// covariance eigenvalue). With a `viewpoint` the normals are flipped to face it. Normals of
  /// points stored earlier are kept. Returns the number of points added.
  int append(const PointCloud& cloud, const std::optional<Vec3>& viewpoint = std::nullopt);

  [[nodiscard]] const PointCloud& points() const { return points_; }
  /// Unit normals, or zero where fewer than 3 neighbours were available.
  [[nodiscard]] const std::vector<Vec3f>& normals() const { return normals_; }
  [[nodiscard]] std::size_t size() const { return points_.size(); }
  [[nodiscard]] bool empty() const { return points_.empty(); }
  [[nodiscard]] double voxelSize() const { return voxel_size_; }

  /// Nearest stored point to `query`: its index and squared distance (m^2), or -1 when empty.
  int nearest(const Vec3f& query, float* squared_distance = nullptr) const;
  /// The k nearest stored points (fewer when the cloud is smaller), closest first.
  std::vector<std::uint32_t> kNearest(const Vec3f& query, int k) const;

 private:
  struct Index;
  [[nodiscard]] std::uint64_t voxelKey(const Vec3f& p) const;

  double voxel_size_;
  int normal_neighbors_;
  PointCloud points_;
  std::vector<Vec3f> normals_;
  std::unordered_set<std::uint64_t> voxel_keys_;  // occupied voxels
  std::unique_ptr<Index> index_;
};

}  // namespace vantage::registration
