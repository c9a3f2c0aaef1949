vantage_test(test_robot
  SOURCES test_robot_model.cpp test_steering.cpp test_collision.cpp test_context.cpp test_continuous.cpp test_urdf_robustness.cpp test_vendor_urdf.cpp test_mesh_spheres_volume.cpp test_allowed_collisions.cpp test_conventions.cpp test_obstacles.cpp
  DEPS vantage::robot vantage::sim)
