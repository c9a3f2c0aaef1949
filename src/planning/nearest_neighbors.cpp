#include "planning/nearest_neighbors.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>

#include "core/error.h"
#include "core/types.h"

namespace vantage::planning {
namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kTwoPi = 2.0 * kPi;
#ifndef VANTAGE_NN_LEAF
#define VANTAGE_NN_LEAF 32
#endif
constexpr int kLeafSize = VANTAGE_NN_LEAF;
// Leaf scans accumulate at most this many squared distances at once.
constexpr int kScanChunk = 64;
// Nodes are pruned when their bound exceeds best2 by more than this relative slack, so a
// bound that rounds a hair above a point's own rounded distance never loses that point.
constexpr double kPruneSlack = 1.0 + 1e-12;
constexpr int kMaxStack = 256;
// Values per dimension in a node's box: lo, hi, and the arc length outside [lo, hi].
constexpr int kBoxValues = 3;
}  // namespace

NearestNeighbors::NearestNeighbors(std::vector<double> weights, std::vector<bool> wraps)
    : dim_(static_cast<int>(weights.size())), weights_(std::move(weights)) {
  if (dim_ == 0) throw Error("NearestNeighbors: 'weights' is empty; need one weight per dimension");
  if (wraps.size() != weights_.size()) {
    throw Error("NearestNeighbors: 'wraps' has " + std::to_string(wraps.size()) +
                " entries, 'weights' has " + std::to_string(weights_.size()) + "; they must match");
  }
  for (int i = 0; i < dim_; ++i) {
    if (!(weights_[i] > 0.0) || !std::isfinite(weights_[i])) {
      throw Error("NearestNeighbors: weight " + std::to_string(i) + " is " +
                  std::to_string(weights_[i]) + "; weights must be finite and > 0");
    }
    weights2_.push_back(weights_[i] * weights_[i]);
    wraps_.push_back(wraps[i] ? 1 : 0);
  }
  buffer_.assign(static_cast<std::size_t>(kBufferSize) * dim_, 0.0);
  buffer_ids_.assign(kBufferSize, -1);
}

void NearestNeighbors::normalise(const double* in, double* out) const {
  for (int i = 0; i < dim_; ++i) {
    out[i] = wraps_[i] ? wrapAngle(in[i]) : in[i];
  }
}

double NearestNeighbors::distance(const double* a, const double* b) const {
  double s = 0.0;
  for (int i = 0; i < dim_; ++i) {
    double d = b[i] - a[i];
    if (wraps_[i]) d = wrapAngle(d);
    s += weights2_[i] * d * d;
  }
  return std::sqrt(s);
}

void NearestNeighbors::clear() {
  count_ = 0;
  buffer_count_ = 0;
  levels_.clear();
}

void NearestNeighbors::add(const double* x) {
  if (count_ >= std::numeric_limits<std::int32_t>::max()) {
    throw Error("NearestNeighbors::add: more than 2^31 - 1 points");
  }
  double p[64];
  std::vector<double> p_heap;
  double* pp = p;
  if (dim_ > 64) {
    p_heap.resize(dim_);
    pp = p_heap.data();
  }
  normalise(x, pp);
  for (int i = 0; i < dim_; ++i) buffer_[static_cast<std::size_t>(i) * kBufferSize + buffer_count_] = pp[i];
  buffer_ids_[buffer_count_] = static_cast<std::int32_t>(count_);
  ++buffer_count_;
  ++count_;
  if (buffer_count_ < kBufferSize) return;

  // Binary-counter merge: the buffer plus every full level below the first empty one.
  std::size_t level = 0;
  while (level < levels_.size() && !levels_[level].ids.empty()) ++level;
  const std::size_t total = static_cast<std::size_t>(kBufferSize) << level;
  std::vector<double> pts;
  std::vector<std::int32_t> ids;
  pts.reserve(total * dim_);
  ids.reserve(total);
  for (int j = 0; j < kBufferSize; ++j) {
    for (int i = 0; i < dim_; ++i) pts.push_back(buffer_[static_cast<std::size_t>(i) * kBufferSize + j]);
    ids.push_back(buffer_ids_[j]);
  }
  for (std::size_t k = 0; k < level; ++k) {
    appendPoints(levels_[k], pts, ids);
    levels_[k] = Tree{};
  }
  if (level == levels_.size()) levels_.emplace_back();
  build(levels_[level], pts, ids);
  buffer_count_ = 0;
}

