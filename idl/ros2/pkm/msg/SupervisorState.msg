# pkm/supervisor_state (rt/pkm/supervisor_state): supervisor -> all, on change and as a
# heartbeat. The CDR of pkm::msg::SupervisorState (idl/pkm_msgs.idl).

# mode values (IDL enum pkm::msg::Mode: 32 bits on the wire)
uint32 MODE_INIT=0
uint32 MODE_READY=1
uint32 MODE_RUNNING=2
uint32 MODE_DEGRADED=3
uint32 MODE_HOLD=4
uint32 MODE_ESTOP=5
uint32 MODE_FAULT=6

int64 time_ns
uint64 sequence_number
uint32 mode                 # MODE_*
int32[<=16] active_joints   # the actuation in force (degraded mode drops one)
uint32 accepted_trajectory  # id the controller may run (0: none)
uint32 rejected_trajectory
string<=256 reason
