# The planning benchmark of the experiment module as a standalone program (the CLI's
# `vantage bench` runs the same library entry).
add_executable(vantage_bench_experiment bench_experiment.cpp)
target_link_libraries(vantage_bench_experiment PRIVATE vantage::experiment vantage_warnings)
