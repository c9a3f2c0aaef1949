#include "vantage/registration/icp.h"

#include <nanoflann.hpp>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "vantage/core/error.h"

namespace vantage::registration {
namespace {

constexpr int kNormalNeighbors = 10;
constexpr double kHuber = 1.345;   // Huber's constant (95 % efficiency for Gaussian residuals)
constexpr double kTruncate = 3.0;  // robust cost: residuals beyond 3 sigma count as outliers
constexpr double kMadToSigma = 1.4826;
constexpr double kMinSigma = 1e-5;  // metres: keeps the scales positive on noise-free data
constexpr int kCycleIterations = 4;
constexpr int kFaceSearch = 16;   // target points searched for one facing the source point's way
constexpr double kCycleFactor = 5.0;
constexpr double kTangentialGate = 2.5;  // x the median tangential offset

struct SourceAdaptor {
  const PointCloud* pts = nullptr;
  [[nodiscard]] std::size_t kdtree_get_point_count() const { return pts->size(); }
  [[nodiscard]] float kdtree_get_pt(std::size_t i, std::size_t d) const { return (*pts)[i][static_cast<int>(d)]; }
  template <class Bbox>
  bool kdtree_get_bbox(Bbox&) const {
    return false;
  }
};
using SourceTree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, SourceAdaptor>,
                                                       SourceAdaptor, 3, std::uint32_t>;

// PCA normals of the source (zero where the neighbourhood is degenerate), facing `viewpoint`
// when given, else unoriented.
std::vector<Vec3> sourceNormals(const PointCloud& source, const std::optional<Vec3>& viewpoint) {
  std::vector<Vec3> normals(source.size(), Vec3::Zero());
  if (source.size() < 3) return normals;
  SourceAdaptor adaptor{&source};
  SourceTree tree(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(16));
  tree.buildIndex();
  const int k = static_cast<int>(std::min<std::size_t>(kNormalNeighbors, source.size()));
  std::vector<std::uint32_t> idx(static_cast<std::size_t>(k));
  std::vector<float> d2(static_cast<std::size_t>(k));
  for (std::size_t i = 0; i < source.size(); ++i) {
    const std::size_t n = tree.knnSearch(source[i].data(), static_cast<std::size_t>(k), idx.data(), d2.data());
    if (n < 3) continue;
    Vec3 mean = Vec3::Zero();
    for (std::size_t j = 0; j < n; ++j) mean += source[idx[j]].cast<double>();
    mean /= static_cast<double>(n);
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (std::size_t j = 0; j < n; ++j) {
      const Vec3 d = source[idx[j]].cast<double>() - mean;
      cov += d * d.transpose();
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
    if (eig.eigenvalues()(1) <= 1e-12 * std::max(1e-30, eig.eigenvalues()(2))) continue;
    Vec3 normal = eig.eigenvectors().col(0).normalized();
    if (viewpoint && normal.dot(*viewpoint - source[i].cast<double>()) < 0.0) normal = -normal;
    normals[i] = normal;
  }
  return normals;
}

// One source point matched to the target under the current transform.
struct Match {
  Vec3 p;       // transformed source point
  Vec3 n;       // target normal
  double r;     // point-to-plane residual
  double s;     // tangential distance: |(p - q) - r n|
  std::size_t k;  // source index
};

struct Matching {
  std::vector<Match> matches;  // normal-compatible matches with a target normal
  std::size_t within = 0;      // source points with any target point within the distance gate
};

Matching match(const PointCloud& source, const std::vector<Vec3>& source_normals, bool oriented,
               const ObjectCloud& target, const Pose& t, double max_dist) {
  Matching m;
  m.matches.reserve(source.size());
  const float max2 = static_cast<float>(max_dist * max_dist);
  const double min_cos = std::cos(kMaxNormalAngle);
  const auto& pts = target.points();
  const auto& normals = target.normals();
  for (std::size_t k = 0; k < source.size(); ++k) {
    const Vec3 p = t * source[k].cast<double>();
    float d2 = 0.0f;
    int i = target.nearest(p.cast<float>(), &d2);
    if (i < 0 || d2 > max2) continue;
    ++m.within;
    const Vec3& ns = source_normals[k];
    const Vec3 ns_t = t.linear() * ns;
    // The cosine between the source point's normal and target point j's: NaN without a target
    // normal (no match), 1 without a source normal (any target normal will do).
    const auto cosine = [&](std::size_t j) {
      const Vec3 n = normals[j].cast<double>();
      if (n.squaredNorm() == 0.0) return std::numeric_limits<double>::quiet_NaN();
      return ns.squaredNorm() == 0.0 ? 1.0 : ns_t.dot(n);
    };
    // The normals agree (in sign as well when oriented); false for NaN.
    const auto agree = [&](double c) { return (oriented ? c : std::abs(c)) >= min_cos; };
    const double c = cosine(static_cast<std::size_t>(i));
    if (!agree(c)) {
      // No plane estimate, or across an edge: counts for fitness only.
      if (!oriented || !(c <= -min_cos)) continue;
      // The nearest point faces the opposite way (the other side of a part thinner than the
      // distance gate): the nearest of the next few that faces this way, if any.
      i = -1;
      for (const std::uint32_t j : target.kNearest(p.cast<float>(), kFaceSearch)) {
        if ((pts[j].cast<double>() - p).squaredNorm() > max_dist * max_dist) break;
        if (agree(cosine(j))) {
          i = static_cast<int>(j);
          break;
        }
      }
      if (i < 0) continue;
    }
    const Vec3 n = normals[static_cast<std::size_t>(i)].cast<double>();
    const Vec3 d = p - pts[static_cast<std::size_t>(i)].cast<double>();
    const double r = n.dot(d);
    m.matches.push_back({p, n, r, (d - r * n).norm(), k});
  }
  // Matches far beyond the typical tangential offset are a scan point past the edge of P_obj
  // paired with P_obj's border: they drag the scan over the border, so they are dropped.
  if (!m.matches.empty()) {
    std::vector<double> s(m.matches.size());
    for (std::size_t j = 0; j < s.size(); ++j) s[j] = m.matches[j].s;
    const auto mid = s.begin() + static_cast<std::ptrdiff_t>(s.size() / 2);
    std::nth_element(s.begin(), mid, s.end());
    const double gate = kTangentialGate * std::max(*mid, kMinSigma);
    std::erase_if(m.matches, [&](const Match& x) { return x.s > gate; });
  }
  return m;
}

double robustSigma(const std::vector<Match>& matches) {
  if (matches.empty()) return kMinSigma;
  std::vector<double> a(matches.size());
  for (std::size_t i = 0; i < matches.size(); ++i) a[i] = std::abs(matches[i].r);
  const auto mid = a.begin() + static_cast<std::ptrdiff_t>(a.size() / 2);
  std::nth_element(a.begin(), mid, a.end());
  return std::max(kMinSigma, kMadToSigma * *mid);
}

// Mean truncated quadratic cost over the source points in `used` (matched in either pose
// compared): points without a match here count c^2.
double truncatedCost(const Matching& m, const std::vector<std::uint8_t>& used, std::size_t used_count, double c) {
  const double c2 = c * c;
  if (used_count == 0) return 0.0;
  double sum = static_cast<double>(used_count) * c2;
  for (const Match& x : m.matches)
    if (used[x.k]) sum += std::min(x.r * x.r, c2) - c2;
  return sum / static_cast<double>(used_count);
}

// Inlier (|r| <= c) rms residual.
double inlierRmse(const Matching& m, double c) {
  double sum = 0.0;
  std::size_t n = 0;
  for (const Match& x : m.matches)
    if (std::abs(x.r) <= c) {
      sum += x.r * x.r;
      ++n;
    }
  return n > 0 ? std::sqrt(sum / static_cast<double>(n)) : 0.0;
}

}  // namespace

IcpResult registerPointToPlane(const PointCloud& source, const ObjectCloud& target, const Pose& initial,
                               const RegistrationConfig& config, const IcpOptions& options) {
  const double start_correspondence = options.start_correspondence;
  if (config.max_iterations < 1) {
    throw Error("registration.max_iterations is " + std::to_string(config.max_iterations) + "; need >= 1");
  }
  if (!(config.max_correspondence > 0.0)) {
    throw Error("registration.max_correspondence is " + std::to_string(config.max_correspondence) +
                "; need > 0 (metres)");
  }
  IcpResult result;
  result.transform = initial;
  if (source.empty() || target.size() < 3) return result;

  const std::vector<Vec3> source_normals = sourceNormals(source, options.viewpoint);
  const bool oriented = options.viewpoint.has_value();
  Vec3 mean = Vec3::Zero();
  for (const Vec3f& p : source) mean += p.cast<double>();
  mean /= static_cast<double>(source.size());
  double gyration = 0.0;  // radius of gyration: scales rotation to metres of point motion
  for (const Vec3f& p : source) gyration += (p.cast<double>() - mean).squaredNorm();
  gyration = std::max(1e-3, std::sqrt(gyration / static_cast<double>(source.size())));

  Pose t = initial;
  double sigma = kMinSigma;
  double gate = std::max(config.max_correspondence, std::isfinite(start_correspondence) ? start_correspondence : 0.0);
  int small_steps = 0;
  for (int it = 1; it <= config.max_iterations; ++it) {
    const Vec3 center = t * mean;
    const bool final_gate = gate <= config.max_correspondence;
    const Matching m = match(source, source_normals, oriented, target, t, gate);
    gate = std::max(config.max_correspondence, gate * kCorrespondenceShrink);
    if (m.matches.size() < 6) break;
    result.iterations = it;
    sigma = robustSigma(m.matches);
    const double huber = kHuber * sigma;
    // Weighted normal equations for the scaled increment (omega * gyration, tau).
    Eigen::Matrix<double, 6, 6> ata = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 1> atb = Eigen::Matrix<double, 6, 1>::Zero();
    for (const Match& x : m.matches) {
      const double w = std::abs(x.r) <= huber ? 1.0 : huber / std::abs(x.r);
      Eigen::Matrix<double, 6, 1> j;
      j.head<3>() = (x.p - center).cross(x.n) / gyration;
      j.tail<3>() = x.n;
      if (options.planar) j(0) = j(1) = j(5) = 0.0;  // no roll, pitch or vertical motion
      ata.selfadjointView<Eigen::Upper>().rankUpdate(j, w);
      atb += w * x.r * j;
    }
    ata.triangularView<Eigen::StrictlyLower>() = ata.transpose();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> eig(ata);
    const double lmax = eig.eigenvalues().maxCoeff();
    // (Planar: the three fixed motions have zero rows, so their eigenvalues are 0 and they get no
    // update; the constraint is that of the three free motions.)
    if (!(lmax > 0.0)) break;
    double lmin = lmax;
    for (int k = 0; k < 6; ++k) {
      const auto v = eig.eigenvectors().col(k);
      const bool free_motion = !options.planar || v(2) * v(2) + v(3) * v(3) + v(4) * v(4) > 0.5;
      if (free_motion) lmin = std::min(lmin, eig.eigenvalues()(k));
    }
    result.constraint = std::max(0.0, lmin) / lmax;
    // Pseudo-inverse: directions the target leaves (nearly) unconstrained get no update.
    Eigen::Matrix<double, 6, 1> x = Eigen::Matrix<double, 6, 1>::Zero();
    for (int k = 0; k < 6; ++k) {
      const double l = eig.eigenvalues()(k);
      if (l > config.min_constraint * lmax) {
        const auto v = eig.eigenvectors().col(k);
        x -= v * (v.dot(atb) / l);
      }
    }
    const Vec3 omega = x.head<3>() / gyration;
    const Vec3 tau = x.tail<3>();
    Pose delta = Pose::Identity();
    const double angle = omega.norm();
    if (angle > 0.0) delta.linear() = Eigen::AngleAxisd(angle, omega / angle).toRotationMatrix();
    delta.translation() = center - delta.linear() * center + tau;
    t = delta * t;
    if (final_gate && tau.norm() < config.convergence_translation && angle < config.convergence_rotation) {
      result.settled = true;
      break;
    }
    // A limit cycle among a few correspondence sets: the points keep moving by micrometres.
    // Settled once they moved less than kCycleFactor x convergence_translation in each of the
    // last kCycleIterations iterations at the final distance.
    const double motion = tau.norm() + angle * gyration;
    small_steps = final_gate && motion < kCycleFactor * config.convergence_translation ? small_steps + 1 : 0;
    if (small_steps >= kCycleIterations) {
      result.settled = true;
      break;
    }
  }

  const Matching final_match = match(source, source_normals, oriented, target, t, config.max_correspondence);
  const Matching initial_match = match(source, source_normals, oriented, target, initial, config.max_correspondence);
  const double c = kTruncate * std::max(kMinSigma, robustSigma(final_match.matches));
  std::vector<std::uint8_t> used(source.size(), 0);
  for (const Match& x : final_match.matches) used[x.k] = 1;
  for (const Match& x : initial_match.matches) used[x.k] = 1;
  const auto used_count = static_cast<std::size_t>(std::count(used.begin(), used.end(), std::uint8_t{1}));
  result.cost_final = truncatedCost(final_match, used, used_count, c);
  result.cost_initial = truncatedCost(initial_match, used, used_count, c);
  const double n = static_cast<double>(source.size());
  const double fitness_final = static_cast<double>(final_match.within) / n;
  const bool improves = result.cost_final <= (1.0 - kMinImprovement) * result.cost_initial;
  // An ICP that keeps moving after max_iterations is drifting along a weak direction (noise on
  // a nearly symmetric overlap), not converging: its result is not trusted.
  if (result.settled && fitness_final >= config.min_fitness && improves) {
    result.converged = true;
    result.transform = t;
    result.fitness = fitness_final;
    result.rmse = inlierRmse(final_match, c);
  } else {
    result.fitness = static_cast<double>(initial_match.within) / n;
    result.rmse = inlierRmse(initial_match, c);
  }
  return result;
}

}  // namespace vantage::registration
