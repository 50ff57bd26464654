# Parameters of `ros2 run rps_perception camera --ros-args --params-file <this file>`.
camera:
  ros__parameters:
    source: "0"              # camera index (0) or device path (/dev/video0), a video file, a folder of photos or one photo
    rate_hz: 30.0            # frames published per second (0.5..120)
    loop: true               # start a video or the photos again from the first at the end (false: the node ends)
    hold_s: 1.5              # s each photo of a folder is shown (0.05..60)
    gap_s: 1.0               # s of blank frames between two photos (0..60)
    frame_id: icub_left_eye  # header.frame_id of the frames
