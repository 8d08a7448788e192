# pkm::process: child processes (fork + exec with PDEATHSIG, captured output, waits on a pidfd
# with timeouts, kill -9, exit status) and the supervisor of named children that `pkm launch`
# runs (ChildSet: process groups, prefixed output, signalfd), and CPU affinity (cpus.hpp: CPU
# lists as taskset -c writes them). No DDS: what a killed Fast DDS participant leaves behind is
# libs/dds's business (dds::cleanAfterKill). Used by pkm, the services, by libs/dds and by the
# tests and benches that start real processes.
add_library(pkm_process STATIC src/process.cpp src/child_set.cpp src/cpus.cpp)
add_library(pkm::process ALIAS pkm_process)
target_include_directories(pkm_process PUBLIC include)
target_link_libraries(pkm_process PRIVATE pkm_warnings)
