#pragma once
/// @file
/// Exact Euclidean distance transform over a regular grid of obstacle cells (Felzenszwalb and
/// Huttenlocher's lower envelope of parabolas, applied separably along x, y and z), and a
/// conservative clearance query for the collision checker.

#include <cstdint>
#include <vector>

#include "vantage/core/types.h"
#include "vantage/map/dense_grid.h"

namespace vantage::robot {

class DistanceField {
 public:
  /// Obstacles: `obstacle[index]` non-zero, one entry per cell, x varying fastest (the layout of
  /// map::DenseGrid). Resolution in metres; origin is the min corner of cell (0, 0, 0).
  void build(const Vec3& origin, double resolution, int nx, int ny, int nz, const std::uint8_t* obstacle);
  /// Obstacles of the partial model: occupied cells, and unknown cells inside W_box (kFlagInBox).
  void build(const map::DenseGrid& grid);
  /// Forgets every obstacle.
  void clear();

  [[nodiscard]] bool hasObstacles() const { return has_obstacles_; }
  [[nodiscard]] int nx() const { return nx_; }
  [[nodiscard]] int ny() const { return ny_; }
  [[nodiscard]] int nz() const { return nz_; }
  /// The grid box, metres.
  [[nodiscard]] Aabb bounds() const { return {origin_, origin_ + resolution_ * Vec3(nx_, ny_, nz_)}; }
  /// Distance, metres, between the centre of cell (i, j, k) and the centre of the nearest
  /// obstacle cell (0 on an obstacle cell, +inf without obstacles).
  [[nodiscard]] float cellDistance(int i, int j, int k) const {
    return dist_[static_cast<std::size_t>(i) +
                 static_cast<std::size_t>(nx_) * (j + static_cast<std::size_t>(ny_) * k)];
  }
  /// A lower bound, metres, on the distance from p to the nearest obstacle cell taken as a solid
  /// cube: cellDistance(cell of p) - (sqrt(3)/2) resolution - |p - centre of that cell|; outside
  /// the grid, the larger of the distance to the grid box and that bound at the nearest grid
  /// point. Can be negative. +inf without obstacles.
  [[nodiscard]] double clearance(const Vec3& p) const;
  /// A lower bound, metres, on how far p can move with clearance() staying >= r: every p' with
  /// |p' - p| < safeDistance(p, r) has clearance(p') >= r (the collision checker's test). Unlike
  /// clearance(), which jumps by up to a cell at cell faces, this holds for motion, so
  /// conservative advancement agrees with dense discrete checks. The largest of: the distance to
  /// the grid box minus r; cellDistance(cell of p) - (3 sqrt(3)/2) resolution - 2 r (the distance
  /// transform changes by at most the distance between cell centres); and, for motions within
  /// one cell, a bound over the 27 cells around p of the cells p' can reach. Can be negative;
  /// +inf without obstacles.
  [[nodiscard]] double safeDistance(const Vec3& p, double r) const;

 private:
  void transform1d(int n);
  Vec3 origin_ = Vec3::Zero();
  double resolution_ = 1.0;
  int nx_ = 0, ny_ = 0, nz_ = 0;
  bool has_obstacles_ = false;
  std::vector<float> dist_;  ///< metres per cell
  std::vector<float> sq_;    ///< squared distances in cells, during build
  // Scratch of the 1-D transform.
  std::vector<float> f_, d_, z_;
  std::vector<int> v_;
};

}  // namespace vantage::robot
