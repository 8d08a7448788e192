// The gateway's CANopen master against the drive emulator on an in-memory bus, virtual time:
// start-up from any state, the mapping configured by SDO, the cyclic traffic as measured on the
// bus, and every fault (silent heartbeat, EMCY, a drive that refuses to enable, bus-off,
// garbage and wrong lengths, an absent or wrong drive, a reboot, a gateway restart): each is
// detected, reported, and ends with the drive in a safe state.

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "allocation_counter.hpp"
#include "can_rig.hpp"
#include "emulator_control.hpp"
#include "pkm/canopen/bus_load.hpp"
#include "pkm/canopen/cob_id.hpp"
#include "pkm/canopen/emcy.hpp"

namespace pkm::canopen {
namespace {

using test::CanRig;
using S = Cia402State;
constexpr std::int64_t kMs = CanRig::kMs;

void expectAllUsable(CanRig& r) {
  for (int k = 0; k < r.net->size(); ++k) {
    EXPECT_TRUE(r.net->usable(k)) << "drive " << k << ": " << toString(r.net->report(k).health);
  }
}

TEST(DriveNetwork, BootsEveryDriveAndMapsThePdosBySdo) {
  CanRig r;
  r.boot();
  ASSERT_TRUE(r.net->booted());
  expectAllUsable(r);
  for (int k = 0; k < 3; ++k) {
    const ObjectDictionary& od = r.emulator->node(k).dictionary();
    const int node = k + 1;
    EXPECT_EQ(r.emulator->node(k).nmtState(), NmtState::kOperational);
    EXPECT_EQ(od.signedValue(0x6060, 0), 10);  // cyclic synchronous torque
    EXPECT_EQ(od.signedValue(0x605A, 0), 6);
    EXPECT_EQ(od.raw(0x6072, 0), 2000U);  // 5 N m / 2.5 N m = 2000 per mille
    EXPECT_EQ(od.raw(0x1017, 0), 50U);
    EXPECT_EQ(od.raw(0x1016, 1), (127U << 16) | 250U);
    EXPECT_EQ(od.raw(0x1006, 0), 1000U);
    EXPECT_EQ(od.raw(0x1400, 1), 0x200U + node);
    EXPECT_EQ(od.raw(0x1600, 0), 2U);
    EXPECT_EQ(od.raw(0x1600, 1), 0x60400010U);
    EXPECT_EQ(od.raw(0x1600, 2), 0x60710010U);
    EXPECT_EQ(od.raw(0x1800, 1), 0x40000180U + node);
    EXPECT_EQ(od.raw(0x1800, 2), 1U);
    EXPECT_EQ(od.raw(0x1A00, 0), 3U);
    EXPECT_EQ(od.raw(0x1A00, 1), 0x60410010U);
    EXPECT_EQ(od.raw(0x1A00, 2), 0x60640020U);
    EXPECT_EQ(od.raw(0x1A00, 3), 0x60770010U);
    for (int i = 1; i < 4; ++i) {  // every other PDO disabled (TPDO2 was on by default)
      EXPECT_NE(od.raw(static_cast<std::uint16_t>(0x1400 + i), 1) & 0x80000000U, 0U);
      EXPECT_NE(od.raw(static_cast<std::uint16_t>(0x1800 + i), 1) & 0x80000000U, 0U);
    }
    EXPECT_STREQ(r.net->report(k).device_name.data(),
                 ("pkm emulated servo drive theta" + std::to_string(node)).c_str());
  }
}

// velocity_pdo: 606Ch mapped in TPDO2 by SDO, decoded at the joint, and the cycle waits for it.
TEST(DriveNetwork, TheOptionalVelocityPdoCarriesTheDrivesVelocity) {
  CanRig r([](CanBusConfig& c) { c.network.velocity_pdo = true; });
  r.boot();
  ASSERT_TRUE(r.net->booted());
  expectAllUsable(r);
  for (int k = 0; k < 3; ++k) {
    const ObjectDictionary& od = r.emulator->node(k).dictionary();
    EXPECT_EQ(od.raw(0x1A01, 0), 1U);
    EXPECT_EQ(od.raw(0x1A01, 1), 0x606C0020U);
    EXPECT_EQ(od.raw(0x1801, 1), 0x40000280U + static_cast<unsigned>(k + 1));
  }
  const double tau[3] = {0.5, -0.4, 0.3};
  r.cycles(5, DriveTarget::kEnabled);
  r.cycles(200, DriveTarget::kEnabled, tau);
  r.bus.clearTrace();
  r.cycles(1, DriveTarget::kEnabled, tau);
  EXPECT_EQ(r.bus.trace().size(), 10U) << "SYNC + 3 RPDO + 3 TPDO1 + 3 TPDO2";
  const auto& st = r.emulator->plant().state();
  double moving = 0.0;
  for (int k = 0; k < 3; ++k) {
    const DriveFeedback& fb = r.net->feedback(k);
    ASSERT_TRUE(fb.velocity_fresh) << "drive " << k;
    const int joint = r.m.actuated[static_cast<std::size_t>(k)];
    // 606Ch carries whole increments per second: the joint velocity within one of them.
    const double one_count =
        std::fabs(r.can.network.drives[static_cast<std::size_t>(k)].scaling.jointVelocity(1.0));
    EXPECT_NEAR(fb.velocity, st.qd(joint), one_count + 1e-12) << "drive " << k;
    moving = std::max(moving, std::fabs(fb.velocity));
  }
  EXPECT_GT(moving, 0.1) << "the test must see the joints move";
}

TEST(DriveNetwork, CyclicTrafficOnTheBusIsSevenFramesAndNoSdo) {
  CanRig r;
  r.boot();
  r.cycles(5, DriveTarget::kEnabled);
  r.bus.clearTrace();
  const int n = 200;
  r.cycles(n, DriveTarget::kEnabled);
  int sync = 0, rpdo = 0, tpdo = 0, sdo = 0, heartbeat = 0, other = 0;
  long long cyclic_bits = 0;
  for (const Frame& f : r.bus.trace()) {
    const CobIdClass c = classifyCobId(f.cobId());
    switch (c.function) {
      case FunctionCode::kSync:
        ++sync;
        break;
      case FunctionCode::kRpdo:
        ++rpdo;
        EXPECT_EQ(f.len, 4);
        break;
      case FunctionCode::kTpdo:
        ++tpdo;
        EXPECT_EQ(f.len, 8);
        EXPECT_EQ(c.pdo_number, 1);
        break;
      case FunctionCode::kSdoRx:
      case FunctionCode::kSdoTx:
        ++sdo;
        break;
      case FunctionCode::kHeartbeat:
        ++heartbeat;
        break;
      default:
        ++other;
        break;
    }
    if (c.function == FunctionCode::kSync || c.function == FunctionCode::kRpdo ||
        c.function == FunctionCode::kTpdo) {
      cyclic_bits += stuffedFrameBits(f);
    }
  }
  EXPECT_EQ(sync, n);
  EXPECT_EQ(rpdo, 3 * n);
  EXPECT_EQ(tpdo, 3 * n);
  EXPECT_EQ(sdo, 0);
  EXPECT_EQ(other, 0);
  // Heartbeats: 3 drives + the master every 50 ms over 200 ms.
  EXPECT_GE(heartbeat, 4 * 3);
  EXPECT_LE(heartbeat, 4 * 5);
  // The bits the frames occupied (with their actual stuff bits) stay within the budget.
  const BusLoadBudget b = busLoadBudget(r.can.network, 1e6);
  EXPECT_LE(static_cast<double>(cyclic_bits) / n, b.bits_per_cycle);
  EXPECT_GT(static_cast<double>(cyclic_bits) / n,
            47 * 7 + 8 * (3 * 4 + 3 * 8));  // no stuffing at all
}

TEST(DriveNetwork, EnablesInThreeCyclesAndAppliesTheTorqueFromTheNextSync) {
  CanRig r;
  r.boot();
  r.cycles(1, DriveTarget::kDisabled);  // the gateway's cycle 0: the first statuswords
  r.cycles(1, DriveTarget::kEnabled);
  EXPECT_EQ(r.driveState(0), S::kReadyToSwitchOn);
  r.cycles(1, DriveTarget::kEnabled);
  EXPECT_EQ(r.driveState(0), S::kSwitchedOn);
  r.cycles(1, DriveTarget::kEnabled);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(r.driveState(k), S::kOperationEnabled);
  r.cycles(1, DriveTarget::kEnabled);  // the statusword of OE is back at the master
  EXPECT_EQ(r.net->report(0).state, S::kOperationEnabled);
  const double tau[3] = {0.4, -0.25, 0.1};
  r.setTargets(DriveTarget::kEnabled);
  r.cycle(tau);
  // Sent before this SYNC, applied from it on (2.5 mN m per mille): 0.4 N m = 160 per mille.
  EXPECT_NEAR(r.emulator->appliedTorque()(0), 0.4, 1e-12);
  EXPECT_NEAR(r.emulator->appliedTorque()(1), -0.25, 1e-12);
  EXPECT_NEAR(r.net->feedback(0).torque, 0.4, 1e-12);  // 6077h in the TPDO of the same SYNC
  EXPECT_EQ(r.net->feedback(0).torque_permille, 160);
  // Position feedback is the plant's joint angle to one count (2 pi / 20000).
  for (int i = 0; i < 50; ++i) {
    r.setTargets(DriveTarget::kEnabled);
    r.cycle(tau);
  }
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(r.net->feedback(k).position, r.emulator->plant().state().q(k),
                2 * std::numbers::pi / 20000 / 2 + 1e-12);
  }
  EXPECT_GT(std::fabs(r.emulator->plant().state().qd(0)), 0.0);  // it moves
  // Torques above the joint's limit never reach the drive.
  const double hostile[3] = {50.0, -50.0, 0.0};
  r.setTargets(DriveTarget::kEnabled);
  r.cycle(hostile);
  EXPECT_NEAR(r.emulator->appliedTorque()(0), 5.0, 1e-12);
  EXPECT_NEAR(r.emulator->appliedTorque()(1), -5.0, 1e-12);
}

TEST(DriveNetwork, QuickStopBrakesAndStaysThenResumes) {
  CanRig r;
  r.boot();
  const double tau[3] = {0.5, 0.5, 0.5};
  r.cycles(60, DriveTarget::kEnabled, tau);
  ASSERT_GT(std::fabs(r.emulator->plant().state().qd(0)), 0.1);
  r.cycles(1, DriveTarget::kQuickStop, tau);
  EXPECT_EQ(r.driveState(0), S::kQuickStopActive);
  // Braking: the applied torque opposes the motion, whatever the command.
  const double v = r.emulator->plant().state().qd(0);
  EXPECT_LT(r.emulator->appliedTorque()(0) * v, 0.0);
  r.cycles(500, DriveTarget::kQuickStop, tau);
  EXPECT_EQ(r.driveState(0), S::kQuickStopActive);  // option 6: stays
  EXPECT_LT(std::fabs(r.emulator->plant().state().qd(0)), std::fabs(v));
  r.cycles(2, DriveTarget::kEnabled, tau);
  EXPECT_EQ(r.driveState(0), S::kOperationEnabled);  // T16
  expectAllUsable(r);
}

TEST(DriveNetwork, SilentHeartbeatIsAFault) {
  CanRig r;
  r.boot();
  r.cycles(10, DriveTarget::kEnabled);
  r.emulator->node(1).setHeartbeatMuted(true);
  int detected_at = -1;
  for (int i = 0; i < 400 && detected_at < 0; ++i) {
    r.cycles(1, DriveTarget::kEnabled);
    if (!r.net->usable(1)) detected_at = i;
  }
  ASSERT_GE(detected_at, 0);
  EXPECT_GE(detected_at, 190);  // 250 ms timeout, last heartbeat up to 50 ms before muting
  EXPECT_EQ(r.net->report(1).health, DriveHealth::kHeartbeatLost);
  EXPECT_EQ(r.net->report(1).fault_code, (2U << 16) | 0x8130U);
  EXPECT_TRUE(r.net->usable(0));
  EXPECT_TRUE(r.net->usable(2));
  r.cycles(3, DriveTarget::kEnabled);
  EXPECT_EQ(r.driveState(1), S::kSwitchOnDisabled);  // the faulted drive is disabled
  EXPECT_EQ(r.driveState(0), S::kOperationEnabled);
  // Back: a reset clears it once heartbeats flow again.
  r.emulator->node(1).setHeartbeatMuted(false);
  r.idle(60 * kMs);
  r.net->reset(r.t, r.master_out);
  r.cycles(5, DriveTarget::kEnabled);
  expectAllUsable(r);
  EXPECT_EQ(r.driveState(1), S::kOperationEnabled);
}

TEST(DriveNetwork, CutCableIsDetectedByMissingTpdosAndTheDriveStopsItself) {
  CanRig r;
  r.boot();
  const double tau[3] = {0.2, 0.2, 0.2};
  r.cycles(10, DriveTarget::kEnabled, tau);
  r.emulator->node(2).setSilent(true);
  r.cycles(2, DriveTarget::kEnabled, tau);
  EXPECT_TRUE(r.net->usable(2));
  r.cycles(1, DriveTarget::kEnabled, tau);
  EXPECT_EQ(r.net->report(2).health, DriveHealth::kPdoMissing);  // 3 cycles without TPDO
  EXPECT_EQ(r.net->report(2).fault_code & 0xFFFFU, 0x8250U);
  EXPECT_TRUE(r.net->cycleComplete());  // a dead drive does not hold up the cycle
  // The drive, cut off from the master's heartbeat, faults by itself after 250 ms.
  r.cycles(300, DriveTarget::kEnabled, tau);
  EXPECT_EQ(r.driveState(2), S::kFault);
  EXPECT_EQ(r.emulator->node(2).dictionary().raw(0x603F, 0), 0x8130U);
  EXPECT_EQ(r.emulator->appliedTorque()(2), 0.0);
}

TEST(DriveNetwork, EmcyIsAReadableFaultUntilReset) {
  CanRig r;
  r.boot();
  const double tau[3] = {0.3, 0.3, 0.3};
  r.cycles(10, DriveTarget::kEnabled, tau);
  r.emulator->node(0).injectFault(emcy_code::kContinuousOverCurrent, r.t, r.emu_out);
  r.pump();
  EXPECT_EQ(r.net->report(0).health, DriveHealth::kFault);
  EXPECT_EQ(r.net->report(0).fault_code, (1U << 16) | 0x2310U);
  EXPECT_EQ(r.net->report(0).last_emcy.code, 0x2310);
  EXPECT_STREQ(describeEmcy(static_cast<std::uint16_t>(r.net->report(0).fault_code)),
               "continuous over-current");
  r.cycles(3, DriveTarget::kEnabled, tau);
  EXPECT_EQ(r.driveState(0), S::kFault);
  EXPECT_EQ(r.emulator->appliedTorque()(0), 0.0);
  EXPECT_EQ(r.driveState(1), S::kOperationEnabled);  // the others go on (degraded mode)
  // The fault persists: a reset does not clear it, and it is still reported.
  r.emulator->node(0).setFaultPersists(true);
  r.net->reset(r.t, r.master_out);
  r.cycles(5, DriveTarget::kEnabled, tau);
  EXPECT_EQ(r.driveState(0), S::kFault);
  EXPECT_FALSE(r.net->usable(0));
  // Cause gone: reset -> fault reset edge -> switch on disabled -> enabled again.
  r.emulator->node(0).setFaultPersists(false);
  r.net->reset(r.t, r.master_out);
  r.cycles(6, DriveTarget::kEnabled, tau);
  EXPECT_EQ(r.driveState(0), S::kOperationEnabled);
  expectAllUsable(r);
}

TEST(DriveNetwork, EmcyWithoutAFaultStateIsStillReported) {
  CanRig r;
  r.boot();
  r.cycles(10, DriveTarget::kEnabled);
  r.emulator->node(2).sendEmcy(0x4310, r.emu_out);  // excess temperature, drive
  r.pump();
  r.cycles(3, DriveTarget::kEnabled);
  EXPECT_EQ(r.net->report(2).health, DriveHealth::kFault);
  EXPECT_EQ(r.driveState(2), S::kSwitchOnDisabled);  // taken out of operation by the master
  r.net->reset(r.t, r.master_out);
  r.cycles(5, DriveTarget::kEnabled);
  expectAllUsable(r);
}

TEST(DriveNetwork, DriveThatRefusesToEnableTimesOut) {
  CanRig r;
  r.boot();
  r.emulator->node(2).setRefuseEnable(true);
  int cycles = 0;
  while (r.net->usable(2) && cycles < 2000) {
    r.cycles(1, DriveTarget::kEnabled);
    ++cycles;
  }
  EXPECT_EQ(r.net->report(2).health, DriveHealth::kRefused);
  EXPECT_GE(cycles, 500);  // the 500 ms transition timeout, not earlier
  EXPECT_LE(cycles, 510);
  r.cycles(3, DriveTarget::kEnabled);
  EXPECT_EQ(r.driveState(2), S::kSwitchOnDisabled);
  EXPECT_EQ(r.driveState(0), S::kOperationEnabled);
  r.emulator->node(2).setRefuseEnable(false);
  r.net->reset(r.t, r.master_out);
  r.cycles(5, DriveTarget::kEnabled);
  expectAllUsable(r);
}

TEST(DriveNetwork, BusOffFaultsEveryDriveAndTheDrivesStopThemselves) {
  CanRig r;
  r.boot();
  const double tau[3] = {0.2, 0.2, 0.2};
  r.cycles(10, DriveTarget::kEnabled, tau);
  BusErrorInfo off;
  off.classes = can_error::kBusOff;
  r.bus.inject(encodeBusError(off));
  r.emu_ep->setDetached(true);  // nothing passes while the controller is off the bus
  r.pump();
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(r.net->report(k).health, DriveHealth::kBusOff);
    EXPECT_EQ(r.net->report(k).fault_code, (5U << 16) | 0x8140U);
  }
  EXPECT_EQ(r.net->busState(), BusState::kBusOff);
  r.cycles(400, DriveTarget::kEnabled, tau);
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(r.driveState(k), S::kFault) << k;  // no master heartbeat for 250 ms
    EXPECT_EQ(r.emulator->appliedTorque()(k), 0.0);
  }
  BusErrorInfo restarted;
  restarted.classes = can_error::kRestarted;
  r.emu_ep->setDetached(false);
  r.bus.inject(encodeBusError(restarted));
  r.pump();
  EXPECT_EQ(r.net->busState(), BusState::kErrorActive);
  EXPECT_FALSE(r.net->usable(0));  // latched until the operator resets
  r.net->reset(r.t, r.master_out);
  r.cycles(8, DriveTarget::kEnabled, tau);
  expectAllUsable(r);
  EXPECT_EQ(r.driveState(0), S::kOperationEnabled);
}

