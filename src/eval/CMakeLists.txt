vantage_module(eval
  SOURCES coverage.cpp
  PUBLIC_DEPS vantage::core vantage::map
  PRIVATE_DEPS nanoflann::nanoflann TBB::tbb)
