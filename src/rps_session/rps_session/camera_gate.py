"""Which camera frames a recording keeps: every one, none, or those around the trials.

A webcam at 30 Hz gives 20 minutes of frames that dwarf everything else in a bag.  What matters
for evaluating perception is what the eye saw while the tutor's move was read: from a little
before "go" (``/rps/robot_move``) until the learner stops waiting for the move.  In ``trials``
mode the frames of the last ``before_s`` are held back, written when a trial starts, and every
frame is kept for ``after_s`` after it.
"""

from __future__ import annotations

from collections import deque
from typing import Generic, TypeVar

from rps_common.protocol import PAIR_WINDOW

MODES = ("all", "trials", "none")
BEFORE_GO_S = 0.5  # s of frames kept before "go": a person's hand comes up with the count's last word
AFTER_GO_S = PAIR_WINDOW  # s of frames kept after "go": a move read later belongs to no trial

Item = TypeVar("Item")


class CameraGate(Generic[Item]):
    """Decides, frame by frame, what to write; items are opaque (the recorder's messages)."""

    def __init__(self, mode: str = "all", before_s: float = BEFORE_GO_S, after_s: float = AFTER_GO_S) -> None:
        if mode not in MODES:
            raise ValueError(f"camera recording {mode!r}: expected one of {', '.join(MODES)}")
        self.mode = mode
        self.before_s, self.after_s = float(before_s), float(after_s)
        self._held: deque[tuple[float, Item]] = deque()
        self._open_until = float("-inf")
        self.dropped = 0  # frames not recorded

    def frame(self, t: float, item: Item) -> list[Item]:
        """A camera frame at ``t``: the items to write now."""
        if self.mode == "all":
            return [item]
        if self.mode == "trials" and t <= self._open_until:
            return [item]
        if self.mode == "none":
            self.dropped += 1
            return []
        self._held.append((t, item))
        while self._held and self._held[0][0] < t - self.before_s:
            self._held.popleft()
            self.dropped += 1
        return []

    def trial(self, t: float) -> list[Item]:
        """A trial starts at ``t``: the held frames of the last ``before_s`` to write first."""
        if self.mode != "trials":
            return []
        self._open_until = max(self._open_until, t + self.after_s)
        out = [item for s, item in self._held if s >= t - self.before_s]
        self.dropped += len(self._held) - len(out)
        self._held.clear()
        return out
