vantage_test(test_registration SOURCES test_registration.cpp DEPS vantage::registration)
