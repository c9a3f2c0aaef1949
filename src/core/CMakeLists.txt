vantage_module(core
  SOURCES atomic_file.cpp config.cpp ply.cpp
  PUBLIC_DEPS Eigen3::Eigen
  PRIVATE_DEPS yaml-cpp)
