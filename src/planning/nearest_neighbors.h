#pragma once
/// @file
/// Exact nearest neighbour in a planner's state space: weighted Euclidean distance with
/// wrap-around dimensions, sqrt(sum_i (w_i d_i)^2), d_i = b_i - a_i wrapped to [-pi, pi) where
/// wraps[i] (the form PlanningContext::distance() promises).
///
/// Points are inserted one at a time and are never removed. Internally a logarithmic set of
/// static k-d trees (sizes kBufferSize * 2^k, rebuilt by merging like a binary counter) plus a
/// small brute-force buffer, so insertion is amortised O(log^2 n) and queries stay exact. Node
/// lower bounds use the per-subtree bounding box, with the circular gap on wrapped dimensions
/// (the distance from a query angle to an arc [lo, hi] that does not cross the seam), which is a
/// valid bound for every query.

#include <cstdint>
#include <vector>

namespace vantage::planning {

class NearestNeighbors {
 public:
  /// `weights` and `wraps` have one entry per dimension (weights > 0).
  NearestNeighbors(std::vector<double> weights, std::vector<bool> wraps);

  [[nodiscard]] int dimension() const { return dim_; }
  [[nodiscard]] int size() const { return static_cast<int>(count_); }
  [[nodiscard]] bool empty() const { return count_ == 0; }

  /// Adds a point (dimension() doubles); its index is the size() before the call. Wrapped
  /// coordinates are stored wrapped to [-pi, pi).
  void add(const double* x);
  /// Removes every point.
  void clear();

  /// Index of the nearest point to `query` (-1 when empty); writes its distance to `distance`
  /// when not null. Ties between equidistant points go to an unspecified one of them.
  int nearest(const double* query, double* distance = nullptr) const;

  /// The distance used by the structure (same formula as PlanningContext::distance()).
  [[nodiscard]] double distance(const double* a, const double* b) const;

  /// Points in the brute-force buffer before it is merged into a tree.
  static constexpr int kBufferSize = 64;

 private:
  struct Node {
    std::int32_t begin, end;   // point range [begin, end) in tree order
    std::int32_t left, right;  // children; left < 0 for a leaf
  };
  struct Tree {
    // Points in tree order. Each leaf's block is stored dimension-major (coordinate i of its
    // j-th point at points[begin * dim + i * (end - begin) + j]) so a leaf scan runs over
    // contiguous arrays. `ids` holds their global indices.
    std::vector<double> points;
    std::vector<std::int32_t> ids;
    std::vector<Node> nodes;
    std::vector<double> boxes;  // per node: lo[dim], hi[dim] (tight bounding box), around[dim]
  };

  void build(Tree& tree, const std::vector<double>& points, const std::vector<std::int32_t>& ids) const;
  int buildNode(Tree& tree, const std::vector<double>& pts, std::vector<std::int32_t>& order, int b,
                int e) const;
  void appendPoints(const Tree& tree, std::vector<double>& pts, std::vector<std::int32_t>& ids) const;
  void search(const Tree& tree, const double* q, double& best2, int& best) const;
  [[nodiscard]] double boxLowerBound2(const double* box, const double* q) const;
  void scan(const double* block, int stride, const std::int32_t* ids, int n, const double* q,
            double& best2, int& best) const;
  void normalise(const double* in, double* out) const;

  int dim_ = 0;
  std::vector<double> weights_;
  std::vector<double> weights2_;
  std::vector<char> wraps_;
  std::int64_t count_ = 0;
  int buffer_count_ = 0;
  std::vector<double> buffer_;  // dimension-major, kBufferSize per dimension
  std::vector<std::int32_t> buffer_ids_;
  std::vector<Tree> levels_;    // levels_[k] empty or holds kBufferSize * 2^k points
};

}  // namespace vantage::planning
