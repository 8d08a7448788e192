// CANopen: the drive gateway's processing time per cycle, and the traffic of one cycle as
// measured on the bus (the unix stand-in with a monitor endpoint, like candump on can0):
// SYNC + 3 RPDO + 3 TPDO, no SDO while cyclic, and the bits they occupy with their actual stuff
// bits against the 1 Mbit/s, 1 kHz budget.
//   bench_canopen --benchmark_counters_tabular=true

#include <benchmark/benchmark.h>
#include <unistd.h>

#include <string>

#include "bench_main.hpp"
#include "drive_emulator.hpp"
#include "pkm/canopen/bus_load.hpp"
#include "pkm/canopen/can_config.hpp"
#include "pkm/canopen/cob_id.hpp"
#include "pkm/canopen/drive_network.hpp"
#include "pkm/canopen/nmt.hpp"
#include "pkm/canopen/sdo_client.hpp"
#include "pkm/canopen/sdo_server.hpp"
#include "pkm/canopen/unix_can_transport.hpp"
#include "pkm/model/config_loader.hpp"

namespace {

using namespace pkm;
using namespace pkm::canopen;

struct Setup {
  Setup() : m(model::loadMechanism(PKM_RIG_CAN_CONFIG)), can(loadCanConfig(PKM_RIG_CAN_CONFIG, m)) {
    can.network.period_ns = 1'000'000;
  }
  model::Mechanism m;
  CanBusConfig can;
};

// Master and emulator over the unix stand-in; a monitor endpoint sees every frame.
struct StandIn {
  explicit StandIn(const Setup& s)
      : path("/tmp/pkm-bench-can-" + std::to_string(getpid()) + ".sock"),
        hub(path),
        master(path, 1'000'000'000),
        monitor(path, 1'000'000'000),
        emulator(s.m, s.can, emu::EmulatorOptions{}) {
    net.configure(s.can.network);
    emulator.powerOn(t, eq);
    flush();
    net.start(t, mq);
    flush();
    for (int i = 0; i < 5000 && !net.booted(); ++i) {
      pump();
      t += 1'000'000;
      emulator.poll(t, eq);
      net.poll(t, mq);
      flush();
    }
    for (int i = 0; i < 5; ++i) cycle(DriveTarget::kEnabled);
    drainMonitor();
  }
  void flush() {
    Frame f;
    while (eq.pop(f)) hub.send(f);
    while (mq.pop(f)) master.send(f);
  }
  void pump() {
    for (int quiet = 0; quiet < 2;) {
      bool any = false;
      Frame f;
      while (hub.receive(f) == IoStatus::kOk) {
        emulator.onFrame(f, t, eq);
        any = true;
      }
      flush();
      while (master.receive(f) == IoStatus::kOk) {
        net.onFrame(f, t, mq);
        any = true;
      }
      flush();
      if (net.cycleComplete() && !any) return;
      quiet = any ? 0 : quiet + 1;
      if (!any) master.waitReadable(1'000'000);
    }
  }
  void cycle(DriveTarget target) {
    const double tau[3] = {0.05, -0.05, 0.02};
    for (int k = 0; k < 3; ++k) net.setTarget(k, target, t);
    net.beginCycle(tau, t, mq);
    flush();
    pump();
    net.endCycle(t);
    t += 1'000'000;
    emulator.poll(t, eq);  // heartbeats both ways (every 50 ms of this virtual time)
    net.poll(t, mq);
    flush();
  }
  struct Count {
    long frames = 0, sync = 0, rpdo = 0, tpdo = 0, sdo = 0, heartbeat = 0, other = 0, bits = 0;
  };
  Count drainMonitor() {
    Count c;
    Frame f;
    while (monitor.waitReadable(0) && monitor.receive(f) == IoStatus::kOk) {
      ++c.frames;
      const FunctionCode fc = classifyCobId(f.cobId()).function;
      if (fc == FunctionCode::kSync || fc == FunctionCode::kRpdo || fc == FunctionCode::kTpdo) {
        c.bits += stuffedFrameBits(f);  // the cyclic frames' bits, with their actual stuff bits
      }
      switch (fc) {
        case FunctionCode::kSync:
          ++c.sync;
          break;
        case FunctionCode::kRpdo:
          ++c.rpdo;
          break;
        case FunctionCode::kTpdo:
          ++c.tpdo;
          break;
        case FunctionCode::kSdoRx:
        case FunctionCode::kSdoTx:
          ++c.sdo;
          break;
        case FunctionCode::kHeartbeat:
          ++c.heartbeat;
          break;
        default:
          ++c.other;
          break;
      }
    }
    return c;
  }
  std::string path;
  UnixCanHub hub;
  UnixCanClient master, monitor;
  emu::DriveEmulator emulator;
  DriveNetwork net;
  FrameQueue<1024> mq, eq;
  std::int64_t t = 0;
};

// The gateway side of one cycle: controlwords and torques into RPDOs + SYNC, three TPDOs
// decoded, the end-of-cycle supervision. No I/O.
void BM_GatewayCycleProcessing(benchmark::State& state) {
  Setup s;
  StandIn rig(s);  // the drives configured and enabled over the stand-in, then replayed
  DriveNetwork& net = rig.net;
  FrameQueue<256> out;
  std::array<Frame, 3> tpdo{};
  for (int k = 0; k < 3; ++k) {
    tpdo[static_cast<std::size_t>(k)].id = tpdoCobId(1, k + 1);
    tpdo[static_cast<std::size_t>(k)].len = 8;
    // statusword 0x1237 (operation enabled), position 10000, torque 32 per mille
    tpdo[static_cast<std::size_t>(k)].data = {0x37, 0x12, 0x10, 0x27, 0, 0, 0x20, 0x00};
  }
  const double tau[3] = {0.1, -0.2, 0.3};
  std::int64_t t = rig.t;
  long i = 0;
  for (auto _ : state) {
    if (++i % 50 == 0) {  // the drives' heartbeats, every 50 ms
      for (int k = 0; k < 3; ++k)
        net.onFrame(encodeHeartbeat(k + 1, NmtState::kOperational), t, out);
    }
    for (int k = 0; k < 3; ++k) net.setTarget(k, DriveTarget::kEnabled, t);
    net.beginCycle(tau, t, out);
    for (const Frame& f : tpdo) net.onFrame(f, t, out);
    net.endCycle(t);
    net.poll(t, out);
    out.clear();
    t += 1'000'000;
    benchmark::DoNotOptimize(net.feedback(0).position);
  }
  if (!net.usable(0)) state.SkipWithError("drive 0 not usable");
  state.SetLabel("3 drives: targets, RPDOs + SYNC, 3 TPDOs, end of cycle, poll");
}
BENCHMARK(BM_GatewayCycleProcessing);

// A whole cycle over the stand-in (sockets, the emulator's plant step included), and what the
// monitor saw on the bus per cycle.
void BM_CycleOnTheBus(benchmark::State& state) {
  Setup s;
  StandIn rig(s);
  long cycles = 0;
  StandIn::Count total;
  for (auto _ : state) {
    rig.cycle(DriveTarget::kEnabled);
    ++cycles;
    state.PauseTiming();
    const StandIn::Count c = rig.drainMonitor();
    total.frames += c.frames;
    total.sync += c.sync;
    total.rpdo += c.rpdo;
    total.tpdo += c.tpdo;
    total.sdo += c.sdo;
    total.heartbeat += c.heartbeat;
    total.other += c.other;
    total.bits += c.bits;
    state.ResumeTiming();
  }
  const double n = static_cast<double>(cycles);
  const long cyclic = total.sync + total.rpdo + total.tpdo;
  state.counters["frames_per_cycle"] = static_cast<double>(cyclic) / n;
  state.counters["sync"] = static_cast<double>(total.sync) / n;
  state.counters["rpdo"] = static_cast<double>(total.rpdo) / n;
  state.counters["tpdo"] = static_cast<double>(total.tpdo) / n;
  state.counters["sdo"] = static_cast<double>(total.sdo) / n;
  state.counters["other"] = static_cast<double>(total.other) / n;
  state.counters["heartbeat"] = static_cast<double>(total.heartbeat) / n;
  state.counters["bits_per_cycle"] = static_cast<double>(total.bits) / n;
  state.counters["load_1k_1M_pct"] = static_cast<double>(total.bits) / n / 1000.0 * 100.0;
  const BusLoadBudget b = busLoadBudget(s.can.network, 1e6);
  state.counters["worst_case_bits"] = b.bits_per_cycle;
  state.SetLabel("frames seen by a monitor endpoint; heartbeats (50 ms) counted apart");
}
BENCHMARK(BM_CycleOnTheBus)->Unit(benchmark::kMicrosecond);

// The emulator's SYNC: plant step (RK4, 4 substeps) + three drives' PDOs.
void BM_EmulatorSync(benchmark::State& state) {
  Setup s;
  StandIn rig(s);
  FrameQueue<256> out;
  const Frame sync = makeFrame(kSyncCobId, {});
  std::int64_t t = rig.t;
  for (auto _ : state) {
    rig.emulator.onFrame(sync, t, out);
    out.clear();
    t += 1'000'000;
  }
}
BENCHMARK(BM_EmulatorSync)->Unit(benchmark::kMicrosecond);

void BM_SdoExpeditedRoundTrip(benchmark::State& state) {
  ObjectDictionary od;
  od.add(0x1017, 0, DataType::kUnsigned16, Access::kRw, 0);
  SdoServer server(od, 1);
  SdoClient client(1);
  FrameQueue<8> to_server;
  for (auto _ : state) {
    client.downloadValue(0x1017, 0, 50, 2, 0, to_server);
    Frame req, resp;
    to_server.pop(req);
    server.onRequest(req, 0, resp);
    client.onFrame(resp, 0, to_server);
    benchmark::DoNotOptimize(client.result());
  }
}
BENCHMARK(BM_SdoExpeditedRoundTrip);

void BM_StuffedFrameBits(benchmark::State& state) {
  const Frame f = makeFrame(0x181, {0x37, 0x12, 0x00, 0x00, 0x00, 0x00, 0xF4, 0x01});
  for (auto _ : state) benchmark::DoNotOptimize(stuffedFrameBits(f));
}
BENCHMARK(BM_StuffedFrameBits);

}  // namespace

PKM_BENCHMARK_MAIN(
    "bench_canopen",
    "the drive gateway's CANopen processing per cycle and the traffic of one cycle on the bus\n"
    "(SYNC + 3 RPDO + 3 TPDO) against the 1 Mbit/s, 1 kHz budget")
