vantage_test(test_recon SOURCES test_reconstruction.cpp test_pose_error.cpp test_resume.cpp
  DEPS vantage::recon vantage::robot vantage::map nlohmann_json::nlohmann_json TBB::tbb)
