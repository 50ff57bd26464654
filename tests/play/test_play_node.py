"""The play page's node in-process: the page's touches become skin arrays and rewards, the game's
topics become the page's state, teaching switches the gesture node's model, bad input is answered."""

import asyncio
import json
import socket
import threading
import time
from pathlib import Path

import aiohttp
import cv2
import numpy as np
import pytest
from rclpy.node import Node
from rclpy.parameter import Parameter
from rosutil import ros_context, spin_until
from rps_common.images import image_to_array
from rps_common.ros_params import ParameterValueError
from rps_perception.dataset import fit_to_camera, read_rgb
from rps_perception.gesture_node import GestureNode
from rps_perception.skin_reader_node import SkinReaderNode
from rps_play.game_view import GameView, rules_view
from rps_play.play_node import PlayNode
from rps_play.touch import PATCH, TouchPad, skin_values
from sensor_msgs.msg import Image
from std_msgs.msg import Float32, Float32MultiArray, String

from rps_common import topics

PHOTOS = Path(__file__).parents[1] / "data" / "real_photos"


def test_a_press_is_a_patch_of_taxels_at_its_strength():
    values = skin_values(0.5)
    assert values.shape == (topics.SKIN_TAXEL_VALUES,) and np.all(values[PATCH] == 127.5)
    assert values.sum() == 127.5 * len(PATCH) and skin_values(0.0)[0] == 25.5  # the weakest the page sends
    pad = TouchPad()
    pad.press("left", 0.7)
    assert [(p.arm, p.strength) for p in pad.held()] == [("left", 0.7)]
    with pytest.raises(ValueError, match="arm 'up'"):
        pad.press("up")
    with pytest.raises(ValueError, match="strength"):
        pad.press("right", 3.0)
    pad.release_all()
    assert pad.held() == []


def test_the_view_judges_trials_by_the_rules_and_counts_errors_per_minute():
    view = GameView()
    for word in ("one", "two", "three", "go"):
        view.on_speech(word, 10.0)
    view.on_robot_move("rock", 10.0)
    view.on_tutor_move("scissors", 10.4)
    view.on_answer("you_win", 10.5)  # wrong: rock beats scissors
    view.on_speech("you win", 10.6)
    view.on_face("set all sad", 11.0)
    view.on_reward(-0.5, 12.0)
    view.on_robot_move("paper", 75.0)
    view.on_tutor_move("paper", 75.3)
    view.on_answer("no_one_wins", 75.4)
    state = view.state()
    assert state["count"] == "go" and state["sentence"] == "you win" and state["face"] == "sad"
    assert [(t["robot_move"], t["tutor_move"], t["correct"], t["feedback"]) for t in state["trials"]] == [
        ("rock", "scissors", False, -0.5), ("paper", "paper", True, 0.0)]  # fmt: skip
    assert state["errors"] == 1 and state["errors_per_minute"] == [1, 0] and state["trial_count"] == 2
    with pytest.raises(ValueError, match="27"):
        view.on_pathways([0.1] * 5)
    rules = rules_view()
    assert rules["stimuli"][0] == "rock / rock" and rules["correct"][2] == [1, 0, 0]  # rock beats scissors


class PageClient:
    """A page stand-in: a WebSocket to the node on its own thread and loop."""

    def __init__(self, url: str) -> None:
        self.url = url
        self.loop = asyncio.new_event_loop()
        self.received: list = []
        self.frames = 0
        self._ws = None
        threading.Thread(target=self.loop.run_forever, daemon=True).start()
        self.session = self.run(self._session())
        self._ws = self.run(self.session.ws_connect(url.replace("http", "ws") + "ws"))
        asyncio.run_coroutine_threadsafe(self._read(), self.loop)

    async def _session(self):
        return aiohttp.ClientSession()

    def run(self, coro, timeout=10):
        return asyncio.run_coroutine_threadsafe(coro, self.loop).result(timeout)

    async def _read(self):
        async for msg in self._ws:
            if msg.type == aiohttp.WSMsgType.TEXT:
                self.received.append(json.loads(msg.data))
            elif msg.type == aiohttp.WSMsgType.BINARY:
                self.frames += 1

    def send(self, message) -> None:
        self.run(self._ws.send_str(message if isinstance(message, str) else json.dumps(message)))

    def send_bytes(self, data: bytes) -> None:
        self.run(self._ws.send_bytes(data))

    def get(self, path: str):
        async def fetch():
            async with self.session.get(self.url + path) as r:
                return r.status, await r.read()
        return self.run(fetch())

    def of_type(self, kind: str) -> list[dict]:
        return [m for m in self.received if m.get("type") == kind]

    def close(self) -> None:
        self.run(self._ws.close())
        self.run(self.session.close())
        self.loop.call_soon_threadsafe(self.loop.stop)


