"""Playing against the robot from a browser: the play page and its node."""
