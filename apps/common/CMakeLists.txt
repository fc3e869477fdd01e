# tarsus_cli_support: the header every program's command-line parser shares
# (include/tarsus/apps/cli_support.h): outcome type, CLI11 driver without I/O, checks.
add_library(tarsus_cli_support INTERFACE)
target_include_directories(tarsus_cli_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
# tarsus::core for tarsus/version.h (--version).
target_link_libraries(tarsus_cli_support INTERFACE CLI11::CLI11 tarsus::core)
