"""rps-report on a small generated bag; cut-short and foreign files."""

import csv
import json
import shutil
import subprocess
import sys

import numpy as np
import pytest
from rosbags.typesys import Stores, get_typestore
from rps_session.bag_writer import BagRecorder
from rps_session.report import make_report

from rps_interfaces import topics

STORE = get_typestore(Stores.ROS2_JAZZY)
String = STORE.types["std_msgs/msg/String"]
Float32 = STORE.types["std_msgs/msg/Float32"]
F32A = STORE.types["std_msgs/msg/Float32MultiArray"]
Layout = STORE.types["std_msgs/msg/MultiArrayLayout"]

# (t_go, robot, tutor, answer, right?) -- Table I: rock beats scissors, paper beats rock, ...
TRIALS = [(10.0, "rock", "scissors", "i_win", True), (20.0, "paper", "paper", "no_one_wins", True),
          (30.0, "scissors", "rock", "i_win", False), (40.0, "rock", "paper", "you_win", True)]  # fmt: skip


def write(bag, topic, t, msg):
    bag.write(topic, topics.message_type(topic), int(t * 1e9), STORE.serialize_cdr(msg, topics.message_type(topic)))


def make_bag(path):
    with BagRecorder(path) as bag:
        for t_go, robot, tutor, answer, right in TRIALS:
            write(bag, topics.ROBOT_MOVE, t_go, String(data=robot))
            write(bag, topics.TUTOR_MOVE, t_go + 0.4, String(data=tutor))
            write(bag, topics.ANSWER, t_go + 1.0, String(data=answer))
            for k in range(10):
                write(bag, topics.REWARD, t_go + 3.0 + 0.02 * k, Float32(data=0.1 if right else -0.1))
        for step in range(250):
            t = step * 0.2
            write(bag, topics.LEARNER_MODULATION, t, Float32(data=float(np.sin(t))))
            write(
                bag,
                topics.LEARNER_OUTPUT_ACTIVITY,
                t,
                F32A(layout=Layout(dim=[], data_offset=0), data=np.full(3, 0.1, np.float32)),
            )
            write(
                bag, topics.FACE, t, String(data="set all neu" + " " * 8000)
            )  # bulk: rosbags closes an MCAP chunk at 1 MB
            if step % 5 == 0:
                write(
                    bag,
                    topics.LEARNER_PATHWAYS,
                    t,
                    F32A(layout=Layout(dim=[], data_offset=0), data=np.linspace(0, 1, 27, dtype=np.float32)),
                )
    return path


def test_report_writes_every_file_with_the_right_trials(tmp_path):
    bag = make_bag(tmp_path / "bag")
    out = tmp_path / "report"
    summary = make_report(bag, out, quiet=True)
    for name in (
        "trials.csv",
        "summary.json",
        "fig4a_pathways.png",
        "fig4b_feedback.png",
        "fig5_activity.png",
        "report.html",
    ):
        assert (out / name).is_file() and (out / name).stat().st_size > 0, name
    rows = list(csv.DictReader(open(out / "trials.csv")))
    assert [r["robot_move"] for r in rows] == [t[1] for t in TRIALS]
    assert [r["correct"] for r in rows] == ["True", "True", "False", "True"]
    assert [float(r["delay"]) for r in rows] == pytest.approx([2.0] * 4)
    assert summary["trials"] == 4 and summary["errors"] == 1 and summary["complete"]
    assert json.loads((out / "summary.json").read_text())["errors"] == 1
    assert "4 trials" in (out / "report.html").read_text()


def test_cut_short_bag_is_read_as_far_as_it_goes(tmp_path):
    bag = make_bag(tmp_path / "bag")
    cut = tmp_path / "cut"
    cut.mkdir()
    (mcap,) = bag.glob("*.mcap")
    data = mcap.read_bytes()
    (cut / mcap.name).write_bytes(data[: len(data) * 2 // 3])  # SIGKILL: no metadata.yaml, no summary
    summary = make_report(cut, tmp_path / "r2", quiet=True)
    assert not summary["complete"] and any("did not end cleanly" in p for p in summary["problems"])
    assert 1 <= summary["trials"] <= 4
    assert "What was missing" in (tmp_path / "r2" / "report.html").read_text()


def test_foreign_file_gets_one_line_and_exit_2(tmp_path):
    junk = tmp_path / "notabag"
    junk.mkdir()
    (junk / "x.mcap").write_bytes(b"this is not mcap at all")
    for target in (junk, tmp_path / "missing"):
        proc = subprocess.run([sys.executable, "-m", "rps_session.report", str(target), "--out", str(tmp_path / "o")],
                              capture_output=True, text=True, timeout=60)  # fmt: skip
        errors = [line for line in proc.stderr.splitlines() if line.startswith("rps-report:")]
        assert proc.returncode == 2 and len(errors) == 1 and "Traceback" not in proc.stderr, proc.stderr
    shutil.rmtree(tmp_path / "o", ignore_errors=True)
