// The MCAP writer and reader of libs/mcap: round trip, CRCs, damaged files, write failures.
// (tests/mcap/check_recording.mjs judges pkm's files with readers nobody here wrote.)

#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "pkm/mcap/crc32.hpp"
#include "pkm/mcap/reader.hpp"
#include "pkm/mcap/writer.hpp"
#include "pkm/process/process.hpp"

namespace pkm::mcap {
namespace {

namespace fs = std::filesystem;

fs::path tempDir() {
  return fs::temp_directory_path() / ("pkm_test_mcap_" + std::to_string(getpid()));
}

std::string tempPath(const std::string& name) {
  fs::create_directories(tempDir());
  return (tempDir() / name).string();
}

class CleanTempDir : public ::testing::Environment {
 public:
  void TearDown() override { fs::remove_all(tempDir()); }
};
const auto* const kCleanTempDir = ::testing::AddGlobalTestEnvironment(new CleanTempDir);

std::vector<std::uint8_t> slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::vector<std::uint8_t> payload(int i) {
  std::vector<std::uint8_t> p(20 + static_cast<std::size_t>(i % 37));
  for (std::size_t k = 0; k < p.size(); ++k) p[k] = static_cast<std::uint8_t>(i * 31 + k);
  return p;
}

// Two schemas, three channels, messages over several chunks.
std::string writeSample(const std::string& name, int messages, std::size_t chunk_size) {
  const std::string path = tempPath(name);
  Writer w(path, {"", "pkm-test", chunk_size});
  const auto s1 = w.addSchema("pkm::msg::A", "omgidl", "struct A { long x; };");
  const auto s2 = w.addSchema("pkm::msg::B", "omgidl", "struct B { double y; };");
  w.addChannel(s1, "pkm/a", "cdr", {{"k", "v"}});
  w.addChannel(s2, "pkm/b", "cdr");
  w.addChannel(s1, "pkm/c", "cdr");
  for (int i = 0; i < messages; ++i) {
    const auto p = payload(i);
    w.write(static_cast<std::uint16_t>(i % 3), 1000 + static_cast<std::uint64_t>(i) * 10,
            500 + static_cast<std::uint64_t>(i), p.data(), p.size());
  }
  w.close();
  return path;
}

TEST(Crc32, CheckValueOfTheCatalogue) {
  // The CRC-32/ISO-HDLC check value of "123456789" (Greg Cook's CRC catalogue).
  EXPECT_EQ(crc32("123456789", 9), 0xCBF43926u);
  Crc32 c;
  c.update("1234", 4);
  c.update("56789", 5);
  EXPECT_EQ(c.value(), 0xCBF43926u);
}

TEST(Mcap, RoundTripOverSeveralChunks) {
  const std::string path = writeSample("round.mcap", 1000, 2048);
  const File f = readFile(path);
  EXPECT_EQ(f.header.library, "pkm-test");
  ASSERT_EQ(f.schemas.size(), 2u);
  EXPECT_EQ(f.schemas[1].name, "pkm::msg::B");
  EXPECT_EQ(f.schemas[1].data, "struct B { double y; };");
  ASSERT_EQ(f.channels.size(), 3u);
  EXPECT_EQ(f.channels[0].metadata.at("k"), "v");
  EXPECT_EQ(f.channels[1].topic, "pkm/b");
  EXPECT_EQ(f.channels[1].schema_id, 2);
  ASSERT_EQ(f.messages.size(), 1000u);
  EXPECT_GT(f.chunk_count, 5u);
  EXPECT_EQ(f.statistics.message_count, 1000u);
  EXPECT_EQ(f.statistics.channel_message_counts.at(1), 333u);
  EXPECT_EQ(f.statistics.message_start_time, 1000u);
  EXPECT_EQ(f.statistics.message_end_time, 1000u + 999u * 10u);
  for (int i = 0; i < 1000; ++i) {
    const Message& m = f.messages[static_cast<std::size_t>(i)];
    ASSERT_EQ(m.channel_id, i % 3);
    ASSERT_EQ(m.sequence, static_cast<std::uint32_t>(i / 3));
    ASSERT_EQ(m.log_time, 1000u + static_cast<std::uint64_t>(i) * 10u);
    ASSERT_EQ(m.publish_time, 500u + static_cast<std::uint64_t>(i));
    ASSERT_EQ(m.data, payload(i));
  }
}

TEST(Mcap, EmptyRecordingIsValid) {
  const File f = readFile(writeSample("empty.mcap", 0, 2048));
  EXPECT_EQ(f.messages.size(), 0u);
  EXPECT_EQ(f.channels.size(), 3u);
}

std::string errorOf(const std::vector<std::uint8_t>& b) {
  try {
    parse(b);
  } catch (const McapError& e) {
    return e.what();
  }
  return "";
}

TEST(Mcap, EveryTruncationIsRejected) {
  const auto b = slurp(writeSample("trunc.mcap", 60, 512));
  for (std::size_t n = 0; n < b.size(); n += 7) {
    const std::string e = errorOf({b.begin(), b.begin() + static_cast<std::ptrdiff_t>(n)});
    ASSERT_FALSE(e.empty()) << "a file cut to " << n << " bytes was accepted";
    ASSERT_EQ(e.find('\n'), std::string::npos);
  }
  EXPECT_NE(errorOf({b.begin(), b.end() - 1}).find("truncated"), std::string::npos);
}

TEST(Mcap, EveryFlippedByteBeforeTheFooterCrcIsRejected) {
  // Every byte is covered by a CRC (data section, chunk, summary) except the Footer's CRC
  // field itself and the closing magic: flipping any other byte must be detected.
  const auto b = slurp(writeSample("flip.mcap", 30, 256));
  const std::size_t unprotected_from = b.size() - 8 - 4;
  for (std::size_t i = 0; i < unprotected_from; ++i) {
    auto c = b;
    c[i] ^= 0x5A;
    ASSERT_FALSE(errorOf(c).empty()) << "flipping byte " << i << " went unnoticed";
  }
}

// Without CRCs (written as 0, which the spec allows) damage reaches the structural checks:
// random bytes overwritten, seeded, must never read out of bounds (ASan / UBSan in the
// sanitizer pass) and either parse or be refused with one McapError line.
TEST(Mcap, RandomDamageWithoutCrcsIsRefusedOrParsed) {
  const std::string path = tempPath("nocrc.mcap");
  {
    Writer w(path, {"", "pkm-test", 300, false});
    const auto s = w.addSchema("pkm::msg::A", "omgidl", "struct A { long x; };");
    w.addChannel(s, "pkm/a", "cdr", {{"k", "v"}});
    w.addChannel(s, "pkm/b", "cdr");
    for (int i = 0; i < 40; ++i) {
      const auto p = payload(i);
      w.write(static_cast<std::uint16_t>(i % 2), static_cast<std::uint64_t>(i), 0, p.data(),
              p.size());
    }
    w.close();
  }
  const auto b = slurp(path);
  EXPECT_EQ(parse(b).messages.size(), 40u);
  std::mt19937 rng(1234);
  int refused = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    auto c = b;
    const int n = 1 + static_cast<int>(rng() % 4);
    for (int k = 0; k < n; ++k) {
      const std::size_t at = rng() % c.size();
      c[at] = static_cast<std::uint8_t>(trial % 3 == 0 ? 0xFF : rng());
    }
    const std::string e = errorOf(c);
    if (!e.empty()) {
      ++refused;
      ASSERT_EQ(e.find('\n'), std::string::npos) << e;
    }
  }
  EXPECT_GT(refused, 1000);  // most damage is structural enough to be seen without CRCs
}

TEST(Mcap, ChunkCrcMismatchIsNamed) {
  auto b = slurp(writeSample("crc.mcap", 30, 100000));
  // The first chunk's records start after its fixed fields; flip a byte of a message payload
  // found by searching for the payload of message 0.
  const auto p = payload(0);
  const auto it = std::search(b.begin(), b.end(), p.begin(), p.end());
  ASSERT_NE(it, b.end());
  *(it + 3) ^= 0xFF;
  const std::string e = errorOf(b);
  EXPECT_NE(e.find("CRC mismatch"), std::string::npos) << e;
}

TEST(Mcap, ForeignBytesAreNotAnMcapFile) {
  const std::string png = "\x89PNG\r\n\x1a\n and then some more bytes of an image";
  EXPECT_NE(errorOf({png.begin(), png.end()}).find("not an MCAP file"), std::string::npos);
  EXPECT_NE(errorOf({}).find("not an MCAP file"), std::string::npos);
}

TEST(Mcap, UnwritablePathIsAClearError) {
  try {
    Writer w("/nonexistent-pkm-dir/run.mcap");
    FAIL() << "no error";
  } catch (const McapError& e) {
    EXPECT_NE(std::string(e.what()).find("No such file or directory"), std::string::npos);
  }
}

// A file-size limit (RLIMIT_FSIZE, SIGXFSZ ignored) makes write(2) fail with EFBIG part way,
// as a full disk fails with ENOSPC: the file must still be a valid MCAP of what fitted.
TEST(Mcap, WriteFailureLeavesAReadableFileOfWhatFitted) {
  for (const rlim_t limit : {rlim_t{3000}, rlim_t{20000}, rlim_t{100000}}) {
    const std::string path = tempPath("full_" + std::to_string(limit) + ".mcap");
    // In a copy of this process (the limit is its own), which ends with _exit: the writer is
    // not closed, the file is what the failed write left. Exit 3 says "failed as expected".
    const int status = process::runForked([&]() -> int {
      signal(SIGXFSZ, SIG_IGN);
      const rlimit r{limit, limit};
      setrlimit(RLIMIT_FSIZE, &r);
      Writer w(path, {"", "pkm-test", 1024});
      const auto s = w.addSchema("pkm::msg::A", "omgidl", "struct A { long x; };");
      w.addChannel(s, "pkm/a", "cdr");
      for (int i = 0; i < 100000; ++i) {
        const auto p = payload(i);
        try {
          w.write(0, static_cast<std::uint64_t>(i), static_cast<std::uint64_t>(i), p.data(),
                  p.size());
        } catch (const McapError& e) {
          // The reason names the system error.
          _exit(std::string(e.what()).find("File too large") != std::string::npos ? 3 : 4);
        }
      }
      _exit(5);
    });
    ASSERT_TRUE(WIFEXITED(status));
    ASSERT_EQ(WEXITSTATUS(status), 3) << "limit " << limit;
    const auto bytes = slurp(path);
    EXPECT_LE(bytes.size(), limit);
    const File f = parse(bytes);  // throws (fails the test) if not a valid file
    EXPECT_EQ(f.channels.size(), 1u);
    if (limit >= 20000) {
      EXPECT_GT(f.messages.size(), 100u) << "limit " << limit;
    }
    for (std::size_t i = 0; i < f.messages.size(); ++i) {
      ASSERT_EQ(f.messages[i].data, payload(static_cast<int>(i)));
    }
  }
}

}  // namespace
}  // namespace pkm::mcap
