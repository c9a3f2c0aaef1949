#include "vantage/sim/mesh.h"

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <cmath>
#include <map>
#include <system_error>
#include <utility>

#include "vantage/core/error.h"

namespace vantage::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

void requirePositive(const char* function, const char* argument, double value) {
  if (!(value > 0.0) || !std::isfinite(value))
    throw Error(std::string(function) + ": " + argument + " = " + std::to_string(value) + " is invalid: allowed a finite value > 0");
}

void requireAtLeast(const char* function, const char* argument, int value, int lo, int hi) {
  if (value < lo || value > hi)
    throw Error(std::string(function) + ": " + argument + " = " + std::to_string(value) + " is invalid: allowed an integer in [" +
                std::to_string(lo) + ", " + std::to_string(hi) + "]");
}

std::uint32_t u32(std::size_t i) { return static_cast<std::uint32_t>(i); }

}  // namespace

Aabb TriangleMesh::bounds() const {
  Aabb box;
  if (vertices.empty()) return box;
  box.min = box.max = vertices.front().cast<double>();
  for (const Vec3f& v : vertices) {
    box.min = box.min.cwiseMin(v.cast<double>());
    box.max = box.max.cwiseMax(v.cast<double>());
  }
  return box;
}

std::array<Vec3, 3> TriangleMesh::corners(std::size_t t) const {
  const auto& tri = triangles[t];
  return {vertices[tri[0]].cast<double>(), vertices[tri[1]].cast<double>(), vertices[tri[2]].cast<double>()};
}

double TriangleMesh::area() const {
  double sum = 0.0;
  for (std::size_t t = 0; t < triangles.size(); ++t) {
    const auto c = corners(t);
    sum += 0.5 * (c[1] - c[0]).cross(c[2] - c[0]).norm();
  }
  return sum;
}

TriangleMesh transformed(const TriangleMesh& mesh, const Eigen::Affine3d& transform) {
  TriangleMesh out = mesh;
  for (Vec3f& v : out.vertices) v = (transform * v.cast<double>()).cast<float>();
  // A mirroring transform would turn the faces inside out; keep them counter-clockwise.
  if (transform.linear().determinant() < 0.0)
    for (auto& tri : out.triangles) std::swap(tri[1], tri[2]);
  return out;
}

TriangleMesh merged(const TriangleMesh& a, const TriangleMesh& b) {
  TriangleMesh out = a;
  const auto offset = u32(a.vertices.size());
  out.vertices.insert(out.vertices.end(), b.vertices.begin(), b.vertices.end());
  for (auto tri : b.triangles) out.triangles.push_back({tri[0] + offset, tri[1] + offset, tri[2] + offset});
  return out;
}

TriangleMesh loadMesh(const std::filesystem::path& path) {
  const std::string name = "mesh file '" + path.string() + "'";
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw Error(name + " does not exist");
  if (!std::filesystem::is_regular_file(path, ec)) throw Error(name + " is not a regular file");
  const auto bytes = std::filesystem::file_size(path, ec);
  if (ec) throw Error(name + " cannot be read: " + ec.message());
  if (bytes == 0) throw Error(name + " is empty (0 bytes): expected a triangle mesh (PLY, OBJ, STL, ...)");

  Assimp::Importer importer;
  // Drop normals, colours etc. so that JoinIdenticalVertices merges by position only.
  importer.SetPropertyInteger(AI_CONFIG_PP_RVC_FLAGS, aiComponent_NORMALS | aiComponent_TANGENTS_AND_BITANGENTS | aiComponent_COLORS |
                                                          aiComponent_TEXCOORDS | aiComponent_BONEWEIGHTS | aiComponent_ANIMATIONS |
                                                          aiComponent_TEXTURES | aiComponent_LIGHTS | aiComponent_CAMERAS |
                                                          aiComponent_MATERIALS);
  const aiScene* scene = importer.ReadFile(path.string(), aiProcess_RemoveComponent | aiProcess_Triangulate | aiProcess_JoinIdenticalVertices |
                                                              aiProcess_PreTransformVertices);
  if (scene == nullptr)
    throw Error(name + " cannot be read as a mesh (supported: PLY, OBJ, STL and the other formats assimp reads): " + importer.GetErrorString());

  TriangleMesh mesh;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* in = scene->mMeshes[m];
    const auto offset = u32(mesh.vertices.size());
    for (unsigned v = 0; v < in->mNumVertices; ++v) {
      const aiVector3D& p = in->mVertices[v];
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
        throw Error(name + ": vertex " + std::to_string(v) + " of mesh " + std::to_string(m) + " is not finite");
      mesh.vertices.emplace_back(p.x, p.y, p.z);
    }
    for (unsigned f = 0; f < in->mNumFaces; ++f) {
      const aiFace& face = in->mFaces[f];
      if (face.mNumIndices != 3) continue;  // points and lines left after triangulation
      mesh.triangles.push_back({offset + face.mIndices[0], offset + face.mIndices[1], offset + face.mIndices[2]});
    }
  }
  if (mesh.triangles.empty())
    throw Error(name + " holds no triangles (" + std::to_string(mesh.vertices.size()) + " vertices): expected a triangle mesh");
  return mesh;
}

