find_package(Threads REQUIRED)
vantage_module(experiment
  SOURCES spec.cpp runner.cpp results.cpp stats.cpp csv.cpp report.cpp svg_plot.cpp slurm.cpp
    benchmark.cpp
  PUBLIC_DEPS vantage::core vantage::recon
  PRIVATE_DEPS yaml-cpp nlohmann_json::nlohmann_json Threads::Threads TBB::tbb ${CMAKE_DL_LIBS})
