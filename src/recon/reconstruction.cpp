#include "vantage/recon/reconstruction.h"

#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <iostream>

#include "vantage/core/error.h"
#include "vantage/core/format.h"
#include "vantage/core/paths.h"
#include "vantage/core/rng.h"
#include "vantage/core/timer.h"
#include "vantage/map/thin_parts.h"
#include "vantage/nbv/start_state.h"
#include "vantage/nbv/state_check.h"
#include "vantage/nbv/view_planner.h"
#include "vantage/planning/planner.h"
#include "vantage/recon/observation.h"
#include "vantage/recon/detail/run_writer.h"
#include "vantage/recon/world.h"
#include "vantage/registration/object_cloud.h"
#include "vantage/robot/robot_model.h"

namespace vantage::recon {

std::string toString(StopReason reason) {
  switch (reason) {
    case StopReason::kMaxScans:
      return "max_scans";
    case StopReason::kTargetCoverage:
      return "target_coverage";
    case StopReason::kNoInformation:
      return "no_information";
    case StopReason::kNoValidState:
      return "no_valid_state";
    case StopReason::kUnreachable:
      return "unreachable";
  }
  return "unknown";
}

struct Reconstruction::Impl {
  Config config;
  RunOptions options;
  std::unique_ptr<World> world;
  std::unique_ptr<nbv::ViewPlanner> planner;  ///< the robot, the partial model M and the planner
  registration::ObjectCloud object_cloud;
  std::vector<IterationRecord> records;
  std::unique_ptr<RunWriter> writer;
  std::vector<PointCloud> scan_points;         ///< each scan's object points, as registered now
  std::vector<std::size_t> scan_accurate;      ///< of which within eval.accuracy_threshold of the surface
  std::vector<PendingScan> pending;            ///< scans whose registration was not accepted yet

  Impl(const Config& c, RunOptions o) : config(c), options(std::move(o)) {
    validateConfig(config);
    const auto data = dataDir();
    // The robot's name is checked first; the world settles W_box (map.object_box: auto) before the
    // planner's map is made from it.
    robot::RobotModel robot = robot::loadRobot(config.robot, data);
    world = std::make_unique<World>(config, data);
    config = world->config;
    planner = std::make_unique<nbv::ViewPlanner>(config, std::move(robot));
    if (config.robot.initial_state.empty())
      chooseInitialState();
    else
      checkInitialState();
    world->config = config;  // run folders record the state the run starts from
    if (!options.out_dir.empty())
      writer = std::make_unique<RunWriter>(options.out_dir, config, world->scene, planner->robot());
  }

  /// No robot.initial_state: the robot's default state if it is valid and sees W_box, else a
  /// state found by nbv::findStartState (with a note on stderr saying which and why).
  void chooseInitialState() {
    const nbv::StartStateResult r = nbv::findStartState(*planner);
    if (!r.found) throw Error(nbv::describeFailure(r, planner->robot().name()) + "; set robot.initial_state");
    config.robot.initial_state = r.state;
    if (r.is_default) return;
    const std::string why = r.default_cause.empty() ? "does not see the object box"
                                                    : "is in collision with " + r.default_cause;
    std::cerr << "note: the robot's default state " << nbv::formatState(planner->robot().defaultState()) << " "
              << why << "; starting from " << nbv::formatState(r.state)
              << " (a valid state that sees it, found among " << r.samples
              << " random states; set robot.initial_state to choose another)\n";
  }

  /// A given robot.initial_state is where a real robot stands: it is checked, never replaced.
  void checkInitialState() {
    const auto& x = config.robot.initial_state;
    nbv::checkStateAgainstLimits(planner->robot(), x, "robot.initial_state");
    const std::string cause = nbv::stateRejection(*planner, x);
    const bool sees = planner->score(x).factors.unknown_cells > 0;
    if (cause.empty() && sees) return;
    const nbv::StartStateResult r = nbv::findStartState(*planner);
    const std::string suggestion =
        r.found ? "; e.g. " + nbv::formatState(r.state) +
                      " is valid and sees the object box; or leave robot.initial_state out to let Vantage choose"
                : "; " + nbv::describeFailure(r, planner->robot().name());
    if (!cause.empty()) throw Error("robot.initial_state is in collision with " + cause + suggestion);
    throw Error(
        "robot.initial_state: the sensor does not see the object box from there (no ray reaches W_box within "
        "map.max_range = " +
        formatShortest(config.map.max_range) + " m)" + suggestion);
  }

