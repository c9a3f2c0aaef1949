vantage_module(map
  SOURCES dense_grid.cpp octomap_output.cpp partial_model.cpp
  PUBLIC_DEPS vantage::core octomap
  PRIVATE_DEPS TBB::tbb)
