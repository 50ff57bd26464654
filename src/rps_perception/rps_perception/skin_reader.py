"""From forearm skin to reward (paper section II.C): left forearm = reward, right = punishment.

The iCub's forearm skin sends 384 values (32 triangles x 12; 240 real taxels), 0 at rest and
up to 255 pressed, at 50 Hz while touched.  Each message adds ``gain * p * sample_period`` to
the reward, p being the mean pressure (0..1) of the taxels pressed harder than
``contact_threshold``.  So reward grows with both pressure and contact time: a firm press
(p = 1) held for 1 s gives a reward of ``gain``, the r = +-1 of the paper's simulation.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from rps_common.topics import SKIN_CONTACT_THRESHOLD, SKIN_RATE_HZ, SKIN_TAXEL_VALUES

N_TAXEL_VALUES = SKIN_TAXEL_VALUES  # per forearm port (the contract, rps_common.topics)
TAXEL_MAX = 255.0


class SkinArrayError(ValueError):
    """A skin message that cannot be read as pressure; the message says what was wrong."""


@dataclass(frozen=True)
class SkinReaderParams:
    """How touches become reward."""

    gain: float = 1.0  # reward of a full-pressure press held for 1 s (the simulation's r = 1)
    contact_threshold: float = SKIN_CONTACT_THRESHOLD  # taxel value below which a taxel is untouched
    sample_period: float = 1.0 / SKIN_RATE_HZ  # s per message: the skin ports' 50 Hz; the nominal period, not
    #   the arrival gaps, so that network jitter or a replay at another rate gives the same reward

    def validate(self) -> None:
        """Raise ``ValueError`` naming a value out of range."""
        if not 0.0 < self.gain <= 100.0:
            raise ValueError(f"skin reader gain={self.gain} must be in (0, 100]")
        if not 0.0 <= self.contact_threshold < TAXEL_MAX:
            raise ValueError(f"skin reader contact_threshold={self.contact_threshold} must be in [0, 255)")
        if not 0.0 < self.sample_period <= 1.0:
            raise ValueError(f"skin reader sample_period={self.sample_period} must be in (0, 1]")


def pressure(values: np.ndarray | list[float], threshold: float) -> float:
    """Mean pressure (0..1) of the pressed taxels of one message; 0 when none is pressed.

    Raises :class:`SkinArrayError` for a wrong length, NaN/Inf, or values outside 0..255.
    """
    arr = np.asarray(values, dtype=np.float64)
    if arr.shape != (N_TAXEL_VALUES,):
        raise SkinArrayError(f"{arr.size} taxel values, expected {N_TAXEL_VALUES}")
    if not np.all(np.isfinite(arr)):
        raise SkinArrayError(f"{int((~np.isfinite(arr)).sum())} taxel values are NaN or Inf")
    lo, hi = float(arr.min()), float(arr.max())
    if lo < 0.0 or hi > TAXEL_MAX:
        raise SkinArrayError(f"taxel values span {lo:g}..{hi:g}, outside 0..255")
    pressed = arr[arr > threshold]
    return float(pressed.mean() / TAXEL_MAX) if pressed.size else 0.0


class SkinReader:
    """Turns forearm messages into signed reward increments."""

    def __init__(self, params: SkinReaderParams | None = None) -> None:
        self.params = params or SkinReaderParams()
        self.params.validate()

    def reward(self, side: str, values: np.ndarray | list[float]) -> float:
        """Signed reward of one message from the ``"left"`` (reward) or ``"right"`` (punishment) forearm."""
        if side not in ("left", "right"):
            raise ValueError(f"side {side!r} must be 'left' or 'right'")
        p = pressure(values, self.params.contact_threshold)
        sign = 1.0 if side == "left" else -1.0
        return sign * self.params.gain * p * self.params.sample_period
