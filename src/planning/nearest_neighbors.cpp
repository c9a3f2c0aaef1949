#include "vantage/planning/nearest_neighbors.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>

#include "vantage/core/error.h"
#include "vantage/core/types.h"

namespace vantage::planning {
namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kTwoPi = 2.0 * kPi;
constexpr double kInf = std::numeric_limits<double>::infinity();
// A rebuild makes leaves of at most this many points; insertions fill them up to
// kLeafCapacity before they split.
constexpr int kBuildLeaf = 24;
// The whole tree is rebuilt (balanced) when the point count reaches this factor times the
// count at the last rebuild.
constexpr double kGrowth = 2.0;
constexpr std::int64_t kFirstRebuild = 64;
// Nodes are pruned only when their bound exceeds best2 by more than a slack (this relative
// part plus prune_slack_), so a bound that rounds a hair above the rounded distance of a point
// inside the box (different summation order, or the arc across the seam computed as
// 2 pi - (hi - lo) - gap) never loses that point.
constexpr double kPruneSlack = 1.0 + 1e-12;
constexpr int kMaxStack = 128;
// Values per dimension in a node's box: lo, hi.
constexpr int kBoxValues = 2;
constexpr int kCap = NearestNeighbors::kLeafCapacity;
static_assert(kBuildLeaf <= kCap && kBuildLeaf >= 2);
}  // namespace

NearestNeighbors::NearestNeighbors(std::vector<double> weights, std::vector<bool> wraps)
    : dim_(static_cast<int>(weights.size())), weights_(std::move(weights)) {
  if (dim_ == 0) throw Error("NearestNeighbors: 'weights' is empty; need one weight per dimension");
  if (wraps.size() != weights_.size()) {
    throw Error("NearestNeighbors: 'wraps' has " + std::to_string(wraps.size()) + " entries, 'weights' has " +
                std::to_string(weights_.size()) + "; they must match");
  }
  for (int i = 0; i < dim_; ++i) {
    if (!(weights_[i] > 0.0) || !std::isfinite(weights_[i])) {
      throw Error("NearestNeighbors: weight " + std::to_string(i) + " is " + std::to_string(weights_[i]) +
                  "; weights must be finite and > 0");
    }
    weights2_.push_back(weights_[i] * weights_[i]);
    wraps_.push_back(wraps[i] ? 1 : 0);
    prune_slack_ += 1e-14 * weights2_.back();
    weights2f_.push_back(static_cast<float>(weights2_.back()));
    turn_.push_back(wraps[i] ? kTwoPi : kInf);
  }
  max_abs_.assign(dim_, 0.0);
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
  next_rebuild_ = 0;
  max_abs_.assign(dim_, 0.0);
  depth_ = 0;
  points_.clear();
  nodes_.clear();
  boxes_.clear();
  blocks_.clear();
  block_ids_.clear();
  block_size_.clear();
}

void NearestNeighbors::add(const double* x) {
  if (count_ >= std::numeric_limits<std::int32_t>::max()) {
    throw Error("NearestNeighbors::add: more than 2^31 - 1 points");
  }
  const std::size_t off = points_.size();
  points_.resize(off + dim_);
  normalise(x, points_.data() + off);
  for (int i = 0; i < dim_; ++i) max_abs_[i] = std::max(max_abs_[i], std::abs(points_[off + i]));
  const auto id = static_cast<std::int32_t>(count_);
  ++count_;
  if (count_ >= next_rebuild_) {
    rebuild();
    return;
  }
  // Down the tree along the cuts, widening every box on the way, into a leaf with room.
  const double* p = point(id);
  int node = 0, depth = 0;
  for (;;) {
    expandBox(node, p);
    if (nodes_[node].left >= 0) {
      const Node& nd = nodes_[node];
      node = p[nd.split] < nd.cut ? nd.left : nd.right;
      ++depth;
      continue;
    }
    if (block_size_[nodes_[node].block] < kCap) break;
    splitLeaf(node, depth);  // the box already holds p: the children's boxes are set below
  }
  const int block = nodes_[node].block;
  const int j = block_size_[block]++;
  float* blk = blocks_.data() + static_cast<std::size_t>(block) * kCap * dim_;
  for (int i = 0; i < dim_; ++i) blk[static_cast<std::size_t>(i) * kCap + j] = static_cast<float>(p[i]);
  block_ids_[static_cast<std::size_t>(block) * kCap + j] = id;
}

