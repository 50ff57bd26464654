# Parameters of `ros2 run rps_perception skin_reader`.
skin_reader:
  ros__parameters:
    gain: 1.0               # reward of a full-pressure press held 1 s (the simulation's r = 1)
    contact_threshold: 10.0 # taxel value (0..255) below which a taxel is untouched
    sample_period: 0.02     # s per skin message (the ports' 50 Hz)
