# pkm/drive_status (rt/pkm/drive_status): gateway -> supervisor, on change and at 10 Hz. The
# CDR of pkm::msg::DriveStatus (idl/pkm_msgs.idl).

# state values (IDL enum pkm::msg::DriveState: 32 bits on the wire)
uint32 DRIVE_DISABLED=0
uint32 DRIVE_ENABLED=1
uint32 DRIVE_QUICK_STOP=2
uint32 DRIVE_FAULT=3

int64 time_ns
uint64 cycle
int32[<=16] joint
uint32[<=16] state          # DRIVE_*
uint32[<=16] fault_code
bool watchdog_tripped
uint64 rejected_commands
uint64 watchdog_trips
# Loop latency measured by the gateway: joint_state k published -> drive_command k received,
# over the cycles since start (microseconds), and cycles whose command came late (counted from
# the first valid command on).
uint64 cycles
float64 latency_p50_us
float64 latency_p99_us
float64 latency_p999_us
float64 latency_max_us
uint64 late_cycles
string<=128 message
# The last drive_command the gateway's guard rejected (empty: none yet): why, in words
# ("stale", "non-finite torque", ...), the cycle it was computed from, and the gateway's cycle
# when it came.
string<=32 last_rejection
uint64 last_rejected_command_cycle
uint64 last_rejection_cycle
# The cycle (of the joint_state it was computed from) of the newest drive_command the gateway
# accepted; 0: none yet.
uint64 last_command_cycle
