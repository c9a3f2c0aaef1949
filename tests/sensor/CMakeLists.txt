vantage_test(test_sensor SOURCES test_range_sensor.cpp test_scan.cpp DEPS vantage::sensor)
