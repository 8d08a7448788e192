// The gateway written once (services/gateway) over a backend that is neither the plant nor the
// drives: a recording backend, in one process with real Fast DDS, lock-step. It sees what the
// node hands the hardware each cycle, so the node's own rules are checked where they are made:
// the command of cycle k applied at the end of cycle k, clamped; zero-order hold until the
// watchdog trips after watchdog_cycles silent cycles, then zero torque; commands resume it; a
// drive the backend reports faulted gets no torque and reads DRIVE_FAULT; ESTOP zeroes all; the
// backend is started before the first exchange and shut down after the last.

#include <gtest/gtest.h>

#include <unistd.h>

#include <array>
#include <atomic>
#include <chrono>
#include <map>
#include <thread>
#include <vector>

#include "gateway_node.hpp"
#include "pkm/dds/endpoint.hpp"
#include "pkm/dds/participant.hpp"
#include "pkm/model/config_loader.hpp"
#include "test_domain.hpp"

namespace pkm::svc {
namespace {

using namespace std::chrono_literals;

using test::testDomain;  // a domain of its own per test process (test_domain.hpp)

struct Exchange {
  std::uint64_t cycle = 0;  ///< the node's cycle at the write (the command is for cycle+1)
  bool tripped = false;
  std::array<double, 3> torque{};
};

// What the recording backend shares with the test. The node's thread writes `writes` and the
// call counts; the test reads them after run() has returned. fault_drive is set by the test.
struct Record {
  std::vector<Exchange> writes;
  std::atomic<int> fault_drive{-1};
  int starts = 0, shutdowns = 0, resets = 0, writes_after_shutdown = 0;
};

class RecordingBackend final : public GatewayBackend {
 public:
  explicit RecordingBackend(Record& r) : r_(r) { r_.writes.reserve(4096); }

  bool start(const std::atomic<bool>&, GatewayContext&) override {
    ++r_.starts;
    return true;
  }
  void write(const GatewayCommand& c, GatewayContext& ctx) override {
    if (r_.shutdowns > 0) ++r_.writes_after_shutdown;
    Exchange e;
    e.cycle = ctx.cycle;
    e.tripped = c.tripped;
    for (int k = 0; k < 3; ++k) e.torque[static_cast<std::size_t>(k)] = c.torque(k);
    r_.writes.push_back(e);
    applied_ = c.torque;
  }
  void read(GatewayFeedback& fb) override {
    for (int k = 0; k < 3; ++k) {
      fb.position(k) = 0.1 * (k + 1);
      fb.torque(k) = applied_.size() == 3 ? applied_(k) : 0.0;
    }
  }
  void reset(GatewayContext&) override { ++r_.resets; }
  void shutdown(GatewayContext&) override { ++r_.shutdowns; }
  bool faulted(int k) const override { return r_.fault_drive.load() == k; }
  DriveState driveState(int k, const OperatorGate& gate, bool tripped) const override {
    if (gate.faulted(k) || faulted(k)) return DriveState::kFault;
    if (gate.estop() || !gate.enabled()) return DriveState::kDisabled;
    return tripped ? DriveState::kQuickStop : DriveState::kEnabled;
  }
  std::uint32_t faultCode(int k, const OperatorGate&) const override {
    return faulted(k) ? 0x1234u : 0u;
  }
  const char* statusMessage(const OperatorGate&, const char* reason) const override {
    return reason;
  }
  const char* watchdogReason() const override { return "watchdog (test)"; }
  const char* watchdogLogText() const override { return "watchdog (test)"; }

 private:
  Record& r_;
  kin::ActuatorVector applied_;
};

// The test's side: a controller and an operator on the node's domain.
class GatewayNodeTest : public ::testing::Test {
 protected:
  GatewayNodeTest()
      : participant(participantOptionsForTest()),
        js_reader(participant, dds::kJointStateTopic, "joint_state_lockstep_reader"),
        ds_reader(participant, dds::kDriveStatusTopic, "drive_status_reader"),
        cmd_writer(participant, dds::kDriveCommandTopic, "drive_command_lockstep_writer"),
        op_writer(participant, dds::kOperatorCommandTopic, "operator_command_writer") {}

  static dds::ParticipantOptions participantOptionsForTest() {
    dds::ParticipantOptions o;
    o.profiles_file = PKM_PROFILES;
    o.domain = testDomain();
    o.name = "test_gateway_node";
    return o;
  }

  static ServiceArgs nodeArgs() {
    ServiceArgs a;
    a.dds_profiles = PKM_PROFILES;
    a.domain = testDomain();
    a.lockstep = true;
    return a;
  }

