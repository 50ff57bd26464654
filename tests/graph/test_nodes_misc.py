"""The remaining nodes in-process: parameters refused by name, the clock, the driver and the tutor;
and node_main's shutdown watchdog (in a subprocess)."""

import json
import os
import subprocess
import sys
import time

import pytest
from rclpy.node import Node
from rclpy.parameter import Parameter
from rosgraph_msgs.msg import Clock
from rosutil import LockStepClock, ros_context, spin_until
from rps_common.protocol import PROTOCOL_RANGES
from rps_common.ros_params import ParameterValueError
from rps_motion.game_driver_node import GameDriverNode
from rps_session.monitor_node import MonitorNode
from rps_session.record_node import RecordNode
from rps_tutor_sim.sim_clock_node import SimClockNode
from rps_tutor_sim.tutor_node import TutorNode
from rps_tutor_sim.tutor_policy import TUTOR_RANGES
from sensor_msgs.msg import Image, JointState
from std_msgs.msg import Float32MultiArray, String

from rps_common import node_main, topics


@pytest.mark.parametrize(
    "cls,name,value",
    [(GameDriverNode, "interval_min", 1.0), (GameDriverNode, "joint_state_rate", 0.0), (TutorNode, "p_missing", 2.0),
     (TutorNode, "camera_rate", 100.0), (SimClockNode, "speedup", 0.0), (MonitorNode, "duration", 0.0),
     (RecordNode, "topics", ["/not/a/contract/topic"])],
)  # fmt: skip
def test_out_of_range_parameters_are_refused_by_name(cls, name, value):
    with ros_context() as (ctx, _):
        with pytest.raises(ParameterValueError, match=f"parameter {name!r}"):
            cls(context=ctx, parameter_overrides=[Parameter(name, value=value)])


def test_nodes_declare_the_ranges_their_records_validate_with():
    """One source for each range: the record's table, read by validate() and the declarations."""
    from rps_learner.learner_node import PROTOCOL_FIELDS, LearnerNode
    from rps_learner.params import PARAM_RANGES

    def declared(node, name):
        d = node.describe_parameter(name)
        r = (d.floating_point_range or d.integer_range)[0]
        return (r.from_value, r.to_value)

    with ros_context() as (ctx, _):
        game, tutor, learner = GameDriverNode(context=ctx), TutorNode(context=ctx), LearnerNode(context=ctx)
        for name in ("interval_min", "interval_max"):
            assert declared(game, name) == PROTOCOL_RANGES[name]
        for name in PROTOCOL_FIELDS:
            assert declared(learner, name) == PROTOCOL_RANGES[name]
        for name in ("gamma", "tau_c"):
            assert declared(learner, name) == PARAM_RANGES[name]
        for name, bounds in TUTOR_RANGES.items():
            assert declared(tutor, name) == bounds
        for node in (game, tutor, learner):
            node.destroy_node()


def test_sim_clock_runs_faster_than_the_wall():
    with ros_context() as (ctx, ex):
        node = SimClockNode(context=ctx, parameter_overrides=[Parameter("speedup", value=20.0)])
        probe = Node("probe", context=ctx)
        seen = []
        probe.create_subscription(Clock, topics.CLOCK, lambda m: seen.append(m.clock.sec + m.clock.nanosec * 1e-9),
                                  topics.qos_profile(topics.CLOCK))  # fmt: skip
        ex.add_node(node)
        ex.add_node(probe)
        assert spin_until(ex, lambda: len(seen) > 40, timeout=10)
        assert all(b >= a for a, b in zip(seen, seen[1:], strict=False)) and seen[-1] - seen[0] > 1.0
        node.destroy_node()
        probe.destroy_node()


