vantage_test(test_view SOURCES test_view.cpp DEPS vantage::view)
