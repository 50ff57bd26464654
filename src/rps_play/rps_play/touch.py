"""The tutor's touch from a key or a button: forearm skin arrays as the iCub's skin sends them.

Held down is pressed: while an arm is held, a patch of taxels reads 255 x strength at the skin
ports' 50 Hz, so the skin reader makes the reward from it as on the robot (left forearm: the
right answer, reward; right forearm: the wrong answer, punishment).
"""

from __future__ import annotations

import threading
from dataclasses import dataclass

import numpy as np
from rps_common.topics import SKIN_LEFT_FOREARM, SKIN_RIGHT_FOREARM, SKIN_TAXEL_VALUES

ARMS = {"left": SKIN_LEFT_FOREARM, "right": SKIN_RIGHT_FOREARM}
PATCH = np.arange(24)  # taxels under a fingertip (two triangles of 12), as the simulated tutor presses
MIN_STRENGTH = 0.1  # the weakest press the page sends: above the skin reader's contact threshold (10 of 255)
DEFAULT_STRENGTH = 1.0  # a firm press: a press held 1 s gives the paper's reward of 1


def skin_values(strength: float) -> np.ndarray:
    """The 384 taxel values of a press of ``strength`` (0..1, clipped to MIN_STRENGTH..1)."""
    values = np.zeros(SKIN_TAXEL_VALUES, np.float32)
    values[PATCH] = 255.0 * float(np.clip(strength, MIN_STRENGTH, 1.0))
    return values


@dataclass
class Press:
    arm: str
    strength: float


class TouchPad:
    """Which forearm is held, and how hard; safe to use from the page's thread and the node's."""

    def __init__(self) -> None:
        self._held: dict[str, float] = {}
        self._lock = threading.Lock()

    def press(self, arm: str, strength: float = DEFAULT_STRENGTH) -> None:
        """Hold ``arm`` ("left" or "right"); ValueError for another arm or a strength not in 0..1."""
        if arm not in ARMS:
            raise ValueError(f"arm {arm!r}: expected 'left' or 'right'")
        if not 0.0 <= float(strength) <= 1.0:
            raise ValueError(f"strength {strength!r}: expected a number in 0..1")
        with self._lock:
            self._held[arm] = float(strength)

    def release(self, arm: str) -> None:
        with self._lock:
            self._held.pop(arm, None)

    def release_all(self) -> None:
        """Let go of both arms (the page was closed while a key was held)."""
        with self._lock:
            self._held.clear()

    def held(self) -> list[Press]:
        with self._lock:
            return [Press(arm, s) for arm, s in self._held.items()]
