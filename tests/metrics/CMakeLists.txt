vantage_test(test_metrics SOURCES test_view_rays.cpp test_trace.cpp test_metric.cpp test_trace_property.cpp
  DEPS vantage::metrics vantage::map vantage::sensor)
