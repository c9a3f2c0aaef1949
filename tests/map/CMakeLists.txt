vantage_test(test_map SOURCES test_partial_model.cpp DEPS vantage::map TBB::tbb)
