"""Replay: record -> replay -> record gives the same messages, with the recorded spacing."""

import subprocess
import sys

import numpy as np
import pytest
from rclpy.node import Node
from rclpy.parameter import Parameter
from rosbags.typesys import Stores, get_typestore
from rosutil import ros_context, spin_until
from rps_session.bag_reader import read_raw
from rps_session.bag_writer import BagRecorder
from rps_session.record_node import RecordNode
from rps_session.replay import parse_remap, plan, play

from rps_common import topics

STORE = get_typestore(Stores.ROS2_JAZZY)


def make_bag(path):
    String, Float32 = STORE.types["std_msgs/msg/String"], STORE.types["std_msgs/msg/Float32"]
    with BagRecorder(path) as bag:
        for i in range(30):
            t = 1.0 + 0.05 * i
            for topic, msg in ((topics.ANSWER, String(data=f"a{i}")), (topics.REWARD, Float32(data=0.1 * i))):
                mt = topics.message_type(topic)
                bag.write(topic, mt, int(t * 1e9), STORE.serialize_cdr(msg, mt))
            if i % 10 == 0:
                mt = topics.message_type(topics.SPEECH)
                bag.write(topics.SPEECH, mt, int(t * 1e9), STORE.serialize_cdr(String(data="go"), mt))
    return path


def test_round_trip_same_messages_and_spacing(tmp_path):
    original, _ = read_raw(make_bag(tmp_path / "a"))
    with ros_context() as (ctx, ex):
        rec = RecordNode(context=ctx, parameter_overrides=[Parameter("output", value=str(tmp_path / "b"))])
        player = Node("replay", context=ctx)
        todo = plan(original)
        pubs = {
            t: player.create_publisher(topics.message_class(t), t, topics.qos_profile(t))
            for t in {m.topic for m in todo}
        }
        ex.add_node(rec)
        ex.add_node(player)
        assert spin_until(ex, lambda: all(p.get_subscription_count() > 0 for p in pubs.values()))
        n = play(todo, lambda m: pubs[m.topic].publish(m.data), lambda s: ex.spin_once(timeout_sec=s), rate=2.0)
        assert spin_until(ex, lambda: sum(rec.bag.counts.values()) == n, timeout=5)
        rec.destroy_node()
        player.destroy_node()
    again, problems = read_raw(tmp_path / "b")
    assert not problems and n == len(original) == 63
    key = lambda m: (m.topic, m.data)  # noqa: E731
    assert sorted(map(key, again)) == sorted(map(key, original))  # byte for byte
    for topic in (topics.ANSWER, topics.REWARD):
        t_a = np.diff([m.t for m in original if m.topic == topic])
        t_b = np.diff([m.t for m in again if m.topic == topic])
        # the spacing, halved by --rate 2, as the recorder received it: one late wake-up on a busy
        # machine can delay a message by tens of ms (two intervals change), the others keep time
        assert abs(t_b.sum() - t_a.sum() / 2.0) < 0.03  # the whole span: 0.725 s, 1.45 s at rate 1
        err = np.abs(t_b - t_a / 2.0)  # each interval is 25 ms at rate 2, 50 ms at rate 1
        assert np.median(err) < 0.005 and np.quantile(err, 0.75) < 0.01, err


def test_plan_filters_offsets_and_remaps(tmp_path):
    msgs, _ = read_raw(make_bag(tmp_path / "a"))
    only = plan(msgs, include=[topics.SPEECH])
    assert [m.topic for m in only] == [topics.SPEECH] * 3
    later = plan(msgs, exclude=[topics.SPEECH], start_offset=1.0)
    assert all(m.t >= 2.0 for m in later) and topics.SPEECH not in {m.topic for m in later}
    renamed = plan(msgs, include=[topics.ANSWER], remap=parse_remap([f"{topics.ANSWER}:=/other/answer"]))
    assert {m.topic for m in renamed} == {"/other/answer"}
    with pytest.raises(ValueError, match="FROM:=TO"):
        parse_remap(["nonsense"])


def test_replay_of_a_foreign_file_is_one_line_and_exit_2(tmp_path):
    bad = tmp_path / "bad"
    bad.mkdir()
    (bad / "x.mcap").write_bytes(b"garbage")
    proc = subprocess.run(
        [sys.executable, "-m", "rps_session.replay", str(bad)], capture_output=True, text=True, timeout=60
    )
    assert proc.returncode == 2 and proc.stderr.startswith("replay:") and "Traceback" not in proc.stderr


def test_replay_waits_for_the_subscribers_it_is_told_to_and_says_which_are_missing(tmp_path):
    bag = make_bag(tmp_path / "a")
    cmd = [sys.executable, "-m", "rps_session.replay", str(bag), "--rate", "20", "--topics", topics.SPEECH]
    proc = subprocess.run([*cmd, "--wait-subscribers", "1", "--min-subscribers", "2"], capture_output=True,
                          text=True, timeout=60)  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    assert f"fewer than 2 subscribers for {topics.SPEECH}" in proc.stderr  # nobody listens here
    assert "published 3 messages" in proc.stdout  # it says so, then replays anyway
    bad = subprocess.run([*cmd, "--min-subscribers", "0"], capture_output=True, text=True, timeout=60)
    assert bad.returncode == 2 and "--min-subscribers: 0 must be in [1, 1000]" in bad.stderr