TEST(DriveNetwork, ErrorPassiveIsReportedWithoutStoppingTheDrives) {
  CanRig r;
  r.boot();
  BusErrorInfo passive;
  passive.classes = can_error::kController;
  passive.controller = can_error::kTxPassive;
  r.bus.inject(encodeBusError(passive));
  r.pump();
  EXPECT_EQ(r.net->busState(), BusState::kErrorPassive);
  NetworkEvent e;
  bool reported = false;
  while (r.net->nextEvent(e))
    reported = reported || (e.kind == NetworkEvent::kBusState && e.value == 2);
  EXPECT_TRUE(reported);
  r.cycles(5, DriveTarget::kEnabled);
  expectAllUsable(r);
}

TEST(DriveNetwork, WrongLengthTpdosAreRejectedAndCounted) {
  CanRig r;
  r.boot();
  r.cycles(5, DriveTarget::kEnabled);
  r.emulator->node(0).setSilent(true);
  for (int i = 0; i < 4; ++i) {
    r.bus.inject(makeFrame(0x181, {0x27, 0x02, 0, 0, 0, 0, 0}));  // 7 bytes instead of 8
    r.cycles(1, DriveTarget::kEnabled);
  }
  EXPECT_EQ(r.net->report(0).health, DriveHealth::kPdoMissing);
  EXPECT_EQ(r.net->report(0).malformed_pdos, 4U);
  EXPECT_EQ(r.net->report(0).fault_code & 0xFFFFU, 0x8210U);  // length error, not a timeout
}

