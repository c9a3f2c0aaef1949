#pragma once
/// @file
/// Collision checking of a robot against the floor, known boxes (the table) and the partial
/// model's obstacles (occupied cells and unknown cells inside W_box, through a distance field),
/// plus self-collision between non-adjacent links.
///
/// Links are approximated by spheres that contain their collision geometry (conservative; the
/// rules are in link_geometry.h). Links joined by fixed joints form one rigid body. Self-collision
/// is checked between the sphere pairs of two links of different bodies that the allowed-collision
/// matrix (allowed_collisions.h) does not allow to touch; adjacent bodies (joined by one moving
/// joint) are always allowed.
/// Bodies moved by no joint but a differential drive's (the base rolling on the floor) or by no
/// joint at all are exempt from the floor check.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "vantage/core/config.h"
#include "vantage/core/types.h"
#include "vantage/map/dense_grid.h"
#include "vantage/robot/allowed_collisions.h"
#include "vantage/robot/distance_field.h"
#include "vantage/robot/robot_model.h"

namespace vantage::robot {

/// A collision object beside the known boxes (scene.obstacles, ViewPlanner::addObstacle): a box or
/// a cylinder in a pose of its own. A mesh obstacle is the box of its vertices in its frame
/// (makeCollisionObject). distance() is exact for both shapes.
struct CollisionObject {
  enum class Shape : std::uint8_t { kBox, kCylinder };
  Shape shape = Shape::kBox;
  Pose pose = Pose::Identity();     ///< world from the object's frame (centred on it)
  Pose inverse = Pose::Identity();  ///< the object's frame from the world
  Vec3 half = Vec3::Zero();         ///< box: half edge lengths, metres
  double radius = 0.0;              ///< cylinder: radius, metres (axis: the frame's z)
  double half_height = 0.0;         ///< cylinder: half its length, metres
  std::string name;                 ///< e.g. "scene.obstacles[1] (box)", in rejection counts
  /// Euclidean distance, metres, from p (world) to the solid; negative inside (minus the depth).
  [[nodiscard]] double distance(const Vec3& p) const;
  /// The world box that holds it (metres).
  [[nodiscard]] Aabb bounds() const;
};

/// The collision object of `obstacle` (validated first; errors name `name`, e.g.
/// "scene.obstacles[1]", and a missing or unreadable mesh file). A relative mesh path is taken
/// from `base_dir` (empty: the working directory).
CollisionObject makeCollisionObject(const ObstacleConfig& obstacle, const std::string& name,
                                    const std::filesystem::path& base_dir = {});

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
  int link = 0;                ///< the link whose geometry it covers
};

/// What a state hits first: per sphere the floor, the boxes, the objects, the map and the
/// environment, then self-collision.
enum class Contact : std::uint8_t { kNone, kFloor, kBox, kMap, kSelf, kEnvironment, kObject };

class CollisionChecker {
 public:
  CollisionChecker() = default;
  /// margin: extra clearance, metres, against the floor, the boxes and the map (not between links).
  /// allowed: the link pairs not checked for self-collision; a default-constructed matrix (or one
  /// of another size) allows the adjacent pairs only (allowFixedPairs).
  CollisionChecker(RobotModel model, CollisionWorld world, double margin, AllowedCollisions allowed = {});

  /// Rebuilds the distance field from the partial model (once per scan).
  void setMap(const map::DenseGrid& grid);
  /// No map obstacles.
  void clearMap() { field_.clear(); }
  /// The environment map's obstacles (cells outside W_box; nbv::ViewPlanner builds them from
  /// PartialModel::environment() and planner.unknown_outside): a second distance field, checked by
  /// the same rule as the map's (cause kCauseEnvironment). Layout as DistanceField::build.
  void setEnvironment(const Vec3& origin, double resolution, int nx, int ny, int nz, const std::uint8_t* obstacle) {
    env_field_.build(origin, resolution, nx, ny, nz, obstacle);
  }
  void clearEnvironment() { env_field_.clear(); }
  [[nodiscard]] const DistanceField& environmentField() const { return env_field_; }
  /// Adds a collision object (checked exactly, cause kCauseBoxes + boxes + its index). The cause
  /// ids of the link pairs move up by one.
  void addObject(CollisionObject object) { objects_.push_back(std::move(object)); }
  void clearObjects() { objects_.clear(); }
  /// The collision objects (scene.obstacles and those added), in cause order.
  [[nodiscard]] const std::vector<CollisionObject>& objects() const { return objects_; }

