"""Crash safety of learning, with real processes: SIGKILL during saves never leaves a damaged
checkpoint, and a learner node killed mid-session resumes with exactly the state of its last
acknowledged checkpoint and goes on playing."""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from rosutil import ros_context
from rps_learner.network import RCHPNetwork
from rps_learner.params import LearnerParams

from rps_common import topics

ACK = re.compile(r"checkpoint after (\d+) feedback episodes: step (\d+), state ([0-9a-f]{16})")
RESUMED = re.compile(r"resumed from .* step (\d+), state ([0-9a-f]{16})")

SAVER = """
import sys
from rps_learner.network import RCHPNetwork
from rps_learner.params import LearnerParams
net = RCHPNetwork(LearnerParams(), seed=3)
net.set_input(2)
while True:
    net.advance(1)
    net.save(sys.argv[1], extra={"step": net.step_count})
    print(net.step_count, flush=True)
"""


def test_sigkill_during_saves_never_leaves_a_damaged_checkpoint(tmp_path):
    path = tmp_path / "state.npz"
    rng = np.random.default_rng(11)
    for _ in range(6):
        proc = subprocess.Popen([sys.executable, "-c", SAVER, str(path)], stdout=subprocess.PIPE, text=True)
        proc.stdout.readline()  # at least one save done
        time.sleep(float(rng.uniform(0.05, 0.4)))
        proc.send_signal(signal.SIGKILL)
        printed = proc.communicate()[0].split()
        net = RCHPNetwork.load(path)  # never raises: the file is the old or the new state, whole
        assert net.saved_extra["step"] == net.step_count
        assert net.step_count >= int(printed[-1]) if printed else True
    # a writer killed mid-write leaves its temporary file; the next successful write removes it
    assert len(list(tmp_path.iterdir())) <= 2
    RCHPNetwork.load(path).save(path)
    assert [p.name for p in tmp_path.iterdir()] == ["state.npz"]


class Driver:
    """The rest of the robot loop for one learner process: /clock at 10x, trials, touches."""

    def __init__(self, ctx, ex) -> None:
        from rclpy.node import Node
        from rosgraph_msgs.msg import Clock
        from std_msgs.msg import Float32, String

        self.String, self.Float32, self.Clock = String, Float32, Clock
        self.node = Node("crash_driver", context=ctx)
        qos = topics.qos_profile
        self.clock = self.node.create_publisher(Clock, topics.CLOCK, qos(topics.CLOCK))
        self.robot = self.node.create_publisher(String, topics.ROBOT_MOVE, qos(topics.ROBOT_MOVE))
        self.tutor = self.node.create_publisher(String, topics.TUTOR_MOVE, qos(topics.TUTOR_MOVE))
        self.reward = self.node.create_publisher(Float32, topics.REWARD, qos(topics.REWARD))
        self.answers: list[str] = []
        self.node.create_subscription(String, topics.ANSWER, lambda m: self.answers.append(m.data), qos(topics.ANSWER))
        self.steps_seen = 0  # /rps/learner/modulation messages: one per step the learner takes
        self.node.create_subscription(Float32, topics.LEARNER_MODULATION, self._on_step, qos(topics.LEARNER_MODULATION))
        self.ex = ex
        ex.add_node(self.node)
        self.t = 1.0
        self.rng = np.random.default_rng(5)

    def advance(self, seconds: float, step: float = 0.05) -> None:
        for _ in range(int(round(seconds / step))):
            self.t += step
            msg = self.Clock()
            msg.clock.sec, msg.clock.nanosec = topics.seconds_to_stamp(self.t)
            self.clock.publish(msg)
            self.ex.spin_once(timeout_sec=0.005)

    def _on_step(self, _msg) -> None:
        self.steps_seen += 1

    def wait_for_learner(self, timeout: float = 30.0) -> None:
        """Advance time until a (new) learner process steps on this clock and hears our moves.

        A process killed with SIGKILL stays in the DDS graph until its lease expires, so the
        matched-subscription count alone would not tell the new process from the dead one."""
        end = time.monotonic() + timeout
        seen = self.steps_seen
        while self.steps_seen < seen + 5:
            assert time.monotonic() < end, "the learner process never joined the graph"
            self.advance(0.05)
        self.advance(1.0)

    def trial(self) -> None:
        """Moves at "go", the learner's answer, a touch 2 s later, then quiet (the episode ends)."""
        words = ("rock", "paper", "scissors")
        self.robot.publish(self.String(data=words[self.rng.integers(3)]))
        self.advance(0.3)
        self.tutor.publish(self.String(data=words[self.rng.integers(3)]))
        self.advance(2.0)
        for _ in range(10):  # a 0.2 s touch at 50 Hz
            self.reward.publish(self.Float32(data=0.1 * (1 if self.rng.random() < 0.7 else -1)))
            self.advance(0.02, step=0.02)
        self.advance(3.5)


