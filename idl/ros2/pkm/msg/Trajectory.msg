# pkm/trajectory (rt/pkm/trajectory): commander -> supervisor (check) -> controller. The CDR of
# pkm::msg::Trajectory (idl/pkm_msgs.idl).

# kind values (IDL enum pkm::msg::TrajectoryKind: 32 bits on the wire)
uint32 TRAJECTORY_HOLD=0
uint32 TRAJECTORY_POINT_TO_POINT=1
uint32 TRAJECTORY_CIRCLE=2
uint32 TRAJECTORY_WAYPOINTS=3

uint32 id
uint32 kind                 # TRAJECTORY_*
float64 duration            # s (0: until replaced, for hold and circle)
float64 center_x            # circle centre / hold / point-to-point target
float64 center_y
float64 radius
float64 frequency           # Hz
float64[<=64] waypoint_x
float64[<=64] waypoint_y