  /// Positioning, Observation, RegisterTo and UpdatePartialModel for the state `x`, and the records of it.
  IterationRecord observeAndRecord(int scan, const std::vector<double>& x, Rng& rng) {
    IterationRecord rec;
    rec.scan = scan;
    rec.state = x;
    // The first scan is taken where the robot starts: it has not moved, so no positioning error.
    const Observation obs = observe(*world, *planner, object_cloud, x, rng, /*moved=*/scan > 1);
    rec.t_update_s = obs.scan_s + obs.registration_s + obs.map_update_s;
    rec.registration_converged = obs.icp.converged;
    rec.registration_fitness = obs.icp.fitness;
    rec.registration_rmse = obs.icp.rmse;
    rec.sensor_pose = obs.registered;
    rec.points_added = obs.appended_to_target ? obs.object_points.size() : 0;
    rec.registration_outcome = obs.registration_outcome;
    rec.registration_correction_m = obs.correction_translation;
    rec.registration_correction_rad = obs.correction_rotation;
    rec.registration_sigmas = obs.correction_sigmas;
    rec.pose_error_before_m = obs.error_translation_before;
    rec.pose_error_before_rad = obs.error_rotation_before;
    rec.pose_error_after_m = obs.error_translation_after;
    rec.pose_error_after_rad = obs.error_rotation_after;
    rec.table_fitted = obs.table.fitted;
    rec.table_sigma = obs.table.sigma;
    const std::size_t accurate = world->surface->countWithin(obs.object_points);
    rec.scan_accuracy = obs.object_points.empty() ? 1.0 : static_cast<double>(accurate) / obs.object_points.size();
    scan_points.push_back(obs.object_points);
    scan_accurate.push_back(accurate);
    world->coverage->add(obs.object_points);
    if (world->coverage_whole) world->coverage_whole->add(obs.object_points);
    if (writer) writer->writeScanPoints(scan, obs.object_points, options.write_scan_files);
    if (!obs.appended_to_target) {
      pending.push_back({scan, obs.object_points, obs.believed.translation(), obs.registered * obs.believed.inverse(),
                         obs.planar, false});
    } else if (obs.registration_outcome == "accepted") {
      // P_obj grew: the scans left out may register now. Their corrected points replace the old
      // ones in the cloud (the map keeps them as integrated).
      for (bool again = true; again;) {
        const std::vector<std::size_t> rescued = retryPending(config, pending, object_cloud);
        again = !rescued.empty();
        for (const std::size_t k : rescued) {
          const PendingScan& p = pending[k];
          const auto i = static_cast<std::size_t>(p.scan - 1);
          scan_points[i] = p.object_points;
          scan_accurate[i] = world->surface->countWithin(p.object_points);
          if (writer) writer->writeScanPoints(p.scan, p.object_points, options.write_scan_files);
          rec.registration_rescued.push_back(p.scan);
        }
      }
      if (!rec.registration_rescued.empty()) {
        world->coverage->reset();
        for (const auto& points : scan_points) world->coverage->add(points);
        if (world->coverage_whole) {
          world->coverage_whole->reset();
          for (const auto& points : scan_points) world->coverage_whole->add(points);
        }
      }
    }
    std::size_t cloud_points = 0, cloud_accurate = 0;
    for (std::size_t i = 0; i < scan_points.size(); ++i) cloud_points += scan_points[i].size(), cloud_accurate += scan_accurate[i];
    rec.cloud_accuracy = cloud_points == 0 ? 1.0 : static_cast<double>(cloud_accurate) / cloud_points;

    const map::PartialModel& model = planner->map();
    rec.coverage = world->coverage->current();
    rec.coverage_whole = world->coverage_whole ? world->coverage_whole->current() : rec.coverage;
    rec.coverage_increment = rec.coverage - (records.empty() ? 0.0 : records.back().coverage);
    rec.voxel_coverage = world->coverage->voxelCoverage(model);
    const auto counts = model.counts();
    rec.occupied_voxels = counts.occupied;
    rec.unknown_voxels = counts.unknown;
    rec.free_voxels = counts.free;
    rec.visible_unknown_voxels = counts.visible_unknown;
    const double r = config.map.resolution;  // as PartialModel::unknownVolume(), without a second snapshot
    rec.unknown_volume_m3 = static_cast<double>(counts.unknown) * r * r * r;
    const auto& robot_model = planner->robot();
    rec.link_poses.resize(static_cast<std::size_t>(robot_model.numLinks()));
    robot_model.linkPoses(x.data(), rec.link_poses.data());
    return rec;
  }

