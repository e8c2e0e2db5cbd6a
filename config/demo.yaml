# The three nodes of `python -m stoch2_analysis.bringup` (ros__parameters per node name).
# This file names only what it overrides: every other setting keeps its one default in
# the code (sim_node: stoch2_sim.config.SimConfig for the physics and
# stoch2_sim.interfaces.SimNodeSettings for the node; `ros2 param describe` lists them).
# `make demo`, the study and the bench read it and apply their own evaluation settings
# (spine_mode, seed, start_noise_rad, duration_s) on top; an edit of any other sim_node
# key here (e.g. `friction: 0.8`) changes their runs and shows in the bag's
# stoch2_params.yaml.
sim_node:
  ros__parameters:
    mode: lockstep            # lockstep (deterministic) or realtime (wall-time grid)
    duration_s: 10.0          # [s] sim time, bringup's --duration overrides it
    start_noise_rad: 0.01     # [rad] as EvalConfig's trials
    watchdog_timeout_s: 2.0   # [s] wall without a good command before the watchdog acts
    wait_subscribers: 2       # policy + recorder on /joint_states before t = 0
    wait_all_topics: true     # and the recorder on every state topic and on /joint_commands
policy_node:
  # controller (default scripted), spine_mode (default active; must match sim_node's and
  # the policy file's), v_des: stoch2_policy.policy_node.DEFAULTS
  ros__parameters:
    wait_command_readers: 2   # the sim's and the recorder's, before the first answer
recorder_node:
  # topics (default: every contract topic), flush_period_s, compression:
  # stoch2_analysis.recorder_node.DEFAULTS
  ros__parameters: {}
