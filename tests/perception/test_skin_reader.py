"""Forearm skin to reward: the core and the node."""

import numpy as np
import pytest
from rclpy.node import Node
from rosutil import ros_context, spin_until
from rps_perception.skin_reader import N_TAXEL_VALUES, SkinArrayError, SkinReader, SkinReaderParams, pressure
from rps_perception.skin_reader_node import SkinReaderNode
from std_msgs.msg import Float32, Float32MultiArray

from rps_common import topics


def press(value: float, n: int = 20) -> np.ndarray:
    arr = np.zeros(N_TAXEL_VALUES)
    arr[100 : 100 + n] = value
    return arr


def test_reward_grows_with_pressure_and_contact_time_and_has_the_arm_sign():
    reader = SkinReader(SkinReaderParams(gain=1.0, sample_period=0.02))
    firm = [reader.reward("left", press(255.0)) for _ in range(50)]  # 1 s at full pressure
    assert sum(firm) == pytest.approx(1.0)
    light = sum(reader.reward("left", press(127.5)) for _ in range(50))
    assert light == pytest.approx(0.5)
    short = sum(reader.reward("left", press(255.0)) for _ in range(10))
    assert short == pytest.approx(0.2)
    assert reader.reward("right", press(255.0)) == pytest.approx(-0.02)
    assert reader.reward("left", press(5.0)) == 0.0  # below the contact threshold: noise


@pytest.mark.parametrize(
    "values,words",
    [
        (np.zeros(100), "100 taxel values"),
        (np.full(N_TAXEL_VALUES, np.nan), "NaN or Inf"),
        (press(np.inf), "NaN or Inf"),
        (press(-3.0), "outside 0..255"),
        (press(1e9), "outside 0..255"),
    ],
)
def test_malformed_arrays_are_refused_with_the_reason(values, words):
    with pytest.raises(SkinArrayError, match=words):
        pressure(values, 10.0)


def test_node_publishes_signed_reward_and_survives_bad_arrays():
    with ros_context() as (ctx, ex):
        node = SkinReaderNode(context=ctx)
        helper = Node("helper", context=ctx)
        got: list[float] = []
        helper.create_subscription(
            Float32, topics.REWARD, lambda m: got.append(m.data), topics.qos_profile(topics.REWARD)
        )
        left = helper.create_publisher(
            Float32MultiArray, topics.SKIN_LEFT_FOREARM, topics.qos_profile(topics.SKIN_LEFT_FOREARM)
        )
        right = helper.create_publisher(
            Float32MultiArray, topics.SKIN_RIGHT_FOREARM, topics.qos_profile(topics.SKIN_RIGHT_FOREARM)
        )
        ex.add_node(node)
        ex.add_node(helper)
        assert spin_until(ex, lambda: left.get_subscription_count() > 0 and right.get_subscription_count() > 0)
        assert spin_until(ex, lambda: node.pub.get_subscription_count() > 0)
        left.publish(Float32MultiArray(data=[float("nan")] * 7))
        right.publish(Float32MultiArray(data=press(1e6).tolist()))
        for _ in range(5):
            left.publish(Float32MultiArray(data=press(255.0).tolist()))
            ex.spin_once(timeout_sec=0.05)
        right.publish(Float32MultiArray(data=press(255.0).tolist()))
        assert spin_until(ex, lambda: len(got) == 6, timeout=5)
        assert sum(got) == pytest.approx(0.08, abs=1e-6) and min(got) < 0
        assert node.counts["rejected"] == 2
        node.destroy_node()
        helper.destroy_node()
