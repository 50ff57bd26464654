"""From per-frame classes to one move per shown gesture."""

from __future__ import annotations

NONE = "none"


class GestureDebouncer:
    """Publish a class once it has been seen ``stable_frames`` frames in a row, once per showing.

    A showing ends when no hand has been seen for ``release_frames`` frames; only then can the
    next gesture be published.  So a flicker between classes while the hand is up never gives
    two moves for one showing, and a hand held still gives exactly one.
    """

    def __init__(self, stable_frames: int = 4, release_frames: int = 3) -> None:
        if stable_frames < 1 or release_frames < 1:
            raise ValueError("stable_frames and release_frames must be >= 1")
        self.stable_frames = stable_frames
        self.release_frames = release_frames
        self.reset()

    def reset(self) -> None:
        """Forget the current showing."""
        self._run_label: str | None = None
        self._run = 0
        self._absent = 0
        self._published = False

    @property
    def showing(self) -> bool:
        """A gesture of the current showing has been published."""
        return self._published

    def update(self, label: str) -> str | None:
        """Feed one frame's class; returns the class to publish now, or None."""
        if label == NONE:
            self._absent += 1
            self._run_label, self._run = None, 0
            if self._absent >= self.release_frames:
                self._published = False
            return None
        self._absent = 0
        if label == self._run_label:
            self._run += 1
        else:
            self._run_label, self._run = label, 1
        if self._run >= self.stable_frames and not self._published:
            self._published = True
            return label
        return None
