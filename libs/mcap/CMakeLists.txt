# MCAP (https://mcap.dev/spec) writer and reader, written against the specification: no DDS,
# no compression, the records pkm record / replay / plot need.
add_library(pkm_mcap src/crc32.cpp src/writer.cpp src/reader.cpp)
add_library(pkm::mcap ALIAS pkm_mcap)
target_include_directories(pkm_mcap PUBLIC include)
target_link_libraries(pkm_mcap PRIVATE pkm_warnings)