void NearestNeighbors::rebuild() {
  nodes_.clear();
  boxes_.clear();
  blocks_.clear();
  block_ids_.clear();
  block_size_.clear();
  depth_ = 0;
  const int n = static_cast<int>(count_);
  const std::size_t expected_nodes = 4 * static_cast<std::size_t>(n / kBuildLeaf + 1);
  nodes_.reserve(expected_nodes);
  boxes_.reserve(expected_nodes * kBoxValues * dim_);
  std::vector<std::int32_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  buildNode(order, 0, n, 0);
  next_rebuild_ = std::max<std::int64_t>(kFirstRebuild, static_cast<std::int64_t>(kGrowth * count_));
}

int NearestNeighbors::fillBlock(int block, const std::int32_t* ids, int n) {
  if (block < 0) {
    block = static_cast<int>(block_size_.size());
    block_size_.push_back(0);
    blocks_.resize(blocks_.size() + static_cast<std::size_t>(kCap) * dim_);
    block_ids_.resize(block_ids_.size() + kCap, -1);
  }
  float* blk = blocks_.data() + static_cast<std::size_t>(block) * kCap * dim_;
  std::int32_t* bid = block_ids_.data() + static_cast<std::size_t>(block) * kCap;
  for (int j = 0; j < n; ++j) {
    const double* p = point(ids[j]);
    for (int i = 0; i < dim_; ++i) blk[static_cast<std::size_t>(i) * kCap + j] = static_cast<float>(p[i]);
    bid[j] = ids[j];
  }
  block_size_[block] = n;
  return block;
}

void NearestNeighbors::setBox(int node, const std::int32_t* ids, int n) {
  double* lo = boxes_.data() + static_cast<std::size_t>(node) * kBoxValues * dim_;
  double* hi = lo + dim_;
  std::fill_n(lo, dim_, kInf);
  std::fill_n(hi, dim_, -kInf);
  for (int j = 0; j < n; ++j) {
    const double* p = point(ids[j]);
    for (int i = 0; i < dim_; ++i) {
      lo[i] = std::min(lo[i], p[i]);
      hi[i] = std::max(hi[i], p[i]);
    }
  }
}

void NearestNeighbors::expandBox(int node, const double* p) {
  double* lo = boxes_.data() + static_cast<std::size_t>(node) * kBoxValues * dim_;
  double* hi = lo + dim_;
  for (int i = 0; i < dim_; ++i) {
    lo[i] = std::min(lo[i], p[i]);
    hi[i] = std::max(hi[i], p[i]);
  }
}

namespace {
// The dimension of widest weighted extent of a box; -1 when every extent is 0.
int widestDimension(const double* lo, const double* hi, const std::vector<double>& weights) {
  int split = -1;
  double widest = 0.0;
  for (std::size_t i = 0; i < weights.size(); ++i) {
    const double w = (hi[i] - lo[i]) * weights[i];
    if (w > widest) {
      widest = w;
      split = static_cast<int>(i);
    }
  }
  return split;
}
}  // namespace

