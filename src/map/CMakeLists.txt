vantage_module(map
  SOURCES dense_grid.cpp partial_model.cpp
  PUBLIC_DEPS vantage::core
  PRIVATE_DEPS TBB::tbb)
# OctoMap stays inside the module; map/detail/octree_access.h users add the include path.
target_include_directories(vantage_map SYSTEM PUBLIC ${OCTOMAP_INCLUDE_DIRS})
target_link_libraries(vantage_map PUBLIC ${OCTOMAP_LIBRARIES})
