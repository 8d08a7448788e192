// ROS 2 names (issue 13): the stack started with --ros2-names is what a ROS 2 tool expects on
// the wire. The ROS 2 interface package idl/ros2/pkm (.msg files) is translated by Debian's
// `rosidl translate --to idl` and compiled by Cyclone's idlc at build time (CMakeLists.txt);
// cyclone_ros2_probe subscribes with those types under rt/pkm/<name> and
// pkm::msg::dds_::<Type>_, as rmw_cyclonedds would, and what it decodes must equal, field by
// field, what `pkm echo --ros2-names` prints. The package itself is checked against
// idl/pkm_msgs.idl: one message per struct, the same fields in the same order with the types
// whose CDR is the same, and the enums' values as constants.

#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "pkm/process/process.hpp"
#include "private_network.hpp"
#include "run_command.hpp"
#include "stack_harness.hpp"

namespace pkm::test {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;

const fs::path kPackage = PKM_ROS2_PACKAGE;  // idl/ros2/pkm

std::string readFile(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string withoutComments(std::string text) {
  text = std::regex_replace(text, std::regex(R"(//[^\n]*)"), "");
  return std::regex_replace(text, std::regex(R"(#[^\n]*)"), "");  // .msg comments
}

// ---- the package against idl/pkm_msgs.idl ----

struct IdlModel {
  std::map<std::string, std::vector<std::string>> enums;  // name -> enumerators in order
  std::map<std::string, std::vector<std::pair<std::string, std::string>>> structs;  // members
  std::map<std::string, std::string> constants;                                     // name -> value
};

IdlModel parseIdl(const std::string& text_in) {
  const std::string text = withoutComments(text_in);
  IdlModel m;
  const std::regex en(R"(enum\s+(\w+)\s*\{([^}]*)\})");
  for (std::sregex_iterator it(text.begin(), text.end(), en), end; it != end; ++it) {
    std::vector<std::string> names;
    const std::string body = (*it)[2];
    const std::regex word(R"(\w+)");
    for (std::sregex_iterator w(body.begin(), body.end(), word); w != end; ++w)
      names.push_back(w->str());
    m.enums[(*it)[1]] = names;
  }
  const std::regex st(R"(struct\s+(\w+)\s*\{([^}]*)\})");
  const std::regex member(R"(\s*([^;]*\S)\s+(\w+)\s*;)");
  for (std::sregex_iterator it(text.begin(), text.end(), st), end; it != end; ++it) {
    const std::string body = (*it)[2];
    auto& members = m.structs[(*it)[1]];
    for (std::sregex_iterator f(body.begin(), body.end(), member); f != end; ++f)
      members.emplace_back(std::regex_replace((*f)[1].str(), std::regex(R"(\s+)"), " "), (*f)[2]);
  }
  const std::regex cst(R"(const\s+[\w ]+\s+(\w+)\s*=\s*(\w+)\s*;)");
  for (std::sregex_iterator it(text.begin(), text.end(), cst), end; it != end; ++it)
    m.constants[(*it)[1]] = (*it)[2];
  return m;
}

// The .msg type whose CDR equals that of an IDL member type (ROS 2 .msg -> IDL mapping of
// rosidl: float64 = double, int32 = long, uint64 = unsigned long long, bool = boolean,
// T[<=N] = sequence<T, N>, string<=N = string<N>; an IDL enum is 32 bits: uint32).
std::string msgType(const std::string& idl, const IdlModel& m) {
  static const std::map<std::string, std::string> basic = {{"unsigned long long", "uint64"},
                                                           {"long long", "int64"},
                                                           {"unsigned long", "uint32"},
                                                           {"long", "int32"},
                                                           {"double", "float64"},
                                                           {"boolean", "bool"}};
  if (const auto b = basic.find(idl); b != basic.end()) return b->second;
  if (m.enums.contains(idl)) return "uint32";
  if (m.structs.contains(idl)) return idl;
  std::smatch s;
  if (std::regex_match(idl, s, std::regex(R"(sequence\s*<\s*(.*\S)\s*,\s*(\w+)\s*>)"))) {
    std::string bound = s[2];
    if (const auto c = m.constants.find(bound); c != m.constants.end()) bound = c->second;
    return msgType(s[1], m) + "[<=" + bound + "]";
  }
  if (std::regex_match(idl, s, std::regex(R"(string\s*<\s*(\d+)\s*>)")))
    return "string<=" + s[1].str();
  return "?" + idl;
}

struct MsgFile {
  std::vector<std::pair<std::string, std::string>> fields;  // type, name
  std::map<std::string, std::string> constants;             // NAME -> value
};

MsgFile parseMsg(const fs::path& p) {
  MsgFile f;
  std::istringstream in(withoutComments(readFile(p)));
  std::string line;
  const std::regex constant(R"(\s*(\S+)\s+([A-Z][A-Z0-9_]*)\s*=\s*(\S+)\s*)");
  const std::regex field(R"(\s*(\S+)\s+([a-z][a-z0-9_]*)\s*)");
  std::smatch s;
  while (std::getline(in, line)) {
    if (std::regex_match(line, s, constant)) {
      f.constants[s[2]] = s[3];
    } else if (std::regex_match(line, s, field)) {
      f.fields.emplace_back(s[1], s[2]);
    } else {
      EXPECT_TRUE(std::regex_match(line, std::regex(R"(\s*)"))) << p << ": '" << line << "'";
    }
  }
  return f;
}

TEST(Ros2Package, EveryIdlStructIsAMessageWithTheSameWireFormat) {
  const IdlModel idl = parseIdl(readFile(PKM_IDL));
  ASSERT_EQ(idl.structs.size(), 10u);
  std::set<std::string> msgs;
  for (const auto& e : fs::directory_iterator(kPackage / "msg")) {
    if (e.path().extension() == ".msg") msgs.insert(e.path().stem());
  }
  std::set<std::string> structs;
  for (const auto& [name, members] : idl.structs) structs.insert(name);
  EXPECT_EQ(msgs, structs) << "one .msg per struct of idl/pkm_msgs.idl";
  const std::string cmake = readFile(kPackage / "CMakeLists.txt");
  for (const auto& [name, members] : idl.structs) {
    EXPECT_NE(cmake.find("\"msg/" + name + ".msg\""), std::string::npos)
        << name << " in rosidl_generate_interfaces";
    if (!msgs.contains(name)) continue;
    const MsgFile msg = parseMsg(kPackage / "msg" / (name + ".msg"));
    std::vector<std::pair<std::string, std::string>> want;
    for (const auto& [type, field] : members) want.emplace_back(msgType(type, idl), field);
    EXPECT_EQ(msg.fields, want) << name << ": fields in IDL order, types of the same CDR";
    // Every enum the struct uses: all its values, as constants of the enum's value.
    for (const auto& [type, field] : members) {
      std::smatch s;
      std::string t = type;
      if (std::regex_match(type, s, std::regex(R"(sequence\s*<\s*(\w+)\s*,.*)"))) t = s[1];
      const auto e = idl.enums.find(t);
      if (e == idl.enums.end()) continue;
      for (std::size_t v = 0; v < e->second.size(); ++v) {
        const auto c = msg.constants.find(e->second[v]);
        EXPECT_TRUE(c != msg.constants.end() && c->second == std::to_string(v))
            << name << ".msg: constant " << e->second[v] << " = " << v << " (" << field << ")";
      }
    }
  }
}

TEST(Ros2Package, PackageXmlIsAValidAmentInterfacePackageNamedPkm) {
  // catkin_pkg (python3-catkin-pkg) is what colcon and ament read package.xml with.
  const auto r = runCommand(std::string(PKM_ROSIDL_PYTHON) +
                            " -c 'import sys; from catkin_pkg.package import parse_package; "
                            "p = parse_package(sys.argv[1]); p.validate(); "
                            "print(p.name, p.get_build_type(), "
                            "\" \".join(g.name for g in p.member_of_groups))' " +
                            kPackage.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, "pkm ament_cmake rosidl_interface_packages\n");
}

// ---- the running stack under ROS 2 names ----

// The probe, started in the background (killed with the test if it dies).
class Probe {
 public:
  Probe(int domain, const std::string& ready, const std::string& out)
      : log_(out + ".log"), process_(options(domain, ready, out, log_)) {}
  /// SIGTERM, then its exit status (-1: had to be killed).
  int stop() {
    process_.signal(SIGTERM);
    const auto status = process_.wait(10s);
    if (!status) {
      process_.kill9();
      return -1;
    }
    return process::exitCode(*status);
  }
  bool running() { return process_.running(); }
  std::string log() const { return readFile(log_); }

 private:
  static process::Options options(int domain, const std::string& ready, const std::string& out,
                                  const std::string& log) {
    std::remove(log.c_str());
    process::Options o;
    o.argv = {PKM_CYCLONE_ROS2_PROBE, std::to_string(domain), ready, out, "120"};
    o.output = process::Options::Output::kFile;
    o.log_file = log;
    return o;
  }
  std::string log_;
  process::Process process_;
};

std::vector<Json> jsonLines(const std::string& text) {
  std::vector<Json> out;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty()) out.push_back(Json::parse(line));
  }
  return out;
}

