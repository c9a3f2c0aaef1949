vantage_test(test_eval SOURCES test_coverage.cpp DEPS vantage::eval TBB::tbb)
