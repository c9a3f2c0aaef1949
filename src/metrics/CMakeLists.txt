# Information metrics: view ray sets, the shared per-view trace through map::DenseGrid
# (header-only use of map), and the metric registry.
vantage_module(metrics
  SOURCES view_rays.cpp trace.cpp metric.cpp
  PUBLIC_DEPS vantage::core)
