# pkm/joint_state (DDS topic rt/pkm/joint_state with pkm --ros2-names): gateway -> estimator,
# supervisor, one per cycle. The CDR of pkm::msg::JointState (idl/pkm_msgs.idl). SI units,
# radians; sequences bounded for up to 8 chains (16 ambient joints).

# drive_state values (IDL enum pkm::msg::DriveState: 32 bits on the wire)
uint32 DRIVE_DISABLED=0
uint32 DRIVE_ENABLED=1
uint32 DRIVE_QUICK_STOP=2
uint32 DRIVE_FAULT=3

CycleStamp stamp
int32[<=16] joint         # ambient joint index of each drive
float64[<=16] position    # rad, at the joint (encoder)
float64[<=16] velocity    # rad/s
float64[<=16] torque      # N m applied during the last cycle
uint32[<=16] drive_state  # DRIVE_*
