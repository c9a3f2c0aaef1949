vantage_test(test_robot
  SOURCES test_robot_model.cpp test_steering.cpp test_collision.cpp test_context.cpp test_continuous.cpp test_urdf_robustness.cpp
  DEPS vantage::robot)