  RunSummary run(const ProgressSink& progress) {
    Stopwatch wall;
    std::unique_ptr<tbb::global_control> threads;
    if (config.recon.threads > 0)
      threads = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                      static_cast<std::size_t>(config.recon.threads));
    Rng rng(config.recon.seed);
    Rng sim_rng = rng.split(1);
    std::vector<double> x = config.robot.initial_state;
    RunSummary summary;
    double t_plan = 0.0, t_move = 0.0, path_length = 0.0, utility = 0.0;
    planning::Trajectory trajectory;
    planning::PlanResult last_plan;
    bool have_plan = false;
    double best_gain = 0.0;  // the best score of any plan so far
    int tiny_plans = 0;      // plans in a row whose gain was tiny (recon.stall_gain)
    for (int scan = 1;; ++scan) {
      IterationRecord rec = observeAndRecord(scan, x, sim_rng);
      rec.t_plan_s = t_plan;
      rec.t_move_s = t_move;
      rec.path_length = path_length;
      rec.trajectory = trajectory;
      rec.best_utility = utility;
      if (have_plan) fillPlannerStats(rec, last_plan);
      if (have_plan && !escalation.reason.empty()) {
        rec.escalation = escalation.reason;
        rec.escalation_first_score = escalation.first_score;
        rec.escalation_score = escalation.score;
        rec.escalation_vertices = escalation.vertices;
        rec.escalation_used = escalation.used;
      }
      const double dt = rec.t_plan_s + rec.t_move_s + rec.t_update_s;
      rec.efficiency = dt > 0 ? rec.coverage_increment / dt : 0.0;
      summary.total_path_length += rec.path_length;
      summary.total_plan_s += rec.t_plan_s;
      summary.total_move_s += rec.t_move_s;
      summary.total_update_s += rec.t_update_s;
      records.push_back(rec);
      summary.scans = scan;
      summary.final_coverage = rec.coverage;

      // The snapshot of M after this scan; the robot's distance field follows it (timed as planning).
      const nbv::RefreshTimes refreshed = planner->refresh();
      if (writer && options.write_scan_files) {
        writer->writeGrid(scan, *planner->snapshot());
        if (have_plan) writer->writeTree(scan, last_plan, planner->context());
      }
      if (progress.scan_done) progress.scan_done(rec);

      bool stop = false;
      if (config.recon.target_coverage > 0 && rec.coverage >= config.recon.target_coverage) {
        summary.reason = StopReason::kTargetCoverage;
        stop = true;
      } else if (scan >= config.recon.max_scans) {
        summary.reason = StopReason::kMaxScans;
        stop = true;
      }
      if (!stop) {
        if (progress.planning_started) progress.planning_started(scan + 1);
        Stopwatch clock;
        last_plan = planner->plan(x, rng.split(100 + scan).next());
        escalation = {};
        const bool stalled = config.recon.stall_scans > 0 && tiny_plans >= config.recon.stall_scans;
        const bool empty = config.recon.stall_scans > 0 && last_plan.status == planning::PlanStatus::kNoInformation;
        if (stalled || empty) tryHarder(x, scan, rng, empty ? "no_information" : "stall", last_plan, summary);
        t_plan = refreshed.distance_field_s + clock.seconds();
        have_plan = true;
        if (last_plan.status == planning::PlanStatus::kSuccess) {
          // Tiny relative to the best gain of the run so far; trying harder starts the count anew.
          const bool tiny = last_plan.best_score < config.recon.stall_gain * best_gain;
          tiny_plans = escalation.reason.empty() && tiny ? tiny_plans + 1 : 0;
          best_gain = std::max(best_gain, last_plan.best_score);
        }
        if (last_plan.status != planning::PlanStatus::kSuccess) {
          const auto& st = last_plan.stats;
          summary.failed_plan = {std::string(planning::toString(last_plan.status)),
                                 st.vertices_added,
                                 st.attempts,
                                 st.evaluated,
                                 st.screened,
                                 st.collisions_rejected,
                                 last_plan.best_score,
                                 t_plan,
                                 st.rejections};
          summary.reason =
              last_plan.status == planning::PlanStatus::kNoInformation ? StopReason::kNoInformation
              : last_plan.status == planning::PlanStatus::kUnreachable ? StopReason::kUnreachable
                                                                       : StopReason::kNoValidState;
          stop = true;
        } else {
          x = last_plan.best_state;
          path_length = last_plan.path_length;
          utility = last_plan.best_score;
          t_move = last_plan.motion_time;
          trajectory = last_plan.trajectory;
        }
      }
      summarizeModel(summary);
      summary.wall_s = wall.seconds();
      if (writer) writer->writeRun(records, summary, stop ? "finished" : "running");
      if (stop) break;
    }
    if (writer) writer->writeFinal(planner->map());
    summary.wall_s = wall.seconds();
    if (writer) writer->writeRun(records, summary, "finished");
    return summary;
  }

