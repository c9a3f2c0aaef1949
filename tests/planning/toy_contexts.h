#pragma once
// Toy robots implementing PlanningContext for the planner tests and benchmarks.

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <functional>
#include <mutex>
#include <vector>

#include "vantage/core/planning_context.h"
#include "vantage/core/types.h"

namespace vantage::planning::test {

constexpr double kPi = 3.14159265358979323846;

/// A point robot in the square [0, size]^2 among closed axis-aligned boxes; holonomic steering
/// along straight lines; edges checked exactly (segment against box).
class PointRobot2D : public PlanningContext {
 public:
  struct Box {
    double x0, y0, x1, y1;
  };
  explicit PointRobot2D(std::vector<Box> boxes = {}, double size = 10.0) : boxes_(std::move(boxes)), size_(size) {}

  int dimension() const override { return 2; }
  void sampleUniform(Rng& rng, double* out) const override {
    out[0] = rng.uniform(0.0, size_);
    out[1] = rng.uniform(0.0, size_);
  }
  double distance(const double* a, const double* b) const override { return std::hypot(b[0] - a[0], b[1] - a[1]); }
  const std::vector<double>& distanceWeights() const override { return weights_; }
  const std::vector<bool>& wrapsAround() const override { return wraps_; }
  bool steer(const double* from, const double* toward, double max_step, double* out) const override {
    const double d = distance(from, toward);
    if (d <= 0.0) return false;
    const double t = d <= max_step ? 1.0 : max_step / d;
    if (t == 1.0) {
      out[0] = toward[0];
      out[1] = toward[1];
    } else {
      out[0] = from[0] + t * (toward[0] - from[0]);
      out[1] = from[1] + t * (toward[1] - from[1]);
    }
    return true;
  }
  void interpolate(const double* from, const double* to, double t, double* out) const override {
    out[0] = from[0] + t * (to[0] - from[0]);
    out[1] = from[1] + t * (to[1] - from[1]);
  }
  bool inBounds(const double* x) const { return x[0] >= 0.0 && x[0] <= size_ && x[1] >= 0.0 && x[1] <= size_; }
  bool isStateValid(const double* x) const override {
    ++state_checks;
    if (!inBounds(x)) return false;
    for (const Box& b : boxes_) {
      if (x[0] >= b.x0 && x[0] <= b.x1 && x[1] >= b.y0 && x[1] <= b.y1) return false;
    }
    return true;
  }
  /// Exact: the closed segment misses every closed box (slab test) and both ends are in bounds.
  bool isMotionValid(const double* from, const double* to) const override {
    if (!inBounds(from) || !inBounds(to)) return false;
    for (const Box& b : boxes_) {
      if (segmentHitsBox(from, to, b)) return false;
    }
    return true;
  }
  /// The test's own fine check: the edge replayed by interpolate() at `samples` points.
  bool fineMotionValid(const double* from, const double* to, int samples = 2000) const {
    double x[2];
    for (int i = 0; i <= samples; ++i) {
      interpolate(from, to, static_cast<double>(i) / samples, x);
      if (!isStateValid(x)) return false;
    }
    return true;
  }
  Pose sensorPose(const double* x) const override {
    Pose p = Pose::Identity();
    p.translation() = Vec3(x[0], x[1], 1.0);
    return p;
  }
  double motionTime(const double* from, const double* to) const override { return distance(from, to) / 0.5; }

  mutable std::atomic<long long> state_checks{0};

 private:
  static bool segmentHitsBox(const double* a, const double* b, const Box& box) {
    double t0 = 0.0, t1 = 1.0;
    const double lo[2] = {box.x0, box.y0}, hi[2] = {box.x1, box.y1};
    for (int i = 0; i < 2; ++i) {
      const double d = b[i] - a[i];
      if (d == 0.0) {
        if (a[i] < lo[i] || a[i] > hi[i]) return false;
        continue;
      }
      double ta = (lo[i] - a[i]) / d, tb = (hi[i] - a[i]) / d;
      if (ta > tb) std::swap(ta, tb);
      t0 = std::max(t0, ta);
      t1 = std::min(t1, tb);
      if (t0 > t1) return false;
    }
    return true;
  }

  std::vector<Box> boxes_;
  double size_;
  std::vector<double> weights_{1.0, 1.0};
  std::vector<bool> wraps_{false, false};
};

/// An 8-D box space [-1, 1]^8 whose dimension 3 is an angle wrapping at [-pi, pi); the
/// obstacles are boxes in the non-wrapping dimensions 0..2. Holonomic steering in the
/// weighted, wrapped metric; edges checked every `resolution` of weighted distance.
class BoxSpace8D : public PlanningContext {
 public:
  static constexpr int kDim = 8;
  static constexpr int kWrap = 3;
  struct Box {
    std::array<double, 3> lo, hi;
  };
  explicit BoxSpace8D(std::vector<Box> boxes = {}, double resolution = 0.05)
      : boxes_(std::move(boxes)), resolution_(resolution) {}

