#include "can_cycle_io.hpp"

#include <ctime>

namespace pkm::svc {

long long CanCycleIo::nowNs() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<long long>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}

void CanCycleIo::flush() {
  canopen::Frame f;
  while (out_.pop(f)) {
    const canopen::IoStatus st = port_->send(f);
    if (st != canopen::IoStatus::kOk) {
      ++send_failures_;
      send_failed_this_cycle_ = true;
      if (st == canopen::IoStatus::kClosed) transport_closed_ = true;
    }
  }
}

void CanCycleIo::checkTransport() {
  failed_cycles_ = send_failed_this_cycle_ ? failed_cycles_ + 1 : 0;
  send_failed_this_cycle_ = false;
  if (transport_closed_ || failed_cycles_ >= kTransportCycles) {
    network_.onTransportFailure(failed_cycles_);
    transport_closed_ = false;
  }
}

void CanCycleIo::drain() {
  canopen::Frame f;
  for (int i = 0; i < 1024; ++i) {
    const canopen::IoStatus st = port_->receive(f);
    if (st == canopen::IoStatus::kMalformed) continue;
    if (st == canopen::IoStatus::kClosed) transport_closed_ = true;
    if (st != canopen::IoStatus::kOk) break;
    network_.onFrame(f, nowNs(), out_);
  }
  flush();
}

}  // namespace pkm::svc
