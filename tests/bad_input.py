"""Bad input for every subscription of every node: hypothesis strategies, and one driver per
node type that hands the messages to the node's callbacks and checks it is still sound.

Shared by ``tests/graph/test_bad_input.py`` (a few hundred examples per node in CI) and
``bench/fuzz_nodes.py`` (at least 100 000 messages per node type).  A driver returns how many
messages it delivered and how many of them were certainly bad (each must be counted as rejected).
Executors deliver messages by calling these same callbacks, so an exception here is exactly what
would kill a spinning node.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from hypothesis import strategies as st
from rclpy.time import Time
from rps_common.topics import SKIN_TAXEL_VALUES
from rps_motion.choreography import RIGHT_ARM_JOINTS
from sensor_msgs.msg import Image, JointState
from std_msgs.msg import Float32, Float32MultiArray, String

MOVE_WORDS = ["rock", "paper", "scissors", " Rock ", "SCISSORS"]
ANSWER_WORDS = ["i_win", "you_win", "no_one_wins", "I_WIN"]
SPEECH = ["one", "two", "three", "go", "GO ", "I win", "You win", "No one wins", "you win!"]
FLOAT32_MAX = 3.4028234663852886e38


@dataclass
class Delivery:
    """What a driver did: messages handed over, and those certainly bad (must be rejected)."""

    messages: int = 0
    certainly_bad: int = 0


# ---------------------------------------------------------------- strategies
def garbage_text() -> st.SearchStrategy[str]:
    """Text that is no word of the vocabulary: empty, unicode, control characters, megabytes."""
    long = st.builds(lambda s, n: "#" + s * n, st.text(max_size=4), st.integers(0, 50_000))
    short = st.text(max_size=30).map(lambda s: "#" + s)
    return st.one_of(st.just(""), short, long, st.sampled_from(["\x00", "rock\x00"]))


def words(valid: list[str]) -> st.SearchStrategy[tuple[str, bool]]:
    """(text, certainly_bad)."""
    return st.one_of(st.sampled_from(valid).map(lambda w: (w, False)), garbage_text().map(lambda w: (w, True)))


def float32s() -> st.SearchStrategy[tuple[float, bool]]:
    """(value, certainly_bad): NaN and Inf are certainly bad; huge, tiny and negative may be legal."""
    special = st.sampled_from([float("nan"), float("inf"), float("-inf")]).map(lambda v: (v, True))
    finite = st.floats(-FLOAT32_MAX, FLOAT32_MAX, width=32).map(lambda v: (v, False))
    return st.one_of(finite, special)


@st.composite
def reward_bursts(draw) -> list[tuple[float, bool]]:
    """A stuck sensor or a flood: many rewards at once, of one value."""
    value = draw(float32s())
    return [value] * draw(st.integers(1, 400))


@st.composite
def skin_arrays(draw) -> tuple[np.ndarray, bool]:
    """A forearm taxel array: wrong length, NaN, Inf, negative or huge values, or a fine press."""
    length = draw(st.one_of(st.just(SKIN_TAXEL_VALUES), st.integers(0, 2 * SKIN_TAXEL_VALUES)))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    kind = draw(st.sampled_from(["press", "nan", "inf", "negative", "huge", "zeros"]))
    values = np.zeros(length, np.float32)
    if length:
        idx = rng.choice(length, size=int(rng.integers(1, length + 1)), replace=False)
        values[idx] = {"press": rng.uniform(0, 255, idx.size), "nan": np.nan, "inf": np.inf,
                       "negative": -rng.uniform(1e-3, 1e30, idx.size), "huge": rng.uniform(256, 3e38, idx.size),
                       "zeros": 0.0}[kind]  # fmt: skip
    bad = length != SKIN_TAXEL_VALUES or (kind in ("nan", "inf", "negative", "huge") and length > 0)
    return values, bad


ENCODINGS = ["rgb8", "bgr8", "rgba8", "bgra8", "mono8", "mono16", "16UC1", "32FC1", "yuv422", "jpeg", "", "RGB8"]


@st.composite
def images(draw) -> tuple[Image, bool]:
    """A camera frame: wrong size, encoding, step, endianness, truncated or extra data, garbage."""
    msg = Image()
    msg.encoding = draw(st.sampled_from(ENCODINGS))
    msg.width = draw(st.one_of(st.just(320), st.integers(0, 700), st.just(2**32 - 1)))
    msg.height = draw(st.one_of(st.just(240), st.integers(0, 500), st.just(2**32 - 1)))
    msg.is_bigendian = draw(st.integers(0, 1))
    channels = {"rgb8": 3, "bgr8": 3, "rgba8": 4, "bgra8": 4, "RGB8": 3}.get(msg.encoding, 1)
    row = min(msg.width, 700) * channels
    step = draw(st.sampled_from(["exact", "zero", "short", "long", "huge"]))
    msg.step = {"exact": row, "zero": 0, "short": max(0, row - 1), "long": row + 7, "huge": 2**32 - 1}[step]
    size = msg.step * min(msg.height, 500) if step in ("exact", "long") else row * min(msg.height, 500)
    data = draw(st.sampled_from(["exact", "truncated", "empty", "extra", "noise"]))
    n = {"exact": size, "truncated": size // 2, "empty": 0, "extra": size + 13, "noise": size}[data]
    n = min(n, 1_200_000)
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    msg.data = rng.integers(0, 256, n, dtype=np.uint8).tobytes()
    good_shape = (msg.encoding in ("rgb8", "bgr8", "rgba8", "bgra8") and (msg.width, msg.height) == (320, 240)
                  and step in ("exact", "long") and data in ("exact", "extra", "noise"))  # fmt: skip
    return msg, not good_shape


@st.composite
def joint_states(draw) -> JointState:
    """/joint_states: the right arm, other joints, wrong counts, NaN or Inf positions."""
    msg = JointState()
    names = draw(st.one_of(st.just(list(RIGHT_ARM_JOINTS)), st.lists(st.text(max_size=10), max_size=20)))
    msg.name = names
    n = draw(st.one_of(st.just(len(names)), st.integers(0, 20)))
    msg.position = draw(st.lists(st.floats(allow_nan=True, allow_infinity=True), min_size=n, max_size=n))
    return msg


def learner_events() -> st.SearchStrategy[list[tuple[str, Any]]]:
    """Moves (valid, unknown, duplicated, out of order), rewards and bursts, and clock jumps."""
    event = st.one_of(
        st.tuples(st.just("robot"), words(MOVE_WORDS)),
        st.tuples(st.just("tutor"), words(MOVE_WORDS)),
        st.tuples(st.just("reward"), float32s()),
        st.tuples(st.just("burst"), reward_bursts()),
        st.tuples(st.just("clock"), st.one_of(st.floats(0.0, 2.0), st.floats(-50.0, 0.0), st.floats(0.0, 30.0))),
    )
    return st.lists(event, min_size=1, max_size=40)


# ---------------------------------------------------------------- drivers
def _finite(values) -> bool:
    return bool(np.all(np.isfinite(np.asarray(values, dtype=float))))


class PublishedLog:
    """Records what a node publishes (by wrapping its publishers' ``publish``)."""

    def __init__(self, node) -> None:
        self.messages: list[Any] = []
        for pub in node.publishers:
            original = pub.publish
            pub.publish = lambda msg, _orig=original: (self.messages.append(msg), _orig(msg))[1]

    def assert_finite(self) -> None:
        for msg in self.messages:
            for field in ("data", "position", "velocity"):
                value = getattr(msg, field, None)
                if isinstance(value, float) or (hasattr(value, "__len__") and not isinstance(value, (str, bytes))):
                    assert _finite(value), f"published a non-finite value in {type(msg).__name__}.{field}"
        self.messages.clear()


class LearnerDriver:
    """The learner node on a clock the driver moves (forward, backward, far ahead)."""

    def __init__(self, node) -> None:
        self.node = node
        self.t = 100.0
        self.log = PublishedLog(node)
        self._set_clock()

    def _set_clock(self) -> None:
        self.node.get_clock().set_ros_time_override(Time(nanoseconds=int(self.t * 1e9)))

    def deliver(self, events: list[tuple[str, Any]]) -> Delivery:
        node, d = self.node, Delivery()
        for kind, value in events:
            if kind in ("robot", "tutor"):
                text, bad = value
                (node.on_robot_move if kind == "robot" else node.on_tutor_move)(String(data=text))
                d.messages += 1
                d.certainly_bad += bad
            elif kind in ("reward", "burst"):
                for r, bad in [value] if kind == "reward" else value:
                    node.on_reward(Float32(data=r))
                    d.messages += 1
                    d.certainly_bad += bad
            else:  # the clock moves by value seconds (backwards when negative), then a timer tick
                self.t = max(0.0, self.t + value)
                self._set_clock()
                node.on_tick()
        node.on_tick()
        return d

    def check(self) -> None:
        net = self.node.loop.net
        for name in ("w", "c", "v", "v_prev"):
            assert _finite(getattr(net, name)), f"non-finite values reached the network's {name}"
        assert _finite([net.modulation, *net.thresholds]), "non-finite modulation or thresholds"
        assert net.w.min() >= 0.0 and net.w.max() <= net.params.w_max
        self.log.assert_finite()


class CallbackDriver:
    """Nodes whose subscriptions are plain callbacks: hand each message to its callback."""

    def __init__(self, node, routes: dict[str, Any], check_state=None) -> None:
        self.node, self.routes, self.check_state = node, routes, check_state
        self.log = PublishedLog(node)

    def deliver(self, items: list[tuple[str, Any, bool]]) -> Delivery:
        d = Delivery()
        for route, msg, bad in items:
            self.routes[route](msg)
            d.messages += 1
            d.certainly_bad += bad
        return d

    def check(self) -> None:
        if self.check_state is not None:
            self.check_state(self.node)
        self.log.assert_finite()


def skin_items() -> st.SearchStrategy[list[tuple[str, Any, bool]]]:
    def to_msg(side_arr):
        side, (arr, bad) = side_arr
        return (side, Float32MultiArray(data=arr.tolist()), bad)

    return st.lists(st.tuples(st.sampled_from(["left", "right"]), skin_arrays()).map(to_msg), min_size=1, max_size=30)


def image_items() -> st.SearchStrategy[list[tuple[str, Any, bool]]]:
    return st.lists(images().map(lambda mb: ("image", mb[0], mb[1])), min_size=1, max_size=6)


def driver_items() -> st.SearchStrategy[list[tuple[str, Any, bool]]]:
    answer = words(ANSWER_WORDS).map(lambda wb: ("answer", String(data=wb[0]), wb[1]))
    reward = float32s().map(lambda vb: ("reward", Float32(data=vb[0]), vb[1]))
    tick = st.just(("tick", None, False))
    return st.lists(st.one_of(answer, reward, tick), min_size=1, max_size=40)


def tutor_items() -> st.SearchStrategy[list[tuple[str, Any, bool]]]:
    speech = st.one_of(st.sampled_from(SPEECH), garbage_text()).map(lambda w: ("speech", String(data=w), False))
    joints = joint_states().map(
        lambda m: ("joints", m, list(m.name) != list(RIGHT_ARM_JOINTS) or len(m.position) != len(m.name)
                   or not _finite(m.position))  # fmt: skip
    )
    tick = st.sampled_from([("camera", None, False), ("skin", None, False)])
    return st.lists(st.one_of(speech, joints, tick), min_size=1, max_size=30)


def monitor_items() -> st.SearchStrategy[list[tuple[str, Any, bool]]]:
    text = st.one_of(st.sampled_from(MOVE_WORDS + ANSWER_WORDS), garbage_text())
    item = st.one_of(
        st.tuples(st.sampled_from(["robot", "tutor", "shown", "answer"]), text.map(lambda w: String(data=w)),
                  st.just(False)),  # fmt: skip
        float32s().map(lambda vb: ("reward", Float32(data=vb[0]), vb[1])),
    )
    return st.lists(item, min_size=1, max_size=40)


# ---------------------------------------------------------------- the node types
def node_types() -> list[str]:
    """Every node type with subscriptions of its own callbacks (record subscribes raw bytes)."""
    return ["learner", "skin_reader", "gesture", "gesture_skin", "game_driver", "tutor", "monitor", "speech", "play"]


def make_driver(kind: str, ctx) -> tuple[Any, st.SearchStrategy]:
    """The node of ``kind`` on ``ctx``, its driver and the strategy of its input."""
    from rclpy.parameter import Parameter

    sim_time = [Parameter("use_sim_time", value=True)]
    if kind == "learner":
        from rps_learner.learner_node import LearnerNode

        return LearnerDriver(LearnerNode(context=ctx, parameter_overrides=sim_time)), learner_events()
    if kind == "skin_reader":
        from rps_perception.skin_reader_node import SkinReaderNode

        node = SkinReaderNode(context=ctx)
        routes = {side: (lambda m, s=side: node.on_skin(s, m)) for side in ("left", "right")}
        return CallbackDriver(node, routes), skin_items()
    if kind in ("gesture", "gesture_skin"):  # landmarks (the default), and the skin front end
        from rps_perception.gesture_node import GestureNode

        front = [Parameter("front_end", value="skin")] if kind == "gesture_skin" else []
        node = GestureNode(context=ctx, parameter_overrides=front)
        return CallbackDriver(node, {"image": node.on_image}), image_items()
    if kind == "speech":
        from rps_motion.speech_node import SpeechNode

        node = SpeechNode(context=ctx, parameter_overrides=[Parameter("command", value="no-such-espeak-ng")])
        return CallbackDriver(node, {"speech": node.on_sentence}), speech_items()
    if kind == "play":
        from rps_play.play_node import PlayNode

        node = PlayNode(context=ctx, parameter_overrides=[Parameter("port", value=0)])

        def page(message: dict) -> None:  # as the page's server hands it over: an error is a reply
            try:
                node.on_message(message)
            except (ValueError, TypeError, KeyError):
                pass

        def play_ok(n) -> None:
            state = n.state()
            assert _finite(state["pathways"]), "non-finite pathways on the play page"
            assert _finite([t["feedback"] for t in state["trials"]] or [0.0]), "non-finite feedback on the play page"
            n.touch.release_all()

        routes = {"robot": node.on_robot_move, "tutor": node.on_tutor_move, "answer": node.on_answer,
                  "speech": lambda m: node._event(node.view.on_speech, m.data),
                  "face": lambda m: node._event(node.view.on_face, m.data), "reward": node.on_reward,
                  "pathways": node.on_pathways, "page": page}  # fmt: skip
        return CallbackDriver(node, routes, play_ok), play_items()
    if kind == "game_driver":
        from rps_motion.game_driver_node import GameDriverNode

        node = GameDriverNode(context=ctx, parameter_overrides=sim_time)

        def state_ok(n) -> None:
            assert _finite([n.schedule.reward_sum]), "non-finite reward sum in the game driver"

        routes = {"answer": node.on_answer, "reward": node.on_reward, "tick": lambda _m: node.on_tick()}
        return CallbackDriver(node, routes, state_ok), driver_items()
    if kind == "tutor":
        from rps_tutor_sim.tutor_node import TutorNode

        node = TutorNode(context=ctx, parameter_overrides=sim_time)
        routes = {"speech": node.on_speech, "joints": node.on_joints,
                  "camera": lambda _m: node.on_camera(), "skin": lambda _m: node.on_skin()}  # fmt: skip
        return CallbackDriver(node, routes), tutor_items()
    if kind == "monitor":
        from rps_session.monitor_node import MonitorNode

        node = MonitorNode(context=ctx, parameter_overrides=sim_time)

        def monitor_ok(n) -> None:
            assert _finite([n.feedback]), "non-finite feedback sum in the monitor"

        routes = {"robot": node.on_robot, "tutor": node.on_tutor, "shown": node.on_shown, "answer": node.on_answer,
                  "reward": node.on_reward}  # fmt: skip
        return CallbackDriver(node, routes, monitor_ok), monitor_items()
    raise ValueError(f"unknown node type {kind!r}")


def rejected(driver) -> int:
    """Messages the driver's node has counted as rejected so far (on its /diagnostics)."""
    return driver.node.counts["rejected"]


def speech_items() -> st.SearchStrategy[list[tuple[str, Any, bool]]]:
    blank = st.sampled_from(["", " ", "\t\n", "   "]).map(lambda w: ("speech", String(data=w), True))
    text = st.one_of(st.sampled_from(SPEECH), garbage_text()).map(
        lambda w: ("speech", String(data=w), not w.strip()))  # fmt: skip
    return st.lists(st.one_of(blank, text), min_size=1, max_size=30)


@st.composite
def page_messages(draw) -> tuple[dict, bool]:
    """What a page (or anything on the port) might send: good and bad touches, teaching, junk."""
    good = st.one_of(
        st.builds(lambda arm, down, s: {"type": "touch", "arm": arm, "down": down, "strength": s},
                  st.sampled_from(["left", "right"]), st.booleans(), st.floats(0, 1)),
    )  # fmt: skip
    bad = st.one_of(
        st.builds(lambda arm: {"type": "touch", "arm": arm, "down": True}, garbage_text().filter(
            lambda a: a not in ("left", "right"))),  # fmt: skip
        st.builds(lambda s: {"type": "touch", "arm": "left", "down": True, "strength": s},
                  st.one_of(st.floats(allow_nan=True).filter(lambda v: not 0 <= v <= 1), st.text(max_size=5))),
        st.builds(lambda t: {"type": t}, garbage_text().filter(lambda t: t not in ("touch", "teach"))),
        st.builds(lambda lab: {"type": "teach", "action": "collect", "label": lab}, garbage_text().filter(
            lambda lab: lab not in ("rock", "paper", "scissors", "none"))),  # fmt: skip
        st.builds(lambda a: {"type": "teach", "action": a},
                  garbage_text().filter(lambda a: a not in ("collect", "train"))),  # fmt: skip
    )
    if draw(st.booleans()):
        return draw(good), False
    return draw(bad), True


def play_items() -> st.SearchStrategy[list[tuple[str, Any, bool]]]:
    move = words(MOVE_WORDS)
    answer = words(ANSWER_WORDS)
    items = st.one_of(
        st.tuples(st.sampled_from(["robot", "tutor"]), move).map(lambda x: (x[0], String(data=x[1][0]), x[1][1])),
        answer.map(lambda wb: ("answer", String(data=wb[0]), wb[1])),
        st.one_of(st.sampled_from(SPEECH), garbage_text()).map(lambda w: ("speech", String(data=w), False)),
        garbage_text().map(lambda w: ("face", String(data=w), False)),
        float32s().map(lambda vb: ("reward", Float32(data=vb[0]), vb[1])),
        st.lists(st.floats(allow_nan=True, allow_infinity=True, width=32), max_size=30).map(
            lambda v: ("pathways", Float32MultiArray(data=v), len(v) != 27 or not _finite(v))),  # fmt: skip
        page_messages().map(lambda mb: ("page", mb[0], mb[1])),
    )
    return st.lists(items, min_size=1, max_size=30)
