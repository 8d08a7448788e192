#include "dds_fastdds_workaround.hpp"

#include "pkm/dds/topics.hpp"

namespace pkm::cli {

void prebuildDdsTypes() {
  dds::registerTypes();  // the one implementation, in libs/dds
}

}  // namespace pkm::cli
