// The object reconstruction tree (paper, Algorithms 2 and 3), and its RRT*-style variant
// "ort_star" (choice of parent and rewiring among the nearest vertices, cost: motion time).
//
// Growth never depends on scores, so vertices are added in batches of batch_size and each
// batch is scored with one evaluate() call (which may run in parallel); the result is the same
// as scoring one vertex at a time, for every batch size. The adaptive tree size reads scores only
// at fixed vertex counts (checkpoints), after waiting for every score so far, and the view-space
// bias reads the tree only at fixed attempt counts, so the tree stays independent of the timing
// and of extension_batch.

#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <unordered_map>

#include "vantage/core/rng.h"
#include "vantage/planning/detail/plan_common.h"
#include "vantage/planning/nearest_neighbors.h"
#include "vantage/planning/planner.h"

namespace vantage::planning {
namespace {

using detail::Clock;
using detail::secondsBetween;

/// The view-space grid of the view bias: cells of the sensor position (view_cell metres) and of
/// its viewing direction (one of 6 cube faces x 3 x 3 bins, about 30 degrees), each holding the
/// tree vertices whose sensor pose falls there.
class ViewGrid {
 public:
  explicit ViewGrid(double cell) : inv_cell_(1.0 / cell) {}

  void add(int v, const Pose& pose) {
    const Vec3 p = pose.translation() * inv_cell_;
    const Vec3 d = pose.linear().col(0);
    int axis = 0;
    for (int a = 1; a < 3; ++a)
      if (std::abs(d[a]) > std::abs(d[axis])) axis = a;
    const int face = 2 * axis + (d[axis] < 0 ? 1 : 0);
    const double u = d[(axis + 1) % 3] / std::abs(d[axis]), w = d[(axis + 2) % 3] / std::abs(d[axis]);
    const auto bin = [](double x) { return std::min(2, std::max(0, static_cast<int>((x + 1.0) * 1.5))); };
    const int dir = face * 9 + bin(u) * 3 + bin(w);
    const auto q = [](double x) { return static_cast<std::uint64_t>(static_cast<std::int64_t>(std::floor(x)) + (1 << 20)) & 0x1fffff; };
    const std::uint64_t key = (q(p.x()) << 42) | (q(p.y()) << 21) | q(p.z());
    const std::uint64_t full = key * 64 + static_cast<std::uint64_t>(dir);
    auto [it, added] = index_.emplace(full, static_cast<int>(cells_.size()));
    if (added) cells_.emplace_back();
    cells_[static_cast<std::size_t>(it->second)].push_back(v);
  }
  [[nodiscard]] bool empty() const { return cells_.empty(); }
  /// A vertex of a cell chosen uniformly among the occupied cells (cells in order of first use).
  int draw(Rng& rng) const {
    const auto& c = cells_[static_cast<std::size_t>(rng.below(cells_.size()))];
    return c[static_cast<std::size_t>(rng.below(c.size()))];
  }

 private:
  double inv_cell_;
  std::unordered_map<std::uint64_t, int> index_;
  std::vector<std::vector<int>> cells_;
};

/// The adaptive size's minimum for a tree whose best screened score so far is `best`: min_vertices,
/// raised as `best` falls below the reference (PlanRequest::adaptive_growth).
long long minimumVertices(const PlanRequest& request, double best) {
  const double base = request.min_vertices;
  if (!(request.adaptive_growth > 0.0) || !(request.adaptive_reference > 0.0) || !(best > 0.0)) return request.min_vertices;
  const double ratio = std::max(1.0, request.adaptive_reference / best);
  const double need = std::min<double>(request.max_vertices, base * std::pow(ratio, request.adaptive_growth));
  return std::max<long long>(request.min_vertices, static_cast<long long>(std::ceil(need)));
}

class OrtPlanner final : public Planner {
 public:
  explicit OrtPlanner(bool star) : star_(star) {}
  [[nodiscard]] std::string_view name() const override { return star_ ? "ort_star" : "ort"; }
  [[nodiscard]] std::vector<std::string_view> paramNames() const override {
    std::vector<std::string_view> names = {
        "vertices",     "step",         "time_budget_s", "max_failed_extensions", "batch_size",
        "extension_batch", "screen",    "screen_keep",   "screen_min",            "screen_max",
        "shortcut",     "adaptive",     "min_vertices",  "max_vertices",          "patience",
        "adaptive_gain", "adaptive_check", "adaptive_growth", "adaptive_reference", "view_bias", "view_cell",
        "view_epoch"};
    if (star_) names.push_back("rewire_factor");
    return names;
  }

