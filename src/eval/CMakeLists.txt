vantage_module(eval
  SOURCES coverage.cpp observability.cpp surface_distance.cpp
  PUBLIC_DEPS vantage::core vantage::map vantage::sim
  PRIVATE_DEPS nanoflann::nanoflann TBB::tbb)