TEST(DriveNetwork, GarbageFramesEndSafely) {
  CanRig r;
  r.boot();
  const double tau[3] = {0.2, -0.2, 0.1};
  r.cycles(10, DriveTarget::kEnabled, tau);
  std::mt19937 rng(2024);
  for (int i = 0; i < 300; ++i) {
    for (int g = 0; g < 5; ++g) {
      Frame f;
      f.id = rng() & 0x7FFU;
      if (rng() % 16 == 0)
        f.id |= kRtrFlag;  // (error frames come from the local controller, not the wire)
      f.len = static_cast<std::uint8_t>(rng() % 9);
      for (auto& b : f.data) b = static_cast<std::uint8_t>(rng());
      r.bus.inject(f);
    }
    r.cycles(1, DriveTarget::kEnabled, tau);
  }
  EXPECT_GT(r.net->unknownFrames(), 0U);
  r.cycles(20, DriveTarget::kEnabled, tau);
  // Whatever the garbage did, a drive the master does not trust is not driving torque.
  for (int k = 0; k < 3; ++k) {
    if (!r.net->usable(k)) {
      EXPECT_NE(r.driveState(k), S::kOperationEnabled)
          << k << " " << toString(r.net->report(k).health);
      EXPECT_EQ(r.emulator->appliedTorque()(k), 0.0) << k;
    }
  }
  // And the operator can bring everything back.
  r.idle(100 * kMs);
  r.net->reset(r.t, r.master_out);
  for (int i = 0; i < 3000 && !(r.net->usable(0) && r.net->usable(1) && r.net->usable(2)); ++i) {
    r.cycles(1, DriveTarget::kEnabled, tau);
    if (i % 500 == 499) r.net->reset(r.t, r.master_out);
  }
  expectAllUsable(r);
}

