# DESIGN VARIANT, not a built rig: deploy/config/four-chain.yaml (the HKUST rig with a fourth
# actuated RR chain, d = 2) with its four drives on CAN (CANopen CiA 301 / CiA 402, cyclic
# synchronous torque mode), for `pkm launch can-sim --config deploy/config/four-chain-can.yaml`.
# Everything above drives_can: is a copy of four-chain.yaml (keep them in step) except the cycle:
# four drives need up to 1040 bits per cycle on a 1 Mbit/s bus (SYNC 55 + 4 x (RPDO 95 + TPDO
# 135) = 975 bits of cyclic frames, plus one heartbeat of 65 ahead of them): at most 961 Hz, and
# the CAN gateway refuses 1 kHz. So the gateway, the emulator and the controller run at 800 Hz
# (period 1.25 ms: cyclic load 78.0 % of the bus, the last cyclic frame done after 83.2 % of
# the period). With velocity_pdo (606Ch) four drives need 1420 bits: at most 704 Hz.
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
  period: 0.00125                    # s, control cycle: 800 Hz (the bus budget of four drives)
  kinematic: {k: 100.0, kd: 4.0}     # paper §4.1: joint stiffness k I (N m/rad), damping (N m s/rad)
                                     #   -> Cartesian modes 27..59 rad/s on the demo circle
  pd: {kp: 100.0, kd: 4.0}           # Fig. 9: per-joint PD to theta_a(X_d) (N m/rad, N m s/rad)
  computed_torque: {kp: 1600.0, kd: 80.0, friction_feedforward: false}  # eq. 15: K_p = w^2, K_d = 2 zeta w (w = 40 rad/s, zeta = 1)
  estimator: {cartesian_bandwidth: 250.0, joint_bandwidth: 250.0,   # rad/s, velocity observers
              fk_max_iterations: 20, fk_step_tol: 1.0e-9}           # G~ forward kinematics per cycle
  preload: {min_torque: 0.0, sign: 1}  # N m: internal-force preload in null(G) (eq. 4), 0 = off;
                                       # optional `vector: [v1, v2, v3, v4]` is projected each cycle
  trajectory_check: {sample_period: 0.002, chain_margin: 0.05, min_singular_value: 1.0}  # s, |sin(phi_i - theta_i)|, rad/m

# The gateway's cycle (services/gateway/gateway_config.hpp), the same 800 Hz as the controller.
gateway:
  period: 0.00125                    # s

# The drives on CAN (pkm-drive-gateway, pkm-drive-emulator). Bus: 1 Mbit/s
# (ip link set can0 up type can bitrate 1000000). Per cycle SYNC + 4 RPDO (4 bytes) + 4 TPDO
# (8 bytes): 975 bits worst case with stuff bits, 78.0 % of the bus at 800 Hz; with one
# heartbeat ahead of them the last is done after 1040 bits (at most 961 Hz).
# ASSUMED: node ids 1..4 and the motor rated torque (6076h) until the rig's drives are known;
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
  velocity_pdo: false             # 606Ch in TPDO2: 1420 bits/cycle for 4 drives, > 1250 at 800 Hz
  sync_counter: 0                 # 1019h: 2..240 = SYNC counter, echoed in statusword bits 14-15
                                  # (the emulator does; ASSUMED for real drives: 0 matches by cycle only)
  drives:
    - {joint: theta1, node_id: 1, encoder_counts: 20000, gear_ratio: 1.0, direction: 1, zero: 0.0,
       rated_torque: 2.5}
    - {joint: theta2, node_id: 2, encoder_counts: 20000, gear_ratio: 1.0, direction: 1, zero: 0.0,
       rated_torque: 2.5}
    - {joint: theta3, node_id: 3, encoder_counts: 20000, gear_ratio: 1.0, direction: 1, zero: 0.0,
       rated_torque: 2.5}
    - {joint: theta4, node_id: 4, encoder_counts: 20000, gear_ratio: 1.0, direction: 1, zero: 0.0,
       rated_torque: 2.5}
