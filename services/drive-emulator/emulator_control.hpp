#pragma once
// Fault injection on command: one line of text per command, from the emulator's control socket
// (--control PATH, a unix datagram socket) or from a test in-process.
//   fault NODE CODE         drive fault with EMCY CODE (e.g. fault 2 0x2310)
//   emcy NODE CODE          an EMCY only, no state change
//   silent NODE on|off      the node neither sends nor receives (a cut cable)
//   heartbeat NODE on|off   the node's heartbeat stops / resumes (everything else goes on)
//   refuse-enable NODE on|off   the node ignores switch on / enable operation
//   fault-persists NODE on|off  a fault reset does not clear the fault
//   reboot NODE             the node resets (boot-up message, default configuration)
//   bus-off MS              (unix transport) bus-off for MS milliseconds, then restarted
//   error-passive           (unix transport) an error-passive error frame to every endpoint
//   garbage N               N frames of random identifiers, lengths and bytes (seeded), and on
//                           the unix transport N packets of wrong sizes
//   plant-fault             the simulated mechanism fails (as a failed plant step): every drive
//                           faults with EMCY 6100h; a fault reset of every drive clears it
//   status                  one line per drive: node, NMT state, CiA 402 state (and the plant)
// The reply is one line: "ok ..." or "error: ...".

#include <cstdint>
#include <random>
#include <string>

#include "drive_emulator.hpp"
#include "pkm/canopen/unix_can_transport.hpp"

namespace pkm::emu {

struct ControlContext {
  DriveEmulator* emulator = nullptr;
  canopen::UnixCanHub* hub = nullptr;  ///< null on SocketCAN
  canopen::FrameSink* out = nullptr;
  std::int64_t now_ns = 0;
  std::int64_t bus_off_until_ns = 0;  ///< set by bus-off; the loop ends it
  std::mt19937_64 rng{1};
};

std::string applyControlCommand(const std::string& line, ControlContext& c);

}  // namespace pkm::emu