int NearestNeighbors::buildNode(std::vector<std::int32_t>& order, int b, int e, int depth) {
  const int node = static_cast<int>(nodes_.size());
  nodes_.emplace_back();
  boxes_.resize(boxes_.size() + kBoxValues * static_cast<std::size_t>(dim_));
  setBox(node, order.data() + b, e - b);
  const double* lo = boxes_.data() + static_cast<std::size_t>(node) * kBoxValues * dim_;
  int split = e - b <= kBuildLeaf ? -1 : widestDimension(lo, lo + dim_, weights_);
  if (split < 0 && e - b <= kCap) {
    nodes_[node].block = fillBlock(-1, order.data() + b, e - b);
    depth_ = std::max(depth_, depth);
    return node;
  }
  if (split < 0) split = 0;  // more identical points than a leaf holds: split by count
  const int mid = b + (e - b) / 2;
  std::nth_element(order.begin() + b, order.begin() + mid, order.begin() + e,
                   [&](std::int32_t x, std::int32_t y) { return point(x)[split] < point(y)[split]; });
  const double cut = point(order[mid])[split];
  const int l = buildNode(order, b, mid, depth + 1);
  const int r = buildNode(order, mid, e, depth + 1);
  Node& nd = nodes_[node];
  nd.left = l;
  nd.right = r;
  nd.split = split;
  nd.cut = cut;
  return node;
}

void NearestNeighbors::splitLeaf(int node, int depth) {
  const int block = nodes_[node].block;
  std::int32_t ids[kCap];
  const int n = block_size_[block];
  std::copy_n(block_ids_.data() + static_cast<std::size_t>(block) * kCap, n, ids);
  // The leaf's box is tight (insertions only widen it to the points they add).
  const double* lo = boxes_.data() + static_cast<std::size_t>(node) * kBoxValues * dim_;
  int split = widestDimension(lo, lo + dim_, weights_);
  if (split < 0) split = 0;  // identical points: split by count
  const int mid = n / 2;
  std::nth_element(ids, ids + mid, ids + n,
                   [&](std::int32_t x, std::int32_t y) { return point(x)[split] < point(y)[split]; });
  const double cut = point(ids[mid])[split];
  const int l = static_cast<int>(nodes_.size());
  const int r = l + 1;
  nodes_.emplace_back();
  nodes_.emplace_back();
  boxes_.resize(boxes_.size() + 2 * kBoxValues * static_cast<std::size_t>(dim_));
  nodes_[l].block = fillBlock(block, ids, mid);
  nodes_[r].block = fillBlock(-1, ids + mid, n - mid);
  setBox(l, ids, mid);
  setBox(r, ids + mid, n - mid);
  Node& nd = nodes_[node];
  nd.block = -1;
  nd.left = l;
  nd.right = r;
  nd.split = split;
  nd.cut = cut;
  depth_ = std::max(depth_, depth + 1);
}

double NearestNeighbors::boxLowerBound2(const double* box, const double* q) const {
  const double* lo = box;
  const double* hi = box + dim_;
  const double* turn = turn_.data();
  // Two partial sums (even and odd dimensions) so the loop runs two dimensions per
  // instruction; a different summation order only moves the bound by rounding, which the
  // pruning slack absorbs.
  double s[2] = {0.0, 0.0};
  int i = 0;
  for (; i + 1 < dim_; i += 2) {
    for (int k = 0; k < 2; ++k) {
      // Gap to [lo, hi] on the line; on a circle the arc can also be reached the other way
      // round, across the seam, a gap of 2 pi - (hi - lo) - g (turn: 2 pi there, +inf on
      // other dimensions).
      double g = std::max(std::max(lo[i + k] - q[i + k], q[i + k] - hi[i + k]), 0.0);
      g = std::min(g, (turn[i + k] - (hi[i + k] - lo[i + k])) - g);
      s[k] += weights2_[i + k] * g * g;
    }
  }
  if (i < dim_) {
    double g = std::max(std::max(lo[i] - q[i], q[i] - hi[i]), 0.0);
    g = std::min(g, (turn[i] - (hi[i] - lo[i])) - g);
    s[0] += weights2_[i] * g * g;
  }
  return s[0] + s[1];
}

// One query's state: the normalised query in double and float, the best point so far and
// the float filter's limit for it.
struct NearestNeighbors::Search {
  const double* q;
  const float* qf;
  double slack;  // sqrt(sum_i w_i^2 E_i^2): the float rounding bound, E_i per dimension
  double best2 = kInf;
  double limit = kInf;  // filterLimit(best2, slack)
  int best = -1;
};