  void doPlan(const PlanningContext& context, const VertexEvaluator& evaluator, const PlanRequest& request,
              Clock::time_point t_start, PlanResult& result) const override {
    PlanStats& st = result.stats;
    const detail::Deadline deadline(t_start, request, st);
    const int dim = context.dimension();

    // K: exactly `vertices`, or with the adaptive size at most max_vertices.
    const int k_max = request.adaptive ? request.max_vertices : request.vertices;
    const long long max_failed =
        request.max_failed_extensions > 0 ? request.max_failed_extensions : 10LL * k_max;
    const std::size_t expected = static_cast<std::size_t>(std::min(k_max, 1 << 20)) + 1;
    result.states.reserve(expected * dim);
    result.parent.reserve(expected);
    result.score.reserve(expected);
    result.sensor_position.reserve(expected);
    detail::PathCosts costs;
    costs.reserve(expected);

    // Line 1: T.init(x_current). The root is where the sensor already is: not evaluated.
    Rng rng(request.seed);
    NearestNeighbors nn(context.distanceWeights(), context.wrapsAround());
    detail::addVertex(result, request.start.data(), -1);
    result.sensor_position[0] = context.sensorPose(request.start.data()).translation().cast<float>();
    costs.push(0.0, 0.0);
    nn.add(request.start.data());

    // ort_star: per vertex the edge from its parent (length, time), its children, and whether its
    // cost changed after it was added (then it is scored again when scores depend on the path).
    std::vector<double> edge_len{0.0}, edge_time{0.0};
    std::vector<std::vector<int>> children(1);
    std::vector<std::uint8_t> stale{0};
    std::vector<int> neighbours;
    const double k_rrt = request.rewire_factor * 2.718281828459045 * (1.0 + 1.0 / dim);

    // View-space bias: its own generator (the uniform samples stay those of the paper's ORT), and
    // the grid of the tree's sensor poses as it stood at the last multiple of view_epoch attempts.
    const bool bias = request.view_bias > 0.0;
    Rng bias_rng = Rng(request.seed).split(0xb1a5);
    ViewGrid grid(request.view_cell);
    int grid_vertices = 0;

    // Extensions are speculated a batch at a time: the next b samples are drawn (the same draws,
    // in the same order, as one at a time), and for each its nearest vertex in the tree as it
    // stands, the steer and the edge check run in parallel. Then they are committed one by one,
    // in order, as the one-at-a-time loop would: a sample whose nearest vertex may be one added
    // earlier in the same batch (within a rounding margin of the speculated distance) is redone
    // with the tree as it is then. The tree is therefore the one-at-a-time tree, whatever b and
    // the thread count.
    const int b_max = request.extension_batch;  // >= 1 (Planner::plan() checks the request)
    std::vector<double> x_rand(static_cast<std::size_t>(b_max) * dim), x_new(static_cast<std::size_t>(b_max) * dim);
    std::vector<int> near0(b_max);
    std::vector<double> dist0(b_max), edge(b_max), t_nearest(b_max), t_steer(b_max), t_collision(b_max);
    std::vector<std::uint8_t> moved(b_max), valid(b_max);
    // Steer and edge check of sample i from vertex `near` (thread safe: the tree is only read).
    const auto extend = [&](int i, int near) {
      const auto t0 = Clock::now();
      const double* from = result.state(near);
      double* out = x_new.data() + static_cast<std::size_t>(i) * dim;
      moved[i] = context.steer(from, x_rand.data() + static_cast<std::size_t>(i) * dim, request.step, out);
      edge[i] = moved[i] ? context.distance(from, out) : 0.0;
      moved[i] = moved[i] && edge[i] > 0.0;
      const auto t1 = Clock::now();
      valid[i] = moved[i] && context.isMotionValid(from, out);
      t_steer[i] += secondsBetween(t0, t1);
      t_collision[i] += secondsBetween(t1, Clock::now());
    };
    const auto speculate = [&](int i) {
      const auto t0 = Clock::now();
      near0[i] = nn.nearest(x_rand.data() + static_cast<std::size_t>(i) * dim, &dist0[i]);
      t_nearest[i] = secondsBetween(t0, Clock::now());
      t_steer[i] = t_collision[i] = 0.0;
      extend(i, near0[i]);
    };
    std::vector<int> pending;
    pending.reserve(request.batch_size);
    // Batches are scored in the background while the tree grows on.
    detail::BackgroundEvaluation background;
    long long failed_in_row = 0;
    // Adaptive size: the best score at each checkpoint (every adaptive_check vertices).
    bool converged = false;
    std::vector<double> best_history;
    double best_so_far = 0.0;
    int scored_upto = 1;
    const auto more = [&] {
      return !converged && st.vertices_added < k_max && failed_in_row < max_failed && !deadline.reached();
    };
    const auto checkpoint = [&] {
      background.start(context, evaluator, request, costs, pending, result);
      background.finish(result);
      for (int v = scored_upto; v < result.vertexCount(); ++v) best_so_far = std::max(best_so_far, result.score[v]);
      scored_upto = result.vertexCount();
      best_history.push_back(best_so_far);
      const long long m = st.vertices_added;
      const std::size_t back = static_cast<std::size_t>(request.patience / request.adaptive_check);
      if (m < minimumVertices(request, best_so_far) || best_history.size() <= back || !(best_so_far > 0.0)) return;
      const double before = best_history[best_history.size() - 1 - back];
      if (best_so_far <= before * (1.0 + request.adaptive_gain)) converged = true;
    };
    // Line 2: K counts vertices added (the tree size), bounded also by failures and time.
    while (more()) {
      // With the view bias a batch never crosses a multiple of view_epoch attempts, where the
      // grid is brought up to date with the tree.
      int b = b_max;
      if (bias) {
        const long long into = st.attempts % request.view_epoch;
        if (into == 0) {
          for (; grid_vertices < result.vertexCount(); ++grid_vertices)
            grid.add(grid_vertices, context.sensorPose(result.state(grid_vertices)));
        }
        b = static_cast<int>(std::min<long long>(b_max, request.view_epoch - into));
      }
      auto t0 = Clock::now();
      for (int i = 0; i < b; ++i) {
        double* xr = x_rand.data() + static_cast<std::size_t>(i) * dim;
        if (bias && bias_rng.uniform() < request.view_bias) {
          // Next to a vertex of a rarely visited view cell: a uniform offset of up to one step
          // (weighted) per coordinate; steer() bounds the extension.
          const int v = grid.draw(bias_rng);
          const auto& w = context.distanceWeights();
          const double* xv = result.state(v);
          for (int j = 0; j < dim; ++j) xr[j] = xv[j] + bias_rng.uniform(-1.0, 1.0) * request.step / w[j];
          ++st.view_samples;
        } else {
          context.sampleUniform(rng, xr);  // line 3
        }
      }
      st.seconds_sampling += secondsBetween(t0, Clock::now());
      // Algorithm 3, lines 1-2 for the whole batch: x_near, NewState = steer + edge check.
      if (b == 1) {
        speculate(0);
      } else {
        // Isolated: this thread must not pick up a background scoring task while it waits.
        tbb::this_task_arena::isolate([&] {
          tbb::parallel_for(
              0, b, [&](int i) { speculate(i); }, tbb::simple_partitioner());
        });
      }
      const int batch_first = result.vertexCount();
      for (int i = 0; i < b && more(); ++i) {
        ++st.attempts;
        const double* x = x_rand.data() + static_cast<std::size_t>(i) * dim;
        int near = near0[i];
        st.seconds_nearest += t_nearest[i];
        const auto t1 = Clock::now();
        bool redo = false;
        for (int v = batch_first; v < result.vertexCount() && !redo; ++v) {
          redo = nn.distance(x, result.state(v)) <= dist0[i] * (1.0 + 1e-9) + 1e-300;
        }
        if (redo) {
          near = nn.nearest(x);
          ++st.extensions_redone;
        }
        st.seconds_nearest += secondsBetween(t1, Clock::now());
        if (near != near0[i]) extend(i, near);
        st.seconds_steering += t_steer[i];
        st.seconds_collision += t_collision[i];
        if (!moved[i]) {
          ++st.steer_failures;
          ++failed_in_row;
          continue;
        }
        if (!valid[i]) {
          ++st.collisions_rejected;
          ++failed_in_row;
          continue;
        }
        failed_in_row = 0;

        // Lines 3-4: add vertex and edge.
        const auto t2 = Clock::now();
        const double* xn = x_new.data() + static_cast<std::size_t>(i) * dim;
        int parent = near;
        double e_len = edge[i], e_time = context.motionTime(result.state(near), xn);
        if (star_) {
          // Choose the parent: the cheapest cost-to-come among the k nearest vertices whose edge
          // to x_new is valid (checked cheapest first; the nearest's edge is).
          const int k = static_cast<int>(std::ceil(k_rrt * std::log(static_cast<double>(result.vertexCount()) + 1.0)));
          nn.nearestK(xn, k, neighbours);
          std::vector<std::pair<double, int>> options;
          for (int c : neighbours) {
            if (c == near) continue;
            const double cost = costs.time[c] + context.motionTime(result.state(c), xn);
            if (cost < costs.time[near] + e_time) options.push_back({cost, c});
          }
          std::sort(options.begin(), options.end());
          const auto tc = Clock::now();
          for (const auto& [cost, c] : options) {
            if (context.isMotionValid(result.state(c), xn)) {
              parent = c;
              e_len = context.distance(result.state(c), xn);
              e_time = context.motionTime(result.state(c), xn);
              break;
            }
          }
          st.seconds_collision += secondsBetween(tc, Clock::now());
        }
        const int v = detail::addVertex(result, xn, parent);
        costs.push(costs.length[parent] + e_len, costs.time[parent] + e_time);
        nn.add(xn);
        ++st.vertices_added;
        if (star_) {
          edge_len.push_back(e_len);
          edge_time.push_back(e_time);
          children.emplace_back();
          children[parent].push_back(v);
          stale.push_back(0);
          rewire(context, request, v, neighbours, result, costs, edge_len, edge_time, children, stale);
        }
        st.seconds_nearest += secondsBetween(t2, Clock::now());

        // Line 5: g(x_new), batched.
        pending.push_back(v);
        if (static_cast<int>(pending.size()) >= request.batch_size) {
          background.start(context, evaluator, request, costs, pending, result);
        }
        if (request.adaptive && st.vertices_added % request.adaptive_check == 0) checkpoint();
      }
    }
    background.start(context, evaluator, request, costs, pending, result);
    background.finish(result);
    if (star_ && evaluator.dependsOnPath()) {
      // Rewiring shortened these paths after they were scored.
      std::vector<int> again;
      for (int v = 1; v < result.vertexCount(); ++v)
        if (stale[v]) again.push_back(v);
      detail::rescore(context, evaluator, request, costs, again, result);
    }
    // Two-stage scoring: the most promising screened vertices are scored in full.
    detail::refineCandidates(context, evaluator, request, costs, 1, result);

    // Algorithm 2, lines 5-6: the best is the highest score, ties to the earliest vertex.
    if (st.vertices_added == 0) {
      result.status = PlanStatus::kNoValidState;
    } else {
      int best = detail::argmaxScore(result);
      result.best_score = best > 0 ? result.score[best] : 0.0;
      if (star_) {
        std::vector<int> index{best};
        detail::renumberTree(result, costs, index);
        best = index[0];
      }
      if (!(result.best_score > 0.0)) {
        result.status = PlanStatus::kNoInformation;
      } else {
        result.status = PlanStatus::kSuccess;
        result.best = best;
        result.best_state.assign(result.state(best), result.state(best) + dim);
        for (int v = best; v >= 0; v = result.parent[v]) {
          result.path.emplace_back(result.state(v), result.state(v) + dim);
        }
        std::reverse(result.path.begin(), result.path.end());
        detail::finishPath(context, request, result);
      }
    }
  }

