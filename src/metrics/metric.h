#pragma once
/// @file
/// Information metrics I(x) (paper, equations 2-9) behind one narrow interface, selectable by
/// name from an explicit registry. The expensive part, the ray trace, is shared (trace.h); a
/// metric only reads the resulting ViewStats.

#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "vantage/metrics/trace.h"

namespace vantage::metrics {

/// An information metric: a cheap function of one view's trace.
class InformationMetric {
 public:
  virtual ~InformationMetric() = default;
  /// Registry name, e.g. "fig".
  [[nodiscard]] virtual std::string_view name() const = 0;
  /// One line for users (CLI help, reports).
  [[nodiscard]] virtual std::string_view description() const = 0;
  /// I(x) of the view whose trace is `stats` (larger is better).
  [[nodiscard]] virtual double value(const ViewStats& stats) const = 0;
  /// What the trace must gather for value() (and for r(x), which needs only unique cells).
  [[nodiscard]] virtual TraceFields fields() const { return TraceFields::kPerRaySums; }
};

/// Frustum information gain, equation 3: entropy of the set of unknown cells touched, each once.
class Fig final : public InformationMetric {
 public:
  [[nodiscard]] std::string_view name() const override { return "fig"; }
  [[nodiscard]] std::string_view description() const override;
  [[nodiscard]] double value(const ViewStats& s) const override { return s.fig; }
  [[nodiscard]] TraceFields fields() const override { return TraceFields::kUniqueCells; }
};

/// Scan information gain (Kriegel et al.), equation 5: entropy of every cell of every ray.
class Sig final : public InformationMetric {
 public:
  [[nodiscard]] std::string_view name() const override { return "sig"; }
  [[nodiscard]] std::string_view description() const override;
  [[nodiscard]] double value(const ViewStats& s) const override { return s.ray_weight * s.sig; }
};

/// Visible unknown voxels, equations 6-7: unique touched unknown cells adjacent to free space.
class Vuv final : public InformationMetric {
 public:
  [[nodiscard]] std::string_view name() const override { return "vuv"; }
  [[nodiscard]] std::string_view description() const override;
  [[nodiscard]] double value(const ViewStats& s) const override { return static_cast<double>(s.vuv); }
  [[nodiscard]] TraceFields fields() const override { return TraceFields::kUniqueCells; }
};

/// Rear side voxels (Isler et al.), equations 8-9: rays whose hit has an unknown cell behind it.
class Rsv final : public InformationMetric {
 public:
  [[nodiscard]] std::string_view name() const override { return "rsv"; }
  [[nodiscard]] std::string_view description() const override;
  [[nodiscard]] double value(const ViewStats& s) const override {
    return s.ray_weight * static_cast<double>(s.rsv);
  }
  [[nodiscard]] TraceFields fields() const override { return TraceFields::kUniqueCells; }
};

/// Occlusion aware (Isler et al. 2016): visibility-weighted entropy of unknown cells per ray.
class OcclusionAware final : public InformationMetric {
 public:
  [[nodiscard]] std::string_view name() const override { return "occlusion_aware"; }
  [[nodiscard]] std::string_view description() const override;
  [[nodiscard]] double value(const ViewStats& s) const override { return s.ray_weight * s.occlusion_aware; }
};

/// Unobserved voxel (Isler et al. 2016): visibility-weighted count of unknown cells per ray.
class UnobservedVoxel final : public InformationMetric {
 public:
  [[nodiscard]] std::string_view name() const override { return "unobserved_voxel"; }
  [[nodiscard]] std::string_view description() const override;
  [[nodiscard]] double value(const ViewStats& s) const override { return s.ray_weight * s.unobserved_voxel; }
};

/// Makes a new metric (registerMetric()).
using MetricFactory = std::function<std::unique_ptr<InformationMetric>()>;

/// The metric registered under `name` (case-sensitive). Throws vantage::Error naming the bad
/// name and listing the valid ones. Thread safe.
std::unique_ptr<InformationMetric> makeMetric(std::string_view name);

/// Registered metric names, in registry order (the built-in ones first).
std::vector<std::string> metricNames();

/// Adds a metric under `name`, selectable from then on as utility.metric / --metric. Its value()
/// reads the ViewStats the trace fills for its fields(). Throws vantage::Error on an empty or
/// taken name. Thread safe.
void registerMetric(const std::string& name, MetricFactory factory);

}  // namespace vantage::metrics
