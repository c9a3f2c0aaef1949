#include "vantage/robot/collision_checker.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "vantage/core/error.h"
#include "vantage/core/rng.h"

namespace vantage::robot {
namespace {

struct LocalSphere {
  Vec3 center;
  double radius;
};

// Spheres containing one collision shape, in the link frame (see the header for the rules).
void shapeSpheres(const CollisionShape& s, std::vector<LocalSphere>& out) {
  switch (s.type) {
    case ShapeType::kSphere:
      if (s.radius > 0) out.push_back({s.origin.translation(), s.radius});
      break;
    case ShapeType::kCylinder: {
      if (s.radius <= 0) break;
      const int n = std::max(1, static_cast<int>(std::ceil(s.length / s.radius - 1e-9)));
      const double step = s.length / n;
      const double r = std::sqrt(s.radius * s.radius + 0.25 * step * step);
      for (int i = 0; i < n; ++i) {
        const double z = -0.5 * s.length + (i + 0.5) * step;
        out.push_back({s.origin * Vec3(0, 0, z), r});
      }
      break;
    }
    case ShapeType::kMesh:
      for (const Sphere& sp : s.spheres) out.push_back({s.origin * sp.center, sp.radius});
      break;
    case ShapeType::kBox: {
      const Vec3 e = s.size;
      if ((e.array() <= 0).any()) break;
      const double cell = std::max(e.minCoeff(), e.maxCoeff() / 8.0);
      int n[3];
      Vec3 c;
      for (int a = 0; a < 3; ++a) {
        n[a] = std::max(1, static_cast<int>(std::ceil(e[a] / cell - 1e-9)));
        c[a] = e[a] / n[a];
      }
      const double r = 0.5 * c.norm();
      for (int i = 0; i < n[0]; ++i)
        for (int j = 0; j < n[1]; ++j)
          for (int k = 0; k < n[2]; ++k) {
            const Vec3 local = -0.5 * e + Vec3((i + 0.5) * c.x(), (j + 0.5) * c.y(), (k + 0.5) * c.z());
            out.push_back({s.origin * local, r});
          }
      break;
    }
  }
}

double squaredDistanceToBox(const Vec3& p, const Aabb& box) {
  const Vec3 q = p.cwiseMax(box.min).cwiseMin(box.max);
  return (p - q).squaredNorm();
}

}  // namespace

CollisionChecker::CollisionChecker(RobotModel model, CollisionWorld world, double margin)
    : model_(std::move(model)), world_(std::move(world)), margin_(margin) {
  if (!(margin_ >= 0.0))
    throw Error("collision margin is " + std::to_string(margin_) + "; it must be >= 0 metres");
  const auto& links = model_.links();
  const int nl = model_.numLinks();
  const DifferentialDrive& dd = model_.differentialDrive();
  const auto isDriveJoint = [&](int j) { return j >= 0 && (j == dd.x || j == dd.y || j == dd.theta); };

  // Rigid bodies, their frames relative to their first link, floor exemption.
  std::vector<int> body_of(nl, 0);
  std::vector<Pose> in_body(nl, Pose::Identity());
  std::vector<bool> only_drive(nl, true);
  bodies_.push_back(Body{0});
  for (int i = 1; i < nl; ++i) {
    const Link& l = links[i];
    only_drive[i] = only_drive[l.parent] && (l.joint < 0 || isDriveJoint(l.joint));
    if (l.joint < 0) {
      body_of[i] = body_of[l.parent];
      in_body[i] = in_body[l.parent] * l.origin;
    } else {
      body_of[i] = static_cast<int>(bodies_.size());
      bodies_.push_back(Body{i});
    }
  }
  for (auto& b : bodies_) b.floor_exempt = only_drive[b.link];

  // Spheres grouped by body.
  std::vector<std::vector<CollisionSphere>> per_body(bodies_.size());
  std::vector<std::vector<LocalSphere>> per_link(nl);
  for (int i = 0; i < nl; ++i) {
    for (const CollisionShape& s : links[i].collision) shapeSpheres(s, per_link[i]);
    for (const LocalSphere& ls : per_link[i])
      per_body[body_of[i]].push_back({body_of[i], in_body[i] * ls.center, ls.radius});
  }
  for (std::size_t b = 0; b < bodies_.size(); ++b) {
    Body& body = bodies_[b];
    body.sphere_begin = static_cast<int>(spheres_.size());
    spheres_.insert(spheres_.end(), per_body[b].begin(), per_body[b].end());
    body.sphere_end = static_cast<int>(spheres_.size());
    if (per_body[b].empty()) continue;
    Vec3 c = Vec3::Zero();
    for (const auto& s : per_body[b]) c += s.center;
    c /= static_cast<double>(per_body[b].size());
    double r = 0.0;
    for (const auto& s : per_body[b]) r = std::max(r, (s.center - c).norm() + s.radius);
    body.bound_center = c;
    body.bound_radius = r;
  }
  if (spheres_.size() > 65535) {
    throw Error("robot URDF '" + model_.source() + "': " + std::to_string(spheres_.size()) +
                " collision spheres; at most 65535 are supported");
  }

  // Reach of each joint over the links downstream of it.
  reach_.assign(model_.dof(), 0.0);
  for (int c = 1; c < nl; ++c) {
    const int j = links[c].joint;
    if (j < 0) continue;
    if (model_.joints()[j].type == JointType::kPrismatic) {
      reach_[j] = 1.0;
      continue;
    }
    for (int l = 0; l < nl; ++l) {
      if (per_link[l].empty()) continue;
      double chain = 0.0;
      int m = l;
      while (m > 0 && m != c) {
        chain += links[m].origin.translation().norm();
        if (links[m].joint >= 0 && model_.joints()[links[m].joint].type == JointType::kPrismatic) {
          const Joint& pj = model_.joints()[links[m].joint];
          chain += std::max(std::abs(pj.lower), std::abs(pj.upper));
        }
        m = links[m].parent;
      }
      if (m != c) continue;  // not downstream of joint j
      for (const LocalSphere& s : per_link[l])
        reach_[j] = std::max(reach_[j], chain + s.center.norm() + s.radius);
    }
  }

  // Self-collision candidates: sphere pairs of bodies that are neither the same nor adjacent.
  const auto parentBody = [&](int b) { return b == 0 ? -1 : body_of[links[bodies_[b].link].parent]; };
  std::vector<std::pair<int, int>> body_candidates;
  for (int a = 0; a < static_cast<int>(bodies_.size()); ++a)
    for (int b = a + 1; b < static_cast<int>(bodies_.size()); ++b) {
      if (bodies_[a].bound_radius < 0 || bodies_[b].bound_radius < 0) continue;
      if (parentBody(a) == b || parentBody(b) == a) continue;
      body_candidates.emplace_back(a, b);
    }
  // Drop sphere pairs that overlap at every sampled state (they overlap by design).
  constexpr int kSamples = 256;
  std::vector<std::pair<int, int>> candidates;
  for (const auto& [a, b] : body_candidates)
    for (int i = bodies_[a].sphere_begin; i < bodies_[a].sphere_end; ++i)
      for (int k = bodies_[b].sphere_begin; k < bodies_[b].sphere_end; ++k) candidates.emplace_back(i, k);
  std::vector<int> overlaps(candidates.size(), 0);
  {
    Rng rng(0x5E1FC011ULL);
    std::vector<double> q(model_.dof());
    std::vector<Vec3> centers(spheres_.size());
    for (int s = 0; s < kSamples; ++s) {
      for (int j = 0; j < model_.dof(); ++j)
        q[j] = rng.uniform(model_.joints()[j].lower, model_.joints()[j].upper);
      sphereCenters(q.data(), centers.data());
      for (std::size_t p = 0; p < candidates.size(); ++p) {
        const auto [i, k] = candidates[p];
        const double r = spheres_[i].radius + spheres_[k].radius;
        if ((centers[i] - centers[k]).squaredNorm() < r * r) ++overlaps[p];
      }
    }
  }
  std::size_t p = 0;
  for (const auto& [a, b] : body_candidates) {
    BodyPair bp{a, b, static_cast<int>(pairs_.size()), 0, {}};
    const std::size_t count = static_cast<std::size_t>(bodies_[a].sphere_end - bodies_[a].sphere_begin) *
                              (bodies_[b].sphere_end - bodies_[b].sphere_begin);
    for (std::size_t e = p + count; p < e; ++p) {
      if (overlaps[p] < kSamples) {
        pairs_.emplace_back(static_cast<std::uint16_t>(candidates[p].first),
                            static_cast<std::uint16_t>(candidates[p].second));
      }
    }
    bp.pair_end = static_cast<int>(pairs_.size());
    // Joints above one body and not the other: the symmetric difference of their chains.
    std::vector<int> above_a, above_b;
    for (int l = bodies_[a].link; l > 0; l = links[l].parent)
      if (links[l].joint >= 0) above_a.push_back(links[l].joint);
    for (int l = bodies_[b].link; l > 0; l = links[l].parent)
      if (links[l].joint >= 0) above_b.push_back(links[l].joint);
    for (int j : above_a)
      if (std::find(above_b.begin(), above_b.end(), j) == above_b.end()) bp.joints.push_back(j);
    for (int j : above_b)
      if (std::find(above_a.begin(), above_a.end(), j) == above_a.end()) bp.joints.push_back(j);
    if (bp.pair_end > bp.pair_begin) body_pairs_.push_back(bp);
  }
  run_end_.resize(pairs_.size());
  for (const BodyPair& bp : body_pairs_) {
    for (int e = bp.pair_end, p = bp.pair_end - 1; p >= bp.pair_begin; --p) {
      if (p + 1 < bp.pair_end && pairs_[p + 1].first != pairs_[p].first) e = p + 1;
      run_end_[p] = e;
    }
  }
}

void CollisionChecker::setMap(const map::DenseGrid& grid) {
  field_.build(grid);
}

void CollisionChecker::sphereCenters(const double* q, Vec3* out) const {
  thread_local std::vector<Pose> poses;
  if (static_cast<int>(poses.size()) < model_.numLinks()) poses.resize(model_.numLinks());
  model_.linkPoses(q, poses.data());
  for (std::size_t s = 0; s < spheres_.size(); ++s)
    out[s] = poses[bodies_[spheres_[s].body].link] * spheres_[s].center;
}

Contact CollisionChecker::firstContact(const double* q) const {
  thread_local std::vector<Pose> poses;
  thread_local std::vector<Vec3> centers;
  if (static_cast<int>(poses.size()) < model_.numLinks()) poses.resize(model_.numLinks());
  if (centers.size() < spheres_.size()) centers.resize(spheres_.size());
  model_.linkPoses(q, poses.data());
  return contactAt(poses.data(), centers.data());
}

Contact CollisionChecker::contactAt(const Pose* poses, Vec3* centers) const {
  const bool use_map = field_.hasObstacles();
  // Map obstacles lie inside the grid box: spheres farther than their radius from it skip the field.
  const Aabb grid = use_map ? field_.bounds() : Aabb{};
  for (const Body& body : bodies_) {
    if (body.sphere_begin == body.sphere_end) continue;
    const Pose& pose = poses[body.link];
    for (int s = body.sphere_begin; s < body.sphere_end; ++s) {
      const Vec3 c = pose * spheres_[s].center;
      centers[s] = c;
      const double r = spheres_[s].radius + margin_;
      if (world_.floor && !body.floor_exempt && c.z() < r) return Contact::kFloor;
      for (const Aabb& box : world_.boxes)
        if (squaredDistanceToBox(c, box) < r * r) return Contact::kBox;
      if (use_map && squaredDistanceToBox(c, grid) < r * r && field_.clearance(c) < r) return Contact::kMap;
    }
  }
  for (const BodyPair& bp : body_pairs_) {
    const Body& a = bodies_[bp.a];
    const Body& b = bodies_[bp.b];
    const double rb = a.bound_radius + b.bound_radius;
    if ((poses[a.link] * a.bound_center - poses[b.link] * b.bound_center).squaredNorm() >= rb * rb) continue;
    // Pairs come in runs of one sphere of a against spheres of b: test it against b's bound first.
    const Vec3 b_center = poses[b.link] * b.bound_center;
    for (int p = bp.pair_begin; p < bp.pair_end;) {
      const int i = pairs_[p].first;
      const int run_end = run_end_[p];
      const double rr = spheres_[i].radius + b.bound_radius;
      if ((centers[i] - b_center).squaredNorm() < rr * rr) {
        for (; p < run_end; ++p) {
          const int k = pairs_[p].second;
          const double r = spheres_[i].radius + spheres_[k].radius;
          if ((centers[i] - centers[k]).squaredNorm() < r * r) return Contact::kSelf;
        }
      }
      p = run_end;
    }
  }
  return Contact::kNone;
}

double CollisionChecker::clearance(const double* q, double stop_below) const {
  thread_local std::vector<Pose> poses;
  thread_local std::vector<Vec3> centers;
  if (static_cast<int>(poses.size()) < model_.numLinks()) poses.resize(model_.numLinks());
  if (centers.size() < spheres_.size()) centers.resize(spheres_.size());
  model_.linkPoses(q, poses.data());
  return clearanceAt(poses.data(), centers.data(), stop_below);
}

double CollisionChecker::clearanceAt(const Pose* poses, Vec3* centers, double stop_below) const {
  double best = worldClearance(poses, centers, stop_below);
  if (best <= stop_below) return best;
  // Self part: pair gaps halved. A body pair (or one sphere against the other body) is skipped
  // when its bounding-sphere gap, a lower bound of its sphere gaps, is already >= 2 best.
  for (const BodyPair& bp : body_pairs_) {
    const Body& a = bodies_[bp.a];
    const Body& b = bodies_[bp.b];
    const Vec3 b_center = poses[b.link] * b.bound_center;
    const double rb = 2.0 * best + a.bound_radius + b.bound_radius;
    if (rb <= 0.0 || (poses[a.link] * a.bound_center - b_center).squaredNorm() >= rb * rb) continue;
    for (int p = bp.pair_begin; p < bp.pair_end;) {
      const int i = pairs_[p].first;
      const int run_end = run_end_[p];
      const double rr = 2.0 * best + spheres_[i].radius + b.bound_radius;
      if (rr > 0.0 && (centers[i] - b_center).squaredNorm() < rr * rr) {
        for (; p < run_end; ++p) {
          const int k = pairs_[p].second;
          const double rsum = spheres_[i].radius + spheres_[k].radius;
          const double r = 2.0 * best + rsum;
          const double d2 = (centers[i] - centers[k]).squaredNorm();
          if (r > 0.0 && d2 < r * r) {
            best = 0.5 * (std::sqrt(d2) - rsum);
            if (best <= stop_below) return best;
          }
        }
      }
      p = run_end;
    }
  }
  return best;
}

double CollisionChecker::worldClearance(const Pose* poses, Vec3* centers, double stop_below) const {
  double best = std::numeric_limits<double>::infinity();
  const bool use_map = field_.hasObstacles();
  const Aabb grid = use_map ? field_.bounds() : Aabb{};
  // World part. A distance d only matters when d - r < best, i.e. d^2 < (best + r)^2: the square
  // root is taken only then.
  for (const Body& body : bodies_) {
    if (body.sphere_begin == body.sphere_end) continue;
    const Pose& pose = poses[body.link];
    const bool floor = world_.floor && !body.floor_exempt;
    for (int s = body.sphere_begin; s < body.sphere_end; ++s) {
      const Vec3 c = pose * spheres_[s].center;
      centers[s] = c;
      const double r = spheres_[s].radius + margin_;
      if (floor) best = std::min(best, c.z() - r);
      for (const Aabb& box : world_.boxes) {
        const double d2 = squaredDistanceToBox(c, box);
        const double reach = best + r;
        if (reach > 0.0 && d2 < reach * reach) best = std::sqrt(d2) - r;
      }
      if (use_map) {
        // How far the sphere can move before the field's test (clearance() < r) fires; never
        // below the distance to the grid box minus r: skip it when that cannot lower the minimum.
        const double d2 = squaredDistanceToBox(c, grid);
        const double reach = best + r;
        if (reach > 0.0 && d2 < reach * reach) best = std::min(best, field_.safeDistance(c, r));
      }
      if (best <= stop_below) return best;
    }
  }
  return best;
}

void CollisionChecker::selfPairRates(const double* joint_rates, double drive_rate, double* out) const {
  const DifferentialDrive& dd = model_.differentialDrive();
  for (std::size_t p = 0; p < body_pairs_.size(); ++p) {
    double rate = 0.0;
    bool drive = false;
    for (int j : body_pairs_[p].joints) {
      if (dd.enabled() && (j == dd.x || j == dd.y || j == dd.theta)) {
        drive = true;
      } else {
        rate += joint_rates[j];
      }
    }
    out[p] = rate + (drive ? drive_rate : 0.0);
  }
}

CollisionChecker::StepBound CollisionChecker::stepBound(const double* q, const double* pair_rates,
                                                        double world_stop, double gap_stop) const {
  thread_local std::vector<Pose> poses;
  thread_local std::vector<Vec3> centers;
  if (static_cast<int>(poses.size()) < model_.numLinks()) poses.resize(model_.numLinks());
  if (centers.size() < spheres_.size()) centers.resize(spheres_.size());
  model_.linkPoses(q, poses.data());
  StepBound out;
  out.world = worldClearance(poses.data(), centers.data(), world_stop);
  out.self_gap = out.self_time = std::numeric_limits<double>::infinity();
  if (out.world <= world_stop) return out;
  // A pair matters when its gap is below self_time * rate (it could close within the step) or
  // below gap_stop; its gap is at least the body bounds' gap.
  for (std::size_t bi = 0; bi < body_pairs_.size(); ++bi) {
    const double rate = pair_rates[bi];
    if (!(rate > 0.0)) continue;
    const BodyPair& bp = body_pairs_[bi];
    const Body& a = bodies_[bp.a];
    const Body& b = bodies_[bp.b];
    const Vec3 b_center = poses[b.link] * b.bound_center;
    const double limit = std::max(out.self_time * rate, gap_stop);  // gaps >= limit change nothing
    const double rb = limit + a.bound_radius + b.bound_radius;
    if ((poses[a.link] * a.bound_center - b_center).squaredNorm() >= rb * rb) continue;
    for (int p = bp.pair_begin; p < bp.pair_end;) {
      const int i = pairs_[p].first;
      const int run_end = run_end_[p];
      const double lim = std::max(out.self_time * rate, gap_stop);
      const double rr = lim + spheres_[i].radius + b.bound_radius;
      if ((centers[i] - b_center).squaredNorm() < rr * rr) {
        for (; p < run_end; ++p) {
          const int k = pairs_[p].second;
          const double rsum = spheres_[i].radius + spheres_[k].radius;
          const double r = std::max(out.self_time * rate, gap_stop) + rsum;
          const double d2 = (centers[i] - centers[k]).squaredNorm();
          if (d2 < r * r) {
            const double gap = std::sqrt(d2) - rsum;
            out.self_gap = std::min(out.self_gap, gap);
            out.self_time = std::min(out.self_time, gap / rate);
            if (out.self_gap <= gap_stop) return out;
          }
        }
      }
      p = run_end;
    }
  }
  return out;
}

}  // namespace vantage::robot