TEST(DriveNetwork, RandomErrorFramesAreDecodedIntoADefinedBusState) {
  CanRig r;
  r.boot();
  std::mt19937 rng(99);
  for (int i = 0; i < 2000; ++i) {
    Frame f;
    f.id = kErrFlag | (rng() & 0x3FFU);
    f.len = static_cast<std::uint8_t>(rng() % 9);
    for (auto& b : f.data) b = static_cast<std::uint8_t>(rng());
    r.net->onFrame(f, r.t, r.master_out);
    const BusState s = r.net->busState();
    EXPECT_TRUE(s == BusState::kErrorActive || s == BusState::kErrorWarning ||
                s == BusState::kErrorPassive || s == BusState::kBusOff);
  }
  BusErrorInfo restarted;
  restarted.classes = can_error::kRestarted;
  r.net->onFrame(encodeBusError(restarted), r.t, r.master_out);
  EXPECT_EQ(r.net->busState(), BusState::kErrorActive);
}

TEST(DriveNetwork, AbsentDriveFailsItsStartUpAndTheOthersRun) {
  CanRig r;
  r.emulator->node(2).setSilent(true);
  r.boot();
  ASSERT_TRUE(r.net->booted());
  EXPECT_EQ(r.net->report(2).health, DriveHealth::kConfigFailed);
  EXPECT_EQ(r.net->report(2).sdo_abort, 0x05040000U);  // SDO timeout
  EXPECT_EQ(r.net->report(2).sdo_index, 0x1000);       // at the very first question
  EXPECT_TRUE(r.net->usable(0));
  r.cycles(5, DriveTarget::kEnabled);
  EXPECT_EQ(r.driveState(0), S::kOperationEnabled);
  EXPECT_TRUE(r.net->cycleComplete());
}

