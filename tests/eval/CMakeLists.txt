vantage_test(test_eval SOURCES test_coverage.cpp test_observability.cpp DEPS vantage::eval vantage::sim TBB::tbb)