// Float leaf scans as a conservative filter. With u = 2^-24, rounding p and q to float and
// taking their difference (and 2 pi - |d| on wrapped dimensions) errs by at most
// E_i = 4 u (max|p_i| + |q_i| + 2 pi [wrapped]) per dimension; squaring, weighting and summing
// dim terms in float multiply by at most (1 + u)^(dim + 3). By Minkowski's inequality a point
// with exact squared distance s has float sum s_f <= ((1 + (dim + 4) u)(sqrt(s) + slack))^2, so
// points with s_f above that limit for s = best2 cannot beat best2; the rest are compared with
// their exact double distances.
double NearestNeighbors::filterLimit(double best2, double slack) const {
  if (!(best2 < kInf)) return kInf;
  const double r = (1.0 + 2.0 * (dim_ + 4) * 0x1.0p-24) * (std::sqrt(best2) + slack);
  return r * r * (1.0 + 1e-12) + 1e-30;
}

void NearestNeighbors::scan(int block, Search& st) const {
  const float* blk = blocks_.data() + static_cast<std::size_t>(block) * kCap * dim_;
  const std::int32_t* ids = block_ids_.data() + static_cast<std::size_t>(block) * kCap;
  const int m = block_size_[block];
  constexpr float kTwoPiF = static_cast<float>(kTwoPi);
  float s[kCap];
  for (int i = 0; i < dim_; ++i) {
    const float* c = blk + static_cast<std::size_t>(i) * kCap;
    const float qi = st.qf[i];
    const float w2 = weights2f_[i];
    if (wraps_[i]) {
      for (int j = 0; j < m; ++j) {
        float d = std::abs(c[j] - qi);
        d = std::min(d, kTwoPiF - d);
        s[j] = (i == 0 ? 0.0f : s[j]) + w2 * d * d;
      }
    } else if (i == 0) {
      for (int j = 0; j < m; ++j) {
        const float d = c[j] - qi;
        s[j] = w2 * d * d;
      }
    } else {
      for (int j = 0; j < m; ++j) {
        const float d = c[j] - qi;
        s[j] += w2 * d * d;
      }
    }
  }
  float lowest = std::numeric_limits<float>::infinity();
  for (int j = 0; j < m; ++j) lowest = std::min(lowest, s[j]);
  if (static_cast<double>(lowest) > st.limit) return;
  for (int j = 0; j < m; ++j) {
    if (static_cast<double>(s[j]) > st.limit) continue;
    // The exact squared distance, summed in dimension order as in distance().
    const double* p = point(ids[j]);
    double e = 0.0;
    for (int i = 0; i < dim_; ++i) {
      double d = std::abs(p[i] - st.q[i]);
      if (wraps_[i]) d = std::min(d, kTwoPi - d);  // both in [-pi, pi): the shorter way round
      e += weights2_[i] * d * d;
    }
    if (e < st.best2) {
      st.best2 = e;
      st.best = ids[j];
      st.limit = filterLimit(e, st.slack);
    }
  }
}

