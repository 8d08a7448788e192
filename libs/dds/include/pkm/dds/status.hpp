#pragma once
// What the middleware tells a node about one endpoint: counters the node reads from any
// thread, and optional callbacks (called on a Fast DDS thread; keep them short).

#include <atomic>
#include <cstdint>
#include <functional>
#include <string>

namespace pkm::dds {

struct EndpointStatus {
  std::atomic<std::uint64_t> deadline_missed{0};  ///< offered (writer) or requested (reader)
  std::atomic<std::uint64_t> liveliness_changes{0};
  std::atomic<std::int32_t> alive_peers{0};  ///< readers: writers currently alive
  std::atomic<std::int32_t> matched{0};      ///< currently matched peers
  std::atomic<std::uint64_t> samples{0};     ///< written or taken
  std::atomic<std::uint64_t> rejected{0};    ///< taken but rejected by the node
};

struct EndpointCallbacks {
  std::function<void()> on_deadline_missed;
  std::function<void(int alive, int not_alive)> on_liveliness_changed;
  std::function<void(int matched)> on_matched;
};

}  // namespace pkm::dds
