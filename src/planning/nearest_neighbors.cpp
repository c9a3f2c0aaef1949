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
constexpr int kLeafSize = 32;

// Wraps a difference of two angles that both lie in [-pi, pi) to [-pi, pi).
inline double wrapDiff(double d) {
  if (d >= kPi) return d - kTwoPi;
  if (d < -kPi) return d + kTwoPi;
  return d;
}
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
    any_wrap_ = any_wrap_ || wraps[i];
  }
  buffer_.reserve(static_cast<std::size_t>(kBufferSize) * dim_);
  buffer_ids_.reserve(kBufferSize);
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

double NearestNeighbors::distance2(const double* a, const double* b) const {
  double s = 0.0;
  for (int i = 0; i < dim_; ++i) {
    double d = b[i] - a[i];
    if (wraps_[i]) d = wrapDiff(d);
    s += weights2_[i] * d * d;
  }
  return s;
}

void NearestNeighbors::clear() {
  count_ = 0;
  buffer_.clear();
  buffer_ids_.clear();
  levels_.clear();
}

void NearestNeighbors::add(const double* x) {
  if (count_ >= std::numeric_limits<std::int32_t>::max()) {
    throw Error("NearestNeighbors::add: more than 2^31 - 1 points");
  }
  const std::size_t off = buffer_.size();
  buffer_.resize(off + dim_);
  normalise(x, buffer_.data() + off);
  buffer_ids_.push_back(static_cast<std::int32_t>(count_));
  ++count_;
  if (static_cast<int>(buffer_ids_.size()) < kBufferSize) return;

  // Binary-counter merge: the buffer plus every full level below the first empty one.
  std::size_t level = 0;
  while (level < levels_.size() && !levels_[level].ids.empty()) ++level;
  std::vector<double> pts = std::move(buffer_);
  std::vector<std::int32_t> ids = std::move(buffer_ids_);
  for (std::size_t k = 0; k < level; ++k) {
    pts.insert(pts.end(), levels_[k].points.begin(), levels_[k].points.end());
    ids.insert(ids.end(), levels_[k].ids.begin(), levels_[k].ids.end());
    levels_[k] = Tree{};
  }
  if (level == levels_.size()) levels_.emplace_back();
  build(levels_[level], std::move(pts), std::move(ids));
  buffer_ = {};
  buffer_ids_ = {};
  buffer_.reserve(static_cast<std::size_t>(kBufferSize) * dim_);
  buffer_ids_.reserve(kBufferSize);
}

void NearestNeighbors::build(Tree& tree, std::vector<double> pts, std::vector<std::int32_t> ids) const {
  const int n = static_cast<int>(ids.size());
  std::vector<std::int32_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  tree = Tree{};
  const int expected_nodes = 2 * (n / kLeafSize + 1);
  tree.begin.reserve(expected_nodes);
  buildNode(tree, pts, ids, order, 0, n);
  tree.points.resize(static_cast<std::size_t>(n) * dim_);
  tree.ids.resize(n);
  for (int j = 0; j < n; ++j) {
    std::copy_n(pts.data() + static_cast<std::size_t>(order[j]) * dim_, dim_,
                tree.points.data() + static_cast<std::size_t>(j) * dim_);
    tree.ids[j] = ids[order[j]];
  }
}

int NearestNeighbors::buildNode(Tree& tree, std::vector<double>& pts, std::vector<std::int32_t>& ids,
                                std::vector<std::int32_t>& order, int b, int e) const {
  const int node = static_cast<int>(tree.begin.size());
  tree.begin.push_back(b);
  tree.end.push_back(e);
  tree.left.push_back(-1);
  tree.right.push_back(-1);
  const std::size_t box = tree.lo.size();
  tree.lo.resize(box + dim_, std::numeric_limits<double>::infinity());
  tree.hi.resize(box + dim_, -std::numeric_limits<double>::infinity());
  for (int j = b; j < e; ++j) {
    const double* p = pts.data() + static_cast<std::size_t>(order[j]) * dim_;
    for (int i = 0; i < dim_; ++i) {
      tree.lo[box + i] = std::min(tree.lo[box + i], p[i]);
      tree.hi[box + i] = std::max(tree.hi[box + i], p[i]);
    }
  }
  if (e - b <= kLeafSize) return node;
  int split = 0;
  double widest = -1.0;
  for (int i = 0; i < dim_; ++i) {
    const double w = (tree.hi[box + i] - tree.lo[box + i]) * weights_[i];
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
  const int l = buildNode(tree, pts, ids, order, b, mid);
  const int r = buildNode(tree, pts, ids, order, mid, e);
  tree.left[node] = l;
  tree.right[node] = r;
  return node;
}

double NearestNeighbors::boxLowerBound2(const Tree& tree, int node, const double* q) const {
  const double* lo = tree.lo.data() + static_cast<std::size_t>(node) * dim_;
  const double* hi = tree.hi.data() + static_cast<std::size_t>(node) * dim_;
  double s = 0.0;
  for (int i = 0; i < dim_; ++i) {
    double g = 0.0;
    if (q[i] < lo[i]) {
      g = lo[i] - q[i];
      // On a circle the arc [lo, hi] can also be reached from the other side, across the seam.
      if (wraps_[i]) g = std::min(g, q[i] + kTwoPi - hi[i]);
    } else if (q[i] > hi[i]) {
      g = q[i] - hi[i];
      if (wraps_[i]) g = std::min(g, lo[i] + kTwoPi - q[i]);
    }
    s += weights2_[i] * g * g;
  }
  return s;
}

void NearestNeighbors::scan(const double* pts, const std::int32_t* ids, int n, const double* q,
                            double& best2, int& best) const {
  for (int j = 0; j < n; ++j) {
    const double* p = pts + static_cast<std::size_t>(j) * dim_;
    double s = 0.0;
    if (any_wrap_) {
      for (int i = 0; i < dim_; ++i) {
        double d = p[i] - q[i];
        if (wraps_[i]) d = wrapDiff(d);
        s += weights2_[i] * d * d;
      }
    } else {
      for (int i = 0; i < dim_; ++i) {
        const double d = p[i] - q[i];
        s += weights2_[i] * d * d;
      }
    }
    if (s < best2) {
      best2 = s;
      best = ids[j];
    }
  }
}

void NearestNeighbors::search(const Tree& tree, int node, const double* q, double lower2,
                              double& best2, int& best) const {
  if (lower2 > best2) return;
  const int l = tree.left[node];
  if (l < 0) {
    const int b = tree.begin[node];
    scan(tree.points.data() + static_cast<std::size_t>(b) * dim_, tree.ids.data() + b,
         tree.end[node] - b, q, best2, best);
    return;
  }
  const int r = tree.right[node];
  const double bl = boxLowerBound2(tree, l, q);
  const double br = boxLowerBound2(tree, r, q);
  if (bl <= br) {
    search(tree, l, q, bl, best2, best);
    search(tree, r, q, br, best2, best);
  } else {
    search(tree, r, q, br, best2, best);
    search(tree, l, q, bl, best2, best);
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
  scan(buffer_.data(), buffer_ids_.data(), static_cast<int>(buffer_ids_.size()), qp, best2, best);
  for (auto it = levels_.rbegin(); it != levels_.rend(); ++it) {
    if (it->ids.empty()) continue;
    search(*it, 0, qp, boxLowerBound2(*it, 0, qp), best2, best);
  }
  if (distance) *distance = std::sqrt(best2);
  return best;
}

}  // namespace vantage::planning