def test_driver_counts_raises_and_plays_and_the_tutor_shows_and_presses():
    sim = [Parameter("use_sim_time", value=True)]
    with ros_context() as (ctx, ex):
        game = GameDriverNode(context=ctx, parameter_overrides=[*sim, Parameter("seed", value=3)])
        tutor = TutorNode(context=ctx, parameter_overrides=[*sim, Parameter("delay_max", value=0.5)])
        probe = Node("probe", context=ctx)
        got = {"speech": [], "move": [], "joints": [], "frames": [], "skin": [], "shown": [], "judgement": []}
        for key, topic in (("shown", topics.TUTOR_SIM_SHOWN_MOVE), ("judgement", topics.TUTOR_SIM_JUDGEMENT)):
            probe.create_subscription(String, topic, lambda m, k=key: got[k].append(m.data), topics.qos_profile(topic))
        probe.create_subscription(
            String, topics.SPEECH, lambda m: got["speech"].append(m.data), topics.qos_profile(topics.SPEECH)
        )
        probe.create_subscription(
            String, topics.ROBOT_MOVE, lambda m: got["move"].append(m.data), topics.qos_profile(topics.ROBOT_MOVE)
        )
        probe.create_subscription(
            JointState, topics.JOINT_STATES, got["joints"].append, topics.qos_profile(topics.JOINT_STATES)
        )
        probe.create_subscription(
            Image, topics.CAMERA_LEFT, got["frames"].append, topics.qos_profile(topics.CAMERA_LEFT)
        )
        probe.create_subscription(Float32MultiArray, topics.SKIN_LEFT_FOREARM, got["skin"].append,
                                  topics.qos_profile(topics.SKIN_LEFT_FOREARM))  # fmt: skip
        probe.create_subscription(Float32MultiArray, topics.SKIN_RIGHT_FOREARM, got["skin"].append,
                                  topics.qos_profile(topics.SKIN_RIGHT_FOREARM))  # fmt: skip
        answer = probe.create_publisher(String, topics.ANSWER, topics.qos_profile(topics.ANSWER))
        for n in (game, tutor, probe):
            ex.add_node(n)
        clock = LockStepClock(ctx, ex)
        clock.advance(0.5, spins=20)
        clock.advance(14.0)  # at least one trial starts within 6-12 s
        assert got["speech"][:4] == ["one", "two", "three", "go"] and got["move"]
        assert len(got["joints"]) > 100 and len(got["joints"][-1].position) == 16
        assert len(got["frames"]) > 10 and got["frames"][0].width == 320
        answer.publish(String(data="i_win"))  # the driver says it, the tutor judges it and touches
        clock.advance(3.0)
        assert "I win" in got["speech"]
        assert len(tutor.tutor.log) == 1 and got["skin"], tutor.tutor.log
        # the ground truth, for evaluation: the move shown at "go", and the judgement of the answer
        (judged,) = tutor.tutor.log
        assert got["shown"] == [judged.shown.word] and len(got["judgement"]) == 1
        verdict = json.loads(got["judgement"][0])
        assert verdict["robot"] == got["move"][0] and verdict["shown"] == judged.shown.word
        assert verdict["heard"] == "i_win" and verdict["decision"] == "give" and 0 <= verdict["delay_s"] <= 0.5
        assert verdict["correct"] == (verdict["right"] == "i_win") and (verdict["reward"] > 0) == verdict["correct"]
        for n in (game, tutor, probe, clock.node):
            n.destroy_node()


_HUNG_TEARDOWN = """
import time, rclpy
from rclpy.node import Node
from rps_common import node_main
rclpy.try_shutdown = lambda *a, **k: time.sleep(60)  # the middleware's teardown hangs
code = node_main.spin_node(lambda: Node("hung_teardown"), name="hung", until=lambda node: True)
print("returned", code)
"""


def test_a_node_whose_middleware_teardown_hangs_ends_itself_and_says_so():
    started = time.monotonic()
    proc = subprocess.run([sys.executable, "-c", _HUNG_TEARDOWN], capture_output=True, text=True, timeout=60,
                          env=os.environ.copy())  # fmt: skip
    took = time.monotonic() - started
    assert proc.returncode == 0, proc.stderr  # cleaned up first: nothing lost, so not a failure
    assert "hung: the middleware's shutdown did not finish" in proc.stderr
    assert "returned" not in proc.stdout  # it did not wait out the hang
    assert node_main.TEARDOWN_GRACE_S <= took < node_main.TEARDOWN_GRACE_S + 20  # well before 60 s
    assert node_main.TEARDOWN_GRACE_S < 10  # session.sh SIGKILLs 10 s after SIGTERM


