vantage_module(sensor
  SOURCES range_sensor.cpp scan.cpp
  PUBLIC_DEPS vantage::core)
