"""``ros2 run rps_session fault_relay``: a lossy link in the middle of one contract topic.

Subscribes (serialized) to ``input_topic`` (default ``/faults<topic>``) and republishes, byte for
byte and with the topic's contract QoS, on ``topic``, dropping, duplicating and delaying messages
as :class:`rps_session.faults.FaultPolicy` says.  Remap the publishing node's ``topic`` to the
input (``session.sh --fault TOPIC=DROP[,DELAY[,JITTER]]`` does it) and every subscriber of the
topic, the recorder included, sees the degraded stream.  Delays run on the node's clock (sim time
under ``use_sim_time``).  Counts go to ``/diagnostics``.
"""

from __future__ import annotations

import sys

from diagnostic_msgs.msg import DiagnosticArray
from rclpy.node import Node
from rps_common.node_health import InputHealth
from rps_common.node_main import spin_node
from rps_common.ros_params import ParameterValueError, declare

from rps_common import topics
from rps_session.faults import FaultPolicy, LossyLink

DELIVERY_PERIOD_S = 0.01  # s between checks for delayed messages that are due


class FaultRelayNode(Node):
    """Relays one topic through a :class:`LossyLink`."""

    def __init__(self, **kwargs) -> None:
        super().__init__("fault_relay", **kwargs)
        topic = declare(self, "topic", topics.TUTOR_MOVE, "contract topic whose stream is degraded",
                        choices=tuple(topics.CONTRACT))  # fmt: skip
        source = declare(self, "input_topic", "", "topic the relay listens on ('' = /faults<topic>)")
        d = FaultPolicy()
        try:
            policy = FaultPolicy(
                drop_rate=declare(self, "drop_rate", d.drop_rate, "probability a message is lost", lo=0.0, hi=1.0),
                duplicate_rate=declare(self, "duplicate_rate", d.duplicate_rate, "probability of a second copy",
                                       lo=0.0, hi=1.0),  # fmt: skip
                delay=declare(self, "delay", d.delay, "s of fixed latency", lo=0.0, hi=60.0),
                jitter=declare(self, "jitter", d.jitter, "s of extra latency, uniform", lo=0.0, hi=60.0),
                seed=declare(self, "seed", d.seed, "seed of the link's draws", lo=0, hi=2**31 - 1),
            )
            self.link = LossyLink(policy)
        except ValueError as exc:
            raise ParameterValueError(f"node 'fault_relay': {exc}") from None
        self.topic, self.source = topic, source or f"/faults{topic}"
        msgtype, spec = topics.CONTRACT[topic]
        cls = topics.message_class(msgtype)
        self.pub = self.create_publisher(cls, topic, topics.qos_profile(spec))
        self.create_subscription(cls, self.source, self.on_message, topics.qos_profile(spec), raw=True)
        self.immediate = policy.delay == 0.0 and policy.jitter == 0.0
        if not self.immediate:
            self.create_timer(DELIVERY_PERIOD_S, self.deliver_due)
        self.health = InputHealth(self, "rps_session/fault_relay", topic)
        diag_qos = topics.qos_profile(topics.DIAGNOSTICS)
        self.pub_diag = self.create_publisher(DiagnosticArray, topics.DIAGNOSTICS, diag_qos)
        self.create_timer(2.0, lambda: self.pub_diag.publish(self.health.diagnostics(dict(self.link.counts))))
        self.get_logger().info(f"{self.source} -> {topic}: {policy.to_dict()}")

    def now(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def on_message(self, data: bytes) -> None:
        self.link.receive(data, self.now())
        if self.immediate:
            self.deliver_due()

    def deliver_due(self) -> None:
        for data in self.link.due(self.now()):
            self.pub.publish(data)


def main(args: list[str] | None = None) -> int:
    """Entry point of ``ros2 run rps_session fault_relay``."""
    return spin_node(FaultRelayNode, args, "fault_relay")


if __name__ == "__main__":
    sys.exit(main())
