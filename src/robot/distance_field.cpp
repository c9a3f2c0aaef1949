#include "vantage/robot/distance_field.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "vantage/core/error.h"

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

double DistanceField::safeDistance(const Vec3& p, double r) const {
  if (!has_obstacles_) return std::numeric_limits<double>::infinity();
  const Vec3 c = (p - origin_) / resolution_;
  const double fx = std::clamp(c.x(), 0.0, static_cast<double>(nx_));
  const double fy = std::clamp(c.y(), 0.0, static_cast<double>(ny_));
  const double fz = std::clamp(c.z(), 0.0, static_cast<double>(nz_));
  const int i = std::min(static_cast<int>(fx), nx_ - 1);
  const int j = std::min(static_cast<int>(fy), ny_ - 1);
  const int k = std::min(static_cast<int>(fz), nz_ - 1);
  // Outside the box, clearance() is at least the distance to it (1-Lipschitz).
  const double ox = c.x() - fx, oy = c.y() - fy, oz = c.z() - fz;
  const double outside = resolution_ * std::sqrt(ox * ox + oy * oy + oz * oz) - r;
  // Anywhere: with q, q' the points of the box nearest p, p' (|q - q'| <= |p - p'|) and C, C'
  // the centres of their cells, clearance(p') >= d(C') - (sqrt 3 / 2) h - |p' - C'|,
  // d(C') >= d(C) - |C - C'|, and |C - C'| <= sqrt(3) h + |p - p'|: inside the box that leaves
  // d(C) - (3 sqrt(3) / 2) h - |p - p'|; outside, clearance(p') is also >= |p' - q'|, and the
  // worse case of the two gives the extra r.
  const double far = cellDistance(i, j, k) - 2.598076211353316 * resolution_ - 2.0 * r;
  const double best = std::max(outside, far);
  if (best >= resolution_) return best;
  // Motions shorter than one cell, cell by cell: q' lies in a cell C' with |q - C'_box| <= |p - p'|,
  // one of the 27 around q's cell. There clearance(p') >= d(C') - (sqrt 3 / 2) h - |p - C'| -
  // |p - p'|; and inside the grid box (where |p' - C'| <= (sqrt 3 / 2) h) also >= d(C') - sqrt(3) h,
  // which for cells on the box's border (p' may be outside it) is only usable when >= 2 r.
  const double h = resolution_;
  const double half_diag = 0.8660254037844386 * h;
  double safe = h;
  for (int kk = std::max(0, k - 1); kk <= std::min(nz_ - 1, k + 1); ++kk)
    for (int jj = std::max(0, j - 1); jj <= std::min(ny_ - 1, j + 1); ++jj)
      for (int ii = std::max(0, i - 1); ii <= std::min(nx_ - 1, i + 1); ++ii) {
        // Distance, in cells, from q to the cell's box.
        const double gx = std::max({0.0, ii - fx, fx - (ii + 1)});
        const double gy = std::max({0.0, jj - fy, fy - (jj + 1)});
        const double gz = std::max({0.0, kk - fz, fz - (kk + 1)});
        const double reach = h * std::sqrt(gx * gx + gy * gy + gz * gz);
        if (reach >= safe) continue;
        const double d = cellDistance(ii, jj, kk);
        const bool border = ii == 0 || jj == 0 || kk == 0 || ii == nx_ - 1 || jj == ny_ - 1 || kk == nz_ - 1;
        if (d - 2.0 * half_diag >= (border ? 2.0 * r : r)) continue;
        const double dx = c.x() - (ii + 0.5), dy = c.y() - (jj + 0.5), dz = c.z() - (kk + 0.5);
        const double limit = d - half_diag - r - h * std::sqrt(dx * dx + dy * dy + dz * dz);
        safe = std::min(safe, reach > 0.0 ? std::max(reach, limit) : limit);
      }
  return std::max(best, safe);
}

}  // namespace vantage::robot