void NearestNeighbors::appendPoints(const Tree& tree, std::vector<double>& pts,
                                    std::vector<std::int32_t>& ids) const {
  for (const Node& nd : tree.nodes) {
    if (nd.left >= 0) continue;
    const int n = nd.end - nd.begin;
    const double* blk = tree.points.data() + static_cast<std::size_t>(nd.begin) * dim_;
    for (int j = 0; j < n; ++j) {
      for (int i = 0; i < dim_; ++i) pts.push_back(blk[static_cast<std::size_t>(i) * n + j]);
      ids.push_back(tree.ids[nd.begin + j]);
    }
  }
}

void NearestNeighbors::build(Tree& tree, const std::vector<double>& pts,
                             const std::vector<std::int32_t>& ids) const {
  const int n = static_cast<int>(ids.size());
  std::vector<std::int32_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  tree = Tree{};
  const int expected_nodes = 2 * (n / (kLeafSize / 2) + 1);
  tree.nodes.reserve(expected_nodes);
  tree.boxes.reserve(static_cast<std::size_t>(expected_nodes) * kBoxValues * dim_);
  buildNode(tree, pts, order, 0, n);
  tree.points.resize(static_cast<std::size_t>(n) * dim_);
  tree.ids.resize(n);
  for (const Node& nd : tree.nodes) {
    if (nd.left >= 0) continue;
    const int m = nd.end - nd.begin;
    double* blk = tree.points.data() + static_cast<std::size_t>(nd.begin) * dim_;
    for (int j = 0; j < m; ++j) {
      const double* p = pts.data() + static_cast<std::size_t>(order[nd.begin + j]) * dim_;
      for (int i = 0; i < dim_; ++i) blk[static_cast<std::size_t>(i) * m + j] = p[i];
      tree.ids[nd.begin + j] = ids[order[nd.begin + j]];
    }
  }
}

int NearestNeighbors::buildNode(Tree& tree, const std::vector<double>& pts, std::vector<std::int32_t>& order,
                                int b, int e) const {
  const int node = static_cast<int>(tree.nodes.size());
  tree.nodes.push_back({b, e, -1, -1});
  const std::size_t box = tree.boxes.size();
  tree.boxes.resize(box + kBoxValues * dim_);
  double* lo = tree.boxes.data() + box;
  double* hi = lo + dim_;
  std::fill_n(lo, dim_, std::numeric_limits<double>::infinity());
  std::fill_n(hi, dim_, -std::numeric_limits<double>::infinity());
  for (int j = b; j < e; ++j) {
    const double* p = pts.data() + static_cast<std::size_t>(order[j]) * dim_;
    for (int i = 0; i < dim_; ++i) {
      lo[i] = std::min(lo[i], p[i]);
      hi[i] = std::max(hi[i], p[i]);
    }
  }
  double* around = hi + dim_;
  for (int i = 0; i < dim_; ++i) {
    around[i] = wraps_[i] ? kTwoPi - (hi[i] - lo[i]) : std::numeric_limits<double>::infinity();
  }
  if (e - b <= kLeafSize) return node;
  int split = 0;
  double widest = -1.0;
  for (int i = 0; i < dim_; ++i) {
    const double w = (hi[i] - lo[i]) * weights_[i];
    if (w > widest) {
      widest = w;
      split = i;
    }
  }
  if (widest <= 0.0) return node;  // all points equal: keep as one leaf
  const int mid = b + (e - b) / 2;
  std::nth_element(order.begin() + b, order.begin() + mid, order.begin() + e,
                   [&](std::int32_t x, std::int32_t y) {
                     return pts[static_cast<std::size_t>(x) * dim_ + split] <
                            pts[static_cast<std::size_t>(y) * dim_ + split];
                   });
  const int l = buildNode(tree, pts, order, b, mid);
  const int r = buildNode(tree, pts, order, mid, e);
  tree.nodes[node].left = l;
  tree.nodes[node].right = r;
  return node;
}

