"""The learner node in-process: moves in, answers and state out; bad input counted, not fatal."""

import math

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from rclpy.node import Node
from rclpy.parameter import Parameter
from rosutil import ros_context, spin_until
from rps_common.ros_params import ParameterValueError
from rps_learner.learner_node import LearnerNode
from std_msgs.msg import Float32, Float32MultiArray, String

from rps_common import topics


def make(ctx, **overrides):
    params = [Parameter(k, value=v) for k, v in overrides.items()]
    return LearnerNode(context=ctx, parameter_overrides=params)


def test_moves_in_answer_out_and_state_published():
    with ros_context() as (ctx, ex):
        node = make(ctx, seed=5)
        helper = Node("helper", context=ctx)
        got: dict[str, list] = {"answer": [], "pathways": [], "modulation": []}
        helper.create_subscription(
            String, topics.ANSWER, lambda m: got["answer"].append(m.data), topics.qos_profile(topics.ANSWER)
        )
        helper.create_subscription(
            Float32MultiArray,
            topics.LEARNER_PATHWAYS,
            lambda m: got["pathways"].append(m),
            topics.qos_profile(topics.LEARNER_PATHWAYS),
        )
        helper.create_subscription(
            Float32,
            topics.LEARNER_MODULATION,
            lambda m: got["modulation"].append(m.data),
            topics.qos_profile(topics.LEARNER_MODULATION),
        )
        pub_robot = helper.create_publisher(String, topics.ROBOT_MOVE, topics.qos_profile(topics.ROBOT_MOVE))
        pub_tutor = helper.create_publisher(String, topics.TUTOR_MOVE, topics.qos_profile(topics.TUTOR_MOVE))
        pub_reward = helper.create_publisher(Float32, topics.REWARD, topics.qos_profile(topics.REWARD))
        ex.add_node(node)
        ex.add_node(helper)
        assert spin_until(ex, lambda: pub_robot.get_subscription_count() > 0 and pub_tutor.get_subscription_count() > 0)
        pub_robot.publish(String(data="rock"))
        pub_tutor.publish(String(data="paper"))
        assert spin_until(ex, lambda: len(got["answer"]) == 1, timeout=5)
        assert got["answer"][0] in ("i_win", "you_win", "no_one_wins")
        assert node.loop.counts["stimuli"] == 1
        pub_reward.publish(Float32(data=1.0))
        assert spin_until(ex, lambda: any(m > 0.1 for m in got["modulation"]), timeout=5)
        assert spin_until(ex, lambda: len(got["pathways"]) > 0, timeout=5)
        msg = got["pathways"][-1]
        assert [d.size for d in msg.layout.dim] == [9, 3] and len(msg.data) == 27
        node.destroy_node()
        helper.destroy_node()


def test_bad_words_and_rewards_are_counted_and_the_node_goes_on():
    with ros_context() as (ctx, ex):
        node = make(ctx)
        helper = Node("helper", context=ctx)
        pub_robot = helper.create_publisher(String, topics.ROBOT_MOVE, topics.qos_profile(topics.ROBOT_MOVE))
        pub_reward = helper.create_publisher(Float32, topics.REWARD, topics.qos_profile(topics.REWARD))
        ex.add_node(node)
        ex.add_node(helper)
        assert spin_until(
            ex, lambda: pub_robot.get_subscription_count() > 0 and pub_reward.get_subscription_count() > 0
        )
        pub_robot.publish(String(data="lizard"))
        pub_reward.publish(Float32(data=float("nan")))
        pub_reward.publish(Float32(data=float("inf")))
        assert spin_until(ex, lambda: node.counts["rejected"] == 3, timeout=5)
        assert node.counts["rejected_bad_move"] == 1 and node.counts["rejected_bad_reward"] == 2
        assert math.isfinite(node.loop.net.modulation) and np.isfinite(node.loop.net.w).all()
        pub_robot.publish(String(data="scissors"))
        assert spin_until(ex, lambda: node.loop.trial == 0, timeout=5)
        diags = []
        helper.create_subscription(
            DiagnosticArray, topics.DIAGNOSTICS, diags.append, topics.qos_profile(topics.DIAGNOSTICS)
        )
        assert spin_until(ex, lambda: len(diags) > 0, timeout=5)
        values = {kv.key: kv.value for kv in diags[-1].status[0].values}
        assert values["rejected"] == "3" and diags[-1].status[0].level == DiagnosticStatus.WARN
        node.destroy_node()
        helper.destroy_node()


@pytest.mark.parametrize("name,value", [("gamma", 0.0), ("tau_c", -1.0), ("n_inputs", 4), ("input_duration", 50.0)])
def test_out_of_range_parameters_are_refused_by_name(name, value):
    with ros_context() as (ctx, _):
        with pytest.raises(ParameterValueError, match=name):
            make(ctx, **{name: value})


def test_the_executable_stops_at_once_on_a_bad_parameter():
    import os
    import subprocess
    import sys

    code = "import sys; from rps_learner.learner_node import main; sys.exit(main())"
    out = subprocess.run(
        [sys.executable, "-c", code, "--ros-args", "-p", "gamma:=0.0"],
        capture_output=True, text=True, timeout=60, env=os.environ.copy(),
    )  # fmt: skip
    assert out.returncode == 2
    assert "gamma" in out.stderr and "0.001" in out.stderr


