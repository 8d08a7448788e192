// The deployment files: docker-compose.yml is valid for docker-compose and runs the four
// services from one image with the same QoS profiles and config; the systemd units start the
// right executables with the common arguments; the Dockerfile builds with the repo's scripts.

#include <gtest/gtest.h>

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "run_command.hpp"

namespace pkm {
namespace {

namespace fs = std::filesystem;
const fs::path kDeploy = fs::path(PKM_SOURCE_DIR) / "deploy";

std::string readFile(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

const std::map<std::string, std::string> kServices = {{"gateway", "pkm-sim-gateway"},
                                                      {"estimator", "pkm-estimator"},
                                                      {"controller", "pkm-controller"},
                                                      {"supervisor", "pkm-supervisor"}};

TEST(Deploy, DockerComposeConfigIsValid) {
  if (test::runCommand("command -v docker-compose").exit_code != 0) {
    GTEST_SKIP() << "docker-compose is not installed (deploy/scripts/setup.sh installs it)";
  }
  const auto r = test::runCommand("docker-compose -f " + (kDeploy / "docker-compose.yml").string() +
                                  " config -q");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;
}

// A service's key, also through a YAML merge key (<<: *anchor), which yaml-cpp keeps as a map.
YAML::Node key(const YAML::Node& service, const std::string& k) {
  if (service[k]) return service[k];
  return service["<<"] ? service["<<"][k] : YAML::Node();
}

TEST(Deploy, DockerComposeRunsEveryServiceFromOneImageWithTheRepoProfiles) {
  const YAML::Node c = YAML::LoadFile((kDeploy / "docker-compose.yml").string());
  ASSERT_TRUE(c["services"]);
  EXPECT_EQ(c["services"].size(), kServices.size());
  for (const auto& [name, exe] : kServices) {
    const YAML::Node s = c["services"][name];
    ASSERT_TRUE(s) << name;
    EXPECT_EQ(key(s, "image").as<std::string>(), "pkm:latest") << name;
    EXPECT_EQ(key(s, "build")["dockerfile"].as<std::string>(), "deploy/Dockerfile");
    EXPECT_TRUE(fs::exists(kDeploy / key(s, "build")["context"].as<std::string>() /
                           key(s, "build")["dockerfile"].as<std::string>()));
    EXPECT_EQ(key(s, "network_mode").as<std::string>(), "host") << name;
    EXPECT_EQ(key(s, "ipc").as<std::string>(), "host")
        << name << ": a site profile with Fast DDS shared memory needs the host's /dev/shm";
    const YAML::Node cmd = key(s, "command");
    ASSERT_TRUE(cmd.IsSequence()) << name;
    EXPECT_EQ(cmd[0].as<std::string>(), exe);
    std::map<std::string, std::string> args;
    for (std::size_t i = 1; i + 1 < cmd.size(); i += 2) {
      args[cmd[i].as<std::string>()] = cmd[i + 1].as<std::string>();
    }
    EXPECT_EQ(args["--config"], "/etc/pkm/config.yaml") << name;
    EXPECT_EQ(args["--dds-profiles"], "/etc/pkm/pkm-profiles.xml") << name;
    // Real time as pkm launch sim: the supervisor 10 below the cyclic services, and the
    // capabilities and limits that SCHED_FIFO and mlockall need.
    EXPECT_EQ(args["--rt-priority"], name == "supervisor" ? "70" : "80") << name;
    const YAML::Node caps = key(s, "cap_add");
    std::set<std::string> cap_set;
    for (const auto& cap : caps) cap_set.insert(cap.as<std::string>());
    EXPECT_TRUE(cap_set.contains("SYS_NICE") && cap_set.contains("IPC_LOCK")) << name;
    EXPECT_EQ(key(s, "ulimits")["rtprio"].as<int>(), 99) << name;
    EXPECT_EQ(key(s, "ulimits")["memlock"].as<int>(), -1) << name;
    std::map<std::string, std::string> mounts;
    for (const auto& v : key(s, "volumes")) {
      const std::string m = v.as<std::string>();
      const auto colon = m.find(':');
      mounts[m.substr(colon + 1)] = m.substr(0, colon);
    }
    ASSERT_TRUE(mounts.contains("/etc/pkm/pkm-profiles.xml:ro")) << name;
    EXPECT_TRUE(fs::equivalent(kDeploy / mounts["/etc/pkm/pkm-profiles.xml:ro"],
                               kDeploy / "dds" / "pkm-profiles.xml"));
    ASSERT_TRUE(mounts.contains("/etc/pkm/config.yaml:ro")) << name;
    EXPECT_TRUE(fs::exists(kDeploy / mounts["/etc/pkm/config.yaml:ro"]));
  }
}

// "Key=value" lines of a unit's sections (repeated keys kept in order).
std::multimap<std::string, std::string> unitKeys(const fs::path& p) {
  std::multimap<std::string, std::string> out;
  std::istringstream in(readFile(p));
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#' || line[0] == '[') continue;
    const auto eq = line.find('=');
    if (eq != std::string::npos) out.emplace(line.substr(0, eq), line.substr(eq + 1));
  }
  return out;
}

TEST(Deploy, SystemdUnitsStartEachServiceWithTheCommonArguments) {
  const std::map<std::string, std::string> units = {
      {"pkm-gateway.service", "pkm-drive-gateway"},  // the rig's SocketCAN gateway
      {"pkm-sim-gateway.service", "pkm-sim-gateway"},
      {"pkm-estimator.service", "pkm-estimator"},
      {"pkm-controller.service", "pkm-controller"},
      {"pkm-supervisor.service", "pkm-supervisor"}};
  for (const auto& [unit, exe] : units) {
    const fs::path p = kDeploy / "systemd" / unit;
    ASSERT_TRUE(fs::exists(p)) << p;
    const auto keys = unitKeys(p);
    ASSERT_EQ(keys.count("ExecStart"), 1u) << unit;
    const std::string exec = keys.find("ExecStart")->second;
    EXPECT_EQ(exec.rfind("/usr/local/bin/" + exe + " ", 0), 0u) << unit << ": " << exec;
    EXPECT_NE(exec.find("--config /etc/pkm/config.yaml"), std::string::npos) << unit;
    EXPECT_NE(exec.find("--dds-profiles /etc/pkm/pkm-profiles.xml"), std::string::npos) << unit;
    EXPECT_NE(exec.find(unit == "pkm-supervisor.service" ? "--rt-priority 70" : "--rt-priority 80"),
              std::string::npos)
        << unit << ": " << exec;
    EXPECT_EQ(keys.find("LimitRTPRIO")->second, "99") << unit;
    EXPECT_EQ(keys.find("Restart")->second, "on-failure") << unit;
    EXPECT_EQ(keys.find("WantedBy")->second, "pkm.target") << unit;
  }
  const auto gw = unitKeys(kDeploy / "systemd" / "pkm-gateway.service");
  bool can = false;
  for (auto [it, end] = gw.equal_range("ExecStartPre"); it != end; ++it) {
    can |= it->second.find("ip link set can0 type can bitrate 1000000") != std::string::npos;
  }
  EXPECT_TRUE(can) << "the gateway sets can0 up at 1 Mbit/s (DESIGN.md)";
  EXPECT_NE(gw.find("ExecStart")->second.find("--transport socketcan:can0"), std::string::npos);
  const std::string target = readFile(kDeploy / "systemd" / "pkm.target");
  for (const char* s : {"pkm-gateway", "pkm-estimator", "pkm-controller", "pkm-supervisor"}) {
    EXPECT_NE(target.find(std::string(s) + ".service"), std::string::npos) << s;
  }
}

TEST(Deploy, DockerfileIsDebian12AndBuildsWithTheRepoScripts) {
  const std::string d = readFile(kDeploy / "Dockerfile");
  EXPECT_NE(d.find("FROM debian:12"), std::string::npos);
  EXPECT_NE(d.find("setup.sh"), std::string::npos);
  EXPECT_NE(d.find("/src/deploy/scripts/build.sh"), std::string::npos);
  EXPECT_NE(d.find("PKM_DDS_PROFILES=/etc/pkm/pkm-profiles.xml"), std::string::npos);
}

}  // namespace
}  // namespace pkm
