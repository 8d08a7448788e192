# The one DDS layer: the only code that includes Fast DDS headers.
add_library(pkm_dds src/participant.cpp src/endpoint.cpp src/raw_endpoint.cpp src/topics.cpp
                    src/shm_cleanup.cpp src/security.cpp src/discovery.cpp
                    src/wakeup.cpp)
add_library(pkm::dds ALIAS pkm_dds)
target_include_directories(pkm_dds PUBLIC include)
find_package(OpenSSL REQUIRED)  # the DDS Security file checks (libssl-dev)
target_link_libraries(pkm_dds PUBLIC pkm::msgs PRIVATE pkm::process fastrtps OpenSSL::Crypto pkm_warnings)
target_compile_definitions(pkm_dds PRIVATE
    PKM_DEFAULT_PROFILES="${PROJECT_SOURCE_DIR}/deploy/dds/pkm-profiles.xml")

# pkm::dds_convert: the IDL samples to the stack's plain types (libs/stack) and back; the
# only code besides the nodes that knows the IDL types. No Fast DDS.
add_library(pkm_dds_convert src/convert.cpp)
add_library(pkm::dds_convert ALIAS pkm_dds_convert)
target_include_directories(pkm_dds_convert PUBLIC include)
target_link_libraries(pkm_dds_convert PUBLIC pkm::msgs pkm::service_cores PRIVATE pkm_warnings)