  // The next joint_state (the node publishes one per cycle; lock-step waits for our command).
  bool nextJointState(msg::JointState& js) {
    for (int i = 0; i < 500; ++i) {  // up to 5 s
      if (js_reader.take(js)) return true;
      js_reader.wait(10ms);
    }
    return false;
  }

  void command(std::uint64_t cycle, const std::array<double, 3>& tau) {
    msg::DriveCommand c;
    c.stamp().cycle(cycle);
    c.joint({joints[0], joints[1], joints[2]});
    c.torque({tau[0], tau[1], tau[2]});
    sent[cycle] = tau;
    ASSERT_TRUE(cmd_writer.write(c));
  }

  void operatorCommand(msg::OperatorAction a) {
    msg::OperatorCommand op;
    op.sequence_number(++sequence);
    op.action(a);
    ASSERT_TRUE(op_writer.write(op));
  }

  const Exchange* writeAt(std::uint64_t cycle) const {
    for (const Exchange& e : record.writes) {
      if (e.cycle == cycle) return &e;
    }
    return nullptr;
  }

  dds::Participant participant;
  dds::Reader<msg::JointState> js_reader;
  dds::Reader<msg::DriveStatus> ds_reader;
  dds::Writer<msg::DriveCommand> cmd_writer;
  dds::Writer<msg::OperatorCommand> op_writer;
  std::array<int, 3> joints{};
  std::map<std::uint64_t, std::array<double, 3>> sent;
  std::uint64_t sequence = 0;
  Record record;
};

std::array<double, 3> torqueFor(std::uint64_t c) {
  return {0.01 * static_cast<double>(c % 7), -0.02, 0.3};
}

TEST_F(GatewayNodeTest, TheNodesRulesOverARecordingBackend) {
  const model::Mechanism m = model::loadMechanism(PKM_RIG_CONFIG);
  for (int k = 0; k < 3; ++k) joints[static_cast<std::size_t>(k)] = m.actuated[k];
  GatewayConfig cfg;
  cfg.watchdog_cycles = 5;
  cfg.lockstep_timeout = 0.3;  // generous under load: every command must be in before it
  std::atomic<bool> stop{false};
  int rc = -1;
  std::uint64_t first = 0, silent = 0, resumed = 0, estopped = 0;  // where each phase began
  {
    GatewayNode node(GatewayIdentity{"pkm-test-gateway", "test-gateway"}, m, cfg, nodeArgs(),
                     std::make_unique<RecordingBackend>(record));
    // Stopped and joined before the node goes, on every path out of this scope (a failed
    // ASSERT returns early).
    struct Runner {
      std::atomic<bool>& stop;
      std::thread thread;
      ~Runner() {
        stop = true;
        if (thread.joinable()) thread.join();
      }
    } runner{stop, std::thread([&] { rc = node.run(stop, 0); })};
    ASSERT_TRUE(op_writer.waitForReaders(1, 5000ms));
    ASSERT_TRUE(cmd_writer.waitForReaders(1, 5000ms));
    operatorCommand(msg::OPERATOR_ENABLE);

    // Enabled, and the watchdog holds the drives: no command has come yet.
    msg::JointState js;
    std::uint64_t enabled_at = 0;
    while (enabled_at == 0) {
      ASSERT_TRUE(nextJointState(js));
      ASSERT_EQ(js.drive_state().size(), 3u);
      if (js.drive_state()[0] == msg::DRIVE_QUICK_STOP) enabled_at = js.stamp().cycle();
    }
    // 1. Twenty commanded cycles (one above the drive's 5 N m limit: clamped, not rejected).
    first = enabled_at;
    std::uint64_t c = first;
    for (; c < first + 20; c = js.stamp().cycle()) {
      std::array<double, 3> tau = torqueFor(c);
      if (c == first + 10) tau[2] = 6.0;
      command(c, tau);
      ASSERT_TRUE(nextJointState(js));
      ASSERT_EQ(js.stamp().cycle(), c + 1) << "lock-step advances on the command";
      ASSERT_EQ(js.drive_state()[0], msg::DRIVE_ENABLED);
    }
    silent = c;
    // 2. Six silent cycles: each advances on the node's lock-step timeout.
    for (; c < silent + 6; c = js.stamp().cycle()) ASSERT_TRUE(nextJointState(js));
    EXPECT_EQ(js.drive_state()[0], msg::DRIVE_QUICK_STOP) << "the watchdog holds the drives";
    // 3. Commands again; from the fifth on, the backend reports drive 1 faulted.
    resumed = c;
    for (; c < resumed + 10; c = js.stamp().cycle()) {
      if (c == resumed + 5) record.fault_drive = 1;
      command(c, torqueFor(c));
      ASSERT_TRUE(nextJointState(js));
    }
    EXPECT_EQ(js.drive_state()[0], msg::DRIVE_ENABLED);
    EXPECT_EQ(js.drive_state()[1], msg::DRIVE_FAULT) << "the backend's fault";
    EXPECT_EQ(js.torque()[1], 0.0);
    // The fault is published on drive_status at once (a change), with the backend's code.
    bool fault_status = false;
    for (int i = 0; i < 500 && !fault_status; ++i) {
      msg::DriveStatus ds;
      while (ds_reader.take(ds)) {
        if (!fault_status && ds.fault_code().size() == 3 && ds.fault_code()[1] == 0x1234u &&
            ds.state()[1] == msg::DRIVE_FAULT) {
          fault_status = true;
          // The cycle of the newest command it had accepted: one this test sent after the
          // fault, the command for the cycle before the status's.
          EXPECT_GE(ds.last_command_cycle(), resumed + 5);
          EXPECT_EQ(ds.last_command_cycle() + 1, ds.cycle());
          EXPECT_EQ(sent.count(ds.last_command_cycle()), 1u);
        }
      }
      if (!fault_status) ds_reader.wait(10ms);
    }
    EXPECT_TRUE(fault_status) << "drive_status with drive 1 faulted";
    // 4. ESTOP while commanding: every drive disabled, zero torque.
    const std::uint64_t estop_sent = c;
    operatorCommand(msg::OPERATOR_ESTOP);
    for (; c < estop_sent + 40 && js.drive_state()[0] != msg::DRIVE_DISABLED;
         c = js.stamp().cycle()) {
      command(c, torqueFor(c));
      ASSERT_TRUE(nextJointState(js));
    }
    EXPECT_EQ(js.drive_state()[0], msg::DRIVE_DISABLED) << "ESTOP latched";
    estopped = c;
    for (; c < estopped + 3; c = js.stamp().cycle()) {
      command(c, torqueFor(c));
      ASSERT_TRUE(nextJointState(js));
    }
  }
  EXPECT_EQ(rc, 0);
  EXPECT_EQ(record.starts, 1);
  EXPECT_EQ(record.shutdowns, 1);
  EXPECT_EQ(record.writes_after_shutdown, 0);

  // Before any command: the watchdog starts tripped, zero torque.
  for (const Exchange& e : record.writes) {
    if (e.cycle >= first) break;
    EXPECT_TRUE(e.tripped) << "cycle " << e.cycle;
    EXPECT_EQ(e.torque, (std::array<double, 3>{0, 0, 0})) << "cycle " << e.cycle;
  }
  // 1. The command of cycle k is what the node hands the backend at the end of cycle k.
  for (std::uint64_t k = first; k < silent; ++k) {
    const Exchange* e = writeAt(k);
    ASSERT_NE(e, nullptr) << "cycle " << k;
    std::array<double, 3> want = sent.at(k);
    if (want[2] > 5.0) want[2] = 5.0;  // the drive's torque_limit
    EXPECT_FALSE(e->tripped) << "cycle " << k;
    EXPECT_EQ(e->torque, want) << "cycle " << k;
  }
  // 2. Silent cycles 1..4 hold the last command; the 5th (watchdog_cycles) trips: zero torque.
  for (std::uint64_t k = silent; k < resumed; ++k) {
    const Exchange* e = writeAt(k);
    ASSERT_NE(e, nullptr) << "cycle " << k;
    const std::uint64_t quiet = k - silent + 1;
    if (quiet < 5) {
      EXPECT_FALSE(e->tripped) << "silent cycle " << quiet;
      EXPECT_EQ(e->torque, sent.at(silent - 1)) << "silent cycle " << quiet;
    } else {
      EXPECT_TRUE(e->tripped) << "silent cycle " << quiet;
      EXPECT_EQ(e->torque, (std::array<double, 3>{0, 0, 0})) << "silent cycle " << quiet;
    }
  }
  // 3. Resumed at once; drive 1 gets nothing from the cycle its fault was reported.
  for (std::uint64_t k = resumed; k < resumed + 10; ++k) {
    const Exchange* e = writeAt(k);
    ASSERT_NE(e, nullptr) << "cycle " << k;
    std::array<double, 3> want = sent.at(k);
    if (k >= resumed + 5) want[1] = 0.0;
    EXPECT_FALSE(e->tripped) << "cycle " << k;
    EXPECT_EQ(e->torque, want) << "cycle " << k;
  }
  // 4. After ESTOP took effect: zero torque on every drive whatever is commanded.
  for (std::uint64_t k = estopped - 1; k < estopped + 3; ++k) {
    const Exchange* e = writeAt(k);
    ASSERT_NE(e, nullptr) << "cycle " << k;
    EXPECT_EQ(e->torque, (std::array<double, 3>{0, 0, 0})) << "cycle " << k;
  }
}

}  // namespace
}  // namespace pkm::svc