  /// What the last planning call's escalation did (recon.stall_*), for the next scan's record.
  struct Escalation {
    std::string reason;  ///< empty: none
    double first_score = 0.0, score = 0.0;
    long long vertices = 0;
    bool used = false;
  } escalation;

  /// Plans again from `x` with a larger tree, a longer step and a fresh seed stream, and keeps
  /// the better plan in `plan`.
  void tryHarder(const std::vector<double>& x, int scan, const Rng& rng, const char* reason, planning::PlanResult& plan,
                 RunSummary& summary) {
    const ReconConfig& rc = config.recon;
    planning::PlanRequest request = planning::makePlanRequest(config.planner, x, rng.split(100000 + scan).next());
    const double grown = std::round(config.planner.vertices * rc.stall_vertices);
    request.vertices = std::max(config.planner.vertices, static_cast<int>(std::min<double>(grown, rc.stall_max_vertices)));
    request.step = config.planner.step * rc.stall_step;
    planning::PlanResult harder = planner->plan(request);
    escalation.reason = reason;
    escalation.first_score = plan.status == planning::PlanStatus::kSuccess ? plan.best_score : 0.0;
    escalation.score = harder.status == planning::PlanStatus::kSuccess ? harder.best_score : 0.0;
    escalation.vertices = request.vertices;
    escalation.used = harder.status == planning::PlanStatus::kSuccess &&
                      (plan.status != planning::PlanStatus::kSuccess || harder.best_score > plan.best_score);
    ++summary.escalations;
    if (escalation.used) {
      ++summary.escalations_used;
      plan = std::move(harder);
    }
  }

  /// The model's unknown voxels for the summary: in W_box (the last scan's counts: planning does
  /// not change the map), and in the object's region (from the planner's snapshot).
  void summarizeModel(RunSummary& summary) {
    const IterationRecord& last = records.back();
    const double cell = std::pow(config.map.resolution, 3);
    summary.unknown_voxels = last.unknown_voxels;
    summary.visible_unknown_voxels = last.visible_unknown_voxels;
    summary.unknown_volume_m3 = static_cast<double>(last.unknown_voxels) * cell;
    Aabb region = world->scene.object.bounds();
    region.min -= Vec3::Constant(config.map.resolution);
    region.max += Vec3::Constant(config.map.resolution);
    const auto grid = planner->snapshot();
    const auto in_region = map::countVoxels(*grid, region);
    summary.object_region_unknown_voxels = in_region.unknown;
    summary.object_region_unknown_volume_m3 = static_cast<double>(in_region.unknown) * cell;
    const auto thin = map::countThinOccupied(*grid, region);
    summary.object_region_occupied_voxels = thin.occupied;
    summary.object_region_thin_voxels = thin.thin;
    const map::UnseenFaces rule = map::parseUnseenFaces(config.utility.unseen_faces);
    summary.object_region_unseen_face_voxels =
        map::countUnseenFaceCells(*grid, region, rule == map::UnseenFaces::kNone ? map::UnseenFaces::kThin : rule);
  }

  static void fillPlannerStats(IterationRecord& rec, const planning::PlanResult& plan) {
    rec.planner_status = std::string(planning::toString(plan.status));
    rec.planner_vertices = plan.stats.vertices_added;
    rec.planner_attempts = plan.stats.attempts;
    rec.planner_evaluated = plan.stats.evaluated;
    rec.planner_collisions = plan.stats.collisions_rejected;
    rec.planner_nn_s = plan.stats.seconds_nearest;
    rec.planner_steer_s = plan.stats.seconds_steering;
    rec.planner_collision_s = plan.stats.seconds_collision;
    rec.planner_eval_s = plan.stats.seconds_evaluation;
  }
};

Reconstruction::Reconstruction(const Config& config, RunOptions options)
    : impl_(std::make_unique<Impl>(config, std::move(options))) {}
Reconstruction::~Reconstruction() = default;
RunSummary Reconstruction::run(const ProgressSink& progress) {
  return impl_->run(progress);
}
const std::vector<IterationRecord>& Reconstruction::iterations() const {
  return impl_->records;
}
const Config& Reconstruction::config() const {
  return impl_->config;
}

RunSummary reconstructToFolder(const Config& config, const std::filesystem::path& run_dir) {
  Reconstruction recon(config, {run_dir, true});
  return recon.run();
}

}  // namespace vantage::recon