double NearestNeighbors::boxLowerBound2(const double* box, const double* q) const {
  const double* lo = box;
  const double* hi = box + dim_;
  const double* around = box + 2 * dim_;
  double s = 0.0;
  for (int i = 0; i < dim_; ++i) {
    // Gap to [lo, hi] on the line; on a circle the arc can also be reached the other way
    // round, across the seam: around = 2 pi - (hi - lo) there (+inf on other dimensions).
    double g = std::max(std::max(lo[i] - q[i], q[i] - hi[i]), 0.0);
    g = std::min(g, around[i] - g);
    s += weights2_[i] * g * g;
  }
  return s;
}

void NearestNeighbors::scan(const double* block, int stride, const std::int32_t* ids, int n,
                            const double* q, double& best2, int& best) const {
  double s[kScanChunk];
  for (int j0 = 0; j0 < n; j0 += kScanChunk) {
    const int m = std::min(kScanChunk, n - j0);
    // Dimension by dimension over the block; each point's sum runs in dimension order, as
    // in distance().
    for (int i = 0; i < dim_; ++i) {
      const double* c = block + static_cast<std::size_t>(i) * stride + j0;
      const double qi = q[i];
      const double w2 = weights2_[i];
      if (wraps_[i]) {
        for (int j = 0; j < m; ++j) {
          double d = std::abs(c[j] - qi);
          d = std::min(d, kTwoPi - d);  // both angles in [-pi, pi): the shorter way round
          s[j] = (i == 0 ? 0.0 : s[j]) + w2 * d * d;
        }
      } else if (i == 0) {
        for (int j = 0; j < m; ++j) {
          const double d = c[j] - qi;
          s[j] = w2 * d * d;
        }
      } else {
        for (int j = 0; j < m; ++j) {
          const double d = c[j] - qi;
          s[j] += w2 * d * d;
        }
      }
    }
    double lowest = s[0];
    for (int j = 1; j < m; ++j) lowest = std::min(lowest, s[j]);
    if (!(lowest < best2)) continue;
    for (int j = 0; j < m; ++j) {
      if (s[j] < best2) {
        best2 = s[j];
        best = ids[j0 + j];
      }
    }
  }
}

void NearestNeighbors::search(const Tree& tree, const double* q, double& best2, int& best) const {
  struct Entry {
    int node;
    double bound;
  };
  Entry stack[kMaxStack];
  int top = 0;
  const std::size_t box_stride = kBoxValues * static_cast<std::size_t>(dim_);
  stack[top++] = {0, boxLowerBound2(tree.boxes.data(), q)};
  while (top > 0) {
    const Entry e = stack[--top];
    if (e.bound > best2 * kPruneSlack) continue;
    const Node& nd = tree.nodes[e.node];
    if (nd.left < 0) {
      const int n = nd.end - nd.begin;
      scan(tree.points.data() + static_cast<std::size_t>(nd.begin) * dim_, n, tree.ids.data() + nd.begin, n,
           q, best2, best);
      continue;
    }
    const double bl = boxLowerBound2(tree.boxes.data() + nd.left * box_stride, q);
    const double br = boxLowerBound2(tree.boxes.data() + nd.right * box_stride, q);
    // The nearer child is searched first (pushed last).
    if (bl <= br) {
      stack[top++] = {nd.right, br};
      stack[top++] = {nd.left, bl};
    } else {
      stack[top++] = {nd.left, bl};
      stack[top++] = {nd.right, br};
    }
  }
}

int NearestNeighbors::nearest(const double* query, double* distance) const {
  if (count_ == 0) {
    if (distance) *distance = std::numeric_limits<double>::infinity();
    return -1;
  }
  double q[64];
  std::vector<double> q_heap;
  double* qp = q;
  if (dim_ > 64) {
    q_heap.resize(dim_);
    qp = q_heap.data();
  }
  normalise(query, qp);
  double best2 = std::numeric_limits<double>::infinity();
  int best = -1;
  // Largest level first: it most likely holds the answer, and its bound prunes the rest.
  for (auto it = levels_.rbegin(); it != levels_.rend(); ++it) {
    if (it->ids.empty()) continue;
    search(*it, qp, best2, best);
  }
  scan(buffer_.data(), kBufferSize, buffer_ids_.data(), buffer_count_, qp, best2, best);
  if (distance) *distance = std::sqrt(best2);
  return best;
}

}  // namespace vantage::planning
