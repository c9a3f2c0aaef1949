#pragma once
/// @file
/// Collision checking of a robot against the floor, known boxes (the table) and the partial
/// model's obstacles (occupied cells and unknown cells inside W_box, through a distance field),
/// plus self-collision between non-adjacent links.
///
/// Links are approximated by spheres that contain their collision geometry (conservative):
/// - sphere: itself;
/// - cylinder of radius r and length l: n = ceil(l / r) spheres along the axis (spacing
///   l / n <= r), each of radius sqrt(r^2 + (l / 2n)^2), so every slice of the cylinder is inside
///   the sphere centred on it;
/// - box: a grid of n_i = ceil(e_i / s) cells per edge e_i, s = max(shortest edge, longest edge
///   / 8), one sphere per cell with the cell's half diagonal as radius;
/// - mesh: the spheres the model holds for it (approximateBySpheres: they contain every triangle;
///   they cover the mesh's surface, not the inside of a closed mesh wider than twice their radius).
/// Links joined by fixed joints form one rigid body. Self-collision is checked between sphere
/// pairs of bodies that are neither the same nor joined by one moving joint, except sphere pairs
/// that overlap at every one of 256 seeded random states (drawn at construction): those overlap
/// by design.
/// Bodies moved by no joint but a differential drive's (the base rolling on the floor) or by no
/// joint at all are exempt from the floor check.

#include <cstdint>
#include <vector>

#include "vantage/core/types.h"
#include "vantage/map/dense_grid.h"
#include "vantage/robot/distance_field.h"
#include "vantage/robot/robot_model.h"

namespace vantage::robot {

/// Known obstacles of the scene.
struct CollisionWorld {
  std::vector<Aabb> boxes;  ///< e.g. the table, metres
  bool floor = true;        ///< a floor plane at z = 0
};

/// A sphere of the robot's approximation, in the frame of its body's first link.
struct CollisionSphere {
  int body = 0;
  Vec3 center = Vec3::Zero();  ///< metres, in the frame of links()[bodies()[body].link]
  double radius = 0.0;         ///< metres
};

/// What a state hits first: per sphere the floor, the boxes and the map, then self-collision.
enum class Contact : std::uint8_t { kNone, kFloor, kBox, kMap, kSelf };

class CollisionChecker {
 public:
  CollisionChecker() = default;
  /// margin: extra clearance, metres, against the floor, the boxes and the map (not between links).
  CollisionChecker(RobotModel model, CollisionWorld world, double margin);

  /// Rebuilds the distance field from the partial model (once per scan).
  void setMap(const map::DenseGrid& grid);
  /// No map obstacles.
  void clearMap() { field_.clear(); }

  /// No contact at joint vector q (joint limits are not checked here). Thread safe.
  [[nodiscard]] bool isCollisionFree(const double* q) const { return firstContact(q) == Contact::kNone; }
  /// The first contact found at q, or Contact::kNone.
  [[nodiscard]] Contact firstContact(const double* q) const;
  /// A lower bound c, metres, on how far the robot is from contact at q: if c > 0, q is
  /// collision free and stays so under any motion in which every sphere centre (so in particular
  /// every point of the robot) moves less than c. The minimum of
  /// - per sphere checked against the world (floor-exempt bodies skip the floor): its centre's
  ///   distance to the floor (z) and to each box minus its radius and the margin, and for the
  ///   map DistanceField::safeDistance (how far the centre can move before the map test of
  ///   firstContact fires: that test's bound jumps at cell faces, so the plain
  ///   DistanceField::clearance would not do);
  /// - per self pair (i, k): (|c_i - c_k| - r_i - r_k) / 2 (both spheres may move).
  /// Joint limits are not checked. Stops early once the bound is <= stop_below and returns that
  /// partial minimum (still <= stop_below), so a caller that only asks "is it above
  /// stop_below?" gets the right answer sooner; stop_below = 0: stops at the first contact.
  /// Thread safe, no allocation after a thread's first call.
  [[nodiscard]] double clearance(const double* q, double stop_below = 0.0) const;
  /// World centres of all spheres at q (out: spheres().size() entries).
  void sphereCenters(const double* q, Vec3* out) const;

