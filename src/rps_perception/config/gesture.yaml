# Parameters of `ros2 run rps_perception gesture --ros-args --params-file <this file>`.
gesture:
  ros__parameters:
    front_end: landmarks    # landmarks: hand landmarks + ELM (real cameras); skin: skin filter + ELM (session.sh's rendered frames)
    model_path: ""          # ELM model file of the front end; empty: the model shipped inside the package
    landmark_min_margin: 0.1  # landmarks: best-over-runner-up ELM margin at or below which a hand shows no move (0..2)
    stable_frames: 4        # frames of one class in a row before it is published (1..60)
    release_frames: 3       # frames without a hand that end a showing (1..120)
    min_margin: 0.1         # skin: hand-over-none ELM margin below which a frame shows no hand (-5..5); the rest is skin's too
    retry_skin_boxes: true  # look again through a wider and a narrower skin box at a frame without a hand
    segment_look: true      # then cut the skin mask along colour edges at a frame without a hand
    dark_look: true         # then look at a dark frame without a hand brightened (hands in dim light)
    balance_look: true      # last, look at a frame without a hand and with a colour cast white-balanced
    relook_margin: 0.0      # >0: also look again at a hand found by a margin under this (0..5; 1.2: +0.8 points, +25 % time)
    part_relook_margin: 1.0 # look again at a hand that is a colour part of a region, found by a margin under this (0..5; 0: never)
    debug_image: false      # true: also publish each frame with the read class and the hand's box on /gesture/debug_image
    fit_other_sizes: false  # true: fit frames of other sizes (a webcam) to 320x240 instead of dropping them
    image_transport: raw    # raw: /icub/cam/left/image_raw; compressed: its JPEG stream (a replayed live bag)
