#include "emulator_control.hpp"

#include <sstream>
#include <vector>

#include "pkm/canopen/cia402.hpp"
#include "pkm/canopen/nmt.hpp"

namespace pkm::emu {

namespace {

bool parseInt(const std::string& s, long long& v) {
  try {
    std::size_t pos = 0;
    v = std::stoll(s, &pos, 0);
    return pos == s.size();
  } catch (...) {
    return false;
  }
}

bool parseOnOff(const std::string& s, bool& v) {
  if (s == "on" || s == "1" || s == "true") {
    v = true;
    return true;
  }
  if (s == "off" || s == "0" || s == "false") {
    v = false;
    return true;
  }
  return false;
}

}  // namespace

std::string applyControlCommand(const std::string& line, ControlContext& c) {
  std::istringstream in(line);
  std::vector<std::string> w;
  for (std::string t; in >> t;) w.push_back(t);
  if (w.empty()) return "error: empty command";
  DriveEmulator& e = *c.emulator;
  canopen::FrameSink& out = *c.out;
  const std::string& cmd = w[0];
  auto nodeArg = [&](int& k) -> std::string {
    long long id = 0;
    if (w.size() < 2 || !parseInt(w[1], id)) return "error: " + cmd + " needs a node id";
    k = e.driveOfNode(static_cast<int>(id));
    if (k < 0) return "error: no drive with node id " + w[1];
    return "";
  };
  auto onOff = [&](void (canopen::Cia402DriveNode::*set)(bool)) -> std::string {
    int k = -1;
    if (std::string err = nodeArg(k); !err.empty()) return err;
    bool v = false;
    if (w.size() < 3 || !parseOnOff(w[2], v)) return "error: " + cmd + " NODE on|off";
    (e.node(k).*set)(v);
    return "ok " + line;
  };
  if (cmd == "fault" || cmd == "emcy") {
    int k = -1;
    if (std::string err = nodeArg(k); !err.empty()) return err;
    long long code = 0;
    if (w.size() < 3 || !parseInt(w[2], code) || code <= 0 || code > 0xFFFF) {
      return "error: " + cmd + " NODE CODE (CODE 0x0001..0xFFFF)";
    }
    if (cmd == "fault") {
      e.node(k).injectFault(static_cast<std::uint16_t>(code), c.now_ns, out);
    } else {
      e.node(k).sendEmcy(static_cast<std::uint16_t>(code), out);
    }
    return "ok " + line;
  }
  if (cmd == "silent") return onOff(&canopen::Cia402DriveNode::setSilent);
  if (cmd == "refuse-enable") return onOff(&canopen::Cia402DriveNode::setRefuseEnable);
  if (cmd == "fault-persists") return onOff(&canopen::Cia402DriveNode::setFaultPersists);
  if (cmd == "heartbeat") {
    int k = -1;
    if (std::string err = nodeArg(k); !err.empty()) return err;
    bool v = false;
    if (w.size() < 3 || !parseOnOff(w[2], v)) return "error: heartbeat NODE on|off";
    e.node(k).setHeartbeatMuted(!v);
    return "ok " + line;
  }
  if (cmd == "reboot") {
    int k = -1;
    if (std::string err = nodeArg(k); !err.empty()) return err;
    e.node(k).powerOn(c.now_ns, out);
    return "ok " + line;
  }
  if (cmd == "bus-off") {
    long long ms = 0;
    if (w.size() < 2 || !parseInt(w[1], ms) || ms <= 0) return "error: bus-off MS";
    if (c.hub == nullptr)
      return "error: bus-off needs the unix transport (a real bus-off comes from the wire)";
    c.hub->setBusOff(true);
    c.bus_off_until_ns = c.now_ns + ms * 1'000'000;
    return "ok " + line;
  }
  if (cmd == "error-passive") {
    if (c.hub == nullptr) return "error: error-passive needs the unix transport";
    canopen::BusErrorInfo info;
    info.classes = canopen::can_error::kController;
    info.controller = canopen::can_error::kRxPassive | canopen::can_error::kTxPassive;
    info.tx_errors = 128;
    info.rx_errors = 128;
    c.hub->sendErrorFrame(info);
    return "ok " + line;
  }
  if (cmd == "garbage") {
    long long n = 0;
    if (w.size() < 2 || !parseInt(w[1], n) || n <= 0 || n > 100000)
      return "error: garbage N (1..100000)";
    for (long long i = 0; i < n; ++i) {
      canopen::Frame f;
      f.id = static_cast<std::uint32_t>(c.rng() & 0x7FFU);
      if ((c.rng() & 7U) == 0) f.id |= canopen::kRtrFlag;
      f.len = static_cast<std::uint8_t>(c.rng() % 9);
      for (auto& b : f.data) b = static_cast<std::uint8_t>(c.rng());
      out.push(f);
      if (c.hub != nullptr) {
        std::uint8_t raw[40];
        for (auto& b : raw) b = static_cast<std::uint8_t>(c.rng());
        c.hub->sendRaw(raw, 1 + c.rng() % sizeof raw);  // a packet that is rarely a can_frame
      }
    }
    return "ok " + line;
  }
  if (cmd == "plant-fault") {
    e.injectPlantFault(c.now_ns, *c.out);
    return "ok " + line;
  }
  if (cmd == "status") {
    std::ostringstream s;
    s << "ok";
    for (int k = 0; k < e.size(); ++k) {
      s << " | node " << e.node(k).node() << ": " << canopen::toString(e.node(k).nmtState()) << ", "
        << canopen::toString(e.node(k).state());
    }
    s << " | syncs " << e.syncs();
    if (e.plantFault()) s << " | plant fault";
    return s.str();
  }
  return "error: unknown command '" + cmd + "'";
}

}  // namespace pkm::emu
