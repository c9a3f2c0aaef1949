vantage_test(test_utility SOURCES test_utility.cpp DEPS vantage::recon TBB::tbb)
