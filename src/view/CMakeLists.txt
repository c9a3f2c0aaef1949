# cpp-httplib from Debian (libcpp-httplib-dev): a header plus a shared library built with
# OpenSSL, zlib and brotli; pkg-config gives the matching compile definitions.
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
find_package(Threads REQUIRED)

vantage_module(view
  SOURCES view.cpp
  PUBLIC_DEPS vantage::core
  PRIVATE_DEPS PkgConfig::HTTPLIB Threads::Threads)
