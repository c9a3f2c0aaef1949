# The command-line tool: each subcommand parses its arguments and calls the library.
add_executable(vantage main.cpp)
target_link_libraries(vantage PRIVATE vantage::recon vantage::experiment vantage::view CLI11::CLI11 vantage_warnings)
