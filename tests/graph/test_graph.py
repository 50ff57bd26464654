"""The whole robot loop in one process on a lock-step simulated clock, with and without lossy links."""

import numpy as np
from rclpy.node import Node
from rclpy.parameter import Parameter
from rosutil import LockStepClock, ros_context
from rps_learner.learner_node import LearnerNode
from rps_motion.game_driver_node import GameDriverNode
from rps_perception.gesture_node import GestureNode
from rps_perception.skin_reader_node import SkinReaderNode
from rps_session.fault_relay_node import FaultRelayNode
from rps_tutor_sim.tutor_node import TutorNode
from std_msgs.msg import Float32, String

from rps_common import topics

SIM = [Parameter("use_sim_time", value=True)]


def run_loop(ctx, ex, seconds: float, faults: dict[str, dict] | None = None):
    """Start the five nodes (and a fault_relay per faulted topic), run ``seconds`` of sim time.

    Returns the nodes by name and what a probe saw on the game topics."""
    faults = faults or {}

    def remap(node_name: str) -> list[str]:
        args = [f"{t}:=/faults{t}" for t in faults if topics.PUBLISHER[t] == node_name]
        return ["--ros-args", *[a for arg in args for a in ("-r", arg)]] if args else []

    nodes = {
        "game_driver": GameDriverNode(context=ctx, parameter_overrides=[*SIM, Parameter("seed", value=1)]),
        "tutor": TutorNode(context=ctx, parameter_overrides=[*SIM, Parameter("seed", value=2),
                                                             Parameter("delay_max", value=2.0)]),  # fmt: skip
        "gesture": GestureNode(context=ctx, parameter_overrides=[*SIM, Parameter("front_end", value="skin")],
                               cli_args=remap("gesture")),
        "skin_reader": SkinReaderNode(context=ctx, parameter_overrides=SIM, cli_args=remap("skin_reader")),
        "learner": LearnerNode(context=ctx, parameter_overrides=[*SIM, Parameter("seed", value=3)]),
    }
    for i, (topic, values) in enumerate(faults.items()):
        params = [Parameter("topic", value=topic), *[Parameter(k, value=v) for k, v in values.items()]]
        nodes[f"relay_{i}"] = FaultRelayNode(context=ctx, parameter_overrides=[*SIM, *params],
                                             cli_args=["--ros-args", "-r", f"__node:=fault_relay_{i}"])  # fmt: skip
    seen: dict[str, list] = {k: [] for k in ("speech", "robot", "tutor", "answer", "reward", "face", "raw_tutor")}
    probe = Node("probe", context=ctx)
    for key, topic, cls in [("speech", topics.SPEECH, String), ("robot", topics.ROBOT_MOVE, String),
                            ("tutor", topics.TUTOR_MOVE, String), ("answer", topics.ANSWER, String),
                            ("reward", topics.REWARD, Float32), ("face", topics.FACE, String),
                            ("raw_tutor", "/faults" + topics.TUTOR_MOVE, String)]:  # fmt: skip
        events = topics.qos_profile(topics.ANSWER)  # reliable: every game event (all are EVENTS topics)
        probe.create_subscription(cls, topic, lambda m, k=key: seen[k].append(m.data), events)
    for n in [*nodes.values(), probe]:
        ex.add_node(n)
    clock = LockStepClock(ctx, ex)
    clock.advance(1.0, spins=20)  # discovery
    clock.advance(seconds)
    return nodes, seen, [probe, clock.node]


def test_the_loop_runs_end_to_end_on_sim_time():
    with ros_context() as (ctx, ex):
        nodes, seen, extra = run_loop(ctx, ex, 75.0)
        game, tutor, learner = nodes["game_driver"], nodes["tutor"], nodes["learner"]
        trials = game.trial + 1
        assert trials >= 5
        assert seen["speech"].count("go") >= trials - 1
        assert len(seen["robot"]) >= trials - 1
        # the gesture node sees most shown moves; the learner answers each trial it got a stimulus for
        assert len(seen["tutor"]) >= 0.5 * len(seen["robot"])
        assert learner.loop.counts["stimuli"] >= 0.5 * len(seen["robot"])
        assert len(seen["answer"]) >= learner.loop.counts["stimuli"] - 1
        assert any(s in ("I win", "you win", "no one wins") for s in seen["speech"])
        assert tutor.tutor.log, "the tutor judged no answer"
        assert seen["reward"] and np.isfinite(seen["reward"]).all()
        assert {"set all hap", "set all sad"} & set(seen["face"])
        rejected = {n.get_name(): n.counts["rejected"] for n in nodes.values()}
        assert sum(rejected.values()) <= 2, rejected
        for n in [*nodes.values(), *extra]:
            n.destroy_node()


def test_the_loop_goes_on_through_lossy_links():
    faults = {topics.TUTOR_MOVE: {"drop_rate": 0.5, "seed": 4},
              topics.REWARD: {"drop_rate": 0.3, "delay": 0.2, "jitter": 0.1, "seed": 5}}  # fmt: skip
    with ros_context() as (ctx, ex):
        nodes, seen, extra = run_loop(ctx, ex, 75.0, faults)
        learner, relay = nodes["learner"], nodes["relay_0"]
        assert len(seen["raw_tutor"]) >= 4, "the gesture node published nothing to the relay"
        assert relay.link.counts["dropped"] >= 1 and len(seen["tutor"]) == relay.link.counts["delivered"]
        # every delivered move starts a stimulus, except: one the learner rejects (no trial waits
        # for it, or a second sighting within a trial), one seen too long before its trial, and
        # one still waiting for its robot move when the run ends
        loop = learner.loop
        dropped = learner.counts["rejected_unpaired_tutor_move"] + loop.counts["stale_tutor_move"]
        dropped += int(loop.waiting_tutor_move)
        assert learner.loop.counts["stimuli"] == len(seen["tutor"]) - dropped
        assert len(seen["answer"]) >= learner.loop.counts["stimuli"] - 1  # every stimulus still gets its answer
        assert nodes["relay_1"].link.counts["received"] > 0 and np.isfinite(seen["reward"]).all()
        net = learner.loop.net
        assert np.isfinite(net.w).all() and np.isfinite(net.c).all() and np.isfinite(net.modulation)
        for n in [*nodes.values(), *extra]:
            n.destroy_node()
