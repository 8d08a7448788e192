#pragma once
// pkm-drive-emulator's core: three (one per actuated joint) emulated CiA 402 drives on one CAN
// port, driving the plant simulator (pkm::sim::Plant). The SYNC is the clock: at each SYNC the
// plant advances one period with the torques held since the previous SYNC (zero-order hold,
// the command of cycle k applied from cycle k + 1 as in the sim gateway), then every drive
// actuates its RPDO (controlword, target torque), and answers with its TPDO (statusword,
// position and torque actual). So real time or lock-step is the gateway's choice: the emulator
// steps exactly as fast as SYNCs arrive (without SYNC, see EmulatorOptions::free_run_after).
// Torque at each joint: operation enabled: the target torque (limited by 6072h); quick stop
// active: a brake -b theta_dot (limited by 6072h; with quick stop option 1..2 the drive
// switches off once the joint rests); otherwise zero.
// Sans-I/O like the nodes: frames in, frames out through a FrameSink, time as an argument.

#include <memory>
#include <vector>

#include <Eigen/Core>

#include "pkm/canopen/can_config.hpp"
#include "pkm/canopen/drive_node.hpp"
#include "pkm/model/mechanism.hpp"
#include "pkm/sim/plant.hpp"

namespace pkm::emu {

struct EmulatorOptions {
  double period = 1e-3;  ///< s per SYNC (the plant's step)
  int substeps = 4;
  Eigen::Vector2d initial{0.30, 0.0};
  double quick_stop_damping = 0.5;  ///< N m s / rad at the joint while quick stop is active
  double rest_velocity = 0.02;      ///< rad/s: a quick-stopped joint below it is at rest
  /// s without SYNC after which the plant free-runs (one period per period of the emulator's
  /// clock) while no drive follows a torque command: a quick stop brakes with no gateway; 0: off.
  double free_run_after = 0.05;
};

class DriveEmulator {
 public:
  /// Throws std::runtime_error when the initial point is not a regular point.
  DriveEmulator(const model::Mechanism& m, const canopen::CanBusConfig& can,
                const EmulatorOptions& o);

  void powerOn(std::int64_t now_ns, canopen::FrameSink& out);
  void onFrame(const canopen::Frame& f, std::int64_t now_ns, canopen::FrameSink& out);
  void poll(std::int64_t now_ns, canopen::FrameSink& out);

  int size() const { return static_cast<int>(nodes_.size()); }
  canopen::Cia402DriveNode& node(int k) { return *nodes_[static_cast<std::size_t>(k)]; }
  /// The drive of a CAN node id, -1 if none.
  int driveOfNode(int node_id) const;
  const sim::Plant& plant() const { return plant_; }
  const kin::ActuatorVector& appliedTorque() const { return tau_; }
  std::uint64_t syncs() const { return syncs_; }
  std::uint64_t malformedFrames() const { return malformed_; }
  /// The simulated mechanism cannot go on (a failed plant step, or injected): every drive
  /// faults (EMCY 6100h) and the plant stands still. Cleared once every drive left fault (the
  /// gateway's fault reset): the plant restarts at rest where it stood (or, if that point is not
  /// regular, at the initial point).
  bool plantFault() const { return plant_fault_; }
  void injectPlantFault(std::int64_t now_ns, canopen::FrameSink& out);
  std::uint64_t plantRecoveries() const { return plant_recoveries_; }

 private:
  void onSync(std::int64_t now_ns, canopen::FrameSink& out, std::uint8_t counter);
  void stepPlant(std::int64_t now_ns, canopen::FrameSink& out);
  void recoverPlant();
  /// Torque of every drive from its state, actual values, and (at SYNC) its TPDOs.
  void updateDrives(std::int64_t now_ns, canopen::FrameSink& out, bool send_tpdos);

  model::Mechanism m_;
  canopen::CanBusConfig can_;
  EmulatorOptions opt_;
  sim::Plant plant_;
  std::vector<std::unique_ptr<canopen::Cia402DriveNode>> nodes_;
  std::vector<int> joint_;  ///< ambient joint of each drive
  kin::ActuatorVector tau_;
  std::uint64_t syncs_ = 0, malformed_ = 0;
  bool plant_fault_ = false;
  std::int64_t last_sync_ns_ = 0, free_run_next_ns_ = -1;
  std::uint64_t plant_recoveries_ = 0;
};

}  // namespace pkm::emu
