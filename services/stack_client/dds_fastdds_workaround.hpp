#pragma once
// Workaround for a crash in Fast DDS 2.9 (Debian 12's libfastrtps 2.9.1): every participant
// that discovers a remote endpoint carrying a complete TypeObject (libs/dds announces them,
// auto_fill_type_object) builds a DynamicType from it in TypeObjectFactory, on whichever
// discovery thread received it; now and then that segfaults in
// TypeObjectFactory::get_stored_type_identifier (cf. eProsima/Fast-DDS#2926). Building the
// pkm types' DynamicTypes once, on one thread, before the process creates its first
// participant avoids it: in a stress run of 5 processes restarting a sixth 300 times, 5
// crashes without, none with (see the report of the stack CLI). Harmless once Fast DDS or
// libs/dds no longer needs it.

namespace pkm::stack_client {

/// Idempotent; call before the first dds::Participant of the process.
void prebuildDdsTypes();

}  // namespace pkm::stack_client
