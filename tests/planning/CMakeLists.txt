vantage_test(test_planning
  SOURCES test_nearest_neighbors.cpp test_planners.cpp test_efficiency.cpp
  DEPS vantage::planning TBB::tbb)
