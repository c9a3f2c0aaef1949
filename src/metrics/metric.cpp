#include "vantage/metrics/metric.h"

#include <array>

#include "vantage/core/error.h"

namespace vantage::metrics {

std::string_view Fig::description() const {
  return "frustum information gain (eq. 3): entropy of the set of unknown voxels touched by any ray, each once";
}
std::string_view Sig::description() const {
  return "scan information gain (eq. 5): entropy of every voxel each ray touches, summed over rays";
}
std::string_view Vuv::description() const {
  return "visible unknown voxels (eq. 6-7): unique touched unknown voxels adjacent to free space";
}
std::string_view Rsv::description() const {
  return "rear side voxels (eq. 8-9): rays whose occupied hit has an unknown voxel right behind it";
}
std::string_view OcclusionAware::description() const {
  return "occlusion aware (Isler et al. 2016): per ray, entropy of unknown voxels weighted by visibility";
}
std::string_view UnobservedVoxel::description() const {
  return "unobserved voxel (Isler et al. 2016): per ray, visibility-weighted count of unknown voxels";
}

namespace {

template <class M>
std::unique_ptr<InformationMetric> create() {
  return std::make_unique<M>();
}

struct Entry {
  std::string_view name;
  std::unique_ptr<InformationMetric> (*make)();
};

// The registry: a new metric is one class and one line here.
constexpr std::array kRegistry = {
    Entry{"fig", &create<Fig>},
    Entry{"sig", &create<Sig>},
    Entry{"vuv", &create<Vuv>},
    Entry{"rsv", &create<Rsv>},
    Entry{"occlusion_aware", &create<OcclusionAware>},
    Entry{"unobserved_voxel", &create<UnobservedVoxel>},
};

}  // namespace

std::unique_ptr<InformationMetric> makeMetric(std::string_view name) {
  for (const Entry& e : kRegistry) {
    if (e.name == name) return e.make();
  }
  std::string valid;
  for (const Entry& e : kRegistry) {
    if (!valid.empty()) valid += ", ";
    valid += e.name;
  }
  throw Error("unknown information metric '" + std::string(name) + "' (utility.metric); valid names: " + valid);
}

std::vector<std::string> metricNames() {
  std::vector<std::string> out;
  for (const Entry& e : kRegistry) out.emplace_back(e.name);
  return out;
}

}  // namespace vantage::metrics
