"""Timings of one trial of the robot loop, shared by the offline harness and the ROS graph nodes.

The paper gives the trial interval (6-12 s); the rest is the choreography of section II.A
("one, two, three, go", the tutor's move, the answer) turned into numbers, each a named choice.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import asdict, dataclass, fields
from typing import Any

from rps_common.records import record_from_mapping

PAIR_WINDOW = 3.0  # s: a tutor move belongs to the trial of a robot move at most this far away
#   (the gesture node answers about 0.4 s after "go"); the learner pairs moves with it, and
#   the session summary reads trials out of a bag with it

PROTOCOL_RANGES: dict[str, tuple[float, float]] = {  # the one source of the ranges, inclusive
    "interval_min": (3.0, 600.0), "interval_max": (3.0, 600.0),  # s: "one, two, three, go" alone
    #   takes about 3 s; ten minutes between trials is no longer a game
    "perception_latency": (0.0, 10.0), "input_duration": (0.0, 10.0),  # s: a stage of a trial
    "readout_window": (0.0, 10.0), "feedback_duration": (0.0, 10.0),  # longer than 10 s outlasts it
}  # fmt: skip


@dataclass(frozen=True)
class TrialProtocol:
    """When things happen in a trial (seconds)."""

    interval_min: float = 6.0  # paper: one trial approximately every 6 to 12 s
    interval_max: float = 12.0
    perception_latency: float = 0.4  # chosen: from "go" to the stimulus reaching the learner;
    #   the gesture node needs a class stable over a few 15 Hz camera frames.
    input_duration: float = 2.2  # chosen: how long the input group stays on (S = 10) after the
    #   move is seen; the stimulus is the pair of moves, which stays known after the hand goes.
    #   Long enough to overlap the action feedback for over a second: the input -> output
    #   correlations that a reward later converts (calibration: 1.6 s learns slower).
    readout_window: float = 1.0  # chosen: the answer is the output group with the highest mean
    #   activity over this window, starting one step after input onset (the input group answers
    #   the stimulus in one step, the output groups one step later): "at the moment of the
    #   activation of one input, the output groups are monitored". Five steps average out the
    #   noise of a weak, newly learnt pathway (0.4 s: more errors early).
    feedback_duration: float = 2.6  # chosen: how long the performing output group gets the
    #   action feedback (+1), from the answer on: while the sentence is said and the face
    #   waits for the touch. Offline, 1.6-3.6 s give the same runs (the overlap with the input
    #   is what counts).

    def to_dict(self) -> dict[str, Any]:
        """All values as a plain dict."""
        return asdict(self)

    @classmethod
    def from_mapping(cls, values: Mapping[str, Any]) -> TrialProtocol:
        """Build from a mapping, refusing unknown keys and bad values with a clear message."""
        return record_from_mapping(cls, values, "protocol")

    def validate(self) -> None:
        """Raise ``ValueError`` naming the first value out of its range (PROTOCOL_RANGES, which
        the nodes declare their parameters with too) or stages that do not fit in a trial."""
        for f in fields(self):
            lo, hi = PROTOCOL_RANGES[f.name]
            value = getattr(self, f.name)
            if not lo <= value <= hi:  # also refuses NaN
                raise ValueError(f"protocol parameter {f.name}={value} must be in [{lo}, {hi}]")
        if self.interval_min > self.interval_max:
            raise ValueError(
                f"protocol interval_min={self.interval_min}, interval_max={self.interval_max}: "
                "need interval_min <= interval_max"
            )
        if self.readout_window > self.input_duration:
            raise ValueError("protocol readout_window must not exceed input_duration")
        span = self.perception_latency + self.readout_window + self.feedback_duration
        if span >= self.interval_min:
            raise ValueError(
                f"protocol: latency + readout + feedback = {span} s must be shorter than "
                f"interval_min = {self.interval_min} s"
            )
