# Parameters of `ros2 run rps_tutor_sim tutor`: the simulated person (defaults: the paper's simulation).
tutor:
  ros__parameters:
    seed: 0
    delay_min: 0.0          # s, feedback delay uniform in [delay_min, delay_max] (paper: 0-5 s)
    delay_max: 5.0
    p_missing: 0.0          # probability of no feedback
    p_wrong: 0.0            # probability of feedback of the wrong sign
    intensity_spread: 0.0   # |r| uniform in [1 - s, 1 + s]
    habituation_tau: 7200.0 # s, reward decays as exp(-t / tau)
    camera_rate: 15.0       # Hz of frames while the hand is shown
    idle_rate: 2.0          # Hz of frames of the empty scene
