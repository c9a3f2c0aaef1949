vantage_module(map
  SOURCES dense_grid.cpp environment_map.cpp octomap_output.cpp partial_model.cpp thin_parts.cpp
  PUBLIC_DEPS vantage::core octomap
  PRIVATE_DEPS TBB::tbb)
