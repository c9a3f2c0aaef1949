vantage_module(core
  SOURCES atomic_file.cpp config.cpp paths.cpp ply.cpp
  PUBLIC_DEPS Eigen3::Eigen
  PRIVATE_DEPS yaml-cpp nlohmann_json::nlohmann_json)
target_compile_definitions(vantage_core PRIVATE VANTAGE_DEFAULT_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