def start_learner(path: Path, log: Path, resume: bool, env: dict) -> subprocess.Popen:
    cmd = [sys.executable, "-m", "rps_learner.learner_node", "--ros-args", "-p", "use_sim_time:=true",
           "-p", f"checkpoint_path:={path}", "-p", "seed:=7", "-p", f"resume:={str(resume).lower()}"]  # fmt: skip
    return subprocess.Popen(cmd, env=env, stdout=log.open("w"), stderr=subprocess.STDOUT)


def wait_for(pattern: re.Pattern, log: Path, count: int, drive, timeout: float = 60.0) -> list[tuple]:
    end = time.monotonic() + timeout
    while len(found := pattern.findall(log.read_text())) < count:
        assert time.monotonic() < end, f"waited in vain for {pattern.pattern!r}:\n{log.read_text()[-2000:]}"
        drive()
    return found


def test_learner_killed_mid_session_resumes_from_its_last_checkpoint(tmp_path, monkeypatch):
    domain = str(60 + os.getpid() % 40)
    monkeypatch.setenv("ROS_DOMAIN_ID", domain)
    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    env = dict(os.environ)
    ckpt, log1, log2 = tmp_path / "learner.npz", tmp_path / "first.log", tmp_path / "second.log"
    with ros_context() as (ctx, ex):
        driver = Driver(ctx, ex)
        first = start_learner(ckpt, log1, resume=False, env=env)
        try:
            driver.wait_for_learner()
            acks = wait_for(ACK, log1, 3, driver.trial)
            first.send_signal(signal.SIGKILL)
            first.wait(timeout=10)
        finally:
            if first.poll() is None:
                first.kill()
        episodes, step, digest = (int(acks[-1][0]), int(acks[-1][1]), acks[-1][2])
        saved = RCHPNetwork.load(ckpt)
        assert saved.step_count >= step and saved.saved_extra["feedback_episodes"] >= episodes >= 3
        if saved.step_count == step:  # the usual case: the last file written is the last acknowledged
            assert saved.state_digest() == digest
        assert saved.w[saved.plastic].any(), "the touches before the kill changed no weight"

        answers_before = len(driver.answers)
        second = start_learner(ckpt, log2, resume=True, env=env)
        try:
            resumed = wait_for(RESUMED, log2, 1, lambda: driver.advance(0.05))
            assert (int(resumed[0][0]), resumed[0][1]) == (saved.step_count, saved.state_digest())
            driver.wait_for_learner()
            for _ in range(3):
                driver.trial()
            second.send_signal(signal.SIGINT)
            assert second.wait(timeout=20) == 0, log2.read_text()[-2000:]
        finally:
            if second.poll() is None:
                second.kill()
        assert len(driver.answers) - answers_before >= 2, "the resumed learner did not rejoin the loop"
        final = RCHPNetwork.load(ckpt)
        assert final.step_count > saved.step_count
        assert final.saved_extra["feedback_episodes"] > saved.saved_extra["feedback_episodes"]
        assert final.saved_extra["trial"] >= saved.saved_extra["trial"] + 3
        assert final.params == LearnerParams()


@pytest.mark.parametrize("content", [b"", b"PK\x03\x04 not really a zip", b"\x93NUMPY garbage"])
def test_resume_refuses_a_damaged_checkpoint_file(tmp_path, content):
    path = tmp_path / "learner.npz"
    path.write_bytes(content)
    proc = subprocess.run([sys.executable, "-m", "rps_learner.learner_node", "--ros-args", "-p",
                           f"checkpoint_path:={path}", "-p", "resume:=true"],
                          capture_output=True, text=True, timeout=60)  # fmt: skip
    assert proc.returncode == 2
    assert "checkpoint_path" in proc.stderr and "refusing to resume" in proc.stderr
    assert path.read_bytes() == content, "the damaged file was overwritten"
