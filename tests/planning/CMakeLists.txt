vantage_test(test_planning
  SOURCES test_nearest_neighbors.cpp test_planners.cpp
  DEPS vantage::planning TBB::tbb)
