// drives_can: configuration and the per-drive scaling, against hand-computed values.

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <numbers>
#include <string>

#include "pkm/canopen/can_config.hpp"
#include "pkm/model/config_loader.hpp"

namespace pkm::canopen {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(DriveScaling, PositionAndTorqueByHand) {
  DriveScaling s;
  s.encoder_counts = 20000;
  s.gear_ratio = 1.0;
  s.direction = 1;
  s.zero = 0.0;
  s.rated_torque = 2.5;
  EXPECT_EQ(s.counts(kPi / 2), 5000);  // a quarter turn of a 20000-count encoder
  EXPECT_NEAR(s.jointAngle(5000), kPi / 2, 1e-15);
  EXPECT_EQ(s.permille(5.0), 2000);  // 5 N m = 2 x rated 2.5 N m
  EXPECT_NEAR(s.jointTorque(-1000), -2.5, 1e-15);
  EXPECT_NEAR(s.torqueQuantum(), 2.5e-3, 1e-18);
  // Geared, reversed, offset: 2 motor turns per joint turn, direction -1, zero at 0.1 rad.
  DriveScaling g = s;
  g.gear_ratio = 2.0;
  g.direction = -1;
  g.zero = 0.1;
  EXPECT_EQ(g.counts(0.1 + kPi / 2), -10000);
  EXPECT_NEAR(g.jointAngle(-10000), 0.1 + kPi / 2, 1e-15);
  EXPECT_EQ(g.permille(5.0), -1000);  // 5 N m at the joint = 2.5 N m at the motor, reversed
  EXPECT_NEAR(g.jointTorque(-1000), 5.0, 1e-15);
  EXPECT_NEAR(g.jointVelocity(g.countsPerSecond(3.0)), 3.0, 1e-12);
  EXPECT_NEAR(g.countsPerSecond(2 * kPi), -40000.0, 1e-9);  // one joint turn per second
  // Saturation to the object ranges.
  EXPECT_EQ(s.permille(1e9), 32767);
  EXPECT_EQ(s.permille(-1e9), -32768);
  EXPECT_EQ(s.permille(std::nan("")), 0);
  EXPECT_EQ(s.counts(1e12), 2147483647);
}

TEST(CanConfig, TheRigFile) {
  const auto m = model::loadMechanism(PKM_RIG_CAN_CONFIG);
  const CanBusConfig c = loadCanConfig(PKM_RIG_CAN_CONFIG, m);
  EXPECT_EQ(c.transport, "socketcan:can0");
  EXPECT_EQ(c.bitrate, 1000000);
  ASSERT_EQ(c.network.drives.size(), 3U);
  for (int k = 0; k < 3; ++k) {
    const DriveConfig& d = c.network.drives[static_cast<std::size_t>(k)];
    EXPECT_EQ(d.node_id, k + 1);
    EXPECT_EQ(d.joint, k);  // theta1..theta3
    EXPECT_EQ(d.scaling.encoder_counts, 20000);
    EXPECT_EQ(d.scaling.direction, 1);
    EXPECT_DOUBLE_EQ(d.scaling.rated_torque, 2.5);
    EXPECT_DOUBLE_EQ(d.torque_limit, 5.0);
  }
  EXPECT_EQ(c.network.heartbeat_timeout_ns, 250'000'000);
  EXPECT_EQ(c.network.quick_stop_option, 6);
  EXPECT_FALSE(c.network.velocity_pdo);
}

std::string withCanSection(const std::string& drives_can) {
  std::ifstream in(PKM_RIG_CONFIG);
  std::string yaml((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return yaml + "\n" + drives_can;
}

std::string loadError(const std::string& drives_can) {
  const std::string path = testing::TempDir() + "/pkm-can-config-test.yaml";
  std::ofstream(path) << withCanSection(drives_can);
  try {
    const auto m = model::loadMechanism(path);
    loadCanConfig(path, m);
  } catch (const model::ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(CanConfig, ErrorsNameTheKey) {
  const std::string three =
      "    - {joint: theta2, node_id: 2, rated_torque: 2.5}\n"
      "    - {joint: theta3, node_id: 3, rated_torque: 2.5}\n";
  EXPECT_EQ(
      loadError("drives_can:\n  drives:\n    - {joint: theta1, node_id: 1, rated_torque: 2.5}\n" +
                three),
      "");
  EXPECT_NE(
      loadError("drives_can:\n  drives:\n    - {joint: theta1, node_id: 2, rated_torque: 2.5}\n" +
                three)
          .find("node_id 2 used twice"),
      std::string::npos);
  EXPECT_NE(
      loadError("drives_can:\n  drives:\n" + three).find("no entry for actuated joint theta1"),
      std::string::npos);
  EXPECT_NE(loadError("drives_can:\n  drives:\n    - {joint: theta1, node_id: 1, rated_torque: "
                      "2.5, gear_ratio: 2}\n" +
                      three)
                .find("drives_can.drives[0].gear_ratio"),
            std::string::npos);
  EXPECT_NE(loadError("drives_can:\n  drives:\n    - {joint: theta1, node_id: 1, rated_torque: "
                      "2.5, direction: 2}\n" +
                      three)
                .find("drives_can.drives[0].direction"),
            std::string::npos);
  EXPECT_NE(
      loadError("drives_can:\n  drives:\n    - {joint: phi1, node_id: 1, rated_torque: 2.5}\n" +
                three)
          .find("not actuated"),
      std::string::npos);
  EXPECT_NE(loadError("drives_can:\n  velocity_pdo: sometimes\n  drives:\n    - {joint: theta1, "
                      "node_id: 1, rated_torque: 2.5}\n" +
                      three)
                .find("drives_can.velocity_pdo"),
            std::string::npos);
  EXPECT_NE(loadError("drives_can:\n  bogus: 1\n  drives:\n    - {joint: theta1, node_id: 1, "
                      "rated_torque: 2.5}\n" +
                      three)
                .find("drives_can.bogus: unknown key"),
            std::string::npos);
  EXPECT_NE(loadError("drives_can:\n  heartbeat_period_ms: 300\n  drives:\n    - {joint: theta1, "
                      "node_id: 1, rated_torque: 2.5}\n" +
                      three)
                .find("heartbeat_timeout_ms"),
            std::string::npos);
  EXPECT_NE(loadError("drives_can:\n  drives:\n    - {joint: theta1, node_id: 1}\n" + three)
                .find("rated_torque"),
            std::string::npos);
}

}  // namespace
}  // namespace pkm::canopen
