# DESIGN VARIANT, not a built rig: the HKUST 2-DOF planar rig with a FOURTH RR chain and four
# actuated base joints (two degrees of redundancy, d = nu - 2 = 2; issue 15). The three chains of
# deploy/config/hkust-rig.yaml unchanged; the fourth chain's base A4 at (0.23, -0.35) m, branch +1,
# with the same links and drive: ASSUMED (chosen to close over the demo circle, not measured).
# On CAN, four drives at 1 kHz do not fit one 1 Mbit/s bus (1040 of 1000 bits worst case per
# cycle: at most 961 Hz): the CAN gateway refuses it; run it at 800 Hz (controller period 1.25 ms)
# or on two buses. deploy/config/four-chain-can.yaml is this file at 800 Hz with the CAN drives.
mechanism:
  name: hkust-rig-four-chain
  gravity: [0.0, 0.0]        # horizontal rig
  chains:
    - base: [0.0, 0.0]       # A1
      proximal: {length: 0.300, mass: 0.5, com: 0.150, inertia: 3.75e-3}     # mass, com, inertia ASSUMED
      distal:   {length: 0.175, mass: 0.3, com: 0.0875, inertia: 7.65625e-4} # mass, com, inertia ASSUMED
      branch: +1
    - base: [0.46, -0.155]   # A2
      proximal: {length: 0.300, mass: 0.5, com: 0.150, inertia: 3.75e-3}
      distal:   {length: 0.175, mass: 0.3, com: 0.0875, inertia: 7.65625e-4}
      branch: -1
    - base: [0.46, 0.155]    # A3
      proximal: {length: 0.300, mass: 0.5, com: 0.150, inertia: 3.75e-3}
      distal:   {length: 0.175, mass: 0.3, com: 0.0875, inertia: 7.65625e-4}
      branch: -1
    - base: [0.23, -0.35]    # A4: ASSUMED (design variant)
      proximal: {length: 0.300, mass: 0.5, com: 0.150, inertia: 3.75e-3}     # ASSUMED, as A1..A3
      distal:   {length: 0.175, mass: 0.3, com: 0.0875, inertia: 7.65625e-4} # ASSUMED, as A1..A3
      branch: +1
  end_effector: {mass: 0.2, chain: 1}   # ASSUMED
  actuated: [theta1, theta2, theta3, theta4]

# ASSUMED drive values (direct drive, 5 N m peak, 20 000-count encoders).
drives:
  - {joint: theta1, rotor_inertia: 1.0e-4, gear_ratio: 1.0, torque_limit: 5.0,
     viscous_friction: 0.01, coulomb_friction: 0.02, encoder_counts: 20000}
  - {joint: theta2, rotor_inertia: 1.0e-4, gear_ratio: 1.0, torque_limit: 5.0,
     viscous_friction: 0.01, coulomb_friction: 0.02, encoder_counts: 20000}
  - {joint: theta3, rotor_inertia: 1.0e-4, gear_ratio: 1.0, torque_limit: 5.0,
     viscous_friction: 0.01, coulomb_friction: 0.02, encoder_counts: 20000}
  - {joint: theta4, rotor_inertia: 1.0e-4, gear_ratio: 1.0, torque_limit: 5.0,   # ASSUMED, as theta1..3
     viscous_friction: 0.01, coulomb_friction: 0.02, encoder_counts: 20000}

# Control stack (libs/control; read by pkm track and the controller, estimator and supervisor
# services). Every key is optional; these are the defaults. Tuned on the simulated rig
# (1 kHz, one cycle of latency, quantised encoders): both controller families in the same
# bandwidth class, ~40 rad/s (see docs/fig11 and `pkm track --compare`).
controller:
  period: 0.001                      # s, control cycle
  kinematic: {k: 100.0, kd: 4.0}     # paper §4.1: joint stiffness k I (N m/rad), damping (N m s/rad)
                                     #   -> Cartesian modes 27..59 rad/s on the demo circle
  pd: {kp: 100.0, kd: 4.0}           # Fig. 9: per-joint PD to theta_a(X_d) (N m/rad, N m s/rad)
  computed_torque: {kp: 1600.0, kd: 80.0, friction_feedforward: false}  # eq. 15: K_p = w^2, K_d = 2 zeta w (w = 40 rad/s, zeta = 1)
  estimator: {cartesian_bandwidth: 250.0, joint_bandwidth: 250.0,   # rad/s, velocity observers
              fk_max_iterations: 20, fk_step_tol: 1.0e-9}           # G~ forward kinematics per cycle
  preload: {min_torque: 0.0, sign: 1}  # N m: internal-force preload in null(G) (eq. 4), 0 = off;
                                       # optional `vector: [v1, v2, v3, v4]` is projected each cycle
  trajectory_check: {sample_period: 0.002, chain_margin: 0.05, min_singular_value: 1.0}  # s, |sin(phi_i - theta_i)|, rad/m
