vantage_bench(vantage_bench_planning SOURCES bench_planning.cpp DEPS vantage::planning vantage::robot)
target_include_directories(vantage_bench_planning PRIVATE ${PROJECT_SOURCE_DIR}/tests/planning)
