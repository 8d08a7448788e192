// Bus time of CAN frames: the worst-case formula against the published figures, the CRC-15
// against its catalogue check value and its residue property, the stuffing count against an
// independent stuff/destuff of the bit stream, and the cyclic budget of the rig by hand.

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include <random>
#include <vector>

#include "pkm/canopen/bus_load.hpp"
#include "pkm/canopen/drive_network.hpp"

namespace pkm::canopen {
namespace {

TEST(BusLoad, WorstCaseFrameLengthsOfTheLiterature) {
  // Davis, Burns, Bril, Lukkien (2007): 47 + 8n + floor((34 + 8n - 1) / 4) bits for a standard
  // frame, including the 3-bit intermission: 55 bits without data, 135 with eight bytes.
  EXPECT_EQ(worstCaseFrameBits(0), 55);
  EXPECT_EQ(worstCaseFrameBits(8), 135);
  EXPECT_EQ(worstCaseFrameBits(1), 47 + 8 + 10);
  EXPECT_EQ(worstCaseFrameBits(4), 47 + 32 + 16);
}

TEST(BusLoad, Crc15CheckValueAndResidue) {
  // CRC-15/CAN (poly 0x4599, init 0, no reflection, no xor-out): check value of "123456789".
  const std::uint8_t digits[] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  EXPECT_EQ(crc15Bytes(digits, 9), 0x059E);
  // Residue: a message followed by its CRC has CRC 0.
  std::mt19937 rng(7);
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<std::uint8_t> bits(1 + rng() % 100);
    for (auto& b : bits) b = rng() & 1U;
    const std::uint16_t c = crc15(bits.data(), static_cast<int>(bits.size()));
    for (int i = 14; i >= 0; --i) bits.push_back((c >> i) & 1U);
    EXPECT_EQ(crc15(bits.data(), static_cast<int>(bits.size())), 0) << trial;
  }
}

// Reference stuffing: build the stuffed stream explicitly.
std::vector<std::uint8_t> stuff(const std::vector<std::uint8_t>& in) {
  std::vector<std::uint8_t> out;
  for (std::uint8_t b : in) {
    out.push_back(b);
    const std::size_t n = out.size();
    if (n >= 5 && out[n - 1] == out[n - 2] && out[n - 2] == out[n - 3] &&
        out[n - 3] == out[n - 4] && out[n - 4] == out[n - 5]) {
      // five equal bits on the wire (stuff bits count): insert the complement
      out.push_back(static_cast<std::uint8_t>(1U - b));
    }
  }
  return out;
}

std::vector<std::uint8_t> destuff(const std::vector<std::uint8_t>& in, bool& ok) {
  std::vector<std::uint8_t> out;
  int run = 0;
  int last = -1;
  ok = true;
  for (std::size_t i = 0; i < in.size(); ++i) {
    const int b = in[i];
    run = b == last ? run + 1 : 1;
    last = b;
    if (run > 5) ok = false;
    out.push_back(in[i]);
    if (run == 5) {  // the next bit is a stuff bit: drop it, it starts a new run
      if (i + 1 < in.size()) {
        ++i;
        if (in[i] == b) ok = false;
        last = in[i];
        run = 1;
      }
    }
  }
  return out;
}

TEST(BusLoad, StuffingAgreesWithAnExplicitStuffedStream) {
  const std::vector<std::uint8_t> five = {0, 0, 0, 0, 0};
  EXPECT_EQ(stuffBits(five.data(), 5), 1);
  const std::vector<std::uint8_t> ten = {0, 0, 0, 0, 0, 1, 1, 1, 1, 0};  // 00000(1)1111(0)0
  EXPECT_EQ(stuffBits(ten.data(), 10), 2);
  const std::vector<std::uint8_t> alternating = {0, 1, 0, 1, 0, 1, 0, 1};
  EXPECT_EQ(stuffBits(alternating.data(), 8), 0);
  std::mt19937 rng(11);
  for (int trial = 0; trial < 500; ++trial) {
    std::vector<std::uint8_t> bits(1 + rng() % 120);
    const bool runs = trial % 2 == 0;  // half of the trials biased to long runs
    std::uint8_t cur = 0;
    for (auto& b : bits) {
      if (!runs || rng() % 8 == 0) cur = rng() & 1U;
      b = cur;
    }
    const std::vector<std::uint8_t> s = stuff(bits);
    bool ok = false;
    EXPECT_EQ(destuff(s, ok), bits) << trial;
    EXPECT_TRUE(ok) << trial;
    EXPECT_EQ(stuffBits(bits.data(), static_cast<int>(bits.size())),
              static_cast<int>(s.size() - bits.size()))
        << trial;
  }
}

TEST(BusLoad, ActualFramesNeverExceedTheWorstCase) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 3000; ++trial) {
    Frame f;
    f.id = rng() & 0x7FFU;
    f.len = static_cast<std::uint8_t>(rng() % 9);
    const bool zeros = trial % 3 == 0;  // all-zero data stuffs the most
    for (auto& b : f.data) b = zeros ? 0 : static_cast<std::uint8_t>(rng());
    const int bits = stuffedFrameBits(f);
    EXPECT_LE(bits, worstCaseFrameBits(f.len)) << trial;
    EXPECT_GE(bits, 47 + 8 * f.len) << trial;
  }
}

