#include "dds_fastdds_workaround.hpp"

#include "pkm/dds/topics.hpp"

namespace pkm::stack_client {

void prebuildDdsTypes() {
  dds::registerTypes();  // the one implementation, in libs/dds
}

}  // namespace pkm::stack_client
