#include "vantage/registration/object_cloud.h"

#include <nanoflann.hpp>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <string>

#include "vantage/core/error.h"

namespace vantage::registration {

namespace {
struct CloudAdaptor {
  const PointCloud* pts = nullptr;
  [[nodiscard]] std::size_t kdtree_get_point_count() const { return pts->size(); }
  [[nodiscard]] float kdtree_get_pt(std::size_t i, std::size_t d) const { return (*pts)[i][static_cast<int>(d)]; }
  template <class Bbox>
  bool kdtree_get_bbox(Bbox&) const {
    return false;
  }
};
using KdTree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, CloudAdaptor>, CloudAdaptor, 3,
                                                   std::uint32_t>;
// Voxel coordinates are packed in 21 bits each: +-2^20 voxels around the origin.
constexpr std::int64_t kVoxelRange = 1 << 20;
}  // namespace

struct ObjectCloud::Index {
  CloudAdaptor adaptor;
  std::unique_ptr<KdTree> tree;
};

ObjectCloud::ObjectCloud(double voxel_size, int normal_neighbors)
    : voxel_size_(voxel_size), normal_neighbors_(normal_neighbors), index_(std::make_unique<Index>()) {
  if (!(voxel_size > 0.0) || !std::isfinite(voxel_size)) {
    throw Error("ObjectCloud: voxel_size is " + std::to_string(voxel_size) + "; need a finite value > 0 (metres)");
  }
  if (normal_neighbors < 3) {
    throw Error("ObjectCloud: normal_neighbors is " + std::to_string(normal_neighbors) + "; need >= 3");
  }
  index_->adaptor.pts = &points_;
}

ObjectCloud::~ObjectCloud() = default;

ObjectCloud::ObjectCloud(ObjectCloud&& other) noexcept
    : voxel_size_(other.voxel_size_),
      normal_neighbors_(other.normal_neighbors_),
      points_(std::move(other.points_)),
      normals_(std::move(other.normals_)),
      voxel_keys_(std::move(other.voxel_keys_)),
      index_(std::move(other.index_)) {
  index_->adaptor.pts = &points_;
  other.index_ = std::make_unique<Index>();
  other.index_->adaptor.pts = &other.points_;
  other.points_.clear();
  other.normals_.clear();
  other.voxel_keys_.clear();
}

ObjectCloud& ObjectCloud::operator=(ObjectCloud&& other) noexcept {
  if (this != &other) {
    voxel_size_ = other.voxel_size_;
    normal_neighbors_ = other.normal_neighbors_;
    points_ = std::move(other.points_);
    normals_ = std::move(other.normals_);
    voxel_keys_ = std::move(other.voxel_keys_);
    std::swap(index_, other.index_);
    index_->adaptor.pts = &points_;
    other.index_->tree.reset();
    other.index_->adaptor.pts = &other.points_;
    other.points_.clear();
    other.normals_.clear();
    other.voxel_keys_.clear();
  }
  return *this;
}

std::uint64_t ObjectCloud::voxelKey(const Vec3f& p) const {
  std::uint64_t key = 0;
  for (int i = 0; i < 3; ++i) {
    const auto v = static_cast<std::int64_t>(std::floor(static_cast<double>(p[i]) / voxel_size_));
    if (v < -kVoxelRange || v >= kVoxelRange) {
      throw Error("ObjectCloud::append: point coordinate " + std::to_string(p[i]) + " m is outside +-" +
                  std::to_string(kVoxelRange * voxel_size_) + " m (2^20 voxels of " + std::to_string(voxel_size_) +
                  " m)");
    }
    key = (key << 21) | static_cast<std::uint64_t>(v + kVoxelRange);
  }
  return key;
}

int ObjectCloud::append(const PointCloud& cloud, const std::optional<Vec3>& viewpoint) {
  const std::size_t first = points_.size();
  for (const Vec3f& p : cloud) {
    if (!p.allFinite()) continue;
    if (voxel_keys_.insert(voxelKey(p)).second) points_.push_back(p);
  }
  const std::size_t added = points_.size() - first;
  if (added == 0) return 0;
  index_->tree = std::make_unique<KdTree>(3, index_->adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(16));

  normals_.resize(points_.size(), Vec3f::Zero());
  std::vector<std::uint32_t> idx(normal_neighbors_);
  std::vector<float> d2(normal_neighbors_);
  for (std::size_t i = first; i < points_.size(); ++i) {
    const std::size_t n = index_->tree->knnSearch(points_[i].data(), normal_neighbors_, idx.data(), d2.data());
    if (n < 3) continue;
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (std::size_t j = 0; j < n; ++j) mean += points_[idx[j]].cast<double>();
    mean /= static_cast<double>(n);
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (std::size_t j = 0; j < n; ++j) {
      const Eigen::Vector3d d = points_[idx[j]].cast<double>() - mean;
      cov += d * d.transpose();
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
    // Collinear neighbours leave the normal undetermined.
    if (eig.eigenvalues()(1) <= 1e-12 * std::max(1e-30, eig.eigenvalues()(2))) continue;
    Eigen::Vector3d normal = eig.eigenvectors().col(0).normalized();
    if (viewpoint && normal.dot(*viewpoint - points_[i].cast<double>()) < 0.0) normal = -normal;
    normals_[i] = normal.cast<float>();
  }
  return static_cast<int>(added);
}

int ObjectCloud::nearest(const Vec3f& query, float* squared_distance) const {
  if (points_.empty() || !index_->tree) return -1;
  std::uint32_t i = 0;
  float d2 = 0.0f;
  if (index_->tree->knnSearch(query.data(), 1, &i, &d2) == 0) return -1;
  if (squared_distance) *squared_distance = d2;
  return static_cast<int>(i);
}

std::vector<std::uint32_t> ObjectCloud::kNearest(const Vec3f& query, int k) const {
  if (points_.empty() || !index_->tree || k <= 0) return {};
  std::vector<std::uint32_t> idx(k);
  std::vector<float> d2(k);
  idx.resize(index_->tree->knnSearch(query.data(), k, idx.data(), d2.data()));
  return idx;
}

}  // namespace vantage::registration
