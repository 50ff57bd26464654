"""``ros2 run rps_perception skin_reader``: forearm skin to ``/rps/reward``.

Subscribes to ``/icub/skin/left_forearm_comp`` (reward) and ``/icub/skin/right_forearm_comp``
(punishment), sensor-data QoS; publishes one signed ``/rps/reward`` per touched message.
Malformed arrays are dropped with a rate-limited warning and counted on ``/diagnostics``.
"""

from __future__ import annotations

import sys

from diagnostic_msgs.msg import DiagnosticArray
from rclpy.node import Node
from rps_common.node_health import InputHealth
from rps_common.node_main import spin_node
from rps_common.ros_params import ParameterValueError, declare
from std_msgs.msg import Float32, Float32MultiArray

from rps_common import topics
from rps_perception.skin_reader import SkinArrayError, SkinReader, SkinReaderParams


class SkinReaderNode(Node):
    """Thin ROS shell around :class:`SkinReader`."""

    def __init__(self, **kwargs) -> None:
        super().__init__("skin_reader", **kwargs)
        d = SkinReaderParams()
        params = SkinReaderParams(
            gain=declare(self, "gain", d.gain, "reward of a full-pressure 1 s press", lo=0.001, hi=100.0),
            contact_threshold=declare(
                self,
                "contact_threshold",
                d.contact_threshold,
                "taxel value below which a taxel is untouched",
                lo=0.0,
                hi=254.0,
            ),
            sample_period=declare(
                self, "sample_period", d.sample_period, "s per skin message (50 Hz)", lo=0.001, hi=1.0
            ),
        )
        try:
            self.reader = SkinReader(params)
        except ValueError as exc:
            raise ParameterValueError(f"node 'skin_reader': {exc}") from None
        self.health = InputHealth(self, "rps_perception/skin_reader", "icub_forearm_skin")
        self.counts = self.health.counts
        qos = topics.qos_profile
        self.pub = self.create_publisher(Float32, topics.REWARD, qos(topics.REWARD))
        self.pub_diag = self.create_publisher(DiagnosticArray, topics.DIAGNOSTICS, qos(topics.DIAGNOSTICS))
        for side, topic in (("left", topics.SKIN_LEFT_FOREARM), ("right", topics.SKIN_RIGHT_FOREARM)):
            self.create_subscription(Float32MultiArray, topic, lambda msg, s=side: self.on_skin(s, msg), qos(topic))
        self.create_timer(2.0, lambda: self.pub_diag.publish(self.health.diagnostics()))

    def on_skin(self, side: str, msg: Float32MultiArray) -> None:
        """One forearm message: publish its reward if the arm is touched."""
        self.counts[f"{side}_messages"] += 1
        try:
            r = self.reader.reward(side, msg.data)
        except SkinArrayError as exc:
            self.health.reject(f"bad_{side}_skin", f"dropped a {side} forearm message: {exc}")
            return
        if r != 0.0:
            self.pub.publish(Float32(data=float(r)))
            self.counts["rewards_published"] += 1


def main(args: list[str] | None = None) -> int:
    """Entry point of ``ros2 run rps_perception skin_reader``."""
    return spin_node(SkinReaderNode, args, "skin_reader")


if __name__ == "__main__":
    sys.exit(main())