  /// No contact at joint vector q (joint limits are not checked here). Thread safe.
  [[nodiscard]] bool isCollisionFree(const double* q) const { return firstContact(q) == Contact::kNone; }
  /// The first contact found at q, or Contact::kNone.
  [[nodiscard]] Contact firstContact(const double* q) const;
  /// clearance(q) > tolerance, decided without computing the clearance (no square roots; stops at
  /// the first sphere within the tolerance): the planning context's state rule. `cause` (if not
  /// null) is set to what came within the tolerance. Thread safe.
  [[nodiscard]] bool keepsClearance(const double* q, double tolerance, int* cause = nullptr) const;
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
  /// `cause` (if not null) is set to what gave the returned minimum (a cause id, see causeName),
  /// left alone when nothing is in range.
  /// Thread safe, no allocation after a thread's first call.
  [[nodiscard]] double clearance(const double* q, double stop_below = 0.0, int* cause = nullptr) const;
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
    int world_cause = -1;    ///< what gave `world` (cause id), -1: nothing in range
    int self_cause = -1;     ///< the link pair of `self_gap` (cause id), -1: none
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

  /// What stopped a state or an edge, as an id in [0, numCauses()): the floor, the map, the joint
  /// limits (the planning context's), each known box, each checked pair of links.
  static constexpr int kCauseFloor = 0;
  static constexpr int kCauseMap = 1;
  static constexpr int kCauseLimits = 2;
  static constexpr int kCauseEnvironment = 3;  ///< the environment map (seen or unknown cells outside W_box)
  /// boxes: kCauseBoxes + box index; then the collision objects, then the link pairs
  static constexpr int kCauseBoxes = 4;
  [[nodiscard]] int numCauses() const;
  /// A cause in words: "the floor", "the table", "links 'a' and 'b'", ...
  [[nodiscard]] std::string causeName(int cause) const;
  /// The matrix of link pairs not checked.
  [[nodiscard]] const AllowedCollisions& allowedCollisions() const { return allowed_; }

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
    /// The moving joints on the kinematic path between the two bodies: (state index, |multiplier|).
    std::vector<std::pair<int, double>> joints;
  };
  double worldClearance(const Pose* poses, Vec3* centers, double stop_below, int* cause = nullptr) const;
  /// This thread's link poses at q and room for the sphere centres (one scratch per thread, shared
  /// by the queries below, none of which calls another while it uses it).
  struct Scratch {
    std::vector<Pose> poses;
    std::vector<Vec3> centers;
  };
  Scratch& scratchAt(const double* q) const;
  /// The first contact, or with `within` (a tolerance) the first clearance within it.
  Contact contactAt(const Pose* poses, Vec3* centers, const double* within, int* cause) const;
  double clearanceAt(const Pose* poses, Vec3* centers, double stop_below, int* cause = nullptr) const;
  [[nodiscard]] int selfCause(int pair) const {
    return kCauseBoxes + static_cast<int>(world_.boxes.size() + objects_.size()) + pair_cause_[pair];
  }

  RobotModel model_;
  CollisionWorld world_;
  double margin_ = 0.0;
  std::vector<Body> bodies_;
  std::vector<CollisionSphere> spheres_;
  std::vector<std::pair<std::uint16_t, std::uint16_t>> pairs_;
  std::vector<BodyPair> body_pairs_;
  std::vector<int> run_end_;  ///< per pair: end of its run of pairs sharing the first sphere
  std::vector<int> pair_cause_;                    ///< per pair: index into self_causes_
  std::vector<std::pair<int, int>> self_causes_;  ///< the checked link pairs (a < b)
  AllowedCollisions allowed_;
  std::vector<double> reach_;
  DistanceField field_;
  DistanceField env_field_;
  std::vector<CollisionObject> objects_;
};

}  // namespace vantage::robot