TEST(BusLoad, CyclicBudgetOfThreeDrivesAtOneKilohertz) {
  NetworkConfig cfg;
  cfg.period_ns = 1'000'000;
  cfg.drives.resize(3);
  cfg.heartbeat_period_ms = 50;
  cfg.master_heartbeat_period_ms = 50;
  const BusLoadBudget b = busLoadBudget(cfg, 1e6);
  // SYNC 55 + 3 RPDO (4 bytes: 47 + 32 + 16 = 95) + 3 TPDO (8 bytes: 135) = 745 bits.
  EXPECT_EQ(b.frames_per_cycle, 7);
  EXPECT_EQ(b.bits_per_cycle, 55 + 3 * 95 + 3 * 135);
  EXPECT_NEAR(b.cyclic_load, 0.745, 1e-12);
  // Heartbeats: 4 frames of 1 byte (65 bits) every 50 ms = 5200 bit/s.
  EXPECT_NEAR(b.heartbeat_bits_per_s, 4 * 65 * 20.0, 1e-9);
  EXPECT_NEAR(b.total_load, 0.745 + 0.0052, 1e-12);
  EXPECT_EQ(b.worst_completion_bits, 745 + 65);
  EXPECT_LE(b.worst_completion_bits, 1000);
  // Why velocity 606Ch is not in a TPDO: 2 + 4 + 4 + 2 bytes need two TPDOs per drive, and three
  // more 4-byte frames make 745 + 3 x 95 = 1030 bits, more than the 1000 of one period.
  EXPECT_GT(b.bits_per_cycle + 3 * worstCaseFrameBits(4), 1000);
}

// velocity_pdo adds TPDO2 (606Ch, 4 bytes) per drive: the budget says what it costs.
TEST(BusLoad, TheVelocityPdoDoesNotFitThreeDrivesAtOneKilohertzOnOneMegabit) {
  NetworkConfig cfg;
  cfg.period_ns = 1'000'000;
  cfg.drives.resize(3);
  cfg.velocity_pdo = true;
  const BusLoadBudget b = busLoadBudget(cfg, 1e6);
  EXPECT_EQ(b.frames_per_cycle, 10);
  EXPECT_EQ(b.bits_per_cycle, 55 + 3 * 95 + 3 * 135 + 3 * 95);
  EXPECT_GT(b.cyclic_load, 1.0);
  cfg.period_ns = 2'000'000;  // at 500 Hz it fits
  EXPECT_NEAR(busLoadBudget(cfg, 1e6).cyclic_load, 1030.0 / 2000.0, 1e-12);
}

// sync_counter (1019h): the SYNC carries one byte, 65 bits instead of 55 (worst case).
TEST(BusLoad, TheSyncCounterByteCostsTenBitsPerCycle) {
  NetworkConfig cfg;
  cfg.period_ns = 1'000'000;
  cfg.drives.resize(3);
  const int without = busLoadBudget(cfg, 1e6).bits_per_cycle;
  cfg.sync_counter = 4;
  EXPECT_EQ(busLoadBudget(cfg, 1e6).bits_per_cycle, without + 10);
  EXPECT_EQ(worstCaseFrameBits(1) - worstCaseFrameBits(0), 10);
}

// More drives than the cycle allows are refused, with the load and the rate that would fit.
// Four drives at 1 kHz on 1 Mbit/s (the four-chain variant): SYNC 55 + 4 x (95 + 135) = 975
// bits, plus one heartbeat (65) ahead of them = 1040 > 1000: at most 961 Hz.
TEST(BusLoad, MoreDrivesThanTheCycleAllowsAreRefusedWithTheLoad) {
  NetworkConfig cfg;
  cfg.period_ns = 1'000'000;
  cfg.drives.resize(3);
  EXPECT_NO_THROW(requireCyclicFit(cfg, 1e6));  // 810 of 1000 bits
  EXPECT_NEAR(maxCycleRate(cfg, 1e6), 1e6 / 810.0, 1e-9);
  cfg.drives.resize(4);
  EXPECT_EQ(busLoadBudget(cfg, 1e6).worst_completion_bits, 1040);
  EXPECT_NEAR(maxCycleRate(cfg, 1e6), 1e6 / 1040.0, 1e-9);
  try {
    requireCyclicFit(cfg, 1e6);
    ADD_FAILURE() << "four drives at 1 kHz on 1 Mbit/s accepted";
  } catch (const std::invalid_argument& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("drives_can: 4 drives at 1000 Hz need up to 1040 bits per cycle"),
              std::string::npos)
        << m;
    EXPECT_NE(m.find("104.0% of 1000000 bit/s x 1 ms"), std::string::npos) << m;
    EXPECT_NE(m.find("at most 961 Hz"), std::string::npos) << m;
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
  }
  cfg.period_ns = 1'040'000;  // 961.5 Hz: exactly one period
  EXPECT_NO_THROW(requireCyclicFit(cfg, 1e6));
}

}  // namespace
}  // namespace pkm::canopen
