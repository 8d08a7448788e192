#pragma once
#include <string>

#include <fastdds/dds/topic/TypeSupport.hpp>

#include "pkm/dds/participant.hpp"
#include "pkm/dds/topics.hpp"

namespace pkm::dds {
/// A TypeSupport for a pkm message type name (no type information in discovery, see
/// topics.cpp), registered under ros2TypeName(name) when ros2_names is set: same CDR.
eprosima::fastdds::dds::TypeSupport makeTypeSupport(const std::string& name, bool ros2_names);
}  // namespace pkm::dds
