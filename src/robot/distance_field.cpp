#include "robot/distance_field.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.h"

namespace vantage::robot {
namespace {
constexpr float kInf = std::numeric_limits<float>::infinity();
}  // namespace

void DistanceField::clear() {
  has_obstacles_ = false;
  nx_ = ny_ = nz_ = 0;
  dist_.clear();
}

// Squared distance transform of f_[0, n) into d_[0, n): d(q) = min_p (q - p)^2 + f(p). Cells with
// f = inf never enter the lower envelope; a line without finite values stays inf.
void DistanceField::transform1d(int n) {
  int k = -1;
  for (int q = 0; q < n; ++q) {
    if (f_[q] == kInf) continue;
    const float fq = f_[q] + static_cast<float>(q) * q;
    if (k < 0) {
      k = 0;
      v_[0] = q;
      z_[0] = -kInf;
      z_[1] = kInf;
      continue;
    }
    float s;
    while (true) {
      const int p = v_[k];
      s = (fq - (f_[p] + static_cast<float>(p) * p)) / (2.0f * static_cast<float>(q - p));
      if (s <= z_[k] && k > 0) {
        --k;
      } else {
        break;
      }
    }
    if (s <= z_[k]) {  // k == 0 and the new parabola hides the first one everywhere
      v_[0] = q;
      z_[0] = -kInf;
      z_[1] = kInf;
      continue;
    }
    ++k;
    v_[k] = q;
    z_[k] = s;
    z_[k + 1] = kInf;
  }
  if (k < 0) {
    std::fill(d_.begin(), d_.begin() + n, kInf);
    return;
  }
  int j = 0;
  for (int q = 0; q < n; ++q) {
    while (z_[j + 1] < static_cast<float>(q)) ++j;
    const float dq = static_cast<float>(q - v_[j]);
    d_[q] = dq * dq + f_[v_[j]];
  }
}

void DistanceField::build(const Vec3& origin, double resolution, int nx, int ny, int nz,
                          const std::uint8_t* obstacle) {
  if (nx <= 0 || ny <= 0 || nz <= 0 || !(resolution > 0.0)) {
    throw Error("DistanceField::build: grid " + std::to_string(nx) + " x " + std::to_string(ny) + " x " +
                std::to_string(nz) + " at resolution " + std::to_string(resolution) +
                "; need positive sizes and resolution");
  }
  origin_ = origin;
  resolution_ = resolution;
  nx_ = nx, ny_ = ny, nz_ = nz;
  const std::size_t total = static_cast<std::size_t>(nx) * ny * nz;
  sq_.resize(total);
  dist_.resize(total);
  const int longest = std::max({nx, ny, nz});
  f_.resize(longest);
  d_.resize(longest);
  v_.resize(longest);
  z_.resize(longest + 1);
  has_obstacles_ = false;
  for (std::size_t c = 0; c < total; ++c) {
    sq_[c] = obstacle[c] ? 0.0f : kInf;
    has_obstacles_ = has_obstacles_ || obstacle[c];
  }
  if (!has_obstacles_) {
    std::fill(dist_.begin(), dist_.end(), kInf);
    return;
  }
  const std::size_t sx = 1, sy = static_cast<std::size_t>(nx), sz = static_cast<std::size_t>(nx) * ny;
  // Along x, then y, then z: each pass gathers a line into f_, transforms it and scatters it back.
  const auto pass = [&](int n, std::size_t stride, int na, std::size_t stride_a, int nb,
                        std::size_t stride_b) {
    for (int b = 0; b < nb; ++b) {
      for (int a = 0; a < na; ++a) {
        const std::size_t base = a * stride_a + b * stride_b;
        for (int q = 0; q < n; ++q) f_[q] = sq_[base + q * stride];
        transform1d(n);
        for (int q = 0; q < n; ++q) sq_[base + q * stride] = d_[q];
      }
    }
  };
  pass(nx, sx, ny, sy, nz, sz);
  pass(ny, sy, nx, sx, nz, sz);
  pass(nz, sz, nx, sx, ny, sy);
  const float res = static_cast<float>(resolution);
  for (std::size_t c = 0; c < total; ++c) dist_[c] = std::sqrt(sq_[c]) * res;
}

void DistanceField::build(const map::DenseGrid& grid) {
  if (grid.cls.size() != grid.size() || grid.flags.size() != grid.size()) {
    throw Error("DistanceField::build: the DenseGrid has " + std::to_string(grid.cls.size()) +
                " classes and " + std::to_string(grid.flags.size()) + " flags for " +
                std::to_string(grid.size()) + " cells");
  }
  thread_local std::vector<std::uint8_t> obstacle;
  obstacle.resize(grid.size());
  for (std::size_t c = 0; c < grid.size(); ++c) {
    obstacle[c] = grid.cls[c] == map::VoxelClass::kOccupied ||
                  (grid.cls[c] == map::VoxelClass::kUnknown && (grid.flags[c] & map::kFlagInBox) != 0);
  }
  build(grid.origin, grid.resolution, grid.nx, grid.ny, grid.nz, obstacle.data());
}

double DistanceField::clearance(const Vec3& p) const {
  if (!has_obstacles_) return std::numeric_limits<double>::infinity();
  const Vec3 c = (p - origin_) / resolution_;
  const double fx = std::clamp(c.x(), 0.0, static_cast<double>(nx_));
  const double fy = std::clamp(c.y(), 0.0, static_cast<double>(ny_));
  const double fz = std::clamp(c.z(), 0.0, static_cast<double>(nz_));
  const int i = std::min(static_cast<int>(fx), nx_ - 1);
  const int j = std::min(static_cast<int>(fy), ny_ - 1);
  const int k = std::min(static_cast<int>(fz), nz_ - 1);
  const double cell = cellDistance(i, j, k);
  const double dx = c.x() - (i + 0.5), dy = c.y() - (j + 0.5), dz = c.z() - (k + 0.5);
  const double bound = cell - resolution_ * (0.8660254037844386 + std::sqrt(dx * dx + dy * dy + dz * dz));
  if (fx == c.x() && fy == c.y() && fz == c.z()) return bound;
  const double ox = c.x() - fx, oy = c.y() - fy, oz = c.z() - fz;
  return std::max(bound, resolution_ * std::sqrt(ox * ox + oy * oy + oz * oz));
}

}  // namespace vantage::robot
