// pkm-drive-emulator: one CiA 402 drive per actuated joint on a CAN port (SocketCAN or unix),
// driving the plant simulator. Parse arguments and config, build the emulator, serve the bus.
//   pkm-drive-emulator --config FILE [--transport socketcan:can0|unix:PATH] [--control PATH]
//   pkm-drive-emulator --config FILE --control PATH --send "fault 2 0x2310"

#include <spdlog/spdlog.h>

#include <iostream>

#include "control_socket.hpp"
#include "drive_emulator.hpp"
#include "emulator_control.hpp"
#include "gateway_config.hpp"
#include "pkm/canopen/can_config.hpp"
#include "pkm/canopen/transport.hpp"
#include "pkm/model/config_loader.hpp"
#include "service_main.hpp"

namespace {

int serve(const pkm::svc::ServiceArgs& a) {
  using namespace pkm;
  if (a.extra.contains("send")) {
    if (!a.extra.contains("control")) throw std::runtime_error("--send needs --control PATH");
    std::cout << emu::sendControlCommand(a.extra.at("control"), a.extra.at("send")) << std::endl;
    return 0;
  }
  const auto mechanism = model::loadMechanism(a.config);
  const auto can = canopen::loadCanConfig(a.config, mechanism);
  const auto gw = svc::loadGatewayConfig(a.config);
  emu::EmulatorOptions o;
  o.period = gw.period;
  o.substeps = gw.substeps;
  o.initial = gw.initial;
  emu::DriveEmulator emulator(mechanism, can, o);
  const std::string spec = a.extra.contains("transport") ? a.extra.at("transport") : can.transport;
  auto port = canopen::openTransport(spec, canopen::TransportRole::kBus);
  auto* hub = dynamic_cast<canopen::UnixCanHub*>(port.get());
  std::unique_ptr<emu::ControlSocket> control;
  if (a.extra.contains("control"))
    control = std::make_unique<emu::ControlSocket>(a.extra.at("control"));
  spdlog::info("pkm-drive-emulator: {} drives on {}, period {} ms{}", emulator.size(),
               port->describe(), gw.period * 1e3,
               control ? ", control " + a.extra.at("control") : std::string());

  canopen::FrameQueue<4096> out;
  auto flush = [&] {
    canopen::Frame f;
    while (out.pop(f)) port->send(f);
  };
  emu::ControlContext ctx;
  ctx.emulator = &emulator;
  ctx.hub = hub;
  ctx.out = &out;
  emulator.powerOn(svc::monotonicNs(), out);
  flush();
  svc::enterCycle();  // the bus loop above the process's other threads
  const auto& stop = svc::stopFlag();
  std::string command;
  while (!stop.load()) {
    port->waitReadable(1'000'000);
    const long long now = svc::monotonicNs();
    canopen::Frame f;
    for (int i = 0; i < 512; ++i) {
      const canopen::IoStatus st = port->receive(f);
      if (st == canopen::IoStatus::kMalformed) continue;
      if (st != canopen::IoStatus::kOk) break;
      emulator.onFrame(f, now, out);
      flush();
    }
    emulator.poll(now, out);
    if (control) {
      while (control->receive(command)) {
        ctx.now_ns = now;
        const std::string reply = emu::applyControlCommand(command, ctx);
        spdlog::info("pkm-drive-emulator: {} -> {}", command, reply);
        control->reply(reply);
      }
    }
    if (hub != nullptr && hub->busOff() && now >= ctx.bus_off_until_ns) hub->setBusOff(false);
    flush();
  }
  spdlog::info("pkm-drive-emulator: stopped after {} SYNCs ({} malformed packets)",
               emulator.syncs(), port->counters().malformed);
  return 0;
}

const pkm::svc::ServiceHelp kHelp{
    "three emulated CiA 402 drives on a CAN port, driving the plant simulator",
    "--config FILE [--transport SPEC] [--control PATH] [options]\n"
    "       pkm-drive-emulator --config FILE --control PATH --send COMMAND",
    {{"transport", "SPEC", "socketcan:IFACE or unix:PATH (default: can.transport of the config)"},
     {"control", "PATH", "serve the control socket at PATH (faults, bus-off, ...)"},
     {"send", "COMMAND",
      "send one command to a running emulator's --control PATH, print its reply and exit "
      "(\"fault 2 0x2310\")"}}};
}  // namespace

int main(int argc, char** argv) {
  return pkm::svc::runService("pkm-drive-emulator", kHelp, argc, argv, serve);
}
