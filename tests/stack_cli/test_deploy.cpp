// The deployment files: docker-compose.yml is valid for docker-compose and runs the four
// services and the demo from one image with the same QoS profiles and config; the systemd units
// start the right executables with the common arguments; `cmake --install` puts binaries,
// /etc/pkm and the units in place and systemd-analyze accepts the installed units; the
// Dockerfiles build no tests and run without the toolchain. (The compose demo itself, with a
// Docker engine: deploy/scripts/test-compose.sh, ctest deploy_compose_demo.)

#include <gtest/gtest.h>

#include <yaml-cpp/yaml.h>

#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <vector>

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
// The mechanism file every container reads: PKM_RIG_CONFIG in the mounted PKM_CONFIG_DIR.
const std::string kComposeConfig = "/etc/pkm/config/${PKM_RIG_CONFIG:-hkust-rig.yaml}";

TEST(Deploy, DockerComposeConfigIsValid) {
  if (test::runCommand("command -v docker-compose").exit_code != 0) {
    GTEST_SKIP() << "docker-compose is not installed (deploy/scripts/setup.sh installs it)";
  }
  const auto r = test::runCommand("docker-compose -f " + (kDeploy / "docker-compose.yml").string() +
                                  " config -q");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;
  // The stack, the demo and the Discovery Server (started only with --profile discovery: the
  // profiles key is checked below; docker-compose 1.29 lists profiled services here too).
  const auto services = test::runCommand(
      "docker-compose -f " + (kDeploy / "docker-compose.yml").string() + " config --services");
  std::set<std::string> names;
  std::istringstream in(services.out);
  for (std::string l; std::getline(in, l);) names.insert(l);
  EXPECT_EQ(names, (std::set<std::string>{"gateway", "estimator", "controller", "supervisor",
                                          "demo", "discovery"}))
      << services.out << services.err;
}

// The secured variant (docker-compose.security.yml on top): valid for docker-compose, every
// service of the stack and the demo with PKM_SECURITY and the host's PKI mounted read-only;
// without PKM_SECURITY_DIR docker-compose refuses it, naming the variable.
TEST(Deploy, SecuredDockerComposeMountsThePkiReadOnly) {
  if (test::runCommand("command -v docker-compose").exit_code != 0) {
    GTEST_SKIP() << "docker-compose is not installed (deploy/scripts/setup.sh installs it)";
  }
  const std::string files = " -f " + (kDeploy / "docker-compose.yml").string() + " -f " +
                            (kDeploy / "docker-compose.security.yml").string();
  const auto valid =
      test::runCommand("PKM_SECURITY_DIR=/etc/pkm/security docker-compose" + files + " config -q");
  EXPECT_EQ(valid.exit_code, 0) << valid.err;
  EXPECT_TRUE(valid.err.empty()) << valid.err;
  const auto unset =
      test::runCommand("env -u PKM_SECURITY_DIR docker-compose" + files + " config -q");
  EXPECT_NE(unset.exit_code, 0);
  EXPECT_NE(unset.err.find("PKM_SECURITY_DIR"), std::string::npos) << unset.err;
  const auto merged =
      test::runCommand("PKM_SECURITY_DIR=/etc/pkm/security docker-compose" + files + " config");
  ASSERT_EQ(merged.exit_code, 0) << merged.err;
  const YAML::Node c = YAML::Load(merged.out);
  for (const char* name : {"gateway", "estimator", "controller", "supervisor", "demo"}) {
    const YAML::Node svc = c["services"][name];
    ASSERT_TRUE(svc) << name;
    EXPECT_EQ(svc["environment"]["PKM_SECURITY"].as<std::string>(""), "/etc/pkm/security") << name;
    std::set<std::string> volumes;
    for (const auto& v : svc["volumes"]) volumes.insert(v.as<std::string>());
    EXPECT_TRUE(volumes.contains("/etc/pkm/security:/etc/pkm/security:ro")) << name;
    // The rest of the service is docker-compose.yml's.
    EXPECT_TRUE(
        volumes.contains(kDeploy.string() + "/dds/pkm-profiles.xml:/etc/pkm/pkm-profiles.xml:ro"))
        << name;
  }
}

