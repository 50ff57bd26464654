"""The robot's part of a trial: words, arm poses, hand configurations, face (no ROS).

iCub right arm, 16 joints, in the order of its control board; YARP works in degrees, ROS in
radians (converted here).  Hand poses (joints 7-15) and the home pose (joints 0-6) are the
iCub's own (DESIGN.md); the raised arm and the scissors hand are chosen, within the limits.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from rps_common.vocabulary import Move

RIGHT_ARM_JOINTS = (
    "r_shoulder_pitch", "r_shoulder_roll", "r_shoulder_yaw", "r_elbow", "r_wrist_prosup", "r_wrist_pitch",
    "r_wrist_yaw", "r_hand_finger", "r_thumb_oppose", "r_thumb_proximal", "r_thumb_distal", "r_index_proximal",
    "r_index_distal", "r_middle_proximal", "r_middle_distal", "r_pinky",
)  # fmt: skip
# joint limits in degrees (arm joints from the iCub; hand joints 0..180 / 0..90 as on the robot)
LIMITS_DEG = np.array(
    [(-95.5, 5.0), (0.0, 160.8), (-37.0, 100.0), (5.5, 106.0), (-50.0, 50.0), (-65.0, 10.0), (-25.0, 25.0),
     (0.0, 60.0), (0.0, 90.0), (0.0, 90.0), (0.0, 180.0), (0.0, 90.0), (0.0, 180.0), (0.0, 90.0), (0.0, 180.0),
     (0.0, 270.0)]
)  # fmt: skip
HOME_ARM_DEG = np.array([-30.0, 30.0, 0.0, 45.0, 0.0, 0.0, 0.0])
RAISED_ARM_DEG = np.array([-80.0, 40.0, 10.0, 95.0, 0.0, -10.0, 0.0])  # chosen: hand up by the face at "one"
PLAY_ARM_DEG = np.array([-45.0, 35.0, 5.0, 60.0, -30.0, 0.0, 0.0])  # chosen: hand forward, shown to the tutor at "go"
HAND_OPEN_DEG = np.array([20.0, 10.0, 10.0, 10.0, 10.0, 10.0, 10.0, 10.0, 10.0])  # the iCub's open hand
HAND_FIST_DEG = np.array([0.0, 90.0, 50.0, 50.0, 50.0, 60.0, 50.0, 70.0, 150.0])  # the iCub's fist
# scissors: the fist with index and middle opened (joints 11-14 as in the open hand)
HAND_SCISSORS_DEG = HAND_FIST_DEG.copy()
HAND_SCISSORS_DEG[4:8] = HAND_OPEN_DEG[4:8]
HAND_DEG = {Move.ROCK: HAND_FIST_DEG, Move.PAPER: HAND_OPEN_DEG, Move.SCISSORS: HAND_SCISSORS_DEG}

COUNT_WORDS = ("one", "two", "three", "go")
WORD_GAP = 0.5  # s between the words of "one, two, three, go" (chosen: the pace of a game)
RAISE_TIME = 0.5  # s to raise the arm after "one"
LOWER_TIME = 0.5  # s to bring the hand down into the move at "go"
FACE_HAPPY = "set all hap"
FACE_SAD = "set all sad"
FACE_NEUTRAL = "set all neu"


def pose_rad(arm_deg: np.ndarray, hand_deg: np.ndarray) -> np.ndarray:
    """16 joint positions in radians from arm (7) and hand (9) degrees; refuses values off limits."""
    deg = np.concatenate([arm_deg, hand_deg])
    lo, hi = LIMITS_DEG[:, 0], LIMITS_DEG[:, 1]
    bad = np.flatnonzero((deg < lo) | (deg > hi))
    if bad.size:
        j = int(bad[0])
        raise ValueError(f"joint {RIGHT_ARM_JOINTS[j]} at {deg[j]} deg is outside {lo[j]}..{hi[j]}")
    return np.radians(deg)


def move_from_hand(positions_rad: np.ndarray) -> Move:
    """The move a hand configuration shows (nearest of the three, joints 7-15)."""
    hand = np.degrees(np.asarray(positions_rad)[7:16])
    return min(HAND_DEG, key=lambda m: float(np.abs(hand - HAND_DEG[m]).sum()))


@dataclass(frozen=True)
class Cue:
    """Something the robot does at ``t`` seconds after the start of a trial."""

    t: float
    word: str | None = None  # said on /iSpeak
    pose: np.ndarray | None = None  # 16 joint targets, rad
    duration: float = 0.0  # s to reach the pose
    show_move: bool = False  # publish /rps/robot_move now


def trial_cues(move: Move) -> list[Cue]:
    """The choreography of one trial: count, raise at "one", lower into ``move`` at "go"."""
    up = pose_rad(RAISED_ARM_DEG, HAND_FIST_DEG)
    play = pose_rad(PLAY_ARM_DEG, HAND_DEG[move])
    cues = [Cue(0.0, "one", up, RAISE_TIME), Cue(WORD_GAP, "two"), Cue(2 * WORD_GAP, "three")]
    cues.append(Cue(3 * WORD_GAP, "go", play, LOWER_TIME, show_move=True))
    return cues


class SimulatedArm:
    """Joint positions moving linearly to the last commanded target (the simulated robot)."""

    def __init__(self) -> None:
        self.position = pose_rad(HOME_ARM_DEG, HAND_OPEN_DEG)
        self._start = self.position.copy()
        self._target = self.position.copy()
        self._t0 = 0.0
        self._duration = 0.0

    def command(self, target: np.ndarray, duration: float, now: float) -> None:
        """Start moving to ``target`` (rad), arriving after ``duration`` s."""
        self._start = self.position_at(now)
        self._target = np.asarray(target, dtype=float).copy()
        self._t0, self._duration = now, max(duration, 0.0)

    def position_at(self, now: float) -> np.ndarray:
        """Joint positions at time ``now``."""
        if self._duration <= 0.0:
            return self._target.copy()
        a = min(max((now - self._t0) / self._duration, 0.0), 1.0)
        return self._start + (self._target - self._start) * a

    def velocity_at(self, now: float) -> np.ndarray:
        """Joint velocities at ``now`` (rad/s)."""
        moving = self._duration > 0.0 and self._t0 <= now < self._t0 + self._duration
        return (self._target - self._start) / self._duration if moving else np.zeros_like(self._target)


def next_interval(rng: np.random.Generator, lo: float, hi: float) -> float:
    """Seconds to the next trial: uniform in [lo, hi] (the paper's 6-12 s)."""
    if not 0 < lo <= hi:
        raise ValueError(f"trial interval {lo}..{hi}: need 0 < lo <= hi")
    return float(rng.uniform(lo, hi))
