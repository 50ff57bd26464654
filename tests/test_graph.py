"""The whole robot loop in one process on a lock-step simulated clock."""

import numpy as np
from rclpy.node import Node
from rclpy.parameter import Parameter
from rosutil import LockStepClock, ros_context
from rps_learner.learner_node import LearnerNode
from rps_motion.game_driver_node import GameDriverNode
from rps_perception.gesture_node import GestureNode
from rps_perception.skin_reader_node import SkinReaderNode
from rps_tutor_sim.tutor_node import TutorNode
from std_msgs.msg import Float32, String

from rps_interfaces import topics


def test_the_loop_runs_end_to_end_on_sim_time():
    sim = [Parameter("use_sim_time", value=True)]
    with ros_context() as (ctx, ex):
        nodes = [
            GameDriverNode(context=ctx, parameter_overrides=[*sim, Parameter("seed", value=1)]),
            TutorNode(
                context=ctx, parameter_overrides=[*sim, Parameter("seed", value=2), Parameter("delay_max", value=2.0)]
            ),
            GestureNode(context=ctx, parameter_overrides=sim),
            SkinReaderNode(context=ctx, parameter_overrides=sim),
            LearnerNode(context=ctx, parameter_overrides=[*sim, Parameter("seed", value=3)]),
        ]
        seen: dict[str, list] = {"speech": [], "robot": [], "tutor": [], "answer": [], "reward": [], "face": []}
        probe = Node("probe", context=ctx)
        for key, topic, cls in [("speech", topics.SPEECH, String), ("robot", topics.ROBOT_MOVE, String),
                                ("tutor", topics.TUTOR_MOVE, String), ("answer", topics.ANSWER, String),
                                ("reward", topics.REWARD, Float32), ("face", topics.FACE, String)]:  # fmt: skip
            probe.create_subscription(cls, topic, lambda m, k=key: seen[k].append(m.data), topics.qos_profile(topic))
        for n in [*nodes, probe]:
            ex.add_node(n)
        clock = LockStepClock(ctx, ex)
        clock.advance(1.0, spins=20)  # discovery
        clock.advance(75.0)
        game, tutor, gesture, skin, learner = nodes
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
        rejected = {n.get_name(): n.counts["rejected"] for n in nodes}
        assert sum(rejected.values()) <= 2, rejected
        for n in [*nodes, probe, clock.node]:
            n.destroy_node()
