# pkm::cmdline: the one command-line parser of pkm, the services and bench_stack: CLI11 (Debian
# libcli11-dev) with the house's help layout generated from the declared options (usage line,
# summary, prose, aligned and wrapped options with their environment variables) and its errors
# re-worded to one line each. No DDS, no pkm types.
add_library(pkm_cmdline STATIC src/cmdline.cpp)
add_library(pkm::cmdline ALIAS pkm_cmdline)
target_include_directories(pkm_cmdline PUBLIC include)
target_link_libraries(pkm_cmdline PUBLIC CLI11::CLI11 PRIVATE pkm_warnings)
