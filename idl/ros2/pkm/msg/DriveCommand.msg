# pkm/drive_command (rt/pkm/drive_command): controller -> gateway. The CDR of
# pkm::msg::DriveCommand (idl/pkm_msgs.idl).

CycleStamp stamp            # of the joint_state it was computed from
int32[<=16] joint
float64[<=16] torque        # N m at the joint
