"""Sessions as data: rosbag2 recording (and, later, replay and reports) of the rps robot loop."""
