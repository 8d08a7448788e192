#pragma once
// The gateway's CiA 402 backend: the drives on a CAN bus (SocketCAN, or the unix stand-in with
// the drive emulator) behind GatewayNode, with the same topics, profiles and safety rules as the
// plant. Each cycle it sends one RPDO per drive (controlword + target torque) and SYNC; the
// drives answer the SYNC with their TPDO (statusword, position, torque). The command computed
// from cycle k is sent before SYNC k + 1 and applied by the drives from then on. After
// watchdog_cycles without a valid command the drives are quick-stopped (605Ah = 6: they brake
// and stay in quick stop active, and resume on enable operation when commands come back). A
// drive fault, EMCY, missed heartbeat, missing TPDOs, a drive that refuses to enable, or a
// bus-off is published on drive_status and as DRIVE_FAULT in joint_state.drive_state; that
// drive gets no torque until an operator reset. At start-up the drives are found in any state
// and brought to switch on disabled (drive_network.hpp).

#include <memory>
#include <string>

#include "gateway_backend.hpp"
#include "gateway_config.hpp"
#include "pkm/canopen/can_config.hpp"
#include "pkm/model/mechanism.hpp"

namespace pkm::svc {

/// Configures the drive network and opens the transport (spec). Throws on configuration errors.
std::unique_ptr<GatewayBackend> makeDriveBackend(const model::Mechanism& m,
                                                 const GatewayConfig& cfg,
                                                 const canopen::CanBusConfig& can,
                                                 const std::string& transport_spec, bool lockstep);

}  // namespace pkm::svc