// pkm echo prints enum values by their IDL names without the prefix ("READY"); the probe by
// the .msg constant's name ("MODE_READY"). The prefix by field:
void prefixEnums(const std::string& topic, Json& s) {
  const auto prefix = [](Json& v, const std::string& p) {
    if (v.is_array()) {
      for (auto& e : v) e = p + e.get<std::string>();
    } else {
      v = p + v.get<std::string>();
    }
  };
  if (topic == "joint_state") prefix(s["drive_state"], "DRIVE_");
  if (topic == "drive_status") prefix(s["state"], "DRIVE_");
  if (topic == "supervisor_state" || topic == "controller_status") prefix(s["mode"], "MODE_");
  if (topic == "trajectory") prefix(s["kind"], "TRAJECTORY_");
  if (topic == "operator_command") prefix(s["action"], "OPERATOR_");
}

// The key a sample is found by in the probe's output.
std::string sampleKey(const std::string& topic, const Json& s) {
  if (s.contains("stamp")) return s["stamp"]["cycle"].dump();
  if (topic == "drive_status" || topic == "supervisor_state") {
    return s["time_ns"].dump() + "/" + (s.contains("cycle") ? s["cycle"].dump() : "") + "/" +
           (s.contains("sequence_number") ? s["sequence_number"].dump() : "");
  }
  if (topic == "trajectory") return s["id"].dump();
  return s.dump();
}

