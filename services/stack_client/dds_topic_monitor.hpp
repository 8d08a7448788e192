#pragma once
// Passive subscriptions for the monitoring commands (pkm status, launch, move --wait): one
// thread per topic drains its reader as samples arrive, keeps the newest sample, counts
// samples, measures the rate over the last second and optionally hands every sample to a
// callback (on that thread). Not for a control loop: it allocates and locks.

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "pkm/dds/endpoint.hpp"

namespace pkm::stack_client {

/// Steady clock, ns.
inline std::int64_t steadyNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

struct TopicStats {
  std::uint64_t samples = 0;          ///< received since the subscription began
  double rate_hz = 0.0;               ///< samples over the last second (or since start)
  std::uint64_t deadline_missed = 0;  ///< requested-deadline misses of this reader
  int writers = 0;                    ///< matched writers
  std::int64_t last_ns = 0;           ///< steadyNs() of the newest sample (0: none)
};

class TopicMonitor {
 public:
  explicit TopicMonitor(dds::Participant& participant) : participant_(participant) {}
  ~TopicMonitor() { stop(); }
  TopicMonitor(const TopicMonitor&) = delete;
  TopicMonitor& operator=(const TopicMonitor&) = delete;

  /// Subscribes `key` (any name) to topic with the reader profile; on_sample (optional) is
  /// called for every sample on the monitor's thread.
  template <class T>
  void add(const std::string& key, const std::string& topic, const std::string& profile,
           std::function<void(const T&)> on_sample = {}) {
    auto ch = std::make_unique<Channel<T>>(participant_, topic, profile, std::move(on_sample));
    ch->arrival = &arrival_;
    ch->start();
    channels_[key] = std::move(ch);
  }

  bool has(const std::string& key) const { return channels_.contains(key); }
  TopicStats stats(const std::string& key) const { return channel(key).stats(); }

  /// The newest sample of `key`, if any has arrived.
  template <class T>
  std::optional<T> latest(const std::string& key) const {
    const auto& ch = dynamic_cast<const Channel<T>&>(channel(key));
    std::lock_guard lock(ch.mutex);
    if (!ch.has_sample) return std::nullopt;
    return ch.latest;
  }

  /// Waits until every key in `keys` has had at least one sample, for at most `timeout` (and
  /// no longer than until *stop, if given, turns true). True when they all have. A matched
  /// writer alone is not enough for a caller that records what a topic carries: until the
  /// writer has also discovered this reader, it sends it nothing.
  bool waitForSamples(const std::vector<std::string>& keys, std::chrono::milliseconds timeout,
                      const std::atomic<bool>* stop = nullptr) const {
    const auto until = std::chrono::steady_clock::now() + timeout;
    std::unique_lock lock(arrival_.mutex);
    for (;;) {
      const bool all = std::all_of(keys.begin(), keys.end(), [this](const std::string& k) {
        std::lock_guard ch_lock(channel(k).mutex);
        return channel(k).has_sample;
      });
      if (all) return true;
      if ((stop && *stop) || std::chrono::steady_clock::now() >= until) return false;
      // Woken by every arrival; the 50 ms bound only lets *stop be seen.
      arrival_.cv.wait_until(
          lock, std::min(until, std::chrono::steady_clock::now() + std::chrono::milliseconds(50)));
    }
  }

  /// Stops and joins every thread (also done by the destructor).
  void stop() {
    for (auto& [key, ch] : channels_) ch->stopThread();
  }

 private:
  /// Signalled on every arrival, for waitForSamples.
  struct Arrival {
    std::mutex mutex;
    std::condition_variable cv;
  };

  struct ChannelBase {
    virtual ~ChannelBase() = default;
    virtual TopicStats stats() const = 0;
    virtual void stopThread() = 0;
    mutable std::mutex mutex;
    bool has_sample = false;
    std::uint64_t samples = 0;
    std::int64_t last_ns = 0;
    std::deque<std::int64_t> arrivals;  ///< within the last second
    std::int64_t started_ns = 0;
    Arrival* arrival = nullptr;  ///< the monitor's

    void arrived(std::int64_t now) {  // under mutex
      ++samples;
      last_ns = now;
      arrivals.push_back(now);
      while (!arrivals.empty() && arrivals.front() < now - 1000000000) arrivals.pop_front();
    }
    double rate(std::int64_t now) const {  // under mutex
      const std::int64_t window = std::min<std::int64_t>(1000000000, now - started_ns);
      if (window <= 0) return 0.0;
      std::size_t n = 0;
      for (auto it = arrivals.rbegin(); it != arrivals.rend() && *it >= now - window; ++it) ++n;
      return static_cast<double>(n) * 1e9 / static_cast<double>(window);
    }
  };

  template <class T>
  struct Channel final : ChannelBase {
    Channel(dds::Participant& p, const std::string& topic, const std::string& profile,
            std::function<void(const T&)> cb)
        : reader(p, topic, profile), on_sample(std::move(cb)) {}
    ~Channel() override { stopThread(); }

    void start() {
      started_ns = steadyNs();
      thread = std::thread([this] { loop(); });
    }
    void stopThread() override {
      stopping = true;
      if (thread.joinable()) thread.join();
    }
    TopicStats stats() const override {
      TopicStats s;
      std::lock_guard lock(mutex);
      const std::int64_t now = steadyNs();
      s.samples = samples;
      s.rate_hz = rate(now);
      s.last_ns = last_ns;
      s.deadline_missed = reader.status().deadline_missed.load();
      s.writers = reader.status().matched.load();
      return s;
    }
    void loop() {
      T sample;
      while (!stopping) {
        if (!reader.wait(std::chrono::milliseconds(50))) continue;
        while (reader.take(sample)) {
          {
            std::lock_guard lock(mutex);
            latest = sample;
            has_sample = true;
            arrived(steadyNs());
          }
          {
            // Taken, so that a waiter between its check and its wait cannot miss this one.
            std::lock_guard arrival_lock(arrival->mutex);
          }
          arrival->cv.notify_all();
          if (on_sample) on_sample(sample);
        }
      }
    }

    dds::Reader<T> reader;
    std::function<void(const T&)> on_sample;
    T latest;
    std::atomic<bool> stopping{false};
    std::thread thread;
  };

  const ChannelBase& channel(const std::string& key) const { return *channels_.at(key); }

  dds::Participant& participant_;
  mutable Arrival arrival_;  // before channels_: outlives their threads
  std::map<std::string, std::unique_ptr<ChannelBase>> channels_;
};

}  // namespace pkm::stack_client
