# The HKUST 2-DOF planar rig with three RR chains and three actuated base joints, its drives on
# CAN (CANopen CiA 301 / CiA 402, cyclic synchronous torque mode). Everything above drives_can: is
# a copy of hkust-rig.yaml (mechanism, drives, controller; keep them in step); drives_can: is the
# CAN bus (libs/canopen/include/pkm/canopen/can_config.hpp).
# Geometry from shared/reference/hkust-rig.md (inferred from the paper's Examples 2 and 3).
# ASSUMED: every inertial and drive value below is a plausible stand-in (the paper gives none)
# until the rig is measured: aluminium links (slender rods, centre of mass at mid-link),
# direct-drive motors.
mechanism:
  name: hkust-rig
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
  end_effector: {mass: 0.2, chain: 1}   # ASSUMED
  actuated: [theta1, theta2, theta3]

# ASSUMED drive values (direct drive, 5 N m peak, 20 000-count encoders).
drives:
  - {joint: theta1, rotor_inertia: 1.0e-4, gear_ratio: 1.0, torque_limit: 5.0,
     viscous_friction: 0.01, coulomb_friction: 0.02, encoder_counts: 20000}
  - {joint: theta2, rotor_inertia: 1.0e-4, gear_ratio: 1.0, torque_limit: 5.0,
     viscous_friction: 0.01, coulomb_friction: 0.02, encoder_counts: 20000}
  - {joint: theta3, rotor_inertia: 1.0e-4, gear_ratio: 1.0, torque_limit: 5.0,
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
                                       # optional `vector: [v1, v2, v3]` is projected each cycle
  trajectory_check: {sample_period: 0.002, chain_margin: 0.05, min_singular_value: 1.0}  # s, |sin(phi_i - theta_i)|, rad/m

# The drives on CAN (pkm-drive-gateway, pkm-drive-emulator). Bus: 1 Mbit/s
# (ip link set can0 up type can bitrate 1000000). Per cycle SYNC + 3 RPDO (4 bytes) + 3 TPDO
# (8 bytes): 745 bits worst case with stuff bits, 74.5 % of the bus at 1 kHz.
# ASSUMED: node ids 1..3 and the motor rated torque (6076h) until the rig's drives are known;
# the gateway reads 6076h at start-up and refuses a drive whose value differs.
drives_can:
  transport: socketcan:can0       # the rig; CI: --transport unix:/tmp/pkm-can.sock
  bitrate: 1000000
  master_node_id: 127
  heartbeat_period_ms: 50         # 1017h of the drives
  heartbeat_timeout_ms: 250       # the gateway's heartbeat consumer
  master_heartbeat_period_ms: 50  # the gateway's own heartbeat
  master_heartbeat_timeout_ms: 250  # 1016h of the drives: a silent gateway stops the drives
  sdo_timeout_ms: 100
  sdo_retries: 2
  boot_timeout_ms: 5000
  transition_timeout_ms: 500      # CiA 402 state machine: progress expected within
  missed_pdo_limit: 3             # cycles without a TPDO before the drive is faulted
  tpdo_timeout_ms: 50             # lock-step: how long a cycle waits for the TPDOs
  quick_stop_option: 6            # 605Ah: quick stop ramp, stay in quick stop active
  reset_faults_at_startup: false
  velocity_pdo: false             # 606Ch in TPDO2: 1 030 bits/cycle for 3 drives at 1 kHz > 1 Mbit/s
  sync_counter: 0                 # 1019h: 2..240 = SYNC counter, echoed in statusword bits 14-15
                                  # (the emulator does; ASSUMED for real drives: 0 matches by cycle only)
  drives:
    - {joint: theta1, node_id: 1, encoder_counts: 20000, gear_ratio: 1.0, direction: 1, zero: 0.0,
       rated_torque: 2.5}
    - {joint: theta2, node_id: 2, encoder_counts: 20000, gear_ratio: 1.0, direction: 1, zero: 0.0,
       rated_torque: 2.5}
    - {joint: theta3, node_id: 3, encoder_counts: 20000, gear_ratio: 1.0, direction: 1, zero: 0.0,
       rated_torque: 2.5}
