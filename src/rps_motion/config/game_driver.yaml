# Parameters of `ros2 run rps_motion game_driver`.
game_driver:
  ros__parameters:
    seed: 0
    interval_min: 6.0       # s between trials (paper: about every 6 to 12 s)
    interval_max: 12.0
    joint_state_rate: 50.0  # Hz of the simulated /joint_states
