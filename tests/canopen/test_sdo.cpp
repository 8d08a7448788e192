// SDO client and server (CiA 301 7.2.4): expedited and segmented transfers both ways, every
// abort path with its code, toggle errors, timeouts on both sides, foreign and malformed frames.

#include <gtest/gtest.h>

#include <cstring>
#include <string>

#include "pkm/canopen/cob_id.hpp"
#include "sdo_loop.hpp"

namespace pkm::canopen {
namespace {

using test::Recorder;
using test::SdoLoop;

ObjectDictionary dictionary() {
  ObjectDictionary od;
  od.add(0x1000, 0, DataType::kUnsigned32, Access::kConst, 0x00020192);
  od.add(0x1017, 0, DataType::kUnsigned16, Access::kRw, 0);
  od.add(0x6060, 0, DataType::kInteger8, Access::kRw, 0).check = [](std::uint64_t v) {
    return static_cast<std::int8_t>(v) == 10 || v == 0 ? 0U : sdo_abort::kInvalidValue;
  };
  od.add(0x6041, 0, DataType::kUnsigned16, Access::kRo, 0x0240);
  od.add(0x6050, 0, DataType::kUnsigned32, Access::kWo, 0);
  od.addString(0x1008, 0, "pkm emulated servo drive theta2");  // 31 bytes: 5 segments
  od.addWritableString(0x2000, 0, 64);
  return od;
}

TEST(SdoTransfer, ExpeditedDownloadAndUpload) {
  ObjectDictionary od = dictionary();
  SdoLoop loop(od);
  ASSERT_TRUE(loop.client.downloadValue(0x1017, 0, 50, 2, 0, loop.to_server));
  EXPECT_EQ(loop.finish(), SdoResult::kDone);
  EXPECT_EQ(od.raw(0x1017, 0), 50U);
  ASSERT_EQ(loop.to_server.frames.size(), 1U);  // one request, one response: expedited
  EXPECT_EQ(loop.to_server.frames[0].data[0], 0x2B);
  ASSERT_TRUE(loop.client.upload(0x1000, 0, 0, loop.to_server));
  EXPECT_EQ(loop.finish(), SdoResult::kDone);
  EXPECT_EQ(loop.client.valueU32(), 0x00020192U);
  EXPECT_EQ(loop.client.size(), 4U);
  ASSERT_TRUE(loop.client.downloadValue(0x6060, 0, 10, 1, 0, loop.to_server));
  EXPECT_EQ(loop.finish(), SdoResult::kDone);
  EXPECT_EQ(od.signedValue(0x6060, 0), 10);
}

TEST(SdoTransfer, SegmentedUploadOfTheDeviceName) {
  ObjectDictionary od = dictionary();
  SdoLoop loop(od);
  ASSERT_TRUE(loop.client.upload(0x1008, 0, 0, loop.to_server));
  EXPECT_EQ(loop.finish(), SdoResult::kDone);
  const std::string name(reinterpret_cast<const char*>(loop.client.data()), loop.client.size());
  EXPECT_EQ(name, "pkm emulated servo drive theta2");
  // initiate + ceil(31 / 7) = 5 segment requests; the responses alternate the toggle bit.
  ASSERT_EQ(loop.to_server.frames.size(), 6U);
  ASSERT_EQ(loop.to_client.frames.size(), 6U);
  EXPECT_EQ(loop.to_client.frames[0].data[0], 0x41);  // segmented, size indicated
  EXPECT_EQ(getU32(&loop.to_client.frames[0].data[4]), 31U);
  for (int i = 1; i <= 5; ++i) {
    const bool toggle = (i - 1) % 2 == 1;
    EXPECT_EQ((loop.to_server.frames[static_cast<std::size_t>(i)].data[0] & 0x10) != 0, toggle);
    EXPECT_EQ((loop.to_client.frames[static_cast<std::size_t>(i)].data[0] & 0x10) != 0, toggle);
  }
  // The last segment carries 31 - 4 * 7 = 3 bytes: n = 4, c = 1.
  EXPECT_EQ(loop.to_client.frames[5].data[0] & 0x0F, 0x09);
}

TEST(SdoTransfer, SegmentedDownload) {
  ObjectDictionary od = dictionary();
  SdoLoop loop(od);
  const std::string label = "left base drive, rig A";  // 22 bytes: 4 segments
  ASSERT_TRUE(loop.client.download(0x2000, 0, reinterpret_cast<const std::uint8_t*>(label.data()),
                                   label.size(), 0, loop.to_server));
  EXPECT_EQ(loop.finish(), SdoResult::kDone);
  EXPECT_EQ(od.find(0x2000, 0)->text, label);
  ASSERT_EQ(loop.to_server.frames.size(), 5U);  // initiate + 4 segments
  EXPECT_EQ(loop.to_server.frames[0].data[0], 0x21);
  EXPECT_EQ(loop.to_server.frames[4].data[0] & 0x01, 0x01);  // c on the last
  // And read back with a segmented upload.
  ASSERT_TRUE(loop.client.upload(0x2000, 0, 0, loop.to_server));
  EXPECT_EQ(loop.finish(), SdoResult::kDone);
  EXPECT_EQ(std::string(reinterpret_cast<const char*>(loop.client.data()), loop.client.size()),
            label);
}

TEST(SdoTransfer, EveryAbortReachesTheClient) {
  ObjectDictionary od = dictionary();
  struct Case {
    const char* what;
    bool upload;
    std::uint16_t index;
    std::uint8_t sub;
    std::uint32_t value;
    std::size_t bytes;
    std::uint32_t abort;
  };
  const Case cases[] = {
      {"no object", true, 0x3000, 0, 0, 0, 0x06020000},
      {"no sub-index", true, 0x1017, 1, 0, 0, 0x06090011},
      {"write read-only", false, 0x6041, 0, 1, 2, 0x06010002},
      {"write constant", false, 0x1000, 0, 1, 4, 0x06010002},
      {"read write-only", true, 0x6050, 0, 0, 0, 0x06010001},
      {"length too high", false, 0x1017, 0, 1, 4, 0x06070012},
      {"length too low", false, 0x1017, 0, 1, 1, 0x06070013},
      {"value check", false, 0x6060, 0, 7, 1, 0x06090030},
  };
  for (const Case& c : cases) {
    SdoLoop loop(od);
    const bool started =
        c.upload ? loop.client.upload(c.index, c.sub, 0, loop.to_server)
                 : loop.client.downloadValue(c.index, c.sub, c.value, c.bytes, 0, loop.to_server);
    ASSERT_TRUE(started) << c.what;
    EXPECT_EQ(loop.finish(), SdoResult::kServerAbort) << c.what;
    EXPECT_EQ(loop.client.abortCode(), c.abort)
        << c.what << std::hex << " got " << loop.client.abortCode();
    ASSERT_EQ(loop.to_client.frames.size(), 1U) << c.what;
    EXPECT_EQ(loop.to_client.frames[0].data[0], 0x80) << c.what;
    EXPECT_EQ(getU16(&loop.to_client.frames[0].data[1]), c.index) << c.what;
  }
  EXPECT_EQ(od.raw(0x1017, 0), 0U);  // nothing was written by an aborted transfer
  EXPECT_EQ(od.signedValue(0x6060, 0), 0);
}

TEST(SdoTransfer, ClientTimesOutAndAbortsTheTransfer) {
  SdoClient client(3, 100'000'000);
  Recorder out;
  ASSERT_TRUE(client.upload(0x6041, 0, 1'000, out));
  EXPECT_FALSE(client.upload(0x6041, 0, 1'000, out));  // one transfer at a time
  client.poll(1'000 + 99'999'999, out);
  EXPECT_EQ(client.result(), SdoResult::kBusy);
  client.poll(1'000 + 100'000'000, out);
  EXPECT_EQ(client.result(), SdoResult::kTimeout);
  EXPECT_EQ(client.abortCode(), 0x05040000U);
  ASSERT_EQ(out.frames.size(), 2U);
  // The abort goes to the server: 0x603 [0x80, 0x41, 0x60, 0x00, 0x00, 0x00, 0x04, 0x05].
  const Frame& a = out.frames[1];
  EXPECT_EQ(a.id, 0x603U);
  const std::uint8_t expect[8] = {0x80, 0x41, 0x60, 0x00, 0x00, 0x00, 0x04, 0x05};
  EXPECT_EQ(std::memcmp(a.data.data(), expect, 8), 0);
  // A late response is ignored.
  const std::uint8_t sw[2] = {0x40, 0x02};
  EXPECT_TRUE(client.onFrame(sdoUploadExpeditedResponse(3, 0x6041, 0, sw, 2), 2'000'000'000, out));
  EXPECT_EQ(client.result(), SdoResult::kTimeout);
  EXPECT_EQ(client.ignoredFrames(), 1U);
}

TEST(SdoTransfer, ClientRejectsAWrongToggleAndAWrongMultiplexer) {
  {
    SdoClient client(4);
    Recorder out;
    ASSERT_TRUE(client.upload(0x1008, 0, 0, out));
    client.onFrame(sdoUploadInitiateResponse(4, 0x1008, 0, 20), 0, out);
    ASSERT_EQ(out.frames.size(), 2U);
    EXPECT_EQ(out.frames[1].data[0], 0x60);  // first segment request, toggle 0
    const std::uint8_t seg[7] = {1, 2, 3, 4, 5, 6, 7};
    client.onFrame(sdoUploadSegment(4, true, seg, 7, false), 0, out);  // toggle 1: wrong
    EXPECT_EQ(client.result(), SdoResult::kProtocolError);
    EXPECT_EQ(client.abortCode(), 0x05030000U);
    EXPECT_EQ(out.frames.back().data[0], 0x80);
    EXPECT_EQ(getU32(&out.frames.back().data[4]), 0x05030000U);
  }
  {
    SdoClient client(4);
    Recorder out;
    ASSERT_TRUE(client.downloadValue(0x1017, 0, 50, 2, 0, out));
    client.onFrame(sdoDownloadResponse(4, 0x1016, 1), 0, out);  // confirms another object
    EXPECT_EQ(client.result(), SdoResult::kProtocolError);
    EXPECT_EQ(client.abortCode(), 0x08000000U);
  }
  {
    SdoClient client(4);
    Recorder out;
    ASSERT_TRUE(client.upload(0x1008, 0, 0, out));
    client.onFrame(sdoUploadInitiateResponse(4, 0x1008, 0, 100000), 0, out);  // larger than we hold
    EXPECT_EQ(client.result(), SdoResult::kProtocolError);
    EXPECT_EQ(client.abortCode(), 0x05040005U);
  }
  {
    SdoClient client(4);
    Recorder out;
    ASSERT_TRUE(client.upload(0x1008, 0, 0, out));
    client.onFrame(makeFrame(0x584, {0xE0, 0, 0, 0, 0, 0, 0, 0}), 0, out);  // scs 7
    EXPECT_EQ(client.result(), SdoResult::kProtocolError);
    EXPECT_EQ(client.abortCode(), 0x05040001U);
  }
}

TEST(SdoTransfer, ClientIgnoresForeignAndMalformedFrames) {
  SdoClient client(4);
  Recorder out;
  ASSERT_TRUE(client.upload(0x1000, 0, 0, out));
  const std::uint8_t v[4] = {0x92, 0x01, 0x02, 0x00};
  EXPECT_FALSE(client.onFrame(sdoUploadExpeditedResponse(5, 0x1000, 0, v, 4), 0, out));  // node 5
  EXPECT_TRUE(client.onFrame(makeFrame(0x584, {0x43, 0x00}), 0, out));                   // 2 bytes
  EXPECT_EQ(client.result(), SdoResult::kBusy);
  EXPECT_TRUE(client.onFrame(sdoUploadExpeditedResponse(4, 0x1000, 0, v, 4), 0, out));
  EXPECT_EQ(client.result(), SdoResult::kDone);
  EXPECT_EQ(client.valueU32(), 0x00020192U);
}

TEST(SdoServerProtocol, TogglesCommandsAndTimeouts) {
  ObjectDictionary od = dictionary();
  SdoServer server(od, 5, 1'000'000'000);
  Frame r;
  // A download segment without an initiate: command specifier not valid now.
  const std::uint8_t seg[7] = {'a', 'b', 'c', 'd', 'e', 'f', 'g'};
  ASSERT_TRUE(server.onRequest(sdoDownloadSegment(5, false, seg, 7, false), 0, r));
  EXPECT_EQ(getU32(&r.data[4]), 0x05040001U);
  // Initiate, then a segment with the wrong toggle bit.
  ASSERT_TRUE(server.onRequest(sdoDownloadInitiate(5, 0x2000, 0, 14), 0, r));
  EXPECT_EQ(r.data[0], 0x60);
  ASSERT_TRUE(server.onRequest(sdoDownloadSegment(5, true, seg, 7, false), 0, r));
  EXPECT_EQ(r.data[0], 0x80);
  EXPECT_EQ(getU32(&r.data[4]), 0x05030000U);
  EXPECT_FALSE(server.transferInProgress());
  // A block transfer request and a reserved command specifier.
  ASSERT_TRUE(server.onRequest(makeFrame(0x605, {0xC0, 0x00, 0x20, 0x00, 0, 0, 0, 0}), 0, r));
  EXPECT_EQ(getU32(&r.data[4]), 0x05040001U);
  ASSERT_TRUE(server.onRequest(makeFrame(0x605, {0xE0, 0, 0, 0, 0, 0, 0, 0}), 0, r));
  EXPECT_EQ(getU32(&r.data[4]), 0x05040001U);
  // A request of the wrong length.
  ASSERT_TRUE(server.onRequest(makeFrame(0x605, {0x40, 0x00, 0x10}), 0, r));
  EXPECT_EQ(r.data[0], 0x80);
  // Frames of other nodes are not ours.
  EXPECT_FALSE(server.onRequest(sdoUploadInitiate(6, 0x1000, 0), 0, r));
  // A segmented upload whose client goes silent: aborted after the timeout.
  ASSERT_TRUE(server.onRequest(sdoUploadInitiate(5, 0x1008, 0), 10, r));
  EXPECT_TRUE(server.transferInProgress());
  EXPECT_FALSE(server.poll(10 + 999'999'999, r));
  ASSERT_TRUE(server.poll(10 + 1'000'000'000, r));
  EXPECT_EQ(r.id, 0x585U);
  EXPECT_EQ(getU32(&r.data[4]), 0x05040000U);
  EXPECT_FALSE(server.transferInProgress());
  // A client abort ends a transfer without an answer.
  ASSERT_TRUE(server.onRequest(sdoUploadInitiate(5, 0x1008, 0), 0, r));
  EXPECT_FALSE(server.onRequest(sdoAbort(0x605, 0x1008, 0, sdo_abort::kGeneral), 0, r));
  EXPECT_FALSE(server.transferInProgress());
}

// An expedited download without the size (e = 1, s = 0) writes as many bytes as the object
// has; one with the size indicated must match it.
TEST(SdoServerProtocol, ExpeditedDownloadWithoutSizeTakesTheObjectsSize) {
  ObjectDictionary od = dictionary();
  SdoServer server(od, 5, 1'000'000'000);
  Frame r;
  // 0x22: initiate download, e = 1, s = 0; 0x1017 is UNSIGNED16.
  ASSERT_TRUE(
      server.onRequest(makeFrame(0x605, {0x22, 0x17, 0x10, 0x00, 0xE8, 0x03, 0xAA, 0xBB}), 0, r));
  EXPECT_EQ(r.data[0], 0x60) << "aborted with " << std::hex << getU32(&r.data[4]);
  EXPECT_EQ(od.raw(0x1017, 0), 1000u);
  // INTEGER8 with the valid value 10 in its one byte.
  ASSERT_TRUE(
      server.onRequest(makeFrame(0x605, {0x22, 0x60, 0x60, 0x00, 10, 0xFF, 0xFF, 0xFF}), 0, r));
  EXPECT_EQ(r.data[0], 0x60);
  EXPECT_EQ(od.raw(0x6060, 0), 10u);
  // With the size indicated (0x2F: e = 1, s = 1, one byte) a wrong size is refused.
  ASSERT_TRUE(server.onRequest(makeFrame(0x605, {0x2F, 0x17, 0x10, 0x00, 0x01, 0, 0, 0}), 0, r));
  EXPECT_EQ(r.data[0], 0x80);
  EXPECT_EQ(getU32(&r.data[4]), sdo_abort::kLengthTooLow);
  EXPECT_EQ(od.raw(0x1017, 0), 1000u);
}

TEST(SdoServerProtocol, SegmentedDownloadLongerThanIndicatedIsRefused) {
  ObjectDictionary od = dictionary();
  SdoServer server(od, 5);
  Frame r;
  ASSERT_TRUE(server.onRequest(sdoDownloadInitiate(5, 0x2000, 0, 5), 0, r));
  const std::uint8_t seg[7] = {1, 2, 3, 4, 5, 6, 7};
  ASSERT_TRUE(server.onRequest(sdoDownloadSegment(5, false, seg, 7, true), 0, r));
  EXPECT_EQ(r.data[0], 0x80);
  EXPECT_EQ(getU32(&r.data[4]), 0x06070012U);
  EXPECT_TRUE(od.find(0x2000, 0)->text.empty());
}

}  // namespace
}  // namespace pkm::canopen
