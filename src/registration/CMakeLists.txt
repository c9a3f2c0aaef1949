vantage_module(registration
  SOURCES object_cloud.cpp icp.cpp support_plane.cpp
  PUBLIC_DEPS vantage::core
  PRIVATE_DEPS nanoflann::nanoflann)
