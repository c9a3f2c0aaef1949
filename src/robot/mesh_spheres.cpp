#include "vantage/robot/mesh_spheres.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <queue>
#include <string>

#include "vantage/core/error.h"

namespace vantage::robot {
namespace {

using Triangle = std::array<Vec3, 3>;

double longestEdge2(const Triangle& t, int& edge) {
  double best = -1.0;
  for (int e = 0; e < 3; ++e) {
    const double d = (t[(e + 1) % 3] - t[e]).squaredNorm();
    if (d > best) best = d, edge = e;
  }
  return best;
}

/// Longest-edge bisection of triangles longer than `tolerance`, breadth first (the longest are cut
/// first), while the total stays within `max_triangles`.
std::vector<Triangle> cutLong(std::vector<Triangle> triangles, double tolerance, std::size_t max_triangles) {
  std::deque<Triangle> todo(triangles.begin(), triangles.end());
  std::vector<Triangle> done;
  done.reserve(triangles.size());
  const double tol2 = tolerance * tolerance;
  while (!todo.empty()) {
    const Triangle t = todo.front();
    todo.pop_front();
    int e = 0;
    if (longestEdge2(t, e) > tol2 && done.size() + todo.size() + 2 <= max_triangles) {
      const Vec3& a = t[e];
      const Vec3& b = t[(e + 1) % 3];
      const Vec3& c = t[(e + 2) % 3];
      const Vec3 m = 0.5 * (a + b);
      todo.push_back({a, m, c});
      todo.push_back({m, b, c});
    } else {
      done.push_back(t);
    }
  }
  return done;
}

struct Piece {
  std::vector<std::uint32_t> tris;  ///< indices into the cut triangles
  Sphere sphere;
};

double farthest(const std::vector<Triangle>& tris, const std::vector<std::uint32_t>& piece, const Vec3& c,
                Vec3* where) {
  double best = 0.0;
  for (std::uint32_t t : piece)
    for (const Vec3& p : tris[t]) {
      const double d = (p - c).squaredNorm();
      if (d > best) {
        best = d;
        if (where) *where = p;
      }
    }
  return std::sqrt(best);
}

/// A small sphere containing every corner of the piece: from the bounding box centre, a few
/// Badoiu-Clarkson steps toward the farthest corner; the radius is always the farthest corner's
/// distance from the centre taken, so containment holds whatever the steps do.
Sphere enclose(const std::vector<Triangle>& tris, const std::vector<std::uint32_t>& piece) {
  Vec3 lo = tris[piece[0]][0], hi = lo;
  for (std::uint32_t t : piece)
    for (const Vec3& p : tris[t]) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  Vec3 c = 0.5 * (lo + hi);
  Vec3 far = c;
  double r = farthest(tris, piece, c, &far);
  Sphere best{c, r};
  constexpr int kSteps = 12;
  for (int k = 1; k <= kSteps; ++k) {
    c += (far - c) / (k + 1.0);
    r = farthest(tris, piece, c, &far);
    if (r < best.radius) best = {c, r};
  }
  best.radius = best.radius * (1.0 + 1e-9) + 1e-12;
  return best;
}

struct ByRadius {
  const std::vector<Piece>* pieces;
  bool operator()(int a, int b) const {
    const double ra = (*pieces)[a].sphere.radius, rb = (*pieces)[b].sphere.radius;
    return ra != rb ? ra < rb : a > b;  // ties: the earlier piece first, for determinism
  }
};

}  // namespace

MeshSphereResult approximateBySpheres(const std::vector<Vec3>& vertices,
                                      const std::vector<std::array<std::uint32_t, 3>>& triangles,
                                      const MeshSphereRequest& request) {
  if (request.max_spheres < 1)
    throw Error("mesh sphere approximation: max_spheres is " + std::to_string(request.max_spheres) + "; it must be >= 1");
  if (!(request.tolerance > 0.0) || !std::isfinite(request.tolerance))
    throw Error("mesh sphere approximation: tolerance is " + std::to_string(request.tolerance) + "; it must be > 0 metres");
  MeshSphereResult result;
  std::vector<Triangle> tris;
  tris.reserve(triangles.size());
  for (const auto& t : triangles) {
    for (std::uint32_t i : t)
      if (i >= vertices.size())
        throw Error("mesh sphere approximation: a triangle uses vertex " + std::to_string(i) + " of " +
                    std::to_string(vertices.size()));
    tris.push_back({vertices[t[0]], vertices[t[1]], vertices[t[2]]});
  }
  if (tris.empty()) return result;
  tris = cutLong(std::move(tris), request.tolerance, std::max(request.max_triangles, triangles.size()));
  result.triangles = tris.size();

  std::vector<Piece> pieces(1);
  pieces[0].tris.resize(tris.size());
  for (std::uint32_t i = 0; i < tris.size(); ++i) pieces[0].tris[i] = i;
  pieces[0].sphere = enclose(tris, pieces[0].tris);
  std::priority_queue<int, std::vector<int>, ByRadius> open(ByRadius{&pieces});
  std::vector<int> closed;
  open.push(0);
  while (!open.empty() && static_cast<int>(open.size() + closed.size()) < request.max_spheres) {
    const int p = open.top();
    if (pieces[p].sphere.radius <= request.tolerance) break;
    open.pop();
    if (pieces[p].tris.size() < 2) {
      closed.push_back(p);
      continue;
    }
    // Split along the longest side of the corners' box, at the median centroid.
    Vec3 lo = tris[pieces[p].tris[0]][0], hi = lo;
    for (std::uint32_t t : pieces[p].tris)
      for (const Vec3& v : tris[t]) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
    int axis = 0;
    (hi - lo).maxCoeff(&axis);
    std::vector<std::uint32_t> all = std::move(pieces[p].tris);
    const auto key = [&](std::uint32_t t) { return tris[t][0][axis] + tris[t][1][axis] + tris[t][2][axis]; };
    const auto mid = all.begin() + static_cast<std::ptrdiff_t>(all.size() / 2);
    std::nth_element(all.begin(), mid, all.end(), [&](std::uint32_t a, std::uint32_t b) {
      const double ka = key(a), kb = key(b);
      return ka != kb ? ka < kb : a < b;
    });
    Piece left, right;
    left.tris.assign(all.begin(), mid);
    right.tris.assign(mid, all.end());
    left.sphere = enclose(tris, left.tris);
    right.sphere = enclose(tris, right.tris);
    pieces[p] = std::move(left);
    pieces.push_back(std::move(right));
    open.push(p);
    open.push(static_cast<int>(pieces.size()) - 1);
  }
  std::vector<int> order = closed;
  while (!open.empty()) order.push_back(open.top()), open.pop();
  std::sort(order.begin(), order.end());
  for (int p : order) {
    result.spheres.push_back(pieces[p].sphere);
    result.max_radius = std::max(result.max_radius, pieces[p].sphere.radius);
  }
  return result;
}

}  // namespace vantage::robot
