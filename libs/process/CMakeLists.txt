# pkm::process: child processes (fork + exec with PDEATHSIG, captured output, waits on a pidfd
# with timeouts, kill -9, exit status) and the supervisor of named children that `pkm launch`
# runs (ChildSet: process groups, prefixed output, signalfd). No DDS: what a killed Fast DDS
# participant leaves behind is libs/dds's business (dds::cleanAfterKill). Used by pkm, by
# libs/dds and by the tests and benches that start real processes.
add_library(pkm_process STATIC src/process.cpp src/child_set.cpp)
add_library(pkm::process ALIAS pkm_process)
target_include_directories(pkm_process PUBLIC include)
target_link_libraries(pkm_process PRIVATE pkm_warnings)
