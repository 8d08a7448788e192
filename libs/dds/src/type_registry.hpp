#pragma once
#include <string>

#include <fastdds/dds/topic/TypeSupport.hpp>

#include "pkm/dds/participant.hpp"
#include "pkm/dds/topics.hpp"

namespace pkm::dds {
/// A TypeSupport (with TypeObject information) for a pkm message type name.
eprosima::fastdds::dds::TypeSupport makeTypeSupport(const std::string& name);
}  // namespace pkm::dds