// A service's key, also through a YAML merge key (<<: *anchor), which yaml-cpp keeps as a map.
YAML::Node key(const YAML::Node& service, const std::string& k) {
  if (service[k]) return service[k];
  return service["<<"] ? service["<<"][k] : YAML::Node();
}

std::set<std::string> strings(const YAML::Node& seq) {
  std::set<std::string> out;
  for (const auto& v : seq) out.insert(v.as<std::string>());
  return out;
}

TEST(Deploy, DockerComposeRunsEveryServiceFromOneImageWithTheRepoProfiles) {
  const YAML::Node c = YAML::LoadFile((kDeploy / "docker-compose.yml").string());
  ASSERT_TRUE(c["services"]);
  EXPECT_EQ(c["services"].size(), kServices.size() + 2) << "the four services, demo, discovery";
  for (const auto& [name, exe] : kServices) {
    const YAML::Node s = c["services"][name];
    ASSERT_TRUE(s) << name;
    EXPECT_EQ(key(s, "image").as<std::string>(), "pkm:latest") << name;
    EXPECT_EQ(key(s, "build")["dockerfile"].as<std::string>(), "deploy/Dockerfile");
    EXPECT_TRUE(fs::exists(kDeploy / key(s, "build")["context"].as<std::string>() /
                           key(s, "build")["dockerfile"].as<std::string>()));
    // Nothing outside the host's network: the builds and the containers use it.
    EXPECT_EQ(key(s, "build")["network"].as<std::string>(), "host") << name;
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
    EXPECT_EQ(args["--config"], kComposeConfig) << name;
    EXPECT_EQ(key(s, "environment")["PKM_CONFIG"].as<std::string>(), kComposeConfig) << name;
    EXPECT_EQ(args["--dds-profiles"], "/etc/pkm/pkm-profiles.xml") << name;
    // Real time as pkm launch sim: the supervisor 10 below the cyclic services, and the
    // capabilities that SCHED_FIFO and mlockall need. No ulimits: raising RLIMIT_RTPRIO fails
    // to start a container where the host's hard limit is 0.
    EXPECT_EQ(args["--rt-priority"], name == "supervisor" ? "70" : "80") << name;
    const std::set<std::string> caps = strings(key(s, "cap_add"));
    EXPECT_TRUE(caps.contains("SYS_NICE") && caps.contains("IPC_LOCK")) << name;
    EXPECT_FALSE(key(s, "ulimits")) << name;
    std::map<std::string, std::string> mounts;
    for (const auto& v : key(s, "volumes")) {
      const std::string m = v.as<std::string>();
      const auto colon = m.find(':', m.rfind('}') == std::string::npos ? 0 : m.rfind('}'));
      mounts[m.substr(colon + 1)] = m.substr(0, colon);
    }
    ASSERT_TRUE(mounts.contains("/etc/pkm/pkm-profiles.xml:ro")) << name;
    EXPECT_TRUE(fs::equivalent(kDeploy / mounts["/etc/pkm/pkm-profiles.xml:ro"],
                               kDeploy / "dds" / "pkm-profiles.xml"));
    ASSERT_EQ(mounts["/etc/pkm/config:ro"], "${PKM_CONFIG_DIR:-./config}") << name;
    EXPECT_TRUE(fs::exists(kDeploy / "config" / "hkust-rig.yaml"));
  }
  // The one-shot operator and the Discovery Server (only with --profile discovery).
  EXPECT_EQ(key(c["services"]["demo"], "command")[0].as<std::string>(), "pkm-demo-circle");
  EXPECT_EQ(strings(c["services"]["demo"]["depends_on"]),
            (std::set<std::string>{"gateway", "estimator", "controller", "supervisor"}));
  const YAML::Node ds = c["services"]["discovery"];
  EXPECT_EQ(key(ds, "command")[0].as<std::string>(), "pkm-discovery-server");
  EXPECT_EQ(strings(ds["profiles"]), std::set<std::string>{"discovery"});
  EXPECT_EQ(key(ds, "stop_signal").as<std::string>(), "SIGINT")
      << "Fast DDS 2.9.1's server stops on SIGINT only";
  EXPECT_TRUE(key(ds, "environment")["PKM_DISCOVERY_SERVER"]) << "passed from the host";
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

std::string only(const std::multimap<std::string, std::string>& keys, const std::string& k) {
  return keys.count(k) == 1 ? keys.find(k)->second : "(" + std::to_string(keys.count(k)) + " x)";
}

// The services' units and the paths they name, in the templates (@PKM_BINDIR@, @PKM_CONFDIR@)
// or as installed (bindir, confdir).
void expectServiceUnits(const fs::path& dir, const std::string& suffix, const std::string& bindir,
                        const std::string& confdir) {
  const std::map<std::string, std::string> units = {
      {"pkm-gateway.service", "pkm-drive-gateway"},  // the rig's SocketCAN gateway
      {"pkm-sim-gateway.service", "pkm-sim-gateway"},
      {"pkm-estimator.service", "pkm-estimator"},
      {"pkm-controller.service", "pkm-controller"},
      {"pkm-supervisor.service", "pkm-supervisor"}};
  for (const auto& [unit, exe] : units) {
    const fs::path p = dir / (unit + suffix);
    ASSERT_TRUE(fs::exists(p)) << p;
    const auto keys = unitKeys(p);
    const std::string exec = only(keys, "ExecStart");
    EXPECT_EQ(exec.rfind(bindir + "/" + exe + " ", 0), 0u) << unit << ": " << exec;
    EXPECT_NE(exec.find("--config " + confdir + "/config.yaml"), std::string::npos) << unit;
    EXPECT_NE(exec.find("--dds-profiles " + confdir + "/pkm-profiles.xml"), std::string::npos)
        << unit;
    EXPECT_NE(exec.find(unit == "pkm-supervisor.service" ? "--rt-priority 70" : "--rt-priority 80"),
              std::string::npos)
        << unit << ": " << exec;
    EXPECT_EQ(only(keys, "EnvironmentFile"), "-" + confdir + "/pkm.env") << unit;
    EXPECT_EQ(only(keys, "KillSignal"), "SIGINT") << unit;
    EXPECT_EQ(only(keys, "LimitRTPRIO"), "99") << unit;
    EXPECT_EQ(only(keys, "Restart"), "on-failure") << unit;
    EXPECT_EQ(only(keys, "WantedBy"), "pkm.target") << unit;
    // DDS Security's PKI (PKM_SECURITY in pkm.env) read-only, the CAs' keys out of reach.
    EXPECT_EQ(only(keys, "ReadOnlyPaths"), "-" + confdir + "/security") << unit;
    EXPECT_EQ(only(keys, "InaccessiblePaths"), "-" + confdir + "/security/ca-private") << unit;
  }
  const auto gw = unitKeys(dir / ("pkm-gateway.service" + suffix));
  bool can = false;
  for (auto [it, end] = gw.equal_range("ExecStartPre"); it != end; ++it) {
    can |= it->second.find("ip link set can0 type can bitrate 1000000") != std::string::npos;
  }
  EXPECT_TRUE(can) << "the gateway sets can0 up at 1 Mbit/s (DESIGN.md)";
  EXPECT_NE(only(gw, "ExecStart").find("--transport socketcan:can0"), std::string::npos);
  const std::string target = readFile(dir / ("pkm.target" + suffix));
  for (const char* s : {"pkm-gateway", "pkm-estimator", "pkm-controller", "pkm-supervisor"}) {
    EXPECT_NE(target.find(std::string(s) + ".service"), std::string::npos) << s;
  }
  // The Discovery Server: the env file is required (it holds PKM_DISCOVERY_SERVER), and Fast DDS
  // 2.9.1's server stops on SIGINT only.
  const auto ds = unitKeys(dir / ("pkm-discovery.service" + suffix));
  EXPECT_EQ(only(ds, "ExecStart"), bindir + "/pkm-discovery-server");
  EXPECT_EQ(only(ds, "EnvironmentFile"), confdir + "/pkm.env");
  EXPECT_EQ(only(ds, "KillSignal"), "SIGINT");
  EXPECT_EQ(only(ds, "WantedBy"), "pkm.target");
}

TEST(Deploy, SystemdUnitTemplatesStartEachServiceWithTheCommonArguments) {
  expectServiceUnits(kDeploy / "systemd", ".in", "@PKM_BINDIR@", "@PKM_CONFDIR@");
}

// cmake --install of this build into a temporary root (DESTDIR), with the prefix given at
// install time; the tree is removed at the end.
class Installed {
 public:
  explicit Installed(const std::string& prefix) {
    char templ[] = "/tmp/pkm-install-XXXXXX";
    if (mkdtemp(templ) != nullptr) root_ = templ;
    result_ = test::runCommand("DESTDIR=" + root_.string() +
                               " cmake --install " PKM_BINARY_DIR " --prefix " + prefix);
  }
  ~Installed() {
    std::error_code ec;
    if (!root_.empty()) fs::remove_all(root_, ec);
  }
  Installed(const Installed&) = delete;
  Installed& operator=(const Installed&) = delete;
  const fs::path& root() const { return root_; }
  const test::CommandResult& result() const { return result_; }

 private:
  fs::path root_;
  test::CommandResult result_;
};

const std::vector<std::string> kInstalledPrograms = {"pkm",
                                                     "pkm-sim-gateway",
                                                     "pkm-drive-gateway",
                                                     "pkm-drive-emulator",
                                                     "pkm-estimator",
                                                     "pkm-controller",
                                                     "pkm-supervisor",
                                                     "pkm-discovery-server",
                                                     "pkm-demo-circle"};

TEST(Deploy, InstallPutsTheBinariesConfigurationAndUnitsInPlace) {
  const Installed in("/opt/pkm");  // not the default: the units must follow the prefix
  ASSERT_EQ(in.result().exit_code, 0) << in.result().out << in.result().err;
  for (const auto& p : kInstalledPrograms) {
    const fs::path f = in.root() / "opt/pkm/bin" / p;
    EXPECT_TRUE(fs::is_regular_file(f) && access(f.c_str(), X_OK) == 0) << f;
  }
  const fs::path etc = in.root() / "etc/pkm";
  for (const char* f :
       {"pkm-profiles.xml", "config.yaml", "hkust-rig.yaml", "hkust-rig-can.yaml"}) {
    EXPECT_TRUE(fs::is_regular_file(etc / f)) << etc / f;
  }
  EXPECT_EQ(readFile(etc / "config.yaml"), readFile(kDeploy / "config" / "hkust-rig-can.yaml"))
      << "the rig's config is the CAN one";
  EXPECT_EQ(readFile(etc / "pkm-profiles.xml"), readFile(kDeploy / "dds" / "pkm-profiles.xml"));
  const std::string env = readFile(etc / "pkm.env");
  EXPECT_NE(env.find("\nPKM_DDS_DOMAIN=0\n"), std::string::npos) << env;
  EXPECT_NE(env.find("\nPKM_DDS_PROFILES=/etc/pkm/pkm-profiles.xml\n"), std::string::npos) << env;
  EXPECT_NE(env.find("\nPKM_CONFIG=/etc/pkm/config.yaml\n"), std::string::npos) << env;
  EXPECT_NE(env.find("#PKM_DISCOVERY_SERVER="), std::string::npos) << env;
  EXPECT_NE(env.find("\n#PKM_SECURITY=/etc/pkm/security\n"), std::string::npos) << env;
  EXPECT_EQ(env.find('@'), std::string::npos) << "a template variable left: " << env;
  EXPECT_TRUE(fs::is_regular_file(in.root() / "opt/pkm/lib/sysusers.d/pkm.conf"));
  expectServiceUnits(in.root() / "opt/pkm/lib/systemd/system", "", "/opt/pkm/bin", "/etc/pkm");
}

// systemd's own judgement of the installed units: systemd-analyze verify --root on the
// temporary root, completed with what the rig's Debian has outside pkm (systemd's units,
// iproute2's ip for the gateway's ExecStartPre), so that every name a unit uses resolves.
TEST(Deploy, InstalledUnitsPassSystemdAnalyzeVerify) {
  if (test::runCommand("command -v systemd-analyze").exit_code != 0) {
    GTEST_SKIP() << "systemd-analyze is not installed (deploy/scripts/setup.sh installs systemd)";
  }
  const Installed in("/usr/local");
  ASSERT_EQ(in.result().exit_code, 0) << in.result().out << in.result().err;
  const fs::path r = in.root();
  const fs::path unit_dir = r / "usr/local/lib/systemd/system";
  // Debian 12 has a merged /usr: /sbin is /usr/sbin.
  fs::create_directories(r / "usr/lib/systemd");
  fs::create_directories(r / "usr/sbin");
  fs::create_symlink("usr/sbin", r / "sbin");
  fs::create_symlink("usr/bin", r / "bin");
  fs::create_symlink("usr/lib", r / "lib");
  fs::copy("/usr/lib/systemd/system", r / "usr/lib/systemd/system",
           fs::copy_options::recursive | fs::copy_options::copy_symlinks);
  fs::copy_file("/usr/sbin/ip", r / "usr/sbin/ip");
  std::vector<std::string> units;
  for (const auto& e : fs::directory_iterator(unit_dir)) units.push_back(e.path().filename());
  std::sort(units.begin(), units.end());
  EXPECT_EQ(units, (std::vector<std::string>{"pkm-controller.service", "pkm-discovery.service",
                                             "pkm-estimator.service", "pkm-gateway.service",
                                             "pkm-sim-gateway.service", "pkm-supervisor.service",
                                             "pkm.target"}));
  for (const auto& u : units) {
    const auto v = test::runCommand("systemd-analyze verify --root=" + r.string() + " " +
                                    (unit_dir / u).string().substr(r.string().size()));
    EXPECT_EQ(v.exit_code, 0) << u << ": " << v.out << v.err;
    EXPECT_TRUE(v.out.empty() && v.err.empty()) << u << ": warnings:\n" << v.out << v.err;
  }
}

TEST(Deploy, DiscoveryServerScriptRejectsABadAddressInOneLine) {
  const std::string script = (kDeploy / "scripts" / "pkm-discovery-server").string();
  for (const std::string bad :
       {"", "127.0.0.1", "127.0.0.1:port", "127.0.0.1:0", "127.0.0.1:70000", ":11811"}) {
    const auto r = test::runCommand("PKM_DISCOVERY_SERVER='" + bad + "' " + script);
    EXPECT_EQ(r.exit_code, 1) << "'" << bad << "': " << r.out << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_NE(r.err.find(bad.empty() ? "PKM_DISCOVERY_SERVER" : "'" + bad + "'"), std::string::npos)
        << r.err;
  }
  const auto r = test::runCommand("PKM_DISCOVERY_SERVER='127.0.0.1:11811' " + script + " --id 1");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("no entry for server id 1"), std::string::npos) << r.err;
}

