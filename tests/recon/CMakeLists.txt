vantage_test(test_recon SOURCES test_reconstruction.cpp
  DEPS vantage::recon vantage::robot vantage::map nlohmann_json::nlohmann_json TBB::tbb)
