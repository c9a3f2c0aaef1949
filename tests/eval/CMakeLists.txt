vantage_test(test_eval SOURCES test_coverage.cpp test_observability.cpp test_surface_distance.cpp DEPS vantage::eval vantage::sim TBB::tbb)