def make_play(ctx, **params) -> PlayNode:
    return PlayNode(context=ctx, parameter_overrides=[Parameter("port", value=0)]
                    + [Parameter(k, value=v) for k, v in params.items()])  # fmt: skip


def test_held_touches_from_the_page_make_skin_arrays_and_signed_rewards(tmp_path):
    with ros_context() as (ctx, ex):
        play, skin = make_play(ctx, session_dir=str(tmp_path)), SkinReaderNode(context=ctx)
        probe = Node("probe", context=ctx)
        got = {"left": 0, "right": 0, "rewards": []}
        probe.create_subscription(Float32MultiArray, topics.SKIN_LEFT_FOREARM, lambda m: got.__setitem__(
            "left", got["left"] + 1), topics.qos_profile(topics.SKIN_LEFT_FOREARM))  # fmt: skip
        probe.create_subscription(Float32MultiArray, topics.SKIN_RIGHT_FOREARM, lambda m: got.__setitem__(
            "right", got["right"] + 1), topics.qos_profile(topics.SKIN_RIGHT_FOREARM))  # fmt: skip
        probe.create_subscription(Float32, topics.REWARD, lambda m: got["rewards"].append(m.data),
                                  topics.qos_profile(topics.REWARD))  # fmt: skip
        for node in (play, skin, probe):
            ex.add_node(node)
        page = PageClient(play.server.url)
        assert spin_until(ex, lambda: page.of_type("rules") and page.of_type("state"))
        page.send({"type": "touch", "arm": "left", "down": True, "strength": 1.0})
        spin_until(ex, lambda: False, timeout=0.5)
        page.send({"type": "touch", "arm": "left", "down": False})
        assert spin_until(ex, lambda: got["left"] >= 20 and sum(got["rewards"]) > 0.3)
        spin_until(ex, lambda: False, timeout=0.3)
        left_after_release = got["left"]
        spin_until(ex, lambda: False, timeout=0.3)
        assert got["left"] == left_after_release  # released: no more touches
        positive = sum(got["rewards"])
        assert 0.3 < positive < 0.8  # 0.5 s held at full strength: about half the paper's reward of 1
        page.send({"type": "touch", "arm": "right", "down": True, "strength": 0.5})
        spin_until(ex, lambda: False, timeout=0.4)
        page.send({"type": "touch", "arm": "right", "down": False})
        assert spin_until(ex, lambda: got["right"] >= 15)
        spin_until(ex, lambda: False, timeout=0.3)
        assert sum(got["rewards"]) < positive - 0.1  # the right forearm punishes
        page.close()
        for node in (play, skin, probe):
            node.destroy_node()


def test_the_page_state_follows_the_game_and_bad_messages_are_answered(tmp_path):
    with ros_context() as (ctx, ex):
        play = make_play(ctx, session_dir=str(tmp_path))
        game = Node("game", context=ctx)
        pubs = {t: game.create_publisher(String, t, topics.qos_profile(t))
                for t in (topics.SPEECH, topics.ROBOT_MOVE, topics.TUTOR_MOVE, topics.ANSWER)}  # fmt: skip
        pathways = game.create_publisher(Float32MultiArray, topics.LEARNER_PATHWAYS,
                                         topics.qos_profile(topics.LEARNER_PATHWAYS))  # fmt: skip
        ex.add_node(play)
        ex.add_node(game)
        page = PageClient(play.server.url)
        assert spin_until(ex, lambda: all(p.get_subscription_count() > 0 for p in pubs.values()))
        pubs[topics.SPEECH].publish(String(data="go"))
        pubs[topics.ROBOT_MOVE].publish(String(data="paper"))
        pubs[topics.TUTOR_MOVE].publish(String(data="rock"))
        pubs[topics.ANSWER].publish(String(data="i_win"))
        pathways.publish(Float32MultiArray(data=[float(k) for k in range(27)]))
        pathways.publish(Float32MultiArray(data=[1.0, 2.0]))  # bad: dropped and counted
        assert spin_until(ex, lambda: any(s["trial_count"] == 1 and s["trials"][0]["correct"]
                                          for s in page.of_type("state")))  # fmt: skip
        status, body = page.get("api/state")
        state = json.loads(body)
        assert status == 200 and state["robot_move"] == "paper" and state["count"] == "go"
        assert state["pathways"][8] == [24.0, 25.0, 26.0] and play.counts["rejected"] == 1
        status, png = page.get("robot_hand/scissors.png")
        assert status == 200 and cv2.imdecode(np.frombuffer(png, np.uint8), cv2.IMREAD_COLOR).shape[2] == 3
        assert page.get("robot_hand/lizard.png")[0] == 404
        for bad in ("not json", "[1, 2]", {"type": "dance"}, {"type": "touch", "arm": "up", "down": True},
                    {"type": "teach", "action": "collect", "label": "lizard"}):  # fmt: skip
            page.send(bad)
        assert spin_until(ex, lambda: len(page.of_type("error")) == 5)
        assert "arm 'up'" in page.of_type("error")[3]["error"]
        page.close()
        play.destroy_node()
        game.destroy_node()


