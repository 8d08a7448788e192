#include "pkm/dds/wakeup.hpp"

#include <linux/futex.h>
#include <sys/syscall.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>

namespace pkm::dds {

namespace {

// The futex word is the atomic's value (lock-free, same size as its 32-bit integer).
std::uint32_t* word(std::atomic<std::uint32_t>& a) noexcept {
  return reinterpret_cast<std::uint32_t*>(&a);
}

}  // namespace

void Wakeup::notify() noexcept {
  seq_.fetch_add(1, std::memory_order_release);
  syscall(SYS_futex, word(seq_), FUTEX_WAKE_PRIVATE, 1, nullptr, nullptr, 0);
}

bool Wakeup::waitFor(std::uint32_t seen, std::chrono::nanoseconds timeout) noexcept {
  if (timeout.count() <= 0) return seq_.load(std::memory_order_acquire) != seen;
  timespec until{};
  clock_gettime(CLOCK_MONOTONIC, &until);
  const long long ns = until.tv_nsec + static_cast<long long>(timeout.count() % 1'000'000'000);
  until.tv_sec += static_cast<time_t>(timeout.count() / 1'000'000'000 + ns / 1'000'000'000);
  until.tv_nsec = static_cast<long>(ns % 1'000'000'000);
  while (seq_.load(std::memory_order_acquire) == seen) {
    // Absolute CLOCK_MONOTONIC deadline (FUTEX_WAIT_BITSET): EINTR and spurious returns loop
    // without stretching the timeout; EAGAIN means the word moved before the kernel looked.
    const long r = syscall(SYS_futex, word(seq_), FUTEX_WAIT_BITSET_PRIVATE, seen, &until, nullptr,
                           FUTEX_BITSET_MATCH_ANY);
    if (r != 0 && errno == ETIMEDOUT) return seq_.load(std::memory_order_acquire) != seen;
  }
  return true;
}

}  // namespace pkm::dds
