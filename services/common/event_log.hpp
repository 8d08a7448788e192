#pragma once
// Logging outside the loop (realtime_tools style): the cycle pushes fixed-size events into a
// lock-free single-producer ring; a background thread formats and logs them with spdlog.
// push() never allocates, blocks or formats; when the ring is full the event is counted lost.

#include <array>
#include <atomic>
#include <cstdint>
#include <string>
#include <thread>

namespace pkm::svc {

enum class Level : std::uint8_t { kInfo, kWarn, kError };

struct Event;
/// Turns an event into its log text in the logger thread (may allocate; never in the cycle).
using EventFormatter = std::string (*)(const Event&);

struct Event {
  Level level = Level::kInfo;
  const char* text = "";  ///< a string literal (static storage)
  double a = 0.0;
  double b = 0.0;
  std::uint64_t cycle = 0;
  EventFormatter format = nullptr;  ///< nullptr: "text (a, b)"
};

class EventLog {
 public:
  explicit EventLog(const char* node);
  ~EventLog();
  EventLog(const EventLog&) = delete;
  EventLog& operator=(const EventLog&) = delete;

  /// Real-time safe (single producer).
  void push(Level level, const char* text, std::uint64_t cycle, double a = 0.0, double b = 0.0,
            EventFormatter format = nullptr);
  std::uint64_t lost() const { return lost_.load(); }

 private:
  void drain();
  static constexpr std::size_t kSize = 1024;
  const char* node_;
  std::array<Event, kSize> ring_{};
  std::atomic<std::size_t> head_{0};  ///< written by the producer
  std::atomic<std::size_t> tail_{0};  ///< written by the logger thread
  std::atomic<std::uint64_t> lost_{0};
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace pkm::svc