TEST(DriveNetwork, WrongDriveIsRefusedAtStartUp) {
  // The config says 3 N m rated torque; the drive says 2500 mN m.
  CanRig r([](CanBusConfig& c) { c.network.drives[1].scaling.rated_torque = 3.0; });
  r.boot();
  EXPECT_EQ(r.net->report(1).health, DriveHealth::kConfigFailed);
  EXPECT_EQ(r.net->report(1).sdo_index, 0x6076);
  EXPECT_EQ(r.net->report(1).check_value, 2500U);
  EXPECT_EQ(r.emulator->node(1).nmtState(), NmtState::kPreOperational);  // never started
}

TEST(DriveNetwork, RebootedDriveIsReconfiguredAfterReset) {
  CanRig r;
  r.boot();
  r.cycles(10, DriveTarget::kEnabled);
  r.emulator->node(0).powerOn(r.t, r.emu_out);  // power glitch: boot-up, default mapping
  r.pump();
  EXPECT_EQ(r.net->report(0).health, DriveHealth::kRebooted);
  r.cycles(5, DriveTarget::kEnabled);
  EXPECT_EQ(r.driveState(0), S::kSwitchOnDisabled);
  r.net->reset(r.t, r.master_out);  // start-up script again, SDO beside the cyclic traffic
  for (int i = 0; i < 2000 && !r.net->usable(0); ++i) r.cycles(1, DriveTarget::kEnabled);
  r.cycles(5, DriveTarget::kEnabled);
  expectAllUsable(r);
  EXPECT_EQ(r.driveState(0), S::kOperationEnabled);
  EXPECT_EQ(r.emulator->node(0).dictionary().raw(0x1A00, 0), 3U);
}

// A boot-up frame from a drive that did not reboot (garbage, a confused node) must not leave it
// enabled with its last torque: the gateway keeps sending it "disable voltage" and zero torque.
TEST(DriveNetwork, ASpuriousBootUpFrameDisablesTheDriveItNames) {
  CanRig r;
  r.boot();
  const double tau[3] = {0.4, 0.4, 0.4};
  r.cycles(20, DriveTarget::kEnabled, tau);
  ASSERT_EQ(r.driveState(0), S::kOperationEnabled);
  ASSERT_NE(r.emulator->node(0).dictionary().signedValue(0x6071, 0), 0);
  r.net->onFrame(encodeHeartbeat(1, NmtState::kBootUp), r.t, r.master_out);  // master only
  EXPECT_EQ(r.net->report(0).health, DriveHealth::kRebooted);
  r.cycles(3, DriveTarget::kEnabled, tau);
  EXPECT_EQ(r.emulator->node(0).nmtState(), NmtState::kOperational) << "it never rebooted";
  EXPECT_EQ(r.driveState(0), S::kSwitchOnDisabled);
  EXPECT_EQ(r.emulator->node(0).dictionary().signedValue(0x6071, 0), 0);
  EXPECT_EQ(r.driveState(1), S::kOperationEnabled) << "the others run on";
}

// 6007h: the gateway makes every drive fault by itself when it loses the gateway, whatever the
// drive's own default (often 0, no action).
TEST(DriveNetwork, DrivesFaultByThemselvesWhenTheGatewayGoesSilent) {
  CanRig r;
  for (int k = 0; k < 3; ++k) r.emulator->node(k).dictionary().setSigned(0x6007, 0, 0);
  r.boot();
  for (int k = 0; k < 3; ++k) EXPECT_EQ(r.emulator->node(k).dictionary().signedValue(0x6007, 0), 1);
  const double tau[3] = {0.4, 0.4, 0.4};
  r.cycles(20, DriveTarget::kEnabled, tau);
  ASSERT_EQ(r.driveState(0), S::kOperationEnabled);
  r.master_alive = false;  // the gateway hangs: no SYNC, no RPDO, no heartbeat
  r.idle(400 * kMs);       // beyond the 250 ms consumer time
  for (int k = 0; k < 3; ++k) EXPECT_EQ(r.driveState(k), S::kFault) << "drive " << k;
}

