// The emulated CiA 402 drive node: NMT slave behaviour, PDO mapping by SDO under the rules of
// CiA 301, synchronous RPDO/TPDO, heartbeat producer and the consumer of the master, EMCY.

#include <gtest/gtest.h>

#include "pkm/canopen/cob_id.hpp"
#include "pkm/canopen/drive_node.hpp"
#include "sdo_loop.hpp"

namespace pkm::canopen {
namespace {

using test::Recorder;

struct NodeFixture : ::testing::Test {
  NodeFixture() {
    DriveNodeOptions o;
    o.node_id = 2;
    o.rated_torque = 2.5;
    node.configure(o);
    node.powerOn(0, out);
  }
  // One SDO exchange through the node (expedited); returns the response.
  Frame sdo(const Frame& request) {
    out.frames.clear();
    node.onFrame(request, t, out);
    for (const Frame& f : out.frames) {
      if (f.id == sdoTxCobId(2)) return f;
    }
    ADD_FAILURE() << "no SDO response";
    return Frame{};
  }
  std::uint32_t write(std::uint16_t index, std::uint8_t sub, std::uint32_t value,
                      std::uint8_t bytes) {
    std::uint8_t b[4];
    putU32(b, value);
    const Frame r = sdo(sdoDownloadExpedited(2, index, sub, b, bytes));
    return r.data[0] == 0x80 ? getU32(&r.data[4]) : 0U;
  }
  Cia402DriveNode node;
  Recorder out;
  std::int64_t t = 0;
};

TEST_F(NodeFixture, BootsIntoPreOperationalWithABootUpMessage) {
  Recorder boot;
  node.powerOn(0, boot);
  ASSERT_EQ(boot.frames.size(), 1U);
  EXPECT_EQ(boot.frames[0], makeFrame(0x702, {0x00}));
  EXPECT_EQ(node.nmtState(), NmtState::kPreOperational);
  EXPECT_EQ(node.state(), Cia402State::kSwitchOnDisabled);
  // Device type and rated torque as the gateway reads them.
  EXPECT_EQ(getU32(&sdo(sdoUploadInitiate(2, 0x1000, 0)).data[4]), 0x00020192U);
  EXPECT_EQ(getU32(&sdo(sdoUploadInitiate(2, 0x6076, 0)).data[4]), 2500U);  // mN m
}

TEST_F(NodeFixture, NmtCommandsForThisNodeAndForAll) {
  node.onFrame(encodeNmt(NmtCommand::kStart, 3), t, out);  // another node
  EXPECT_EQ(node.nmtState(), NmtState::kPreOperational);
  node.onFrame(encodeNmt(NmtCommand::kStart, 2), t, out);
  EXPECT_EQ(node.nmtState(), NmtState::kOperational);
  node.onFrame(encodeNmt(NmtCommand::kStop, 0), t, out);
  EXPECT_EQ(node.nmtState(), NmtState::kStopped);
  out.frames.clear();
  node.onFrame(sdoUploadInitiate(2, 0x1000, 0), t, out);  // no SDO while stopped
  EXPECT_TRUE(out.frames.empty());
  node.onFrame(encodeNmt(NmtCommand::kEnterPreOperational, 0), t, out);
  EXPECT_EQ(node.nmtState(), NmtState::kPreOperational);
  EXPECT_EQ(write(0x1017, 0, 20, 2), 0U);
  out.frames.clear();
  node.onFrame(encodeNmt(NmtCommand::kResetCommunication, 2), t, out);
  ASSERT_EQ(out.frames.size(), 1U);
  EXPECT_EQ(out.frames[0], makeFrame(0x702, {0x00}));
  EXPECT_EQ(getU16(&sdo(sdoUploadInitiate(2, 0x1017, 0)).data[4]), 0U);  // back to the default
}

TEST_F(NodeFixture, PdoMappingFollowsTheRulesOfCia301) {
  // Mapping of a valid PDO cannot change.
  EXPECT_EQ(write(0x1A00, 0, 0, 1), 0x08000022U);
  // Disable TPDO1, clear, map, count, enable.
  EXPECT_EQ(write(0x1800, 1, 0x80000182, 4), 0U);
  EXPECT_EQ(write(0x1A00, 1, 0x60410010, 4), 0x08000022U);  // sub 0 must be 0 first
  EXPECT_EQ(write(0x1A00, 0, 0, 1), 0U);
  EXPECT_EQ(write(0x1A00, 1, 0x60410010, 4), 0U);
  EXPECT_EQ(write(0x1A00, 2, 0x60640020, 4), 0U);
  EXPECT_EQ(write(0x1A00, 3, 0x606C0020, 4), 0U);
  EXPECT_EQ(write(0x1A00, 4, 0x60770010, 4), 0U);
  EXPECT_EQ(write(0x1A00, 0, 4, 1), 0x06040042U);           // 16 + 32 + 32 + 16 bits > 64
  EXPECT_EQ(write(0x1A00, 5, 0x60640010, 4), 0x06040041U);  // wrong length of 6064h
  EXPECT_EQ(write(0x1A00, 5, 0x10000020, 4), 0x06040041U);  // 1000h is not mappable
  EXPECT_EQ(write(0x1A00, 5, 0x30000010, 4), 0x06040041U);  // no such object
  EXPECT_EQ(write(0x1A00, 0, 9, 1), 0x06090031U);           // more than eight entries
  EXPECT_EQ(write(0x1A00, 0, 3, 1), 0x06040042U);           // 16 + 32 + 32 = 80 bits
  EXPECT_EQ(write(0x1A00, 0, 2, 1), 0U);                    // 6041h + 6064h: 48 bits
  EXPECT_EQ(write(0x1800, 1, 0x40000182, 4), 0U);           // enabled again
  EXPECT_EQ(write(0x1A00, 0, 0, 1), 0x08000022U);
}

TEST_F(NodeFixture, RpdoToReadOnlyObjectsIsNotMappable) {
  EXPECT_EQ(write(0x1400, 1, 0x80000202, 4), 0U);
  EXPECT_EQ(write(0x1600, 0, 0, 1), 0U);
  EXPECT_EQ(write(0x1600, 1, 0x60410010, 4), 0x06040041U);  // statusword is read-only
  EXPECT_EQ(write(0x1600, 1, 0x60400010, 4), 0U);
  EXPECT_EQ(write(0x1400, 1, 0x00000202, 4), 0U);
  EXPECT_EQ(write(0x1400, 1, 0x00000203, 4), 0x06090030U);  // COB-ID of a valid PDO is fixed
  EXPECT_EQ(write(0x1400, 2, 254, 1), 0x06090030U);         // event-driven is not emulated
}

TEST_F(NodeFixture, SynchronousPdosAndTheStateMachine) {
  // Map RPDO1 = {6040h, 6071h} and TPDO1 = {6041h, 6064h, 6077h}, disable TPDO2.
  ASSERT_EQ(write(0x1400, 1, 0x80000202, 4), 0U);
  ASSERT_EQ(write(0x1600, 0, 0, 1), 0U);
  ASSERT_EQ(write(0x1600, 1, 0x60400010, 4), 0U);
  ASSERT_EQ(write(0x1600, 2, 0x60710010, 4), 0U);
  ASSERT_EQ(write(0x1600, 0, 2, 1), 0U);
  ASSERT_EQ(write(0x1400, 1, 0x00000202, 4), 0U);
  ASSERT_EQ(write(0x1800, 1, 0xC0000182, 4), 0U);
  ASSERT_EQ(write(0x1A00, 0, 0, 1), 0U);
  ASSERT_EQ(write(0x1A00, 1, 0x60410010, 4), 0U);
  ASSERT_EQ(write(0x1A00, 2, 0x60640020, 4), 0U);
  ASSERT_EQ(write(0x1A00, 3, 0x60770010, 4), 0U);
  ASSERT_EQ(write(0x1A00, 0, 3, 1), 0U);
  ASSERT_EQ(write(0x1800, 1, 0x40000182, 4), 0U);
  ASSERT_EQ(write(0x1801, 1, 0xC0000282, 4), 0U);
  node.onFrame(encodeNmt(NmtCommand::kStart, 2), t, out);
  auto cycle = [&](std::uint16_t cw, std::int16_t torque) {
    out.frames.clear();
    node.onFrame(
        makeFrame(0x202, {static_cast<std::uint8_t>(cw), static_cast<std::uint8_t>(cw >> 8),
                          static_cast<std::uint8_t>(torque & 0xFF),
                          static_cast<std::uint8_t>((torque >> 8) & 0xFF)}),
        t, out);
    node.sync(t, out);
    node.setActual(-2, 0, node.followsCommand() ? node.commandedTorque() : 0);
    node.sendTpdos(out);
  };
  cycle(0x06, 0);
  EXPECT_EQ(node.state(), Cia402State::kReadyToSwitchOn);
  ASSERT_EQ(out.frames.size(), 1U);  // only TPDO1
  EXPECT_EQ(out.frames[0].id, 0x182U);
  EXPECT_EQ(out.frames[0].len, 8);
  cycle(0x07, 0);
  cycle(0x0F, 500);
  EXPECT_EQ(node.state(), Cia402State::kOperationEnabled);
  EXPECT_TRUE(node.followsCommand());
  EXPECT_EQ(node.commandedTorque(), 500);
  // Statusword 0x1237: operation enabled 0x27, voltage 0x10, remote 0x200, follows 0x1000.
  EXPECT_EQ(out.frames.back(), makeFrame(0x182, {0x37, 0x12, 0xFE, 0xFF, 0xFF, 0xFF, 0xF4, 0x01}));
  // Target torque beyond 6072h (default 3000 per mille) is limited.
  cycle(0x0F, 5000);
  EXPECT_EQ(node.commandedTorque(), 3000);
  // An RPDO of the wrong length is not processed and answered with EMCY 0x8210.
  out.frames.clear();
  node.onFrame(makeFrame(0x202, {0x00, 0x00}), t, out);
  ASSERT_EQ(out.frames.size(), 1U);
  EXPECT_EQ(out.frames[0].id, 0x082U);
  EXPECT_EQ(getU16(&out.frames[0].data[0]), 0x8210);
  EXPECT_EQ(node.state(), Cia402State::kOperationEnabled);
}

TEST_F(NodeFixture, HeartbeatProducerAndASilentMaster) {
  ASSERT_EQ(write(0x1017, 0, 50, 2), 0U);
  ASSERT_EQ(write(0x1016, 1, (127U << 16) | 200U, 4), 0U);
  out.frames.clear();
  node.poll(t, out);
  ASSERT_EQ(out.frames.size(), 1U);
  EXPECT_EQ(out.frames[0], makeFrame(0x702, {0x7F}));
  node.poll(t + 49'000'000, out);
  EXPECT_EQ(out.frames.size(), 1U);
  node.poll(t + 50'000'000, out);
  EXPECT_EQ(out.frames.size(), 2U);
  // Operation enabled by SDO, the master heartbeats, then stops: fault 0x8130 with EMCY.
  node.onFrame(encodeNmt(NmtCommand::kStart, 2), t, out);
  for (std::uint16_t cw : {0x06, 0x07, 0x0F}) write(0x6040, 0, cw, 2);
  ASSERT_EQ(node.state(), Cia402State::kOperationEnabled);
  node.onFrame(encodeHeartbeat(127, NmtState::kOperational), 100'000'000, out);
  out.frames.clear();
  node.poll(250'000'000, out);
  EXPECT_EQ(node.state(), Cia402State::kOperationEnabled);
  node.poll(301'000'000, out);
  EXPECT_EQ(node.state(), Cia402State::kFaultReactionActive);
  bool emcy = false;
  for (const Frame& f : out.frames) emcy = emcy || (f.id == 0x082 && getU16(&f.data[0]) == 0x8130);
  EXPECT_TRUE(emcy);
  node.poll(302'000'000, out);
  EXPECT_EQ(node.state(), Cia402State::kFault);
  EXPECT_EQ(getU16(&sdo(sdoUploadInitiate(2, 0x603F, 0)).data[4]), 0x8130);
}

// What a silent master does to the drive follows 6007h: 0 nothing but the EMCY, 3 quick stop.
TEST(DriveNode, ASilentMasterIsHandledAsTheAbortConnectionOptionSays) {
  struct Fresh : NodeFixture {
    void TestBody() override {}
  };
  for (const std::int16_t option : {0, 2, 3}) {
    Fresh f;
    ASSERT_EQ(f.write(0x6007, 0, static_cast<std::uint16_t>(option), 2), 0U);
    ASSERT_EQ(f.write(0x1016, 1, (127U << 16) | 200U, 4), 0U);
    f.node.onFrame(encodeNmt(NmtCommand::kStart, 2), 0, f.out);
    for (std::uint16_t cw : {0x06, 0x07, 0x0F}) f.write(0x6040, 0, cw, 2);
    ASSERT_EQ(f.node.state(), Cia402State::kOperationEnabled);
    f.node.onFrame(encodeHeartbeat(127, NmtState::kOperational), 100'000'000, f.out);
    f.out.frames.clear();
    f.node.poll(301'000'000, f.out);
    bool emcy = false;
    for (const Frame& fr : f.out.frames)
      emcy = emcy || (fr.id == 0x082 && getU16(&fr.data[0]) == 0x8130);
    EXPECT_TRUE(emcy) << "option " << option;
    const Cia402State want = option == 0   ? Cia402State::kOperationEnabled
                             : option == 2 ? Cia402State::kSwitchOnDisabled
                                           : Cia402State::kQuickStopActive;
    EXPECT_EQ(f.node.state(), want) << "option " << option;
  }
}

TEST_F(NodeFixture, FaultResetSendsTheErrorResetEmcy) {
  node.injectFault(0x2310, t, out);
  node.poll(t, out);
  ASSERT_EQ(node.state(), Cia402State::kFault);
  write(0x6040, 0, 0x00, 2);
  out.frames.clear();
  write(0x6040, 0, 0x80, 2);
  EXPECT_EQ(node.state(), Cia402State::kSwitchOnDisabled);
  bool reset = false;
  for (const Frame& f : out.frames)
    reset = reset || f == makeFrame(0x082, {0, 0, 0, 0, 0, 0, 0, 0});
  EXPECT_TRUE(reset);
}

}  // namespace
}  // namespace pkm::canopen
