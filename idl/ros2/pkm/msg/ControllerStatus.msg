# pkm/controller_status (rt/pkm/controller_status): controller -> monitors, 100 Hz. The CDR of
# pkm::msg::ControllerStatus (idl/pkm_msgs.idl).

# mode values (IDL enum pkm::msg::Mode: 32 bits on the wire)
uint32 MODE_INIT=0
uint32 MODE_READY=1
uint32 MODE_RUNNING=2
uint32 MODE_DEGRADED=3
uint32 MODE_HOLD=4
uint32 MODE_ESTOP=5
uint32 MODE_FAULT=6

CycleStamp stamp
uint32 mode                 # MODE_*
uint32 trajectory_id
float64 error_x
float64 error_y
float64 rms_error
float64 max_error
uint64 cycles
uint64 saturated_cycles
uint64 rejected_inputs
