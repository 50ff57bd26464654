"""``ros2 run rps_session record``: every contract topic to a rosbag2 directory.

MCAP storage, metadata.yaml version 9, written with rosbags; messages are stored serialized,
byte for byte, stamped with the node's clock (sim time under ``use_sim_time``).  The bag is
closed cleanly on SIGINT and SIGTERM, and what it holds is flushed to the file every second
(``bag_writer.FLUSH_INTERVAL_S``), so that a killed recorder loses at most that.  Parameters:
``output`` (the bag directory, which must not exist yet; default ``bags/<UTC timestamp>``),
``topics`` (default: all of the contract), ``compression`` (MCAP chunks: ``zstd``, ``lz4`` or
``none``) and ``record_camera`` (``all`` frames, those around ``trials``, or ``none``:
:mod:`rps_session.camera_gate`).
"""

from __future__ import annotations

import errno
import sys
import time
from pathlib import Path

from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rps_common.node_main import spin_node
from rps_common.ros_params import ParameterValueError, declare

from rps_common import topics
from rps_session.bag_writer import COMPRESSIONS, DEFAULT_COMPRESSION, BagRecorder, BagWriteError
from rps_session.camera_gate import MODES as CAMERA_MODES
from rps_session.camera_gate import CameraGate
from rps_session.disk_space import free_space_note


class RecordNode(Node):
    """Subscribes (raw) to each topic and appends every message to the bag."""

    def __init__(self, **kwargs) -> None:
        super().__init__("record", **kwargs)
        default_out = f"bags/{time.strftime('%Y%m%d-%H%M%S', time.gmtime())}"
        output = declare(self, "output", default_out, "bag directory to create (must not exist)")
        wanted = declare(self, "topics", list(topics.CONTRACT), "topics to record (default: the whole contract)",
                         choices=tuple(topics.CONTRACT))  # fmt: skip
        compression = declare(self, "compression", DEFAULT_COMPRESSION, "MCAP chunk compression", choices=COMPRESSIONS)
        camera = declare(self, "record_camera", "all", "camera frames kept: all, around trials, none",
                         choices=CAMERA_MODES)  # fmt: skip
        self.camera = CameraGate(camera)
        self.sim_time = bool(self.get_parameter("use_sim_time").value)
        self._early: list[tuple] = []  # messages heard before the first clock tick (sim time)
        self.exit_code = 0  # 1 once the bag cannot be written: the session must stop
        try:
            self.bag = BagRecorder(Path(output), compression=compression)
        except BagWriteError as exc:
            raise ParameterValueError(f"parameter 'output' of node 'record': {exc}") from None
        for topic in wanted:
            msgtype, spec = topics.CONTRACT[topic]
            self.create_subscription(
                topics.message_class(msgtype), topic,
                lambda data, t=topic, m=msgtype, s=spec: self.on_message(t, m, s, data),
                topics.qos_profile(spec), raw=True,
            )  # fmt: skip
        # the bag's messages go to disk every second of wall time, also when none arrive (writes
        # flush as they come); wall time, so that they do when a sim clock has stopped
        self.create_timer(self.bag.flush_interval_s, self.flush, clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.get_logger().info(
            f"recording {len(wanted)} topics to {self.bag.path} ({compression} chunks, camera frames: {camera})"
        )

    def on_message(self, topic: str, msgtype: str, spec: topics.QosSpec, data: bytes) -> None:
        """Append one serialized message, stamped now.  On simulated time a message heard before
        the first clock tick waits for it: no message in the bag is stamped 0."""
        stamp = self.get_clock().now().nanoseconds
        if self.sim_time and stamp == 0:
            self._early.append((topic, msgtype, spec, data))
            return
        if self._early:
            self.get_logger().warning(
                f"{len(self._early)} messages arrived before the first clock tick; stamped at it "
                f"(t = {stamp * 1e-9:.3f} s)"
            )
            early, self._early = self._early, []
            for item in early:
                self.record(*item, stamp)
        self.record(topic, msgtype, spec, data, stamp)

    def record(self, topic: str, msgtype: str, spec: topics.QosSpec, data: bytes, stamp: int) -> None:
        """Append one serialized message stamped ``stamp`` ns (camera frames as the camera gate says)."""
        if self.exit_code:
            return
        item = (topic, msgtype, stamp, data, spec.reliable, spec.depth)
        if topic in topics.CAMERA_STREAMS:
            items = self.camera.frame(stamp * 1e-9, item)
        elif topic == topics.ROBOT_MOVE:
            items = [*self.camera.trial(stamp * 1e-9), item]
        else:
            items = [item]
        try:
            for it in items:
                self.bag.write(*it)
        except OSError as exc:
            self.write_failed(exc, stamp)

    def flush(self) -> None:
        """Put what was written so far into the file (every second of wall time)."""
        if self.exit_code:
            return
        try:
            self.bag.flush()
        except OSError as exc:
            self.write_failed(exc, self.get_clock().now().nanoseconds)

    def write_failed(self, exc: OSError, stamp: int) -> None:
        """The bag cannot take more (a full disk, say): keep what it has and stop the node, which
        stops the session."""
        what = "disk full" if exc.errno == errno.ENOSPC else f"cannot write ({exc.strerror or exc})"
        self.get_logger().error(
            f"{what} at t = {stamp * 1e-9:.1f} s: {self.bag.path} keeps the messages written until "
            f"then; recording stops ({free_space_note(self.bag.path)})"
        )
        self.exit_code = 1
        self._close_bag()

    def _close_bag(self) -> None:
        try:
            self.bag.close()
        except OSError as exc:  # its chunks written so far stay readable (bag_reader reads around)
            self.get_logger().error(f"{self.bag.path}: could not finish the bag ({exc.strerror or exc})")
            self.bag.closed = True

    def destroy_node(self) -> None:
        """Close the bag (MCAP summary, metadata.yaml) before the node goes."""
        for item in self._early:  # the clock never ticked: stamped 0 rather than lost
            self.record(*item, 0)
        if self._early:
            self.get_logger().warning(f"{len(self._early)} messages recorded at t = 0: the clock never ticked")
        self._early = []
        self._close_bag()
        total = sum(self.bag.counts.values())
        dropped = f", {self.camera.dropped} camera frames left out" if self.camera.dropped else ""
        self.get_logger().info(f"closed {self.bag.path}: {total} messages on {len(self.bag.counts)} topics{dropped}")
        super().destroy_node()


def main(args: list[str] | None = None) -> int:
    """Entry point of ``ros2 run rps_session record``."""
    return spin_node(RecordNode, args, "record", until=lambda node: node.exit_code != 0)


if __name__ == "__main__":
    sys.exit(main())