  [[nodiscard]] const RobotModel& model() const { return model_; }
  [[nodiscard]] const std::vector<CollisionSphere>& spheres() const { return spheres_; }
  [[nodiscard]] const DistanceField& distanceField() const { return field_; }
  [[nodiscard]] const CollisionWorld& world() const { return world_; }
  /// Sphere index pairs checked for self-collision.
  [[nodiscard]] const std::vector<std::pair<std::uint16_t, std::uint16_t>>& selfPairs() const {
    return pairs_;
  }
  /// Conservative advancement with relative motion between links: the distance between two
  /// links changes only through the joints on the kinematic path between them (motion they share
  /// moves both rigidly).
  struct StepBound {
    double world = 0.0;      ///< world part of clearance(), metres (floor, boxes, map)
    double self_gap = 0.0;   ///< smallest gap |c_i - c_k| - r_i - r_k over moving self pairs, metres
    double self_time = 0.0;  ///< smallest gap / pair rate over moving self pairs (units of the rates)
  };
  /// Number of self body pairs (entries of pair_rates below).
  [[nodiscard]] int numSelfBodyPairs() const { return static_cast<int>(body_pairs_.size()); }
  /// The two bodies (indices into bodies()) of self body pair p.
  [[nodiscard]] std::pair<int, int> selfBodyPair(int p) const { return {body_pairs_[p].a, body_pairs_[p].b}; }
  /// Per self body pair, an upper bound on how fast its sphere gaps change: the sum of
  /// joint_rates[j] over the joints j on the path between its two bodies, with the three joints
  /// of a differential drive counted once as drive_rate. joint_rates: per state index (drive
  /// entries ignored); out: numSelfBodyPairs() values.
  void selfPairRates(const double* joint_rates, double drive_rate, double* out) const;
  /// At q: the world clearance and, over self pairs with a positive rate, the smallest gap and
  /// gap / rate. Pairs with rate 0 keep their gap along the edge and are skipped. Stops early
  /// (with world <= world_stop or self_gap <= gap_stop) once a bound falls that low.
  [[nodiscard]] StepBound stepBound(const double* q, const double* pair_rates, double world_stop,
                                    double gap_stop) const;

  /// Per joint (state index), an upper bound, metres, on how far any point of the robot moves per
  /// unit of that joint (1 for prismatic joints; for a revolute joint the largest distance of a
  /// point downstream from its axis). Used to space edge checks.
  [[nodiscard]] const std::vector<double>& jointReach() const { return reach_; }

  /// A rigid body: links joined by fixed joints.
  struct Body {
    int link = 0;  ///< its first link (the frame of its spheres)
    int sphere_begin = 0, sphere_end = 0;
    Vec3 bound_center = Vec3::Zero();  ///< bounding sphere of its spheres, body frame
    double bound_radius = -1.0;        ///< < 0: no spheres
    bool floor_exempt = false;
  };
  [[nodiscard]] const std::vector<Body>& bodies() const { return bodies_; }

 private:
  struct BodyPair {
    int a = 0, b = 0;
    int pair_begin = 0, pair_end = 0;
    std::vector<int> joints;  ///< state indices on the kinematic path between the two bodies
  };
  double worldClearance(const Pose* poses, Vec3* centers, double stop_below) const;
  Contact contactAt(const Pose* poses, Vec3* centers) const;
  double clearanceAt(const Pose* poses, Vec3* centers, double stop_below) const;

  RobotModel model_;
  CollisionWorld world_;
  double margin_ = 0.0;
  std::vector<Body> bodies_;
  std::vector<CollisionSphere> spheres_;
  std::vector<std::pair<std::uint16_t, std::uint16_t>> pairs_;
  std::vector<BodyPair> body_pairs_;
  std::vector<int> run_end_;  ///< per pair: end of its run of pairs sharing the first sphere
  std::vector<double> reach_;
  DistanceField field_;
};

}  // namespace vantage::robot