TEST(DriveNetwork, GatewayRestartFindsDrivesInAnyStateAndMakesThemSafe) {
  for (const std::int64_t outage_ms : {5, 400}) {
    CanRig r;
    r.boot();
    const double tau[3] = {0.3, 0.3, 0.3};
    r.cycles(20, DriveTarget::kEnabled, tau);
    ASSERT_EQ(r.driveState(0), S::kOperationEnabled);
    // Drives in different states when the gateway dies: enabled, quick stop, stopped (NMT).
    r.net->setTarget(1, DriveTarget::kQuickStop, r.t);
    r.cycle(tau);
    ASSERT_EQ(r.driveState(1), S::kQuickStopActive);
    r.master_alive = false;
    r.emulator->node(2).onFrame(encodeNmt(NmtCommand::kStop, 3), r.t, r.emu_out);
    r.idle(outage_ms * kMs);
    // A new gateway.
    r.newMaster();
    r.master_alive = true;
    r.boot();
    ASSERT_TRUE(r.net->booted());
    r.cycles(3, DriveTarget::kDisabled);
    for (int k = 0; k < 3; ++k) {
      const S s = r.driveState(k);
      EXPECT_TRUE(s == S::kSwitchOnDisabled || s == S::kFault)
          << outage_ms << " ms, drive " << k << ": " << toString(s);
      EXPECT_EQ(r.emulator->appliedTorque()(k), 0.0);
      EXPECT_EQ(r.emulator->node(k).nmtState(), NmtState::kOperational);
      // A drive found in fault is reported as such.
      EXPECT_EQ(r.net->usable(k), s != S::kFault) << outage_ms << " ms, drive " << k;
    }
    if (outage_ms > 250) {
      for (int k = 0; k < 2; ++k)
        EXPECT_EQ(r.driveState(k), S::kFault) << "the drives saw the gateway go";
    }
    r.net->reset(r.t, r.master_out);
    r.cycles(8, DriveTarget::kEnabled, tau);
    expectAllUsable(r);
    for (int k = 0; k < 3; ++k) EXPECT_EQ(r.driveState(k), S::kOperationEnabled);
  }
}

// Start-up on a moving axis: the gateway restarts while the mechanism moves and the drives stay
// powered (6007h 0: no reaction to the NMT pre-operational of the new gateway, found in
// operation enabled; 6007h 3: quick stop by itself, found in quick stop active). The new gateway
// quick-stops them and disables them only once they rest (6041h / 606Ch), not one SDO round
// trip after the quick stop; the emulator's quick stop brakes without SYNC (free-run).
TEST(DriveNetwork, ARestartedGatewayLetsAMovingAxisComeToRestBeforeDisableVoltage) {
  for (const int abort_option : {0, 3}) {
    CanRig r;
    r.boot();
    const double tau[3] = {0.5, -0.5, 0.5};
    r.cycles(60, DriveTarget::kEnabled, tau);
    ASSERT_EQ(r.driveState(0), S::kOperationEnabled);
    ASSERT_FALSE(r.emulator->plantFault());
    for (int k = 0; k < 3; ++k) {
      r.emulator->node(k).dictionary().setSigned(0x6007, 0, abort_option);
    }
    const int j0 = r.m.actuated[0];
    const double v_start = std::fabs(r.emulator->plant().state().qd(j0));
    ASSERT_GT(v_start, 0.2) << "the axis must move for this test to mean anything";
    r.master_alive = false;
    r.idle(5 * kMs);
    r.newMaster();
    r.master_alive = true;
    r.net->start(r.t, r.master_out);
    r.pump();
    std::int64_t t_qs = -1, t_off = -1;
    double v_qs = 0.0, v_off = -1.0;
    for (int i = 0; i < 10000 && !r.net->booted(); ++i) {
      r.idle(kMs);
      const S s = r.driveState(0);
      const double v = std::fabs(r.emulator->plant().state().qd(j0));
      if (s == S::kQuickStopActive && t_qs < 0) {
        t_qs = r.t;
        v_qs = v;
      }
      if (s == S::kSwitchOnDisabled && t_off < 0) {
        t_off = r.t;
        v_off = v;
      }
    }
    ASSERT_TRUE(r.net->booted());
    EXPECT_EQ(r.net->report(0).initial_statusword & 0x6F,
              abort_option == 0 ? 0x27 : 0x07);  // operation enabled / quick stop active
    ASSERT_GE(t_qs, 0) << "6007h " << abort_option;
    ASSERT_GT(t_off, t_qs) << "6007h " << abort_option;
    EXPECT_GT(v_qs, 0.1) << "quick-stopped while moving";
    EXPECT_LE(v_off, 2.0 * r.can.network.rest_velocity)
        << "disable voltage at " << v_off << " rad/s, " << (t_off - t_qs) / kMs
        << " ms after the quick stop (6007h " << abort_option << ")";
    EXPECT_LT(t_off - t_qs, r.can.network.rest_timeout_ns);
    expectAllUsable(r);
    for (int k = 0; k < 3; ++k) EXPECT_EQ(r.driveState(k), S::kSwitchOnDisabled) << k;
  }
}

// The wait is bounded: an axis still moving at rest_timeout is not switched off (it goes on
// braking in quick stop active); its start-up fails at 606Ch with 08000022h (device state).
TEST(DriveNetwork, AnAxisThatDoesNotComeToRestInTimeFailsItsStartUpStillBraking) {
  CanRig r;
  r.boot();
  const double tau[3] = {0.5, -0.5, 0.5};
  r.cycles(60, DriveTarget::kEnabled, tau);
  for (int k = 0; k < 3; ++k) r.emulator->node(k).dictionary().setSigned(0x6007, 0, 0);
  r.master_alive = false;
  r.idle(5 * kMs);
  r.can.network.rest_timeout_ns = 20 * kMs;
  r.newMaster();
  r.master_alive = true;
  r.boot();
  ASSERT_TRUE(r.net->booted());
  const DriveReport& rep = r.net->report(0);
  EXPECT_EQ(rep.health, DriveHealth::kConfigFailed);
  EXPECT_EQ(rep.sdo_abort, sdo_abort::kDeviceState);
  EXPECT_EQ(rep.sdo_index, 0x606C);
  EXPECT_NE(rep.check_value, 0U);  // the velocity it still had
  EXPECT_EQ(r.driveState(0), S::kQuickStopActive);
  EXPECT_FALSE(r.net->operational(0));
}

