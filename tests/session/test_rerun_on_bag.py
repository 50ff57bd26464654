"""Re-running perception on a recording: fresh gesture and skin_reader nodes fed the recorded
camera and skin topics reproduce the recorded /rps/reward sequence of each forearm exactly and the
/rps/tutor_move sequence up to one sighting (camera frames are best effort)."""

import difflib
import math
import os
import subprocess
from pathlib import Path

import pytest
from rclpy.node import Node
from rclpy.parameter import Parameter
from rosbags.typesys import Stores, get_typestore
from rosutil import ros_context, spin_until
from rps_perception.gesture_node import GestureNode
from rps_perception.skin_reader_node import SkinReaderNode
from rps_session.bag_reader import read_raw
from rps_session.replay import plan, play
from std_msgs.msg import Float32, String

from rps_common import topics

ROOT = Path(__file__).resolve().parents[2]
STORE = get_typestore(Stores.ROS2_JAZZY)


@pytest.fixture(scope="module")
def session_bag(tmp_path_factory):
    out = tmp_path_factory.mktemp("rerun") / "session"
    env = {k: v for k, v in os.environ.items() if k != "ROS_AUTOMATIC_DISCOVERY_RANGE"}
    script = str(ROOT / "ros2_ws" / "session.sh")
    proc = subprocess.run(["bash", script, "--minutes", "1", "--seed", "6", "--out", str(out)],
                          capture_output=True, text=True, timeout=240, env=env)  # fmt: skip
    assert proc.returncode == 0, proc.stderr[-2000:]
    return out / "bag"


def test_fresh_perception_nodes_reproduce_the_recorded_moves_and_rewards(session_bag):
    msgs, problems = read_raw(session_bag)
    assert not problems
    recorded_moves = [STORE.deserialize_cdr(m.data, m.msgtype).data for m in msgs if m.topic == topics.TUTOR_MOVE]
    recorded_rewards = [STORE.deserialize_cdr(m.data, m.msgtype).data for m in msgs if m.topic == topics.REWARD]
    assert recorded_moves and recorded_rewards
    inputs = plan(msgs, include=[topics.CAMERA_LEFT, topics.SKIN_LEFT_FOREARM, topics.SKIN_RIGHT_FOREARM])
    with ros_context() as (ctx, ex):
        gesture = GestureNode(context=ctx, parameter_overrides=[Parameter("front_end", value="skin")])
        skin = SkinReaderNode(context=ctx)
        probe = Node("probe", context=ctx)
        moves, rewards = [], []
        probe.create_subscription(
            String, topics.TUTOR_MOVE, lambda m: moves.append(m.data), topics.qos_profile(topics.TUTOR_MOVE)
        )
        probe.create_subscription(
            Float32, topics.REWARD, lambda m: rewards.append(m.data), topics.qos_profile(topics.REWARD)
        )
        pubs = {
            t: probe.create_publisher(topics.message_class(t), t, topics.qos_profile(t))
            for t in {m.topic for m in inputs}
        }
        for n in (gesture, skin, probe):
            ex.add_node(n)
        assert spin_until(ex, lambda: all(p.get_subscription_count() > 0 for p in pubs.values()))

        sent = {topics.CAMERA_LEFT: 0, topics.SKIN_LEFT_FOREARM: 0, topics.SKIN_RIGHT_FOREARM: 0}
        received = {
            topics.CAMERA_LEFT: lambda: gesture.counts["frames"],
            topics.SKIN_LEFT_FOREARM: lambda: skin.counts["left_messages"],
            topics.SKIN_RIGHT_FOREARM: lambda: skin.counts["right_messages"],
        }

        def publish(m):  # hand each message over before the next: a best-effort queue drops none
            pubs[m.topic].publish(m.data)
            sent[m.topic] += 1
            assert spin_until(ex, lambda: received[m.topic]() >= sent[m.topic], timeout=5)

        play(inputs, publish, lambda s: ex.spin_once(timeout_sec=s), rate=5.0)
        spin_until(ex, lambda: len(rewards) >= len(recorded_rewards) and len(moves) >= len(recorded_moves), timeout=5)
        print("rewards", len(rewards), "recorded", len(recorded_rewards))
        # The camera is best effort (sensor-data QoS), as on the robot: under load the live gesture
        # node can lose a frame the recorder kept, and one frame can decide whether a showing is
        # stable, so a sighting can differ.  The replay hands every frame over; its moves must be
        # the recorded ones apart from such a sighting.
        match = difflib.SequenceMatcher(a=recorded_moves, b=moves, autojunk=False)
        same = sum(b.size for b in match.get_matching_blocks())
        assert same >= len(recorded_moves) - 1 and abs(len(moves) - len(recorded_moves)) <= 1, (moves, recorded_moves)
        # rewards message for message on each forearm (the recorder keeps every skin sample and
        # every reward: reliable, depth 1000).  Each forearm's samples keep their order in the
        # bag, but the two forearms' topics need not keep theirs to each other: a recorder whose
        # subscription to one forearm matches late gets that forearm's first samples (its
        # publisher's history) after the other's, so the replay, which follows the bag's order,
        # can interleave the two sides' rewards differently from the live reader.  The sign
        # says the side: left is reward, right punishment (-0.0 for a right touch too light).
        # At the very end the live skin_reader can be stopped before it turns the last recorded
        # samples into rewards, so the replay may give a few more, after the recorded ones.
        for side in (1.0, -1.0):
            recorded = [r for r in recorded_rewards if math.copysign(1.0, r) == side]
            replayed = [r for r in rewards if math.copysign(1.0, r) == side]
            assert replayed[: len(recorded)] == recorded, side
        assert 0 <= len(rewards) - len(recorded_rewards) <= 5
        for n in (gesture, skin, probe):
            n.destroy_node()