// The real server (fast-discovery-server) on loopback, entry 1 of a two-server list, stopped by
// SIGINT as the unit and compose stop it: it must come up with that id and address and shut down.
TEST(Deploy, DiscoveryServerScriptRunsFastDdsServerForItsEntryAndStopsOnSigint) {
  if (test::runCommand("command -v fast-discovery-server").exit_code != 0) {
    GTEST_SKIP() << "fast-discovery-server is not installed (setup.sh installs fastdds-tools)";
  }
  const std::string script = (kDeploy / "scripts" / "pkm-discovery-server").string();
  const int port = 20000 + static_cast<int>(getpid() % 10000);
  const std::string list =
      "127.0.0.1:" + std::to_string(port + 1) + ";127.0.0.1:" + std::to_string(port);
  // The script execs the server, so $! is the server: SIGINT once it says it runs (polled).
  const auto r = test::runCommand(
      "log=$(mktemp); PKM_DISCOVERY_SERVER='" + list + "' PKM_DISCOVERY_SERVER_ID=1 " + script +
      " >$log 2>&1 & pid=$!; i=0; until grep -q 'Server is running' $log; do i=$((i+1)); "
      "[ $i -gt 300 ] && break; sleep 0.1; done; kill -INT $pid; wait $pid; echo rc=$?; "
      "cat $log; rm -f $log");
  EXPECT_NE(r.out.find("rc=0"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("Server ID:          1"), std::string::npos) << r.out;
  // With -x the profile's protocol wins over the tool's: pkm's profile must keep it a SERVER
  // (a SIMPLE participant on the server's port serves no client).
  EXPECT_NE(r.out.find("Participant Type:   SERVER"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("pkm-discovery-server.xml"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("UDPv4:[127.0.0.1]:" + std::to_string(port)), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("Server shut down"), std::string::npos) << r.out;
}

TEST(Deploy, DiscoveryServerScriptNamesAnUnreadableProfile) {
  const std::string script = (kDeploy / "scripts" / "pkm-discovery-server").string();
  const auto r = test::runCommand(
      "PKM_DISCOVERY_SERVER=127.0.0.1:11811 "
      "PKM_DISCOVERY_SERVER_PROFILE=/nonexistent/server.xml " +
      script + " 2>&1; echo rc=$?");
  EXPECT_NE(r.out.find("rc=1"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("cannot read /nonexistent/server.xml"), std::string::npos) << r.out;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 2) << "one line, then rc: " << r.out;
}

TEST(Deploy, DockerfilesStartFromAPlainDebian12AndRunWithoutTheToolchain) {
  const std::string d = readFile(kDeploy / "Dockerfile");
  EXPECT_NE(d.find("ARG BASE=debian:12"), std::string::npos);
  EXPECT_NE(d.find("FROM ${BASE} AS build"), std::string::npos);
  EXPECT_NE(d.find("setup.sh --build"), std::string::npos);
  EXPECT_NE(d.find("/src/deploy/scripts/build.sh"), std::string::npos);
  EXPECT_NE(d.find("-DPKM_BUILD_TESTS=OFF"), std::string::npos) << "the image builds no tests";
  // The runtime stage is the same in both Dockerfiles, apart from where /stage comes from.
  const std::string runtime = d.substr(d.rfind("\nFROM ${BASE}\n"));
  std::string prebuilt = readFile(kDeploy / "Dockerfile.prebuilt");
  prebuilt = prebuilt.substr(prebuilt.rfind("\nFROM ${BASE}\n"));
  EXPECT_NE(runtime.find("setup.sh --runtime"), std::string::npos);
  EXPECT_NE(runtime.find("PKM_DDS_PROFILES=/etc/pkm/pkm-profiles.xml"), std::string::npos);
  auto code = [](const std::string& s) {  // the instructions, without comments
    std::string out;
    std::istringstream in(s);
    for (std::string l; std::getline(in, l);) {
      if (!l.empty() && l[0] != '#') out += l + "\n";
    }
    return out;
  };
  std::string a = code(runtime), b = code(prebuilt);
  const std::string from_build = "COPY --from=build /stage/ /\n", from_ctx = "COPY stage/ /\n";
  ASSERT_NE(a.find(from_build), std::string::npos);
  ASSERT_NE(b.find(from_ctx), std::string::npos);
  a.replace(a.find(from_build), from_build.size(), from_ctx);
  EXPECT_EQ(a, b);
}

}  // namespace
}  // namespace pkm
