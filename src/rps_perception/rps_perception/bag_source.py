"""Camera frames of a recorded session bag, for ``rps-collect-gestures`` (no rclpy; rosbags).

A session recorded with ``rps_session``'s recorder holds the eye camera's frames
(``/icub/cam/left/image_raw``, in the topic contract it records by default), so a session in
which a person played at a webcam can be labelled by time afterwards, as a video is:
``rps-collect-gestures --source BAG --segments none=0-2,rock=2.5-6,...``.  Times are seconds
from the bag's first frame on that topic (``time_s``).  Frames are read one at a time (a
20-minute session holds a gigabyte of them), and one that is not a colour image, or whose data
does not match its header, is skipped and counted (``dropped``, ``problems``).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from rps_common.images import colour_frame

from rps_common import topics
from rps_perception.camera_source import SourceError
from rps_perception.dataset import fit_to_camera

MAX_PROBLEMS = 20  # dropped frames whose reason is kept (all are counted)


def is_bag(path: str | Path) -> bool:
    """Whether ``path`` is a rosbag2 directory: its metadata.yaml, or an .mcap file in it (a
    recording that did not end cleanly, which :class:`BagSource` refuses with that reason)."""
    p = Path(path)
    return p.is_dir() and ((p / "metadata.yaml").is_file() or any(p.glob("*.mcap")))


class BagSource:
    """The frames of one image topic of a bag, in order, each with its time."""

    is_device = False  # labelled by time (--segments), like a video

    def __init__(self, bag: str | Path, topic: str = topics.CAMERA_LEFT) -> None:
        from rosbags.highlevel import AnyReader
        from rosbags.typesys import Stores, get_typestore

        self.path = Path(bag)
        self.description = f"bag {self.path} ({topic})"
        if not (self.path / "metadata.yaml").is_file():
            raise SourceError(f"the bag {self.path} has no metadata.yaml: its recording did not end cleanly "
                              "(rps-report reads such a bag as far as it goes; this reads closed bags)")  # fmt: skip
        try:
            self._reader = AnyReader([self.path], default_typestore=get_typestore(Stores.ROS2_JAZZY))
            self._reader.open()
        except Exception as exc:  # noqa: BLE001 - rosbags raises its own errors and OS errors
            raise SourceError(f"cannot read the bag {self.path} ({type(exc).__name__}: {exc})") from None
        conns = [c for c in self._reader.connections if c.topic == topic]
        if not conns:
            found = sorted({c.topic for c in self._reader.connections})
            self._reader.close()
            raise SourceError(f"the bag {self.path} has no {topic} (it has {', '.join(found) or 'no topics'})")
        self._messages = self._reader.messages(connections=conns)
        self.finished = False
        self.frames = 0  # frames given
        self.dropped = 0  # frames that could not be read as a colour image
        self.problems: list[str] = []
        self.time_s: float | None = None  # time of the last frame given, s from the first one
        self._t0: int | None = None

    def read(self) -> np.ndarray | None:
        """The next frame, or None at the end of the bag (then ``finished``)."""
        for conn, stamp, raw in self._messages:
            if self._t0 is None:
                self._t0 = stamp
            try:
                msg = self._reader.deserialize(raw, conn.msgtype)
                frame = fit_to_camera(colour_frame(msg))
            except Exception as exc:  # noqa: BLE001 - a bad frame is skipped, never fatal
                self.dropped += 1
                if len(self.problems) < MAX_PROBLEMS:
                    self.problems.append(f"frame at {(stamp - self._t0) * 1e-9:.2f} s: {exc}")
                continue
            self.frames += 1
            self.time_s = (stamp - self._t0) * 1e-9
            return frame
        self.finished = True
        return None

    def close(self) -> None:
        self._reader.close()
