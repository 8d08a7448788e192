#pragma once
// What the middleware tells a node about one endpoint: counters the node reads from any
// thread, and optional callbacks (called on a Fast DDS thread; keep them short).

#include <atomic>
#include <cstdint>
#include <functional>
#include <string>

namespace pkm::dds {

class Wakeup;

struct EndpointStatus {
  std::atomic<std::uint64_t> deadline_missed{0};  ///< offered (writer) or requested (reader)
  std::atomic<std::uint64_t> liveliness_changes{0};
  std::atomic<std::int32_t> alive_peers{0};  ///< readers: writers currently alive
  std::atomic<std::int32_t> matched{0};      ///< currently matched peers
  std::atomic<std::uint64_t> samples{0};     ///< written or taken
  std::atomic<std::uint64_t> rejected{0};    ///< taken but rejected by the node
  /// Readers: steady-clock ns of the last valid sample taken (0: none yet).
  std::atomic<long long> last_sample_ns{0};
};

/// Whether a reader's writers are alive, for a node that watches a peer through them: their
/// liveliness says so, or a sample came within max_silence_ns. Fast DDS 2.9's alive_count
/// alone is wrong around a restarted peer, both ways seen here with a restarted controller:
/// - the report that a newly matched writer is alive can be lost for good, although its
///   samples arrive (its supervisor_state reader stayed at alive_count 0, Fast DDS's own
///   status included, and it held ESTOP);
/// - when the killed predecessor's writer is unmatched (participant lease), alive_count drops
///   to 0 although the new writer is alive (the supervisor then refused every reset).
/// - a killed writer's liveliness lost can go unreported: alive_count stayed 1 after the
///   writer was unmatched at its participant's lease (a gateway did not see its supervisor go).
/// A peer that dies is therefore lost once its liveliness lapses (or it is unmatched) and its
/// last sample is max_silence_ns old.
bool writersAlive(const EndpointStatus& s, long long now_ns, long long max_silence_ns);
/// The same, now.
bool writersAlive(const EndpointStatus& s, long long max_silence_ns);
/// For a peer that promises a heartbeat (a sample at least every period, e.g. the
/// supervisor's 10 Hz supervisor_state): writersAlive, and lost once its newest sample is
/// max_heartbeat_silence_ns old whatever liveliness and matching say. Seen in CI: a
/// kill -9'd supervisor stayed alive and matched for the gateway for more than 30 s.
bool heartbeatAlive(const EndpointStatus& s, long long now_ns, long long max_silence_ns,
                    long long max_heartbeat_silence_ns);
/// The same, now.
bool heartbeatAlive(const EndpointStatus& s, long long max_silence_ns,
                    long long max_heartbeat_silence_ns);
/// The steady clock of last_sample_ns, in ns.
long long steadyNowNs();

struct EndpointCallbacks {
  std::function<void()> on_deadline_missed;
  std::function<void(int alive, int not_alive)> on_liveliness_changed;
  std::function<void(int matched)> on_matched;
  /// Readers: posted (Wakeup::notify, lock-free) when samples arrive, for the one thread that
  /// takes them (the event-driven cycle). Must outlive the reader. Nothing else runs on the
  /// Fast DDS thread for data: it never takes a node's lock nor runs its cycle.
  Wakeup* wakeup = nullptr;
};

}  // namespace pkm::dds
