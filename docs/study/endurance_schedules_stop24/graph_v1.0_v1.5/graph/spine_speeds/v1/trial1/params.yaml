policy_node:
  ros__parameters:
    controller: spine_speeds
    spine_mode: active
    v_des: 1.0
    wait_command_readers: 2
recorder_node:
  ros__parameters: {}
sim_node:
  ros__parameters:
    closure_max_force_n: 200.0
    control_dt_s: 0.01
    duration_s: 60.0
    erp: 0.8
    friction: 0.6
    gui: false
    kd: 0.3
    kp: 40.0
    log_throttle_s: 1.0
    max_command_age_s: 0.05
    mode: lockstep
    physics_dt_s: 0.002
    plane_friction: 1.0
    push_interval_s: 0.0
    push_speed_mps: 0.0
    rigid_spine_hold_nm: 200.0
    rt_priority: 0
    seed: 1
    settle_s: 0.3
    solver_iterations: 40
    spine_kd: 0.3
    spine_kp: 100.0
    spine_mode: active
    spine_torque_limit_nm: 7.0
    start_height_m: 0.27
    start_noise_rad: 0.01
    stats_file: ''
    torque_limit_nm: 7.0
    urdf: ''
    wait_all_topics: true
    wait_subscribers: 2
    watchdog_action: hold
    watchdog_timeout_s: 2.0
