# The three nodes of `python -m stoch2_analysis.bringup` (ros__parameters per node name).
# sim_node: every SimConfig field plus the node's own settings (interfaces.SimNodeSettings).
sim_node:
  ros__parameters:
    mode: lockstep            # lockstep (deterministic) or realtime (wall-clock timer)
    duration_s: 10.0          # [s] sim time, bringup's --duration overrides it
    physics_dt_s: 0.002       # [s]
    control_dt_s: 0.01        # [s] 100 Hz state and command rate
    solver_iterations: 40
    erp: 0.8
    kp: 40.0                  # [N m/rad]
    kd: 0.3                   # [N m s/rad]
    spine_kp: 100.0           # [N m/rad]
    spine_kd: 0.3             # [N m s/rad]
    torque_limit_nm: 7.0      # [N m]
    friction: 0.6
    spine_mode: active        # active or rigid (policy_node.spine_mode must match)
    seed: 0
    start_height_m: 0.27      # [m]
    start_noise_rad: 0.01     # [rad] as EvalConfig's trials
    closure_max_force_n: 200.0  # [N]
    gui: false
    urdf: ""
    watchdog_timeout_s: 2.0   # [s] wall without a good command before the watchdog acts
    watchdog_action: hold     # hold (last good targets) or damp
    max_command_age_s: 0.05   # [s] realtime only
    wait_subscribers: 2       # policy + recorder on /joint_states before t = 0
    wait_all_topics: true     # and the recorder on every state topic
    settle_s: 0.3             # [s] wall
    log_throttle_s: 1.0       # [s]
    stats_file: ""            # JSON with loop timing and counts at exit (empty: none)
policy_node:
  ros__parameters:
    controller: scripted      # scripted, spine, rigid, spine_cmd, rigid_cmd or a policy file
    spine_mode: active
    v_des: 2.0                # [m/s] command of a speed-conditioned policy; settable live
    stats_file: ""
recorder_node:
  ros__parameters:
    topics: ["/joint_states", "/imu/data", "/joint_commands", "/odom", "/clock"]
    flush_period_s: 1.0       # [s]
    compression: zstd
