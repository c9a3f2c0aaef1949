#pragma once
/// @file
/// Exact nearest neighbour in a planner's state space: weighted Euclidean distance with
/// wrap-around dimensions, sqrt(sum_i (w_i d_i)^2), d_i = b_i - a_i wrapped to [-pi, pi) where
/// wraps[i] (the form PlanningContext::distance() promises).
///
/// Points are inserted one at a time and are never removed. Internally one k-d tree over all
/// points: an insertion walks down along the cuts, widening each node's bounding box, into a
/// leaf, and a leaf that reaches kLeafCapacity points splits at the median of its widest
/// (weighted) dimension; every time the size doubles the whole tree is rebuilt balanced
/// (median splits), so insertion is amortised O(log n). Queries are exact: a depth-first
/// search, nearer child first, prunes nodes by the distance to their tight bounding box, with
/// the circular gap on wrapped dimensions (the distance from a query angle to an arc [lo, hi]
/// that does not cross the seam), a valid bound for every query. Leaf scans run on float copies
/// of the points as a filter whose rounding error is bounded (so it never drops a point that
/// could be nearer); the survivors are compared by their exact double distance, so results are
/// the same as a brute-force scan in double (ties aside) and deterministic.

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

  /// The k nearest points to `query` (fewer when there are fewer), nearest first, ties to the
  /// lower index, into `out` (cleared first). Exact: distances compared in double, the same as
  /// a brute-force scan sorted by (distance, index).
  void nearestK(const double* query, int k, std::vector<int>& out) const;

  /// The distance used by the structure (same formula as PlanningContext::distance()).
  [[nodiscard]] double distance(const double* a, const double* b) const;

  /// Points a leaf holds before it splits.
  static constexpr int kLeafCapacity = 32;

 private:
  struct Node {
    std::int32_t left = -1, right = -1;  // children; -1 for a leaf
    std::int32_t block = -1;             // leaf: its point block
    std::int32_t split = 0;              // inner node: insertions go left when x[split] < cut
    double cut = 0.0;
  };

  void rebuild();
  int buildNode(std::vector<std::int32_t>& order, int b, int e, int depth);
  int fillBlock(int block, const std::int32_t* ids, int n);
  void splitLeaf(int node, int depth);
  void setBox(int node, const std::int32_t* ids, int n);
  void expandBox(int node, const double* p);
  struct Search;
  void scan(int block, Search& s) const;
  [[nodiscard]] double filterLimit(double best2, double slack) const;
  [[nodiscard]] double boxLowerBound2(const double* box, const double* q) const;
  void normalise(const double* in, double* out) const;
  [[nodiscard]] const double* point(std::int32_t id) const {
    return points_.data() + static_cast<std::size_t>(id) * dim_;
  }

  int dim_ = 0;
  std::vector<double> weights_;
  std::vector<double> weights2_;
  std::vector<char> wraps_;
  double prune_slack_ = 0.0;          // absolute pruning slack on squared distances
  std::int64_t count_ = 0;
  std::int64_t next_rebuild_ = 0;
  int depth_ = 0;                     // deepest leaf (root: 0)
  std::vector<double> points_;        // every point (normalised), in insertion order
  std::vector<Node> nodes_;           // nodes_[0] is the root
  std::vector<double> boxes_;         // per node: lo[dim], hi[dim] (tight bounding box)
  std::vector<float> blocks_;         // per leaf block: kLeafCapacity points, dimension-major,
                                      // rounded to float (a filter; distances are exact doubles)
  std::vector<float> weights2f_;
  std::vector<double> turn_;          // 2 pi on wrapped dimensions, +inf elsewhere
  std::vector<double> max_abs_;       // largest |coordinate| per dimension over all points
  std::vector<std::int32_t> block_ids_;
  std::vector<std::int32_t> block_size_;
};

}  // namespace vantage::planning
