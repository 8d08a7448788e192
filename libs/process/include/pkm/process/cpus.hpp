#pragma once
// CPU affinity, in the words of taskset -c and systemd's CPUAffinity=: a CPU list is
// comma-separated CPU numbers and ranges ("1", "0,2", "2-3"). `--cpus` of every service and
// the placement `pkm launch` and bench_stack give the stack's processes, which pays only
// where the services get the SCHED_FIFO they ask for (schedFifoRefusal).

#include <string>
#include <vector>

namespace pkm::process {

/// The CPUs the calling thread may run on (sched_getaffinity), ascending.
std::vector<int> allowedCpus();

/// "0,2-3" -> {0, 2, 3}, ascending, without repeats. Throws std::invalid_argument with a
/// message that names the bad part ("'2-x' is not a CPU number or range N-M").
std::vector<int> parseCpuList(const std::string& text);

/// The CPUs of `cpus` the calling thread may not run on (not in allowedCpus()), in order.
std::vector<int> notAllowed(const std::vector<int>& cpus);

/// {0, 2, 3} -> "0,2-3" (ascending input).
std::string formatCpuList(const std::vector<int>& cpus);

/// The last `n` CPUs the calling thread may run on, one per entry, highest last (the
/// CPUs a machine's housekeeping and interrupts least often land on); empty if it has fewer.
std::vector<std::vector<int>> lastCpus(int n);

/// The calling thread, and every thread and child it creates from now on, on `cpus` only
/// (sched_setaffinity). Call it before any other thread exists to pin the whole process.
/// Returns 0, or the errno of the refusal (EINVAL: none of them may be used).
int pinTo(const std::vector<int>& cpus);

/// 0 if a thread of this process may take SCHED_FIFO at `priority` (tried on a thread made
/// for it and gone on return, so the caller's own scheduling is untouched), else the errno
/// of the refusal: EPERM without CAP_SYS_NICE above RLIMIT_RTPRIO, or in a cgroup with no
/// real-time budget (a container's default); EINVAL for a priority outside 1..99.
int schedFifoRefusal(int priority);

}  // namespace pkm::process
