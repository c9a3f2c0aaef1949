vantage_module(recon
  SOURCES plan_job.cpp reconstruction.cpp run_writer.cpp scan_job.cpp state_check.cpp utility.cpp world.cpp
  PUBLIC_DEPS vantage::core vantage::map vantage::sensor vantage::sim vantage::eval vantage::robot
              vantage::metrics vantage::planning vantage::registration
  PRIVATE_DEPS nlohmann_json::nlohmann_json TBB::tbb)
