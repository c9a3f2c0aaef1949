#pragma once
/// @file
/// The observation half of a run, built from a config: the simulated scene and sensor, the
/// partial model M and the ground truth with its coverage evaluator.

#include <filesystem>
#include <memory>

#include "vantage/core/config.h"
#include "vantage/eval/coverage.h"
#include "vantage/map/partial_model.h"
#include "vantage/sensor/scan.h"
#include "vantage/sim/scene.h"
#include "vantage/sim/simulator.h"

namespace vantage::recon {

struct World {
  /// Builds everything from `config`; objects are looked up under `data_dir`.
  World(const Config& config, const std::filesystem::path& data_dir);

  Config config;
  sim::Scene scene;
  std::unique_ptr<sim::Simulator> simulator;
  std::unique_ptr<map::PartialModel> model;
  /// Sampled on the object's faces a sensor can observe (eval.gt_max_incidence); the faces
  /// resting on the table are always excluded.
  PointCloud ground_truth;
  std::unique_ptr<eval::CoverageEvaluator> coverage;

  /// The points of `world_points` that belong to the object: inside W_box and above the table
  /// top by more than the range noise.
  [[nodiscard]] PointCloud objectPoints(const PointCloud& world_points) const;

  /// UpdatePartialModel: integrates a scan whose sensor_pose and points_world are registered.
  void integrate(const sensor::Scan& scan);
};

}  // namespace vantage::recon
