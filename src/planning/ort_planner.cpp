// The object reconstruction tree (paper, Algorithms 2 and 3).
//
// Growth never depends on scores, so vertices are added in batches of batch_size and each
// batch is scored with one evaluate() call (which may run in parallel); the result is the same
// as scoring one vertex at a time, for every batch size.

#include <algorithm>

#include "core/rng.h"
#include "planning/detail/plan_common.h"
#include "planning/nearest_neighbors.h"
#include "planning/planner.h"

namespace vantage::planning {
namespace {

using detail::Clock;
using detail::secondsBetween;

class OrtPlanner final : public Planner {
 public:
  [[nodiscard]] std::string_view name() const override { return "ort"; }

  void doPlan(const PlanningContext& context, const VertexEvaluator& evaluator, const PlanRequest& request,
              Clock::time_point t_start, PlanResult& result) const override {
    const detail::Deadline deadline(t_start, request.time_budget_s);
    const int dim = context.dimension();
    PlanStats& st = result.stats;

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

    std::vector<double> x_rand(dim), x_near(dim), x_new(dim);
    std::vector<int> pending;
    pending.reserve(request.batch_size);
    // Batches are scored in the background while the tree grows on.
    detail::BackgroundEvaluation background;
    long long failed_in_row = 0;
    // Line 2: K counts vertices added (the tree size), bounded also by failures and time.
    while (st.vertices_added < request.vertices && failed_in_row < max_failed && !deadline.reached()) {
      ++st.attempts;
      auto t0 = Clock::now();
      context.sampleUniform(rng, x_rand.data());  // line 3
      auto t1 = Clock::now();
      st.seconds_sampling += secondsBetween(t0, t1);

      // Algorithm 3, line 1: x_near.
      const int near = nn.nearest(x_rand.data());
      std::copy_n(result.state(near), dim, x_near.data());
      auto t2 = Clock::now();
      st.seconds_nearest += secondsBetween(t1, t2);

      // Line 2: NewState = steer + edge check.
      const bool moved = context.steer(x_near.data(), x_rand.data(), request.step, x_new.data());
      const double edge = moved ? context.distance(x_near.data(), x_new.data()) : 0.0;
      auto t3 = Clock::now();
      st.seconds_steering += secondsBetween(t2, t3);
      if (!moved || !(edge > 0.0)) {
        ++st.steer_failures;
        ++failed_in_row;
        continue;
      }
      const bool valid = context.isMotionValid(x_near.data(), x_new.data());
      auto t4 = Clock::now();
      st.seconds_collision += secondsBetween(t3, t4);
      if (!valid) {
        ++st.collisions_rejected;
        ++failed_in_row;
        continue;
      }
      failed_in_row = 0;

      // Lines 3-4: add vertex and edge.
      const int v = detail::addVertex(result, x_new.data(), near);
      path_length.push_back(path_length[near] + edge);
      nn.add(x_new.data());
      ++st.vertices_added;
      st.seconds_nearest += secondsBetween(t4, Clock::now());

      // Line 5: g(x_new), batched.
      pending.push_back(v);
      if (static_cast<int>(pending.size()) >= request.batch_size) {
        background.start(context, evaluator, request, path_length, pending, result);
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

std::unique_ptr<Planner> makeOrtPlanner() { return std::make_unique<OrtPlanner>(); }

}  // namespace vantage::planning