def test_the_held_clock_runs_only_once_every_node_has_seen_it(tmp_path):
    """The start barrier: sim_clock holds its first tick; the monitor opens the barrier once each
    node it waits for has announced that its clock reads that tick."""
    from rps_common.start_barrier import announce_clock_seen

    sim = [Parameter("use_sim_time", value=True)]
    up, ready = tmp_path / "up", tmp_path / "ready"
    with ros_context() as (ctx, ex):
        clock = SimClockNode(context=ctx, parameter_overrides=[Parameter("hold", value=True),
                                                              Parameter("speedup", value=20.0)])  # fmt: skip
        early = Node("early", context=ctx, parameter_overrides=sim)
        announce_clock_seen(early)
        monitor = MonitorNode(context=ctx, parameter_overrides=[
            *sim, Parameter("wait_for", value=["early", "late"]), Parameter("clock_barrier", value=True),
            Parameter("up_file", value=str(up)), Parameter("ready_file", value=str(ready))])  # fmt: skip
        for n in (clock, early, monitor):
            ex.add_node(n)
        spin_until(ex, lambda: False, timeout=2.0)
        assert not up.exists() and not monitor.ready  # "late" is not up yet
        assert early.get_clock().now().nanoseconds == 50_000_000  # held at the first tick, 0.05 s
        late = Node("late", context=ctx, parameter_overrides=sim)
        ex.add_node(late)
        assert spin_until(ex, lambda: up.exists(), timeout=10)
        spin_until(ex, lambda: False, timeout=1.0)
        assert not monitor.ready and early.get_clock().now().nanoseconds == 50_000_000  # late is silent
        assert monitor.clock_seen.missing == ["late"]
        announce_clock_seen(late)
        assert spin_until(ex, lambda: monitor.ready and ready.exists(), timeout=10)
        assert spin_until(ex, lambda: early.get_clock().now().nanoseconds > 500_000_000, timeout=10)
        assert monitor.t_ready == pytest.approx(0.05)
        for n in (clock, early, late, monitor):
            n.destroy_node()


def test_in_lock_step_a_node_runs_its_timers_of_a_tick_at_the_go_and_hears_after_them():
    """A node's timers due at a tick wait for the clock's go; a message of that tick that reaches
    the node before its go (first in the executor's order) waits for the go and the node's own
    timers, so the node does at each tick what it did in any other run."""
    from rps_common.lockstep import LOCKSTEP_GO, LockstepAgent

    with ros_context() as (ctx, ex):
        node = Node("listener", context=ctx, parameter_overrides=[Parameter("use_sim_time", value=True)])
        done: list[tuple[str, int]] = []
        node.create_subscription(String, topics.ROBOT_MOVE, lambda _m: done.append(("move", agent.now())),
                                 topics.qos_profile(topics.ROBOT_MOVE))  # fmt: skip
        agent = LockstepAgent(node)  # its go subscription after the move's: the move comes first
        clock = LockStepClock(ctx, ex, start=2.0)
        sender = Node("sender", context=ctx)
        move = sender.create_publisher(String, topics.ROBOT_MOVE, topics.qos_profile(topics.ROBOT_MOVE))
        go = sender.create_publisher(Clock, LOCKSTEP_GO, topics.qos_profile(topics.EVENTS))
        ex.add_node(node)
        ex.add_node(sender)
        assert spin_until(ex, lambda: move.get_subscription_count() > 0 and go.get_subscription_count() > 0)
        clock.publish()
        assert spin_until(ex, lambda: agent.now() == 2_000_000_000)
        node.create_timer(0.05, lambda: done.append(("timer", agent.now())))
        clock.t = 2.05
        clock.publish()
        deadline = time.monotonic() + 5
        while agent.now() < 2_050_000_000 and time.monotonic() < deadline:
            agent.drain_and_report(ex)
        agent.drain_and_report(ex)
        assert agent.now() == 2_050_000_000 and done == [] and len(agent.held) == 1  # held for the go

        tick = Clock()
        tick.clock.sec, tick.clock.nanosec = 2, 50_000_000
        go.publish(tick)
        move.publish(String(data="rock"))
        time.sleep(0.3)  # both in the node's readers before the executor looks
        agent.drain_and_report(ex)
        assert done == [("timer", 2_050_000_000), ("move", 2_050_000_000)]
        assert agent.handled[topics.ROBOT_MOVE] == 1 and agent.go_ns == 2_050_000_000 and not agent.held
