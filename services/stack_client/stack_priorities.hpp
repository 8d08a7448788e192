#pragma once
// The SCHED_FIFO priority of each service of the stack at `--rt-priority N`: what `pkm launch`
// gives them and bench_stack starts them at (the systemd units and docker-compose write the
// same figures out for N = 80). Each service runs its cycle thread at that priority and its
// Fast DDS threads one below it (svc::applyRealtime).
//   gateway, controller (and the drive emulator): N
//   estimator: N-2, so that the controller's Fast DDS threads (N-1), which take ee_state, are
//     above the estimator's cycle thread, which sends it. On a CPU the two share (pkm launch
//     --cpus auto puts them together) the controller then starts its cycle the moment ee_state
//     is sent to it, not once the estimator has also sent it to its other readers (the
//     supervisor, any monitor) and gone back to waiting: bench_stack's placed 1 kHz loop p50
//     went from 219 / 220 to 182 / 186 us (alternated 30 s runs).
//   supervisor: N-10, not in the loop (normal scheduling when N <= 10).
// The estimator at least 1 (0 would be normal scheduling); 0 for all when N is 0.

#include <algorithm>
#include <string>

namespace pkm::stack_client {

inline int servicePriority(const std::string& service, int n) {
  if (n <= 0) return 0;
  if (service == "supervisor") return std::max(0, n - 10);
  if (service == "estimator") return std::max(1, n - 2);
  return n;
}

}  // namespace pkm::stack_client
