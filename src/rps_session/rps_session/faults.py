"""What a lossy link does to a stream of messages: drop, duplicate, delay with jitter (no ROS).

The paper's robot ran across a LAN with delays and lost packets; :class:`FaultPolicy` is a
seeded model of such a link for one topic, used by the ``fault_relay`` node to degrade a live
graph on purpose.  Every draw comes from the policy's own generator, so a run is reproducible.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
from rps_common.records import record_from_mapping


@dataclass(frozen=True)
class FaultPolicy:
    """A link for one topic.  All zero: a perfect link."""

    drop_rate: float = 0.0  # probability that a message is lost
    duplicate_rate: float = 0.0  # probability that a delivered message arrives twice
    delay: float = 0.0  # s, fixed latency of the link
    jitter: float = 0.0  # s, extra latency uniform in [0, jitter] (can reorder messages)
    seed: int = 0

    def validate(self) -> None:
        """Raise ``ValueError`` naming the first value out of range."""
        for name in ("drop_rate", "duplicate_rate"):
            if not 0.0 <= getattr(self, name) <= 1.0:
                raise ValueError(f"fault parameter {name}={getattr(self, name)} must be in [0, 1]")
        for name in ("delay", "jitter"):
            if not 0.0 <= getattr(self, name) <= 60.0:
                raise ValueError(f"fault parameter {name}={getattr(self, name)} must be in [0, 60] s")

    @classmethod
    def from_mapping(cls, values: Mapping[str, Any]) -> FaultPolicy:
        """Build from a mapping, refusing unknown keys and bad values."""
        return record_from_mapping(cls, values, "fault")

    def to_dict(self) -> dict[str, Any]:
        """All values as a plain dict."""
        return asdict(self)


class LossyLink:
    """Applies a :class:`FaultPolicy` to messages as they arrive; :meth:`due` hands out those
    whose (delayed) delivery time has come, in delivery order."""

    def __init__(self, policy: FaultPolicy) -> None:
        policy.validate()
        self.policy = policy
        self.rng = np.random.Generator(np.random.PCG64(np.random.SeedSequence([policy.seed, 0x6C696E6B])))
        self._queue: list[tuple[float, int, Any]] = []  # (deliver_at, arrival order, message)
        self._order = 0
        self.counts = {"received": 0, "dropped": 0, "duplicated": 0, "delivered": 0}

    def receive(self, message: Any, now: float) -> None:
        """A message arrives at the link at ``now`` (s)."""
        self.counts["received"] += 1
        u_drop, u_dup, u_j1, u_j2 = self.rng.random(4)  # the same draws whatever happens
        if u_drop < self.policy.drop_rate:
            self.counts["dropped"] += 1
            return
        copies = [u_j1] + ([u_j2] if u_dup < self.policy.duplicate_rate else [])
        self.counts["duplicated"] += len(copies) - 1
        for u in copies:
            self._queue.append((now + self.policy.delay + u * self.policy.jitter, self._order, message))
            self._order += 1

    def due(self, now: float) -> list[Any]:
        """Messages to deliver by ``now``, earliest first."""
        ready = sorted(item for item in self._queue if item[0] <= now)
        if ready:
            self._queue = [item for item in self._queue if item[0] > now]
        self.counts["delivered"] += len(ready)
        return [message for _, _, message in ready]

    @property
    def in_flight(self) -> int:
        """Messages received and not yet delivered."""
        return len(self._queue)
