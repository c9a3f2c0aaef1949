#include "sim/ray_caster.h"

#include <embree3/rtcore.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cmath>
#include <cstring>
#include <string>

#include "core/error.h"

namespace vantage::sim {

struct RayCaster::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  bool has_geometry = false;

  ~Impl() {
    if (scene != nullptr) rtcReleaseScene(scene);
    if (device != nullptr) rtcReleaseDevice(device);
  }
};

namespace {

void checkDevice(RTCDevice device, const char* what) {
  const RTCError error = rtcGetDeviceError(device);
  if (error != RTC_ERROR_NONE) throw Error(std::string("RayCaster: Embree failed to ") + what + " (error code " + std::to_string(static_cast<int>(error)) + ")");
}

// Rays per task: large enough to amortise scheduling, small enough to balance 2-8 cores.
constexpr std::size_t kGrain = 512;

}  // namespace

RayCaster::RayCaster(const std::vector<const TriangleMesh*>& meshes) : impl_(std::make_unique<Impl>()) {
  if (meshes.size() > kNoGeometry) throw Error("RayCaster: " + std::to_string(meshes.size()) + " meshes given: allowed at most 255");
  impl_->device = rtcNewDevice(nullptr);
  if (impl_->device == nullptr) throw Error("RayCaster: Embree could not create a device (error code " + std::to_string(static_cast<int>(rtcGetDeviceError(nullptr))) + ")");
  impl_->scene = rtcNewScene(impl_->device);
  // Robust traversal: no ray slips through a shared edge or vertex.
  rtcSetSceneFlags(impl_->scene, RTC_SCENE_FLAG_ROBUST);
  rtcSetSceneBuildQuality(impl_->scene, RTC_BUILD_QUALITY_HIGH);
  for (std::size_t id = 0; id < meshes.size(); ++id) {
    const TriangleMesh* mesh = meshes[id];
    if (mesh == nullptr || mesh->empty()) continue;
    const std::size_t nv = mesh->vertices.size();
    for (const auto& tri : mesh->triangles)
      for (std::uint32_t v : tri)
        if (v >= nv)
          throw Error("RayCaster: mesh " + std::to_string(id) + " has a triangle with vertex index " + std::to_string(v) + " but only " +
                      std::to_string(nv) + " vertices");
    RTCGeometry geom = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), nv));
    auto* indices = static_cast<std::uint32_t*>(
        rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(std::uint32_t), mesh->triangles.size()));
    checkDevice(impl_->device, "allocate mesh buffers");
    for (std::size_t v = 0; v < nv; ++v) std::memcpy(vertices + 3 * v, mesh->vertices[v].data(), 3 * sizeof(float));
    std::memcpy(indices, mesh->triangles.data(), mesh->triangles.size() * 3 * sizeof(std::uint32_t));
    rtcCommitGeometry(geom);
    rtcAttachGeometryByID(impl_->scene, geom, static_cast<unsigned>(id));
    rtcReleaseGeometry(geom);
    impl_->has_geometry = true;
  }
  rtcCommitScene(impl_->scene);
  checkDevice(impl_->device, "build the scene");
}

RayCaster::~RayCaster() = default;
RayCaster::RayCaster(RayCaster&&) noexcept = default;
RayCaster& RayCaster::operator=(RayCaster&&) noexcept = default;

CastResult RayCaster::cast(const CastRequest& request) const {
  CastResult result;
  cast(request, result);
  return result;
}

void RayCaster::cast(const CastRequest& request, CastResult& result) const {
  result.range.resize(request.directions.size());
  result.geometry.resize(request.directions.size());
  cast(request, result.range, result.geometry);
}

void RayCaster::cast(const CastRequest& request, std::span<float> range, std::span<std::uint8_t> geometry) const {
  const std::size_t n = request.directions.size();
  if (range.size() != n || geometry.size() != n)
    throw Error("RayCaster::cast: " + std::to_string(n) + " rays but output arrays of " + std::to_string(range.size()) + " and " +
                std::to_string(geometry.size()) + " elements");
  if (!(request.near >= 0.0) || !(request.far >= request.near))
    throw Error("RayCaster::cast: near = " + std::to_string(request.near) + ", far = " + std::to_string(request.far) +
                " is invalid: allowed 0 <= near <= far");
  constexpr float kInf = std::numeric_limits<float>::infinity();
  if (!impl_->has_geometry || n == 0) {
    std::fill(range.begin(), range.end(), kInf);
    std::fill(geometry.begin(), geometry.end(), kNoGeometry);
    return;
  }
  const Eigen::Matrix3f rotation = request.frame.linear().cast<float>();
  const Eigen::Vector3f origin = request.frame.translation().cast<float>();
  const auto tnear = static_cast<float>(request.near);
  const float tfar = std::isfinite(request.far) ? static_cast<float>(request.far) : kInf;
  RTCScene scene = impl_->scene;
  const Vec3f* dirs = request.directions.data();
  float* out_range = range.data();
  std::uint8_t* out_geom = geometry.data();

  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, kGrain), [&](const tbb::blocked_range<std::size_t>& chunk) {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    for (std::size_t i = chunk.begin(); i < chunk.end(); ++i) {
      const Eigen::Vector3f d = rotation * dirs[i];
      RTCRayHit rh;
      rh.ray.org_x = origin.x();
      rh.ray.org_y = origin.y();
      rh.ray.org_z = origin.z();
      rh.ray.tnear = tnear;
      rh.ray.dir_x = d.x();
      rh.ray.dir_y = d.y();
      rh.ray.dir_z = d.z();
      rh.ray.time = 0.0f;
      rh.ray.tfar = tfar;
      rh.ray.mask = 0xFFFFFFFFu;
      rh.ray.id = 0;
      rh.ray.flags = 0;
      rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
      rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
      rtcIntersect1(scene, &context, &rh);
      if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) {
        out_range[i] = kInf;
        out_geom[i] = kNoGeometry;
      } else {
        out_range[i] = rh.ray.tfar;
        out_geom[i] = static_cast<std::uint8_t>(rh.hit.geomID);
      }
    }
  });
}

}  // namespace vantage::sim
