#pragma once
// The gateway's plant backend: the simulator of libs/sim behind GatewayNode. The command latched
// at the end of cycle k is applied over cycle k+1's period, integrated right after joint_state
// k+1 is out (while the estimator and controller work), so that nothing sits between the
// deadline and the publish. A failed plant step faults every drive until an operator reset.

#include <memory>

#include "gateway_backend.hpp"
#include "gateway_config.hpp"
#include "pkm/model/mechanism.hpp"

namespace pkm::svc {

/// Throws when gateway.initial is not a regular point of the configured branch.
std::unique_ptr<GatewayBackend> makePlantBackend(const model::Mechanism& m,
                                                 const GatewayConfig& cfg);

}  // namespace pkm::svc
