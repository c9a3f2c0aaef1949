#include "vantage/eval/observability.h"

#include <cmath>
#include <sstream>
#include <string>

#include "vantage/core/error.h"
#include "vantage/sim/ray_caster.h"

namespace vantage::eval {
namespace {

std::string fmt(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

// Unit directions in the frame of a normal along +z: a Fibonacci spiral on the spherical cap of
// half-angle `max_angle`, uniform by area.
std::vector<Vec3> capDirections(int count, double max_angle) {
  std::vector<Vec3> dirs;
  dirs.reserve(static_cast<std::size_t>(count));
  const double golden = M_PI * (3.0 - std::sqrt(5.0));
  const double min_z = std::cos(max_angle);
  for (int i = 0; i < count; ++i) {
    const double z = 1.0 - (1.0 - min_z) * (i + 0.5) / count;
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    const double phi = golden * i;
    dirs.emplace_back(r * std::cos(phi), r * std::sin(phi), z);
  }
  return dirs;
}

}  // namespace

std::vector<std::uint8_t> observableFaces(const sim::TriangleMesh& object,
                                          const std::vector<const sim::TriangleMesh*>& occluders,
                                          const ObservabilityRequest& request) {
  if (!(request.min_free_distance > 0.0) || !std::isfinite(request.min_free_distance))
    throw Error("observableFaces: min_free_distance must be a positive number of metres, got " +
                fmt(request.min_free_distance));
  if (!(request.max_incidence > 0.0) || request.max_incidence > M_PI / 2 + 1e-12)
    throw Error("observableFaces: max_incidence must be in (0, pi/2] radians, got " + fmt(request.max_incidence));
  if (request.directions < 1)
    throw Error("observableFaces: directions must be >= 1, got " + std::to_string(request.directions));

  std::vector<const sim::TriangleMesh*> meshes{&object};
  meshes.insert(meshes.end(), occluders.begin(), occluders.end());
  const sim::RayCaster caster(meshes);
  const std::vector<Vec3> cap = capDirections(request.directions, request.max_incidence);
  std::vector<Vec3f> dirs(cap.size());
  std::vector<float> range(cap.size());
  std::vector<std::uint8_t> geometry(cap.size());
  constexpr double kLift = 1e-5;  // metres off the face, so the ray does not hit its own face

  std::vector<std::uint8_t> out(object.triangles.size(), 0);
  for (std::size_t t = 0; t < object.triangles.size(); ++t) {
    const auto c = object.corners(t);
    Vec3 n = (c[1] - c[0]).cross(c[2] - c[0]);
    if (!(n.norm() > 0.0)) continue;
    n.normalize();
    const Vec3 centroid = (c[0] + c[1] + c[2]) / 3.0;
    const Vec3 points[4] = {centroid, 0.5 * (centroid + c[0]), 0.5 * (centroid + c[1]), 0.5 * (centroid + c[2])};
    bool seen = false;
    for (int side = 0; side < 2 && !seen; ++side) {
      const Vec3 normal = side == 0 ? n : Vec3(-n);
      const Eigen::Quaterniond to_normal = Eigen::Quaterniond::FromTwoVectors(Vec3::UnitZ(), normal);
      for (std::size_t k = 0; k < cap.size(); ++k) dirs[k] = (to_normal * cap[k]).cast<float>();
      for (int p = 0; p < 4 && !seen; ++p) {
        sim::CastRequest cast;
        cast.frame = Pose::Identity();
        cast.frame.translation() = points[p] + kLift * normal;
        cast.directions = dirs;
        cast.near = 0.0;
        cast.far = request.min_free_distance;
        caster.cast(cast, range, geometry);
        for (std::size_t k = 0; k < cap.size(); ++k)
          if (geometry[k] == sim::RayCaster::kNoGeometry) {
            seen = true;
            break;
          }
      }
    }
    out[t] = seen ? 1 : 0;
  }
  return out;
}

}  // namespace vantage::eval