// The emulator's plant fault (the simulated mechanism failed: every drive faults with 6100h)
// clears with the operator's fault reset: the drives enable again and the plant moves again.
TEST(DriveNetwork, APlantFaultClearsWithTheFaultResetAndTheDrivesRunAgain) {
  CanRig r;
  r.boot();
  const double tau[3] = {0.3, -0.3, 0.3};
  r.cycles(10, DriveTarget::kEnabled, tau);
  expectAllUsable(r);
  emu::ControlContext ctx;  // the emulator's control command (pkm-drive-emulator --send)
  ctx.emulator = r.emulator.get();
  ctx.out = &r.emu_out;
  ctx.now_ns = r.t;
  EXPECT_EQ(emu::applyControlCommand("plant-fault", ctx), "ok plant-fault");
  r.pump();
  r.cycles(5, DriveTarget::kEnabled, tau);
  ASSERT_TRUE(r.emulator->plantFault());
  EXPECT_NE(emu::applyControlCommand("status", ctx).find("| plant fault"), std::string::npos);
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(r.net->report(k).health, DriveHealth::kFault) << k;
    EXPECT_EQ(r.net->report(k).fault_code, (1U << 16) | 0x6100U) << k;
    EXPECT_EQ(r.driveState(k), S::kFault) << k;
    EXPECT_EQ(r.emulator->appliedTorque()(k), 0.0) << k;
  }
  const double q_stopped = r.emulator->plant().state().q(r.m.actuated[0]);
  r.cycles(5, DriveTarget::kEnabled, tau);
  EXPECT_EQ(r.emulator->plant().state().q(r.m.actuated[0]), q_stopped) << "a faulted plant stands";
  r.net->reset(r.t, r.master_out);
  r.cycles(10, DriveTarget::kEnabled, tau);
  EXPECT_FALSE(r.emulator->plantFault());
  EXPECT_EQ(r.emulator->plantRecoveries(), 1U);
  expectAllUsable(r);
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(r.driveState(k), S::kOperationEnabled) << k;
    EXPECT_NEAR(r.emulator->appliedTorque()(k), tau[k], 2.5e-3) << k;
  }
  EXPECT_NE(r.emulator->plant().state().q(r.m.actuated[0]), q_stopped) << "the plant moves again";
  // A drive whose fault persists keeps the plant faulted.
  r.emulator->node(1).setFaultPersists(true);
  r.emulator->injectPlantFault(r.t, r.emu_out);
  r.pump();
  r.cycles(3, DriveTarget::kEnabled, tau);
  r.net->reset(r.t, r.master_out);
  r.cycles(10, DriveTarget::kEnabled, tau);
  EXPECT_TRUE(r.emulator->plantFault());
  EXPECT_EQ(r.driveState(1), S::kFault);
}

TEST(DriveNetwork, ACycleDoesNotAllocate) {
#if !PKM_ALLOCATION_COUNTER
  GTEST_SKIP() << "allocation counting is unavailable under AddressSanitizer (it owns malloc)";
#endif
  CanRig r;
  r.boot();
  r.cycles(10, DriveTarget::kEnabled);
  FrameQueue<64> to_bus;
  const double tau[3] = {0.1, 0.1, 0.1};
  // Frames the drives answer with, prepared outside the measurement.
  r.net->beginCycle(tau, r.t, to_bus);
  Frame f;
  while (to_bus.pop(f)) r.emu_ep->send(f);
  r.pump();
  r.net->endCycle(r.t);
  std::vector<Frame> tpdos;
  for (int k = 0; k < 3; ++k) {
    Frame t;
    t.id = tpdoCobId(1, k + 1);
    t.len = 8;
    t.data = {0x37, 0x12, 0, 0, 0, 0, 0, 0};
    tpdos.push_back(t);
  }
  long allocations = 0;
  {
    pkm::test::AllocationCounter count;
    for (int i = 0; i < 100; ++i) {
      r.net->beginCycle(tau, r.t, to_bus);
      to_bus.clear();
      for (const Frame& t : tpdos) r.net->onFrame(t, r.t, to_bus);
      r.net->endCycle(r.t);
      r.net->onFrame(tpdos[0], r.t, to_bus);  // a late TPDO: counted and dropped
      r.net->poll(r.t, to_bus);
      to_bus.clear();
    }
    allocations = count.count();
  }
  EXPECT_EQ(allocations, 0);
  EXPECT_EQ(r.net->report(0).late_pdos, 100U);  // the late path ran in the measurement
}