  int dimension() const override { return kDim; }
  void sampleUniform(Rng& rng, double* out) const override {
    for (int i = 0; i < kDim; ++i) out[i] = i == kWrap ? rng.uniform(-kPi, kPi) : rng.uniform(-1.0, 1.0);
  }
  double diff(const double* a, const double* b, int i) const {
    const double d = b[i] - a[i];
    return i == kWrap ? wrapAngle(d) : d;
  }
  double distance(const double* a, const double* b) const override {
    double s = 0.0;
    for (int i = 0; i < kDim; ++i) {
      const double d = weights_[i] * diff(a, b, i);
      s += d * d;
    }
    return std::sqrt(s);
  }
  const std::vector<double>& distanceWeights() const override { return weights_; }
  const std::vector<bool>& wrapsAround() const override { return wraps_; }
  bool steer(const double* from, const double* toward, double max_step, double* out) const override {
    const double d = distance(from, toward);
    if (d <= 0.0) return false;
    if (d <= max_step) {
      std::copy_n(toward, kDim, out);
      out[kWrap] = wrapAngle(out[kWrap]);
      return true;
    }
    interpolate(from, toward, max_step / d, out);
    return true;
  }
  void interpolate(const double* from, const double* to, double t, double* out) const override {
    for (int i = 0; i < kDim; ++i) out[i] = from[i] + t * diff(from, to, i);
    out[kWrap] = wrapAngle(out[kWrap]);
  }
  bool inBounds(const double* x) const {
    for (int i = 0; i < kDim; ++i) {
      if (i == kWrap) continue;
      if (x[i] < -1.0 || x[i] > 1.0) return false;
    }
    return true;
  }
  bool isStateValid(const double* x) const override {
    if (!inBounds(x)) return false;
    for (const Box& b : boxes_) {
      if (x[0] >= b.lo[0] && x[0] <= b.hi[0] && x[1] >= b.lo[1] && x[1] <= b.hi[1] && x[2] >= b.lo[2] &&
          x[2] <= b.hi[2]) {
        return false;
      }
    }
    return true;
  }
  bool checkEdge(const double* from, const double* to, double resolution) const {
    const int n = std::max(1, static_cast<int>(std::ceil(distance(from, to) / resolution)));
    double x[kDim];
    for (int i = 1; i <= n; ++i) {
      interpolate(from, to, static_cast<double>(i) / n, x);
      if (!isStateValid(x)) return false;
    }
    return true;
  }
  bool isMotionValid(const double* from, const double* to) const override { return checkEdge(from, to, resolution_); }
  bool fineMotionValid(const double* from, const double* to) const { return checkEdge(from, to, resolution_ / 50.0); }
  Pose sensorPose(const double* x) const override {
    Pose p = Pose::Identity();
    p.translation() = Vec3(x[0], x[1], x[2]);
    p.linear() = Eigen::AngleAxisd(x[kWrap], Vec3::UnitZ()).toRotationMatrix();
    return p;
  }
  double motionTime(const double* from, const double* to) const override { return distance(from, to); }

 private:
  std::vector<Box> boxes_;
  double resolution_;
  std::vector<double> weights_{1.0, 1.0, 1.0, 0.3, 0.5, 0.5, 0.5, 0.5};
  std::vector<bool> wraps_{false, false, false, true, false, false, false, false};
};

/// Scores each query with a function of its state; records the size of each call.
/// Scores f(x) with evaluate() and estimates g(x) with screen(); counts the vertices each saw.
class ScreeningEvaluator : public VertexEvaluator {
 public:
  ScreeningEvaluator(std::function<double(const double*)> f, std::function<double(const double*)> g)
      : f_(std::move(f)), g_(std::move(g)) {}
  void evaluate(std::span<const VertexQuery> queries, std::span<double> scores) const override {
    std::lock_guard<std::mutex> lock(mutex_);
    evaluated += static_cast<long long>(queries.size());
    for (std::size_t i = 0; i < queries.size(); ++i) scores[i] = f_(queries[i].state);
  }
  [[nodiscard]] bool screens() const override { return true; }
  void screen(std::span<const VertexQuery> queries, std::span<double> estimates) const override {
    std::lock_guard<std::mutex> lock(mutex_);
    screened += static_cast<long long>(queries.size());
    for (std::size_t i = 0; i < queries.size(); ++i) estimates[i] = g_(queries[i].state);
  }
  mutable long long evaluated = 0, screened = 0;

 private:
  std::function<double(const double*)> f_, g_;
  mutable std::mutex mutex_;
};

class FunctionEvaluator : public VertexEvaluator {
 public:
  explicit FunctionEvaluator(std::function<double(const double*)> f) : f_(std::move(f)) {}
  void evaluate(std::span<const VertexQuery> queries, std::span<double> scores) const override {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      call_sizes.push_back(static_cast<int>(queries.size()));
    }
    for (std::size_t i = 0; i < queries.size(); ++i) scores[i] = f_(queries[i].state);
  }
  mutable std::vector<int> call_sizes;

 private:
  std::function<double(const double*)> f_;
  mutable std::mutex mutex_;
};

}  // namespace vantage::planning::test
