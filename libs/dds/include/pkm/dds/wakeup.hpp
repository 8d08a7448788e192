#pragma once
// A wake-up that a middleware thread posts and one owning thread waits on (the event-driven
// cycle of the estimator and the controller). notify() is one atomic increment and one futex
// wake: it takes no lock, never blocks and never allocates, so a Fast DDS thread may call it
// from a data callback while it holds the reader's own lock. The owner reads epoch(), takes
// every pending sample, then waitFor(epoch) sleeps only if nothing was posted since: a sample
// that arrives between the last take and the wait moves the epoch and the wait returns at once
// (no lost wake-up, no mutex shared with the callback).

#include <atomic>
#include <chrono>
#include <cstdint>

namespace pkm::dds {

class Wakeup {
 public:
  Wakeup() = default;
  Wakeup(const Wakeup&) = delete;
  Wakeup& operator=(const Wakeup&) = delete;

  /// The count of notifications so far (read before draining the readers).
  std::uint32_t epoch() const noexcept { return seq_.load(std::memory_order_acquire); }
  /// Any thread: posts a wake-up (lock-free; one futex wake).
  void notify() noexcept;
  /// The owner: returns true as soon as epoch() != seen, false when the timeout passes first.
  /// Blocks in the kernel (futex) meanwhile; no allocation, no exception.
  bool waitFor(std::uint32_t seen, std::chrono::nanoseconds timeout) noexcept;

 private:
  std::atomic<std::uint32_t> seq_{0};
  static_assert(std::atomic<std::uint32_t>::is_always_lock_free);
  static_assert(sizeof(std::atomic<std::uint32_t>) == sizeof(std::uint32_t));
};

}  // namespace pkm::dds
