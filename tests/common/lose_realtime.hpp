#pragma once
// SCHED_FIFO in tests: whether this machine grants it, judged by chrt (util-linux), and taking
// it away as a container or an unprivileged user has it taken: no CAP_SYS_NICE (nor a way to
// regain it, in this process or the ones it runs) and an RLIMIT_RTPRIO of 0.

#include <linux/capability.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <cstdlib>

namespace pkm::test {

/// `chrt -f 80 true`: whether a process started now gets SCHED_FIFO 80.
inline bool chrtGranted() {
  return std::system("chrt -f 80 true >/dev/null 2>&1") == 0;
}

/// For a forked child (it cannot be undone). False if a step failed (the child should then say so
/// rather than test anything).
inline bool loseRealtime() {
  const rlimit none{0, 0};
  if (setrlimit(RLIMIT_RTPRIO, &none) != 0) return false;
  __user_cap_header_struct header{_LINUX_CAPABILITY_VERSION_3, 0};
  __user_cap_data_struct caps[2]{};
  if (syscall(SYS_capget, &header, caps) != 0) return false;
  if ((caps[0].effective & (1u << CAP_SYS_NICE)) == 0) return true;      // never had it
  if (prctl(PR_CAPBSET_DROP, CAP_SYS_NICE, 0, 0, 0) != 0) return false;  // for what it execs
  for (auto* set : {&caps[0].effective, &caps[0].permitted, &caps[0].inheritable}) {
    *set &= ~(1u << CAP_SYS_NICE);
  }
  return syscall(SYS_capset, &header, caps) == 0;
}

}  // namespace pkm::test
