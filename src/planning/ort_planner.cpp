// The object reconstruction tree (paper, Algorithms 2 and 3).
//
// Growth never depends on scores, so vertices are added in batches of batch_size and each
// batch is scored with one evaluate() call (which may run in parallel); the result is the same
// as scoring one vertex at a time, for every batch size.

#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cstdint>

#include "vantage/core/rng.h"
#include "vantage/planning/detail/plan_common.h"
#include "vantage/planning/nearest_neighbors.h"
#include "vantage/planning/planner.h"

namespace vantage::planning {
namespace {

using detail::Clock;
using detail::secondsBetween;

class OrtPlanner final : public Planner {
 public:
  [[nodiscard]] std::string_view name() const override { return "ort"; }
  [[nodiscard]] std::vector<std::string_view> paramNames() const override {
    return {"vertices",      "step",
            "time_budget_s", "max_failed_extensions",
            "batch_size",    "extension_batch",
            "screen",        "screen_keep",
            "screen_min",    "screen_max"};
  }

  void doPlan(const PlanningContext& context, const VertexEvaluator& evaluator, const PlanRequest& request,
              Clock::time_point t_start, PlanResult& result) const override {
    PlanStats& st = result.stats;
    const detail::Deadline deadline(t_start, request, st);
    const int dim = context.dimension();

    const long long max_failed =
        request.max_failed_extensions > 0 ? request.max_failed_extensions : 10LL * request.vertices;
    const std::size_t expected = static_cast<std::size_t>(std::min(request.vertices, 1 << 20)) + 1;
    result.states.reserve(expected * dim);
    result.parent.reserve(expected);
    result.score.reserve(expected);
    result.sensor_position.reserve(expected);
    std::vector<double> path_length;
    path_length.reserve(expected);

    // Line 1: T.init(x_current). The root is where the sensor already is: not evaluated.
    Rng rng(request.seed);
    NearestNeighbors nn(context.distanceWeights(), context.wrapsAround());
    detail::addVertex(result, request.start.data(), -1);
    result.sensor_position[0] = context.sensorPose(request.start.data()).translation().cast<float>();
    path_length.push_back(0.0);
    nn.add(request.start.data());

    // Extensions are speculated a batch at a time: the next b samples are drawn (the same draws,
    // in the same order, as one at a time), and for each its nearest vertex in the tree as it
    // stands, the steer and the edge check run in parallel. Then they are committed one by one,
    // in order, as the one-at-a-time loop would: a sample whose nearest vertex may be one added
    // earlier in the same batch (within a rounding margin of the speculated distance) is redone
    // with the tree as it is then. The tree is therefore the one-at-a-time tree, whatever b and
    // the thread count.
    const int b = request.extension_batch;  // >= 1 (Planner::plan() checks the request)
    std::vector<double> x_rand(static_cast<std::size_t>(b) * dim), x_new(static_cast<std::size_t>(b) * dim);
    std::vector<int> near0(b);
    std::vector<double> dist0(b), edge(b), t_nearest(b), t_steer(b), t_collision(b);
    std::vector<std::uint8_t> moved(b), valid(b);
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
    const auto more = [&] {
      return st.vertices_added < request.vertices && failed_in_row < max_failed && !deadline.reached();
    };
    // Line 2: K counts vertices added (the tree size), bounded also by failures and time.
    while (more()) {
      auto t0 = Clock::now();
      for (int i = 0; i < b; ++i)
        context.sampleUniform(rng, x_rand.data() + static_cast<std::size_t>(i) * dim);  // line 3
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
        const int v = detail::addVertex(result, xn, near);
        path_length.push_back(path_length[near] + edge[i]);
        nn.add(xn);
        ++st.vertices_added;
        st.seconds_nearest += secondsBetween(t2, Clock::now());

        // Line 5: g(x_new), batched.
        pending.push_back(v);
        if (static_cast<int>(pending.size()) >= request.batch_size) {
          background.start(context, evaluator, request, path_length, pending, result);
        }
      }
    }
    background.start(context, evaluator, request, path_length, pending, result);
    background.finish(result);
    // Two-stage scoring: the most promising screened vertices are scored in full.
    detail::refineCandidates(context, evaluator, request, path_length, 1, result);

    // Algorithm 2, lines 5-6: the best is the highest score, ties to the earliest vertex.
    if (st.vertices_added == 0) {
      result.status = PlanStatus::kNoValidState;
    } else {
      const int best = detail::argmaxScore(result);
      result.best_score = best > 0 ? result.score[best] : 0.0;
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
        detail::measurePath(context, result);
      }
    }
  }
};

}  // namespace

std::unique_ptr<Planner> makeOrtPlanner() {
  return std::make_unique<OrtPlanner>();
}

}  // namespace vantage::planning
