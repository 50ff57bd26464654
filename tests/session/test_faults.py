"""The lossy link (drop, duplicate, delay) and the fault_relay node that puts it on a topic."""

import numpy as np
import pytest
from rclpy.node import Node
from rclpy.parameter import Parameter
from rosutil import ros_context, spin_until
from rps_common.ros_params import ParameterValueError
from rps_session.fault_relay_node import FaultRelayNode
from rps_session.faults import FaultPolicy, LossyLink
from std_msgs.msg import Float32

from rps_common import topics


def test_drop_rate_is_kept_and_the_link_is_seeded():
    a, b = LossyLink(FaultPolicy(drop_rate=0.3, seed=4)), LossyLink(FaultPolicy(drop_rate=0.3, seed=4))
    out_a, out_b = [], []
    for i in range(10_000):
        a.receive(i, now=i * 0.01)
        b.receive(i, now=i * 0.01)
        out_a += a.due(i * 0.01)
        out_b += b.due(i * 0.01)
    assert out_a == out_b and out_a == sorted(out_a)  # no delay: order kept
    assert 0.68 < len(out_a) / 10_000 < 0.72
    assert a.counts == {"received": 10_000, "dropped": 10_000 - len(out_a), "duplicated": 0, "delivered": len(out_a)}
    other = LossyLink(FaultPolicy(drop_rate=0.3, seed=5))
    kept = []
    for i in range(10_000):
        other.receive(i, now=0.0)
        kept += other.due(0.0)
    assert kept != out_a


def test_delay_jitter_and_duplicates():
    link = LossyLink(FaultPolicy(delay=0.5, jitter=0.2, duplicate_rate=0.5, seed=1))
    for i in range(200):
        link.receive(i, now=0.0)
    assert link.due(0.49) == []
    early = link.due(0.6)
    late = link.due(0.71)
    assert early and late and link.in_flight == 0
    got = early + late
    assert len(got) == 200 + link.counts["duplicated"] and 70 < link.counts["duplicated"] < 130
    assert sorted(set(got)) == list(range(200))
    assert got != sorted(got)  # jitter reorders


@pytest.mark.parametrize("bad", [{"drop_rate": 1.5}, {"delay": -1.0}, {"latency": 1.0}])
def test_bad_fault_values_are_refused_by_name(bad):
    with pytest.raises(ValueError, match=next(iter(bad))):
        FaultPolicy.from_mapping(bad)


def test_relay_node_drops_messages_and_passes_the_rest_byte_for_byte():
    with ros_context() as (ctx, ex):
        overrides = [Parameter("topic", value=topics.REWARD), Parameter("drop_rate", value=0.5),
                     Parameter("seed", value=3)]  # fmt: skip
        relay = FaultRelayNode(context=ctx, parameter_overrides=overrides)
        io = Node("io", context=ctx)
        qos = topics.qos_profile(topics.REWARD)
        pub = io.create_publisher(Float32, "/faults" + topics.REWARD, qos)
        got = []
        io.create_subscription(Float32, topics.REWARD, lambda m: got.append(m.data), qos)
        for n in (relay, io):
            ex.add_node(n)
        assert spin_until(ex, lambda: pub.get_subscription_count() > 0 and relay.pub.get_subscription_count() > 0)
        sent = np.float32(np.arange(200) * 0.125 - 3.0)
        for v in sent:
            pub.publish(Float32(data=float(v)))
            for _ in range(3):  # the relay's callback, then ours
                ex.spin_once(timeout_sec=0.0)
        counts = relay.link.counts
        assert spin_until(ex, lambda: counts["received"] == 200 and len(got) == counts["delivered"])
        assert 60 < len(got) < 140
        assert set(np.float32(got)) <= set(sent) and list(got) == sorted(got)
        for n in (relay, io):
            n.destroy_node()


def test_relay_refuses_a_topic_outside_the_contract():
    with ros_context() as (ctx, _):
        with pytest.raises(ParameterValueError, match="topic"):
            FaultRelayNode(context=ctx, parameter_overrides=[Parameter("topic", value="/chatter")])