def test_a_port_in_use_is_refused_naming_it():
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        with ros_context() as (ctx, _):
            with pytest.raises(ParameterValueError, match=f"port {port}"):
                PlayNode(context=ctx, parameter_overrides=[Parameter("port", value=port)])


def test_the_page_s_webcam_frames_become_the_eye_camera_and_the_view_comes_back(tmp_path):
    photo = fit_to_camera(read_rgb(PHOTOS / "paper" / "handSrc.jpg"))
    jpeg = cv2.imencode(".jpg", cv2.cvtColor(cv2.resize(photo, (640, 480)), cv2.COLOR_RGB2BGR))[1].tobytes()
    with ros_context() as (ctx, ex):
        play = make_play(ctx, session_dir=str(tmp_path), browser_camera=True)
        probe = Node("probe", context=ctx)
        frames = []
        probe.create_subscription(Image, topics.CAMERA_LEFT, frames.append, topics.qos_profile(topics.CAMERA_LEFT))
        ex.add_node(play)
        ex.add_node(probe)
        page = PageClient(play.server.url)
        assert spin_until(ex, lambda: page.of_type("state"))
        for _ in range(5):
            page.send_bytes(jpeg)
            page.send_bytes(b"not a jpeg")
            spin_until(ex, lambda: False, timeout=0.1)
        assert spin_until(ex, lambda: len(frames) >= 5 and page.frames >= 1)
        assert image_to_array(frames[0]).shape == (240, 320, 3) and play.counts["rejected"] == 5
        page.close()
        play.destroy_node()
        probe.destroy_node()


def test_teach_me_your_hand_trains_a_model_and_the_gesture_node_takes_it(tmp_path):
    photo = fit_to_camera(read_rgb(PHOTOS / "paper" / "handSrc.jpg"))
    blank = fit_to_camera(read_rgb(PHOTOS / "none" / "230501201_1.jpg"))
    from rps_common.images import fill_image

    with ros_context() as (ctx, ex):
        play = make_play(ctx, session_dir=str(tmp_path))
        gesture = GestureNode(context=ctx)
        camera = Node("camera", context=ctx)
        pub = camera.create_publisher(Image, topics.CAMERA_LEFT, topics.qos_profile(topics.CAMERA_LEFT))
        for node in (play, gesture, camera):
            ex.add_node(node)
        page = PageClient(play.server.url)
        assert spin_until(ex, lambda: page.of_type("state"))
        shipped = gesture.classifier
        for k, label in enumerate(("rock", "paper", "scissors", "none")):
            page.send({"type": "teach", "action": "collect", "label": label, "seconds": 1.0, "first": k == 0})
            end = time.monotonic() + 1.3
            while time.monotonic() < end:  # the "camera": a hand for the moves, a portrait for none
                pub.publish(fill_image(Image(), blank if label == "none" else photo))
                ex.spin_once(timeout_sec=0.03)
        assert spin_until(ex, lambda: len(page.of_type("collected")) == 4)
        assert all(m["frames"] >= 5 for m in page.of_type("collected"))
        page.send({"type": "teach", "action": "train"})
        assert spin_until(ex, lambda: page.of_type("taught"), timeout=60)
        taught = page.of_type("taught")[0]
        assert "error" not in taught, taught
        assert Path(taught["model"]).is_file() and taught["in_use"] and taught["seconds"] < 30
        assert gesture.classifier is not shipped
        assert gesture.get_parameter("model_path").value == taught["model"]
        page.close()
        for node in (play, gesture, camera):
            node.destroy_node()


def test_a_tab_closed_with_a_key_held_lets_go_and_a_new_tab_gets_the_game(tmp_path):
    with ros_context() as (ctx, ex):
        play = make_play(ctx, session_dir=str(tmp_path))
        ex.add_node(play)
        page = PageClient(play.server.url)
        assert spin_until(ex, lambda: page.of_type("state"))
        page.send({"type": "touch", "arm": "right", "down": True, "strength": 0.8})
        assert spin_until(ex, lambda: play.counts["skin_right"] >= 5)
        page.close()  # closed while the key is held
        assert spin_until(ex, lambda: not play.touch.held())
        sent = play.counts["skin_right"]
        spin_until(ex, lambda: False, timeout=0.3)
        assert play.counts["skin_right"] == sent
        again = PageClient(play.server.url)  # reopened: the rules and the state come first
        assert spin_until(ex, lambda: again.of_type("rules") and again.of_type("state"))
        assert again.received[0]["type"] == "rules"
        again.close()
        play.destroy_node()
