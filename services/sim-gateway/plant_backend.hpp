#pragma once
// The gateway's plant backend: the simulator of libs/sim behind GatewayNode. The command latched
// at the end of cycle k is applied over cycle k+1's period, integrated right after joint_state
// k+1 is out (while the estimator and controller work), so that nothing sits between the
// deadline and the publish. A failed plant step faults every drive until an operator reset.
// The plant is the project's model (sim::Plant) or MuJoCo (sim::MujocoPlant), --plant.

#include <memory>

#include "gateway_backend.hpp"
#include "gateway_config.hpp"
#include "pkm/model/mechanism.hpp"
#include "pkm/sim/plant_interface.hpp"

namespace pkm::svc {

/// Throws when gateway.initial is not a regular point of the configured branch, or when the
/// plant refuses the mechanism.
std::unique_ptr<GatewayBackend> makePlantBackend(const model::Mechanism& m,
                                                 const GatewayConfig& cfg,
                                                 sim::PlantKind kind = sim::PlantKind::kModel);

}  // namespace pkm::svc
