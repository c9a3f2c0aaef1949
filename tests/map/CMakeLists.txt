vantage_test(test_map SOURCES test_partial_model.cpp test_dense_grid.cpp test_octomap_output.cpp test_octree_files.cpp test_thin_parts.cpp test_environment_map.cpp DEPS vantage::map TBB::tbb)