def test_checkpoint_after_feedback_on_shutdown_and_resume(tmp_path):
    from rps_learner.network import RCHPNetwork

    path = tmp_path / "state.npz"
    with ros_context() as (ctx, ex):
        node = make(ctx, seed=8, checkpoint_path=str(path))
        helper = Node("helper", context=ctx)
        pub_robot = helper.create_publisher(String, topics.ROBOT_MOVE, topics.qos_profile(topics.ROBOT_MOVE))
        pub_tutor = helper.create_publisher(String, topics.TUTOR_MOVE, topics.qos_profile(topics.TUTOR_MOVE))
        pub_reward = helper.create_publisher(Float32, topics.REWARD, topics.qos_profile(topics.REWARD))
        ex.add_node(node)
        ex.add_node(helper)
        assert spin_until(
            ex, lambda: pub_reward.get_subscription_count() > 0 and pub_tutor.get_subscription_count() > 0
        )
        pub_robot.publish(String(data="paper"))
        pub_tutor.publish(String(data="rock"))
        assert spin_until(ex, lambda: node.loop.counts["answers"] == 1, timeout=5)
        for _ in range(5):
            pub_reward.publish(Float32(data=0.2))
        # the episode ends 1 s after the last touch: a checkpoint with exactly the node's state
        assert spin_until(ex, lambda: node.counts["checkpoints"] == 1, timeout=10)
        saved = RCHPNetwork.load(path)
        assert np.array_equal(saved.w, node.loop.net.w) and saved.step_count == node.loop.net.step_count
        spin_until(ex, lambda: False, timeout=0.5)
        final_w, final_steps = node.loop.net.w.copy(), node.loop.net.step_count
        node.destroy_node()  # shutdown writes the last state
        assert RCHPNetwork.load(path).step_count == final_steps
        resumed = make(ctx, checkpoint_path=str(path), resume=True)
        assert np.array_equal(resumed.loop.net.w, final_w) and resumed.loop.net.step_count == final_steps
        resumed.destroy_node()
        helper.destroy_node()


def test_damaged_or_missing_checkpoint_is_refused(tmp_path):
    bad = tmp_path / "bad.npz"
    bad.write_bytes(b"\x00garbage")
    with ros_context() as (ctx, _):
        for path in (bad, tmp_path / "missing.npz"):
            with pytest.raises(ParameterValueError, match="checkpoint_path.*refusing to resume"):
                make(ctx, checkpoint_path=str(path), resume=True)
        with pytest.raises(ParameterValueError, match="needs 'checkpoint_path'"):
            make(ctx, resume=True)


def test_a_checkpoint_that_cannot_be_written_is_a_warning_and_keeps_the_previous_one(tmp_path, monkeypatch):
    """A full disk mid-session: the learner goes on learning, the last good checkpoint stays whole."""
    import errno
    import tempfile

    from rps_learner.network import RCHPNetwork

    path = tmp_path / "state.npz"
    with ros_context() as (ctx, _):
        node = make(ctx, seed=8, checkpoint_path=str(path))
        assert node.checkpoint() is True
        good = path.read_bytes()
        node.loop.run(25)  # the state moves on

        def no_space(*_args, **_kwargs):
            raise OSError(errno.ENOSPC, "No space left on device")

        monkeypatch.setattr(tempfile, "mkstemp", no_space)
        assert node.checkpoint() is False
        assert node.counts["checkpoint_failed"] == 1 and node.counts["checkpoints"] == 1
        assert path.read_bytes() == good and RCHPNetwork.load(path).step_count == 0
        assert node.loop.step() is None  # and it keeps stepping
        node.destroy_node()  # the final checkpoint fails too: logged, no exception
        assert path.read_bytes() == good


@pytest.mark.parametrize("rule", ["td", "eh"])
def test_the_node_runs_any_rule_answers_and_resumes_it_from_its_checkpoint(tmp_path, rule):
    """-p rule:=NAME: the node answers with that rule, checkpoints it and resumes the same state."""
    from rps_learner.learners import load_learner

    path = tmp_path / "state.npz"
    with ros_context() as (ctx, ex):
        node = make(ctx, seed=2, rule=rule, checkpoint_path=str(path))
        helper = Node("helper", context=ctx)
        pub_robot = helper.create_publisher(String, topics.ROBOT_MOVE, topics.qos_profile(topics.ROBOT_MOVE))
        pub_tutor = helper.create_publisher(String, topics.TUTOR_MOVE, topics.qos_profile(topics.TUTOR_MOVE))
        answers = []
        helper.create_subscription(String, topics.ANSWER, lambda m: answers.append(m.data),
                                   topics.qos_profile(topics.ANSWER))  # fmt: skip
        ex.add_node(node)
        ex.add_node(helper)
        assert spin_until(ex, lambda: pub_tutor.get_subscription_count() > 0 and pub_robot.get_subscription_count() > 0)
        pub_robot.publish(String(data="rock"))
        pub_tutor.publish(String(data="scissors"))
        assert spin_until(ex, lambda: answers, timeout=5)
        assert answers[0] in ("i_win", "you_win", "no_one_wins") and node.loop.net.params.rule == rule
        digest = node.loop.net.state_digest()
        assert node.checkpoint()
        resumed = make(ctx, checkpoint_path=str(path), resume=True)
        assert type(resumed.loop.net) is type(node.loop.net) and resumed.loop.net.state_digest() == digest
        assert load_learner(path).params.rule == rule
        resumed.destroy_node()
        node.destroy_node()
        helper.destroy_node()


def test_an_unknown_rule_is_refused_naming_the_rules():
    with ros_context() as (ctx, _), pytest.raises(ParameterValueError, match="rchp, hebbian, eh, td"):
        make(ctx, rule="sarsa")
