# pkm/ee_state (rt/pkm/ee_state): estimator -> controller, supervisor. The CDR of
# pkm::msg::EndEffectorState (idl/pkm_msgs.idl).

CycleStamp stamp            # of the joint_state it derives from
bool valid                  # FK converged
float64 x
float64 y
float64 vx
float64 vy
float64[<=16] theta         # ambient angles Theta (theta_1..theta_N, phi_1..phi_N)
float64[<=16] theta_dot
float64 residual            # encoder-consistency residual, rad
float64 sigma_min           # of the active actuation Jacobian G^T, rad/m
float64 condition
uint64 rejected_inputs
