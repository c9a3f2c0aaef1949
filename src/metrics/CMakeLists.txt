# Information metrics: view ray sets, the shared per-view trace through map::DenseGrid
# (header-only use of map), and the metric registry. The trace is in three parts: trace.cpp
# (entry points, set-up, scalar walks), trace_reference.cpp (the plain walk), trace_avx512.cpp;
# near_range.cpp the rays a surface nearer than the sensor's minimum range blocks.
vantage_module(metrics
  SOURCES view_rays.cpp trace.cpp trace_reference.cpp trace_avx512.cpp near_range.cpp metric.cpp
  PUBLIC_DEPS vantage::core
  PRIVATE_DEPS vantage::sensor)
# The walks' set-up must give the same bits scalar and vectorised (and as metrics::detail::walkRay):
# no fused multiply-adds.
set_source_files_properties(trace.cpp trace_reference.cpp trace_avx512.cpp near_range.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
