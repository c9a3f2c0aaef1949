#include "vantage/registration/support_plane.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <vector>

namespace vantage::registration {
namespace {

constexpr double kBin = 0.001;     // metres: height histogram bins
constexpr double kSlab = 0.005;    // metres: the first plane is the densest slab this thick
constexpr double kMadToSigma = 1.4826;
constexpr int kRounds = 10;

}  // namespace

SupportPlane fitSupportPlane(const PointCloud& points, const SupportPlaneRequest& request) {
  SupportPlane plane;
  plane.offset = request.height;
  const double band = std::max(request.band, 3.0 * request.noise);
  std::vector<Vec3> candidates;
  for (const Vec3f& pf : points) {
    const Vec3 p = pf.cast<double>();
    if (!p.allFinite() || std::abs(p.z() - request.height) > band) continue;
    if (p.x() < request.footprint.min.x() || p.x() > request.footprint.max.x() || p.y() < request.footprint.min.y() ||
        p.y() > request.footprint.max.y())
      continue;
    candidates.push_back(p);
  }
  if (candidates.size() < request.min_points) return plane;

  // The densest slab, the lowest of those near the densest.
  const int bins = static_cast<int>(std::ceil(2.0 * band / kBin)) + 1;
  std::vector<int> histogram(static_cast<std::size_t>(bins), 0);
  const double z0 = request.height - band;
  for (const Vec3& p : candidates)
    ++histogram[static_cast<std::size_t>(std::clamp(static_cast<int>((p.z() - z0) / kBin), 0, bins - 1))];
  const int window = std::max(1, static_cast<int>(std::lround(kSlab / kBin)));
  std::vector<int> slab(static_cast<std::size_t>(bins), 0);
  int running = 0, best = 0;
  for (int b = 0; b < bins; ++b) {
    running += histogram[static_cast<std::size_t>(b)];
    if (b >= window) running -= histogram[static_cast<std::size_t>(b - window)];
    slab[static_cast<std::size_t>(b)] = running;
    best = std::max(best, running);
  }
  int chosen = 0;
  while (slab[static_cast<std::size_t>(chosen)] * 2 < best) ++chosen;
  // Walk up to the local maximum of that slab.
  while (chosen + 1 < bins && slab[static_cast<std::size_t>(chosen + 1)] >= slab[static_cast<std::size_t>(chosen)]) ++chosen;
  const double slab_top = z0 + (chosen + 1) * kBin, slab_bottom = slab_top - window * kBin;
  double sum = 0.0;
  std::size_t n = 0;
  for (const Vec3& p : candidates)
    if (p.z() >= slab_bottom && p.z() <= slab_top) sum += p.z(), ++n;
  if (n < request.min_points) return plane;
  Vec3 normal = Vec3::UnitZ();
  double offset = sum / static_cast<double>(n);

  // Principal-component refits over the points near the plane, the distance gate shrinking.
  double gate = std::max(kSlab, 3.0 * request.noise);
  double sigma = gate / 3.0;
  std::size_t inliers = 0;
  std::vector<double> distances;
  for (int round = 0; round < kRounds; ++round) {
    Vec3 mean = Vec3::Zero();
    std::vector<const Vec3*> near;
    near.reserve(candidates.size());
    for (const Vec3& p : candidates)
      if (std::abs(normal.dot(p) - offset) <= gate) near.push_back(&p), mean += p;
    if (near.size() < request.min_points) break;
    mean /= static_cast<double>(near.size());
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (const Vec3* p : near) cov += (*p - mean) * (*p - mean).transpose();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
    Vec3 fitted_normal = eig.eigenvectors().col(0).normalized();
    if (fitted_normal.z() < 0.0) fitted_normal = -fitted_normal;
    if (fitted_normal.z() < 0.9) break;  // not a table top (more than 25 degrees off level): keep the last plane
    normal = fitted_normal;
    offset = normal.dot(mean);
    distances.clear();
    for (const Vec3* p : near) distances.push_back(std::abs(normal.dot(*p) - offset));
    const auto mid = distances.begin() + static_cast<std::ptrdiff_t>(distances.size() / 2);
    std::nth_element(distances.begin(), mid, distances.end());
    sigma = std::max(request.noise, kMadToSigma * *mid);
    inliers = near.size();
    const double next = std::max(3.0 * sigma, 3.0 * request.noise);
    if (std::abs(next - gate) < 1e-6) break;
    gate = next;
  }
  if (inliers < request.min_points) return plane;
  plane.fitted = true;
  plane.normal = normal;
  plane.offset = offset;
  plane.sigma = sigma;
  plane.inliers = inliers;
  return plane;
}

}  // namespace vantage::registration
