# Parameters of `ros2 run rps_perception gesture` (ros2 run ... --ros-args --params-file this).
gesture:
  ros__parameters:
    model_path: ""        # empty: the model shipped inside the package
    stable_frames: 4      # frames of one class in a row before it is published
    release_frames: 3     # frames without a hand before the next gesture may be published
    min_score: 0.0        # ELM hand-vs-none margin below which a frame counts as "no hand"
