#include "event_log.hpp"

#include <chrono>

#include <spdlog/spdlog.h>

namespace pkm::svc {

EventLog::EventLog(const char* node) : node_(node), thread_([this] { drain(); }) {}

EventLog::~EventLog() {
  stop_.store(true);
  thread_.join();
}

void EventLog::push(Level level, const char* text, std::uint64_t cycle, double a, double b,
                    EventFormatter format) {
  const std::size_t head = head_.load(std::memory_order_relaxed);
  if (head - tail_.load(std::memory_order_acquire) >= kSize) {
    lost_.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  ring_[head % kSize] = Event{level, text, a, b, cycle, format};
  head_.store(head + 1, std::memory_order_release);
}

void EventLog::drain() {
  while (true) {
    const bool stopping = stop_.load();
    std::size_t tail = tail_.load(std::memory_order_relaxed);
    const std::size_t head = head_.load(std::memory_order_acquire);
    for (; tail != head; ++tail) {
      const Event& e = ring_[tail % kSize];
      const auto lvl = e.level == Level::kError  ? spdlog::level::err
                       : e.level == Level::kWarn ? spdlog::level::warn
                                                 : spdlog::level::info;
      if (e.format != nullptr) {
        spdlog::log(lvl, "{}: cycle {}: {}", node_, e.cycle, e.format(e));
      } else {
        spdlog::log(lvl, "{}: cycle {}: {} ({:g}, {:g})", node_, e.cycle, e.text, e.a, e.b);
      }
      tail_.store(tail + 1, std::memory_order_release);
    }
    if (stopping) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));  // the logger thread's pace
  }
}

}  // namespace pkm::svc