 private:
  /// RRT* rewiring: every one of the k nearest that x_new (vertex v) reaches faster than its
  /// current cost-to-come, along a valid edge, gets v as its parent; its subtree's costs follow.
  void rewire(const PlanningContext& context, const PlanRequest& request, int v, const std::vector<int>& neighbours,
              PlanResult& result, detail::PathCosts& costs, std::vector<double>& edge_len,
              std::vector<double>& edge_time, std::vector<std::vector<int>>& children,
              std::vector<std::uint8_t>& stale) const {
    const double* xv = result.state(v);
    for (int c : neighbours) {
      if (c == result.parent[v] || c == 0) continue;
      const double* xc = result.state(c);
      const double t = context.motionTime(xv, xc);
      if (!(costs.time[v] + t < costs.time[c] * (1.0 - 1e-12))) continue;
      const auto tc = Clock::now();
      const bool ok = context.isMotionValid(xv, xc);
      result.stats.seconds_collision += secondsBetween(tc, Clock::now());
      if (!ok) continue;
      auto& siblings = children[result.parent[c]];
      siblings.erase(std::find(siblings.begin(), siblings.end(), c));
      result.parent[c] = v;
      children[v].push_back(c);
      edge_len[c] = context.distance(xv, xc);
      edge_time[c] = t;
      ++result.stats.rewired;
      // The subtree of c, depth first: each cost is its parent's plus its own edge.
      std::vector<int> stack{c};
      while (!stack.empty()) {
        const int u = stack.back();
        stack.pop_back();
        const int p = result.parent[u];
        costs.length[u] = costs.length[p] + edge_len[u];
        costs.time[u] = costs.time[p] + edge_time[u];
        stale[u] = 1;
        for (int w : children[u]) stack.push_back(w);
      }
    }
  }

  bool star_;
};

}  // namespace

std::unique_ptr<Planner> makeOrtPlanner() {
  return std::make_unique<OrtPlanner>(false);
}

std::unique_ptr<Planner> makeOrtStarPlanner() {
  return std::make_unique<OrtPlanner>(true);
}

}  // namespace vantage::planning
