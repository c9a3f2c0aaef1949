# Per-view metric evaluation on a realistic grid, against a paper-style OctoMap baseline
# (octomap is used here only, as the reference the dense snapshot replaces).
vantage_bench(vantage_bench_metrics SOURCES bench_metrics.cpp DEPS vantage::metrics vantage::map ${OCTOMAP_LIBRARIES})
target_include_directories(vantage_bench_metrics PRIVATE ${OCTOMAP_INCLUDE_DIRS} ${PROJECT_SOURCE_DIR}/tests/metrics)
