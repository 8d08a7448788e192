#pragma once
// The SCHED_FIFO priority of each service of the stack at `--rt-priority N`: what `pkm launch`
// gives them and bench_stack starts them at (the systemd units and docker-compose, which do
// not place the services, write the unplaced figures out for N = 80). Each service runs its
// cycle thread at that priority and its Fast DDS threads one below it, or, secured on one CPU,
// at it too (svc::applyRealtime); either way the controller's are above an estimator at N-2.
//   gateway, controller (and the drive emulator): N
//   estimator: N, or N-2 when it shares one CPU with the controller (`pkm launch --cpus auto`,
//     or G:R with R one CPU): the controller's Fast DDS threads (N-1), which take ee_state, are
//     then above the estimator's cycle thread, which sends it, so the controller starts its
//     cycle the moment ee_state is sent to it, not once the estimator has also sent it to its
//     other readers (the supervisor, any monitor) and gone back to waiting: bench_stack's placed
//     1 kHz loop p50 went from 219 / 220 to 182 / 186 us (alternated 30 s runs). Left to the
//     kernel it is the other way round (298 / 275 us at N, 386 / 385 us at N-2): an estimator
//     below the other services' Fast DDS threads then waits for whichever of them holds a CPU.
//   supervisor: N-10, not in the loop (normal scheduling when N <= 10).
// 0 for all when N is 0.

#include <algorithm>
#include <string>

namespace pkm::stack_client {

inline int servicePriority(const std::string& service, int n,
                           bool estimator_shares_controller_cpu) {
  if (n <= 0) return 0;
  if (service == "supervisor") return std::max(0, n - 10);
  if (service == "estimator" && estimator_shares_controller_cpu) return std::max(1, n - 2);
  return n;
}

}  // namespace pkm::stack_client