int NearestNeighbors::nearest(const double* query, double* distance) const {
  if (count_ == 0) {
    if (distance) *distance = kInf;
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
  float qf[64];
  std::vector<float> qf_heap;
  float* qfp = qf;
  if (dim_ > 64) {
    qf_heap.resize(dim_);
    qfp = qf_heap.data();
  }
  // The float filter's rounding bound (see filterLimit). Where float sums could overflow
  // (huge coordinates or weights) the filter is switched off: every point is then compared
  // exactly.
  double slack2 = 0.0, worst = 0.0;
  bool float_ok = true;
  for (int i = 0; i < dim_; ++i) {
    qfp[i] = static_cast<float>(qp[i]);
    const double span = max_abs_[i] + std::abs(qp[i]) + (wraps_[i] ? kTwoPi : 0.0);
    const double e = 4.0 * 0x1.0p-24 * span;
    slack2 += weights2_[i] * e * e;
    worst += weights2_[i] * 4.0 * span * span;
    float_ok = float_ok && span < 1e30 && weights2_[i] < 1e30;
  }
  Search st{qp, qfp, float_ok && worst < 1e36 ? std::sqrt(slack2) : kInf};

  struct Entry {
    int node;
    double bound;
  };
  // Depth-first, nearer child first: the stack never holds more than depth_ + 1 entries.
  Entry local[kMaxStack];
  std::vector<Entry> heap_stack;
  Entry* stack = local;
  if (depth_ + 2 > kMaxStack) {
    heap_stack.resize(static_cast<std::size_t>(depth_) + 2);
    stack = heap_stack.data();
  }
  const std::size_t box_stride = kBoxValues * static_cast<std::size_t>(dim_);
  int top = 0;
  stack[top++] = {0, boxLowerBound2(boxes_.data(), qp)};
  while (top > 0) {
    const Entry e = stack[--top];
    if (e.bound > st.best2 * kPruneSlack + prune_slack_) continue;
    const Node& nd = nodes_[e.node];
    if (nd.left < 0) {
      scan(nd.block, st);
      continue;
    }
    const double bl = boxLowerBound2(boxes_.data() + nd.left * box_stride, qp);
    const double br = boxLowerBound2(boxes_.data() + nd.right * box_stride, qp);
    if (bl <= br) {
      stack[top++] = {nd.right, br};
      stack[top++] = {nd.left, bl};
    } else {
      stack[top++] = {nd.left, bl};
      stack[top++] = {nd.right, br};
    }
  }
  if (distance) *distance = std::sqrt(st.best2);
  return st.best;
}

void NearestNeighbors::nearestK(const double* query, int k, std::vector<int>& out) const {
  out.clear();
  if (count_ == 0 || k <= 0) return;
  std::vector<double> q(static_cast<std::size_t>(dim_));
  normalise(query, q.data());
  // A max-heap of the k best (squared distance, index) so far: its top is the one to beat.
  std::vector<std::pair<double, int>> best;
  best.reserve(static_cast<std::size_t>(k) + 1);
  const auto worst = [&] { return static_cast<int>(best.size()) < k ? kInf : best.front().first; };
  const std::size_t box_stride = kBoxValues * static_cast<std::size_t>(dim_);
  std::vector<std::pair<int, double>> stack;
  stack.push_back({0, boxLowerBound2(boxes_.data(), q.data())});
  while (!stack.empty()) {
    const auto [node, bound] = stack.back();
    stack.pop_back();
    if (bound > worst() * kPruneSlack + prune_slack_) continue;
    const Node& nd = nodes_[node];
    if (nd.left < 0) {
      const std::int32_t* ids = block_ids_.data() + static_cast<std::size_t>(nd.block) * kCap;
      for (int j = 0; j < block_size_[nd.block]; ++j) {
        const double* p = point(ids[j]);
        double e = 0.0;
        for (int i = 0; i < dim_; ++i) {
          double d = std::abs(p[i] - q[i]);
          if (wraps_[i]) d = std::min(d, kTwoPi - d);
          e += weights2_[i] * d * d;
        }
        const std::pair<double, int> cand{e, ids[j]};
        if (static_cast<int>(best.size()) < k) {
          best.push_back(cand);
          std::push_heap(best.begin(), best.end());
        } else if (cand < best.front()) {
          std::pop_heap(best.begin(), best.end());
          best.back() = cand;
          std::push_heap(best.begin(), best.end());
        }
      }
      continue;
    }
    const double bl = boxLowerBound2(boxes_.data() + nd.left * box_stride, q.data());
    const double br = boxLowerBound2(boxes_.data() + nd.right * box_stride, q.data());
    if (bl <= br) {
      stack.push_back({nd.right, br});
      stack.push_back({nd.left, bl});
    } else {
      stack.push_back({nd.left, bl});
      stack.push_back({nd.right, br});
    }
  }
  std::sort(best.begin(), best.end());
  for (const auto& b : best) out.push_back(b.second);
}

}  // namespace vantage::planning
