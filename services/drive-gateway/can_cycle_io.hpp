#pragma once
// The CAN side of pkm-drive-gateway's loop, without DDS: sends what the DriveNetwork queued,
// receives into it, and latches every drive unreachable when the transport fails (closed, or
// sends failing kTransportCycles cycles in a row: a lost RPDO leaves the drive on its previous
// torque). The gateway node runs it under its DDS loop; pkm-can-cycle (tests/guest) runs it
// alone, as the CAN-only driver of the tests on a real SocketCAN stack.
// Real-time safe: no allocation, no exceptions, no logging.

#include <algorithm>
#include <cstdint>

#include "pkm/canopen/drive_network.hpp"
#include "pkm/canopen/transport.hpp"

namespace pkm::svc {

class CanCycleIo {
 public:
  static constexpr std::uint32_t kTransportCycles = 3;
  using Queue = canopen::FrameQueue<512>;

  CanCycleIo(canopen::DriveNetwork& network, Queue& out) : network_(network), out_(out) {}
  /// The port, once it is open (before any other call).
  void attach(canopen::CanTransport& port) { port_ = &port; }

  /// Sends every queued frame; failures are counted, a closed transport remembered.
  void flush();
  /// Receives what is there (at most 1024 frames) into the network, then flushes its answers.
  void drain();
  /// Once per cycle, after the exchange.
  void checkTransport();
  /// Receives and polls until timeout_ns passes or until() returns true.
  template <class Pred>
  void serviceFor(long long timeout_ns, Pred until) {
    const long long end = nowNs() + timeout_ns;
    while (true) {
      drain();
      network_.poll(nowNs(), out_);
      flush();
      if (until()) break;
      const long long left = end - nowNs();
      if (left <= 0) break;
      port_->waitReadable(std::min(left, 1'000'000LL));
    }
  }

  std::uint64_t sendFailures() const { return send_failures_; }
  static long long nowNs();  ///< CLOCK_MONOTONIC

 private:
  canopen::DriveNetwork& network_;
  Queue& out_;
  canopen::CanTransport* port_ = nullptr;
  std::uint64_t send_failures_ = 0;
  std::uint32_t failed_cycles_ = 0;
  bool send_failed_this_cycle_ = false, transport_closed_ = false;
};

}  // namespace pkm::svc