// Every TPDO matched to its SYNC, with the SYNC counter (1019h = 4): the drives answer SYNC k,
// but their TPDOs reach the master only after it sent SYNC k + 1. They are counted late and
// complete nothing; the TPDOs that answer SYNC k + 1 do.
TEST(DriveNetwork, ATpdoOfAnEarlierSyncIsCountedLateNotTakenForTheNextCycle) {
  CanRig r([](CanBusConfig& c) { c.network.sync_counter = 4; });
  r.boot();
  ASSERT_TRUE(r.net->booted());
  for (int k = 0; k < 3; ++k) EXPECT_EQ(r.emulator->node(k).dictionary().raw(0x1019, 0), 4U);
  r.cycles(10, DriveTarget::kEnabled);
  expectAllUsable(r);
  // The SYNCs on the bus carry the counter 1, 2, 3, 4, 1, ... (CiA 301 7.2.5).
  std::vector<int> counters;
  for (const Frame& f : r.bus.trace()) {
    if (f.cobId() == 0x080) counters.push_back(f.len == 1 ? f.data[0] : 0);
  }
  ASSERT_GE(counters.size(), 10U);
  for (std::size_t i = 0; i < counters.size(); ++i) {
    EXPECT_EQ(counters[i], static_cast<int>(i % 4) + 1) << i;
  }
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(r.net->report(k).late_pdos, 0U);
    EXPECT_EQ(r.net->report(k).missed_pdos, 0U);
    EXPECT_EQ(r.net->feedback(k).statusword & 0xC000U, 0U) << "the echo is stripped";
  }
  const double zero[kMaxDrives] = {};
  // Cycle k: the drives get SYNC k and answer; the master sees nothing in its window.
  r.setTargets(DriveTarget::kEnabled);
  r.net->beginCycle(zero, r.t, r.master_out);
  Frame f;
  while (r.emu_ep->receive(f) == IoStatus::kOk) r.emulator->onFrame(f, r.t, r.emu_out);
  r.net->endCycle(r.t);
  r.t += r.can.network.period_ns;
  std::vector<Frame> late;
  while (r.master_ep->receive(f) == IoStatus::kOk) late.push_back(f);
  ASSERT_GE(late.size(), 3U);
  // Cycle k + 1: SYNC k + 1 goes out, then the answers to SYNC k come in.
  r.setTargets(DriveTarget::kEnabled);
  r.net->beginCycle(zero, r.t, r.master_out);
  for (const Frame& l : late) r.net->onFrame(l, r.t, r.master_out);
  EXPECT_FALSE(r.net->cycleComplete()) << "TPDOs of SYNC k taken as answers to SYNC k + 1";
  for (int k = 0; k < 3; ++k) {
    EXPECT_FALSE(r.net->feedback(k).fresh) << k;
    EXPECT_EQ(r.net->report(k).late_pdos, 1U) << k;
  }
  r.pump();  // the drives answer SYNC k + 1
  EXPECT_TRUE(r.net->cycleComplete());
  r.net->endCycle(r.t);
  for (int k = 0; k < 3; ++k) {
    EXPECT_TRUE(r.net->feedback(k).fresh) << k;
    EXPECT_EQ(r.net->report(k).missed_pdos, 1U) << "cycle k missed its TPDO, drive " << k;
    EXPECT_EQ(r.net->report(k).late_pdos, 1U) << k;
  }
  int late_events = 0;
  NetworkEvent e;
  while (r.net->nextEvent(e)) late_events += e.kind == NetworkEvent::kPdoLate ? 1 : 0;
  EXPECT_EQ(late_events, 3);  // one per drive
  r.cycles(5, DriveTarget::kEnabled);
  expectAllUsable(r);  // one late cycle is no fault (missed_pdo_limit 3)
  for (int k = 0; k < 3; ++k) EXPECT_EQ(r.net->report(k).late_pdos, 1U);
  // A gateway without the counter writes 1019h = 0: the drives no longer echo.
  r.can.network.sync_counter = 0;
  r.newMaster();
  r.boot();
  r.net->reset(r.t, r.master_out);  // they faulted when it took them out of operational (6007h)
  r.cycles(8, DriveTarget::kEnabled);
  expectAllUsable(r);
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(r.emulator->node(k).dictionary().raw(0x1019, 0), 0U);
    EXPECT_EQ(r.net->report(k).late_pdos, 0U);
    EXPECT_EQ(r.net->feedback(k).statusword & 0xC000U, 0U);
  }
}

// Without a SYNC counter, the cycle boundary: TPDOs that come after the cycle closed (the
// gateway receives them before it sends the next SYNC) are late, their data dropped.
TEST(DriveNetwork, ATpdoAfterItsCycleClosedIsLateWithoutASyncCounter) {
  CanRig r;
  r.boot();
  r.cycles(10, DriveTarget::kEnabled);
  expectAllUsable(r);
  const double tau[kMaxDrives] = {1.0, -1.0, 1.0};
  r.cycles(50, DriveTarget::kEnabled, tau);  // moving: every TPDO has a new position
  const std::int32_t before = r.net->feedback(0).position_counts;
  r.setTargets(DriveTarget::kEnabled);
  r.net->beginCycle(tau, r.t, r.master_out);
  Frame f;
  while (r.emu_ep->receive(f) == IoStatus::kOk) r.emulator->onFrame(f, r.t, r.emu_out);
  r.net->endCycle(r.t);
  std::vector<Frame> late;
  while (r.master_ep->receive(f) == IoStatus::kOk) late.push_back(f);
  bool moved = false;  // the late TPDO of drive 1 carries a new position (else this proves nothing)
  for (const Frame& l : late) {
    moved = moved || (l.cobId() == tpdoCobId(1, 1) &&
                      static_cast<std::int32_t>(getU32(&l.data[2])) != before);
  }
  ASSERT_TRUE(moved);
  for (const Frame& l : late) r.net->onFrame(l, r.t, r.master_out);  // after the cycle closed
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(r.net->report(k).late_pdos, 1U) << k;
    EXPECT_EQ(r.net->report(k).missed_pdos, 1U) << k;
  }
  EXPECT_EQ(r.net->feedback(0).position_counts, before) << "a late TPDO's data was taken";
  r.t += r.can.network.period_ns;
  r.cycle(tau);
  EXPECT_TRUE(r.net->feedback(0).fresh);
  EXPECT_NE(r.net->feedback(0).position_counts, before);
  expectAllUsable(r);
  // 1019h out of range is refused by the master's configuration.
  NetworkConfig bad = r.can.network;
  DriveNetwork net;
  for (const int bad_value : {1, 5, 241, -4}) {
    bad.sync_counter = bad_value;
    EXPECT_THROW(net.configure(bad), std::invalid_argument) << bad_value;
  }
  bad.sync_counter = 240;
  EXPECT_NO_THROW(net.configure(bad));
}

}  // namespace
}  // namespace pkm::canopen
