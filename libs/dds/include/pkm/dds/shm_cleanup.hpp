#pragma once
// Clean-up after a participant was killed (kill -9): `fastdds shm clean` removes the SHM
// transport's segments (/dev/shm/fastrtps_*) but not the data-sharing pools
// (/dev/shm/fast_datasharing_*) of the killed process's writers.

#include <sys/types.h>

#include <string>
#include <vector>

namespace pkm::dds {

/// Removes the data-sharing segments of the killed processes: the GUID prefix in a segment's
/// name carries the low 16 bits of the writer's pid; a segment still mapped by a live process
/// (per /proc/*/maps) is left alone. Returns how many were removed.
int removeDataSharingSegments(const std::vector<pid_t>& killed);

struct KilledCleanup {
  bool shm_cleaned = false;      ///< `fastdds shm clean` ran and exited 0
  std::string shm_clean_status;  ///< "exit status 127", ... (process::describeStatus)
  int data_sharing_removed = 0;  ///< removeDataSharingSegments(killed)
};

/// Everything after a kill -9 of participants: `fastdds shm clean` (its output discarded;
/// at most 30 s), then removeDataSharingSegments(killed).
KilledCleanup cleanAfterKill(const std::vector<pid_t>& killed);

}  // namespace pkm::dds