TriangleMesh makeSphere(double radius, int subdivisions) {
  requirePositive("makeSphere", "radius", radius);
  requireAtLeast("makeSphere", "subdivisions", subdivisions, 0, 8);
  const double g = 0.5 * (1.0 + std::sqrt(5.0));
  std::vector<Vec3> v = {{-1, g, 0}, {1, g, 0}, {-1, -g, 0}, {1, -g, 0}, {0, -1, g}, {0, 1, g},
                         {0, -1, -g}, {0, 1, -g}, {g, 0, -1}, {g, 0, 1}, {-g, 0, -1}, {-g, 0, 1}};
  for (Vec3& p : v) p.normalize();
  std::vector<std::array<std::uint32_t, 3>> f = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
                                                 {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
                                                 {3, 8, 9},  {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
  for (int s = 0; s < subdivisions; ++s) {
    std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> midpoint;
    auto mid = [&](std::uint32_t a, std::uint32_t b) {
      const auto key = std::minmax(a, b);
      auto it = midpoint.find(key);
      if (it != midpoint.end()) return it->second;
      v.push_back((v[a] + v[b]).normalized());
      const auto id = u32(v.size() - 1);
      midpoint.emplace(key, id);
      return id;
    };
    std::vector<std::array<std::uint32_t, 3>> next;
    next.reserve(f.size() * 4);
    for (const auto& t : f) {
      const std::uint32_t ab = mid(t[0], t[1]), bc = mid(t[1], t[2]), ca = mid(t[2], t[0]);
      next.push_back({t[0], ab, ca});
      next.push_back({t[1], bc, ab});
      next.push_back({t[2], ca, bc});
      next.push_back({ab, bc, ca});
    }
    f = std::move(next);
  }
  TriangleMesh mesh;
  mesh.vertices.reserve(v.size());
  for (const Vec3& p : v) mesh.vertices.push_back((radius * p).cast<float>());
  mesh.triangles = std::move(f);
  return mesh;
}

TriangleMesh makeBox(const Vec3& size) {
  requirePositive("makeBox", "size.x", size.x());
  requirePositive("makeBox", "size.y", size.y());
  requirePositive("makeBox", "size.z", size.z());
  const Vec3 h = 0.5 * size;
  TriangleMesh mesh;
  for (int i = 0; i < 8; ++i)  // bit 0: +x, bit 1: +y, bit 2: +z
    mesh.vertices.emplace_back(static_cast<float>((i & 1) ? h.x() : -h.x()), static_cast<float>((i & 2) ? h.y() : -h.y()),
                               static_cast<float>((i & 4) ? h.z() : -h.z()));
  mesh.triangles = {{0, 2, 3}, {0, 3, 1},   // -z
                    {4, 5, 7}, {4, 7, 6},   // +z
                    {0, 1, 5}, {0, 5, 4},   // -y
                    {2, 6, 7}, {2, 7, 3},   // +y
                    {0, 4, 6}, {0, 6, 2},   // -x
                    {1, 3, 7}, {1, 7, 5}};  // +x
  return mesh;
}

TriangleMesh makeTorus(double major_radius, double minor_radius, int major_segments, int minor_segments) {
  requirePositive("makeTorus", "major_radius", major_radius);
  requirePositive("makeTorus", "minor_radius", minor_radius);
  if (!(minor_radius < major_radius))
    throw Error("makeTorus: minor_radius = " + std::to_string(minor_radius) + " is invalid: allowed < major_radius = " + std::to_string(major_radius));
  requireAtLeast("makeTorus", "major_segments", major_segments, 3, 100000);
  requireAtLeast("makeTorus", "minor_segments", minor_segments, 3, 100000);
  TriangleMesh mesh;
  for (int i = 0; i < major_segments; ++i) {
    const double u = 2.0 * kPi * i / major_segments;
    for (int j = 0; j < minor_segments; ++j) {
      const double w = 2.0 * kPi * j / minor_segments;
      const double rho = major_radius + minor_radius * std::cos(w);
      mesh.vertices.emplace_back(static_cast<float>(rho * std::cos(u)), static_cast<float>(rho * std::sin(u)),
                                 static_cast<float>(minor_radius * std::sin(w)));
    }
  }
  auto id = [&](int i, int j) { return u32(static_cast<std::size_t>((i % major_segments) * minor_segments + (j % minor_segments))); };
  for (int i = 0; i < major_segments; ++i)
    for (int j = 0; j < minor_segments; ++j) {
      mesh.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      mesh.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  return mesh;
}

TriangleMesh makeCylinder(double radius, double height, int segments) {
  requirePositive("makeCylinder", "radius", radius);
  requirePositive("makeCylinder", "height", height);
  requireAtLeast("makeCylinder", "segments", segments, 3, 100000);
  TriangleMesh mesh;
  const auto hz = static_cast<float>(0.5 * height);
  for (int i = 0; i < segments; ++i) {
    const double u = 2.0 * kPi * i / segments;
    const auto x = static_cast<float>(radius * std::cos(u)), y = static_cast<float>(radius * std::sin(u));
    mesh.vertices.emplace_back(x, y, -hz);
    mesh.vertices.emplace_back(x, y, hz);
  }
  const auto bottom = u32(mesh.vertices.size());
  mesh.vertices.emplace_back(0.0f, 0.0f, -hz);
  mesh.vertices.emplace_back(0.0f, 0.0f, hz);
  const std::uint32_t top = bottom + 1;
  for (int i = 0; i < segments; ++i) {
    const auto b0 = u32(2 * static_cast<std::size_t>(i)), t0 = b0 + 1;
    const auto b1 = u32(2 * static_cast<std::size_t>((i + 1) % segments)), t1 = b1 + 1;
    mesh.triangles.push_back({b0, b1, t1});
    mesh.triangles.push_back({b0, t1, t0});
    mesh.triangles.push_back({bottom, b1, b0});
    mesh.triangles.push_back({top, t0, t1});
  }
  return mesh;
}

TriangleMesh resolveObject(const std::string& name_or_path, const std::filesystem::path& data_dir) {
  if (name_or_path == "sphere") return makeSphere(0.5, 4);
  if (name_or_path == "box") return makeBox(Vec3(1.0, 1.0, 1.0));
  if (name_or_path == "torus") return makeTorus(0.5, 0.2, 96, 48);
  if (name_or_path == "cylinder") return makeCylinder(0.5, 1.0, 96);
  if (name_or_path == "bunny") {
    const std::filesystem::path path = data_dir / "objects" / "bunny.ply";
    std::error_code ec;
    if (!std::filesystem::exists(path, ec))
      throw Error("scene.object = bunny: mesh file '" + path.string() +
                  "' does not exist; run `scripts/setup.sh` (or `make setup`) to fetch the Stanford bunny");
    return loadMesh(path);
  }
  if (name_or_path.empty())
    throw Error("scene.object is empty: allowed \"bunny\", \"sphere\", \"box\", \"torus\", \"cylinder\" or the path of a mesh file");
  try {
    return loadMesh(name_or_path);
  } catch (const Error& e) {
    throw Error(std::string("scene.object = ") + name_or_path + " (not one of bunny, sphere, box, torus, cylinder, so read as a path): " + e.what());
  }
}

}  // namespace vantage::sim