// A pkm command line on the stack's domain, with --ros2-names unless told otherwise.
std::string pkm(const Stack& stack, const std::string& command, bool ros2_names = true) {
  return std::string(PKM_CLI) + " " + command + " --domain " + std::to_string(stack.domain()) +
         " --dds-profiles " + PKM_PROFILES + (ros2_names ? " --ros2-names" : "");
}

TEST(Ros2Names, CycloneWithTheRos2TypesDecodesTheStackAsPkmEchoPrintsIt) {
  Stack stack(PKM_RIG_CONFIG, /*lockstep=*/true, /*ros2_names=*/true);
  stack.startAll();
  ASSERT_TRUE(stack.waitMode(msg::MODE_READY, 30s)) << stack.logs();
  const std::string base = "/tmp/pkm-ros2-" + std::to_string(getpid());
  const std::string ready = base + ".ready", out = base + ".probe";
  std::remove(ready.c_str());
  Probe probe(stack.domain(), ready, out);
  // Until the probe has a sample of every topic the stack publishes (bounded).
  const auto until = std::chrono::steady_clock::now() + 60s;
  while (!fs::exists(ready) && probe.running() && std::chrono::steady_clock::now() < until) {
    stack.waitMode(msg::MODE_READY, 100ms);  // a bounded wait on DDS data, not a sleep
  }
  ASSERT_TRUE(fs::exists(ready)) << "the probe matched none or not all of the stack's topics\n"
                                 << probe.log() << stack.logs();

  // An operator command and a trajectory from the harness (ROS 2 names too), once the probe's
  // readers are matched as well (volatile: a reader that matched late would miss it); the
  // trajectory writer lives on, so that pkm echo gets it (transient-local). Then a trajectory
  // from the command line: accepted, so the supervisor heard pkm move under the ROS 2 names.
  ASSERT_TRUE(stack.op->waitForReaders(3, 10s)) << "supervisor, gateway, probe";
  stack.operatorCommand(msg::OPERATOR_ENABLE);
  ASSERT_TRUE(stack.waitFor<msg::DriveStatus>(
      *stack.drive_status,
      [](const msg::DriveStatus& d) {
        return !d.state().empty() && std::all_of(d.state().begin(), d.state().end(),
                                                 [](auto s) { return s == msg::DRIVE_ENABLED; });
      },
      10s))
      << stack.logs();
  ASSERT_TRUE(stack.trajectory->waitForReaders(3, 10s)) << "controller, supervisor, probe";
  msg::Trajectory move;
  move.id(7);
  move.kind(msg::TRAJECTORY_POINT_TO_POINT);
  move.center_x(0.31);
  move.center_y(0.01);
  move.duration(1.0);
  stack.trajectory->write(move);
  auto r = runCommand(pkm(stack, "move --x 0.30 --y 0.0 --duration 1"));
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err << stack.logs();
  const std::vector<std::string> topics = {"joint_state",       "ee_state",         "drive_command",
                                           "drive_status",      "supervisor_state", "singularity",
                                           "controller_status", "trajectory"};
  std::string script = "set -u; rc=0; pids=; ";
  for (const auto& t : topics) {
    const std::string echo =
        "echo " + t + " --json --timeout 30 --count " + (t == "trajectory" ? "1" : "10");
    // ee_state's takes the switch from the environment.
    const std::string c =
        t == "ee_state" ? "PKM_ROS2_NAMES=1 " + pkm(stack, echo, false) : pkm(stack, echo);
    script += c + " > " + base + "." + t + " & pids=\"$pids $!\"; ";
  }
  script += "for p in $pids; do wait $p || rc=1; done; exit $rc";
  r = runCommand("bash -c '" + script + "'");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  // The names on the wire, as discovery shows them.
  r = runCommand(pkm(stack, "topics --live --json", false));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  bool estimator_writer = false;
  const Json live = Json::parse(r.out);
  for (const auto& e : live["endpoints"]) {
    EXPECT_EQ(e["topic"].get<std::string>().rfind("pkm/", 0), std::string::npos)
        << "a plain pkm name on the wire: " << e.dump();
    if (e["topic"] == "rt/pkm/ee_state" && e["kind"] == "writer" &&
        e["participant"] == "pkm-estimator") {
      estimator_writer = true;
      EXPECT_EQ(e["type"], "pkm::msg::dds_::EndEffectorState_");
    }
  }
  EXPECT_TRUE(estimator_writer) << "no estimator writer of rt/pkm/ee_state:\n" << r.out;
  // Without the switch pkm is on other topics: no ee_state.
  r = runCommand(pkm(stack, "echo ee_state --count 1 --timeout 2", false));
  EXPECT_EQ(r.exit_code, 1) << "pkm echo without --ros2-names got a sample:\n" << r.out;
  EXPECT_EQ(probe.stop(), 0) << probe.log();

  // What the probe decoded, by topic and key.
  std::map<std::string, std::map<std::string, Json>> decoded;
  for (auto& line : jsonLines(readFile(out))) {
    const std::string t = line["topic"];
    decoded[t][sampleKey(t, line["sample"])] = line["sample"];
  }
  for (const auto& t : topics) {
    const std::vector<Json> echoed = jsonLines(readFile(base + "." + t));
    EXPECT_EQ(echoed.size(), t == "trajectory" ? 1u : 10u) << t;
    int found = 0;
    for (Json s : echoed) {
      prefixEnums(t, s);
      const auto d = decoded[t].find(sampleKey(t, s));
      if (d == decoded[t].end()) continue;
      ++found;
      EXPECT_EQ(d->second, s) << t << ": Cyclone with the ROS 2 types (left) and pkm echo";
    }
    // Best effort: the probe may miss a sample pkm echo got, not most of them.
    EXPECT_GE(found, t == "trajectory" ? 1 : 5) << t << ": samples of pkm echo the probe had";
    std::printf("%-18s pkm echo %zu, decoded by Cyclone %zu, compared %d\n", t.c_str(),
                echoed.size(), decoded[t].size(), found);
    std::remove((base + "." + t).c_str());
  }
  // The harness's operator command, decoded with the .msg's constants.
  ASSERT_FALSE(decoded["operator_command"].empty()) << "no operator_command decoded";
  const Json op = decoded["operator_command"].begin()->second;
  EXPECT_EQ(op["action"], "OPERATOR_ENABLE") << op.dump();
  EXPECT_EQ(op["joint"], -1) << op.dump();
  EXPECT_EQ(op["sequence_number"], 1) << op.dump();
  // (pkm move's may be gone before the probe matched its writer: volatile reader.)
  ASSERT_TRUE(decoded["trajectory"].contains("7")) << "the harness's trajectory";
  EXPECT_EQ(decoded["trajectory"]["7"]["kind"], "TRAJECTORY_POINT_TO_POINT");
  for (const auto& f : {ready, out, out + ".log"}) std::remove(f.c_str());
}

}  // namespace
}  // namespace pkm::test

int main(int argc, char** argv) {
  return pkm::test::runAllTestsInPrivateNetwork(argc, argv);
}
