#include "drive_emulator.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "pkm/canopen/cob_id.hpp"
#include "pkm/canopen/emcy.hpp"
#include "pkm/canopen/nmt.hpp"

namespace pkm::emu {

using canopen::Frame;
using canopen::FrameSink;

DriveEmulator::DriveEmulator(const model::Mechanism& m, const canopen::CanBusConfig& can,
                             const EmulatorOptions& o)
    : m_(m), can_(can), opt_(o) {
  sim::PlantOptions po;
  po.period = o.period;
  po.substeps = o.substeps;
  plant_.configure(m_, po);
  if (plant_.reset(o.initial, Eigen::Vector2d::Zero()) != kin::Status::kOk) {
    throw std::runtime_error("emulator: initial point (" + std::to_string(o.initial.x()) + ", " +
                             std::to_string(o.initial.y()) +
                             ") is not a regular point of the branch");
  }
  const auto& drives = can_.network.drives;
  if (drives.size() != m_.actuated.size())
    throw std::runtime_error("emulator: one CAN drive per actuated joint");
  for (const canopen::DriveConfig& d : drives) {
    auto node = std::make_unique<canopen::Cia402DriveNode>();
    canopen::DriveNodeOptions no;
    no.node_id = d.node_id;
    no.name = "pkm emulated servo drive " + d.name;
    no.rated_torque = d.scaling.rated_torque;
    node->configure(no);
    nodes_.push_back(std::move(node));
    joint_.push_back(d.joint);
  }
  tau_.setZero(static_cast<int>(drives.size()));
}

int DriveEmulator::driveOfNode(int node_id) const {
  for (std::size_t k = 0; k < nodes_.size(); ++k) {
    if (nodes_[k]->node() == node_id) return static_cast<int>(k);
  }
  return -1;
}

void DriveEmulator::powerOn(std::int64_t now_ns, FrameSink& out) {
  for (auto& n : nodes_) n->powerOn(now_ns, out);
  tau_.setZero();
}

void DriveEmulator::onFrame(const Frame& f, std::int64_t now_ns, FrameSink& out) {
  if (!f.error() && !f.remote() && !f.extended() && f.cobId() == canopen::kSyncCobId) {
    std::uint8_t counter = 0;
    if (canopen::decodeSync(f, counter) == canopen::DecodeStatus::kOk) {
      onSync(now_ns, out, counter);
    } else {
      ++malformed_;
      for (auto& n : nodes_) {
        if (n->nmtState() != canopen::NmtState::kStopped) n->sendEmcy(0x8240, out);  // SYNC length
      }
    }
    return;
  }
  for (auto& n : nodes_) n->onFrame(f, now_ns, out);
}

void DriveEmulator::onSync(std::int64_t now_ns, FrameSink& out, std::uint8_t counter) {
  ++syncs_;
  last_sync_ns_ = now_ns;
  free_run_next_ns_ = -1;
  // 1. The period that ends now, with the torques held since the last SYNC.
  stepPlant(now_ns, out);
  // 2. The RPDOs received before this SYNC take effect (a fault reset among them).
  for (auto& n : nodes_) n->sync(now_ns, out, counter);
  if (plant_fault_) recoverPlant();
  // 3. Torques for the next period, actual values, TPDOs.
  updateDrives(now_ns, out, true);
}

void DriveEmulator::stepPlant(std::int64_t now_ns, FrameSink& out) {
  if (plant_fault_) return;
  const kin::Status st = plant_.step(tau_);
  if (st != kin::Status::kOk) injectPlantFault(now_ns, out);
}

void DriveEmulator::injectPlantFault(std::int64_t now_ns, FrameSink& out) {
  plant_fault_ = true;  // the simulated mechanism cannot go on: every drive faults
  tau_.setZero();
  for (auto& n : nodes_) n->injectFault(0x6100, now_ns, out);
}

// The fault reset of every drive clears the plant's fault: at rest where it stood, else at the
// initial point (a failed step may have left no regular point to stand at).
void DriveEmulator::recoverPlant() {
  for (const auto& n : nodes_) {
    const canopen::Cia402State s = n->state();
    if (s == canopen::Cia402State::kFault || s == canopen::Cia402State::kFaultReactionActive)
      return;
  }
  const Eigen::Vector2d X = plant_.state().X;
  if (plant_.reset(X, Eigen::Vector2d::Zero()) != kin::Status::kOk &&
      plant_.reset(opt_.initial, Eigen::Vector2d::Zero()) != kin::Status::kOk) {
    return;  // cannot happen for the initial point (checked at construction)
  }
  plant_fault_ = false;
  tau_.setZero();
  ++plant_recoveries_;
}

void DriveEmulator::updateDrives(std::int64_t now_ns, FrameSink& out, bool send_tpdos) {
  const sim::PlantState& s = plant_.state();
  for (std::size_t k = 0; k < nodes_.size(); ++k) {
    canopen::Cia402DriveNode& n = *nodes_[k];
    const canopen::DriveConfig& d = can_.network.drives[k];
    const double qd = s.qd(joint_[k]);
    const double max_joint = std::fabs(d.scaling.jointTorque(n.maxTorque()));
    double tau = 0.0;
    if (plant_fault_) {
      tau = 0.0;
    } else if (n.followsCommand()) {
      tau = d.scaling.jointTorque(n.commandedTorque());
    } else if (n.quickStopActive()) {
      tau = std::clamp(-opt_.quick_stop_damping * qd, -max_joint, max_joint);
      if (std::fabs(qd) < opt_.rest_velocity) n.quickStopDone(now_ns, out);
    }
    tau_(static_cast<int>(k)) = tau;
    n.setActual(d.scaling.counts(s.q(joint_[k])),
                static_cast<std::int32_t>(std::nearbyint(d.scaling.countsPerSecond(qd))),
                d.scaling.permille(tau));
    if (send_tpdos) n.sendTpdos(out);
  }
}

void DriveEmulator::poll(std::int64_t now_ns, FrameSink& out) {
  bool any_follows = false, any_torque = false;
  for (std::size_t k = 0; k < nodes_.size(); ++k) {
    canopen::Cia402DriveNode& n = *nodes_[k];
    n.poll(now_ns, out);
  }
  if (plant_fault_) recoverPlant();
  for (std::size_t k = 0; k < nodes_.size(); ++k) {
    canopen::Cia402DriveNode& n = *nodes_[k];
    // A drive that left operation (fault, disable) between SYNCs stops its torque at once.
    if (!n.followsCommand() && !n.quickStopActive()) tau_(static_cast<int>(k)) = 0.0;
    any_follows = any_follows || n.followsCommand();
    any_torque = any_torque || tau_(static_cast<int>(k)) != 0.0;
  }
  // (a mechanism at rest with no torque stays so: nothing to integrate)
  const bool moving = any_torque || plant_.state().X_d.squaredNorm() > 0.0;
  // Without SYNC (no gateway, or one starting up) the mechanism still moves and the drives'
  // quick stop ramps still run: the plant free-runs on the emulator's clock, one period per
  // period, once no SYNC came for free_run_after and no drive follows a torque command (a
  // drive in operation enabled holds its torque; lock-step stays the gateway's clock then).
  const auto period_ns = static_cast<std::int64_t>(std::llround(opt_.period * 1e9));
  const auto quiet_ns = static_cast<std::int64_t>(std::llround(opt_.free_run_after * 1e9));
  if (opt_.free_run_after <= 0.0 || any_follows || !moving || plant_fault_ ||
      now_ns - last_sync_ns_ < quiet_ns) {
    free_run_next_ns_ = -1;
    return;
  }
  if (free_run_next_ns_ < 0) free_run_next_ns_ = now_ns;
  for (int i = 0; i < 100 && free_run_next_ns_ <= now_ns; ++i) {
    stepPlant(now_ns, out);
    updateDrives(now_ns, out, false);
    free_run_next_ns_ += period_ns;
  }
  if (free_run_next_ns_ <= now_ns) free_run_next_ns_ = now_ns + period_ns;  // far behind
}

}  // namespace pkm::emu
