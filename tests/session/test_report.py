"""rps-report and the trial table on a small generated bag; cut-short and foreign files."""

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
from rps_session.trial_table import TRIAL_COLUMNS

from rps_common import topics

STORE = get_typestore(Stores.ROS2_JAZZY)
String = STORE.types["std_msgs/msg/String"]
Float32 = STORE.types["std_msgs/msg/Float32"]
F32A = STORE.types["std_msgs/msg/Float32MultiArray"]
Layout = STORE.types["std_msgs/msg/MultiArrayLayout"]

# (t_go, robot, shown, perceived, answer, right for shown?, touch delay s) -- Table I: rock beats
# scissors, paper beats rock, ...  Trial 1's paper is read as rock: "no one wins" is right for
# what the robot saw, wrong for what was shown.  Trial 2's touch comes 7 s after its answer,
# after trial 3's "go": it is still trial 2's.
TRIALS = [(10.0, "rock", "scissors", "scissors", "i_win", True, 2.0),
          (20.0, "rock", "paper", "rock", "no_one_wins", False, 2.0),
          (30.0, "scissors", "rock", "rock", "i_win", False, 7.0),
          (40.0, "rock", "paper", "paper", "you_win", True, 2.0)]  # fmt: skip


def write(bag, topic, t, msg):
    bag.write(topic, topics.message_type(topic), int(t * 1e9), STORE.serialize_cdr(msg, topics.message_type(topic)))


def make_bag(path, shown=True, compression="zstd"):
    with BagRecorder(path, compression=compression) as bag:
        samples = []
        for t_go, robot, tutor, perceived, answer, right, delay in TRIALS:
            if shown:
                write(bag, topics.TUTOR_SIM_SHOWN_MOVE, t_go - 0.01, String(data=tutor))
            write(bag, topics.ROBOT_MOVE, t_go, String(data=robot))
            write(bag, topics.TUTOR_MOVE, t_go + 0.4, String(data=perceived))
            write(bag, topics.ANSWER, t_go + 1.0, String(data=answer))
            samples += [(t_go + 1.0 + delay + 0.02 * k, 0.1 if right else -0.1) for k in range(10)]
        for t, r in sorted(samples):
            write(bag, topics.REWARD, t, Float32(data=r))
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
    for name in ("trials.csv", "touches.csv", "summary.json", "fig4a_pathways.png", "fig4b_feedback.png",
                 "fig5_closeup.png", "fig5_average.png", "report.html"):  # fmt: skip
        assert (out / name).is_file() and (out / name).stat().st_size > 0, name
    rows = list(csv.DictReader(open(out / "trials.csv")))
    assert tuple(rows[0]) == TRIAL_COLUMNS
    assert [r["robot_move"] for r in rows] == [t[1] for t in TRIALS]
    assert [r["shown_move"] for r in rows] == [t[2] for t in TRIALS]
    assert [r["correct"] for r in rows] == ["True", "False", "False", "True"]
    assert [r["correct_for_perceived"] for r in rows] == ["True", "True", "False", "True"]
    assert [float(r["feedback_delay_s"]) for r in rows] == pytest.approx([t[6] for t in TRIALS])
    assert [float(r["feedback"]) for r in rows] == pytest.approx([1.0, -1.0, -1.0, 1.0])
    assert [r["touches"] for r in rows] == ["1"] * 4
    assert summary["trials"] == 4 and summary["errors"] == 2 and summary["errors_for_perceived"] == 1
    assert summary["verdict_changed_by_perception"] == [1] and summary["perception_accuracy"] == 0.75
    assert summary["complete"] and summary["bag_bytes"] > 0
    assert json.loads((out / "summary.json").read_text()) == summary
    page = (out / "report.html").read_text()
    assert "4 trials" in page and "None" not in page and "changed the verdict in trials 1." in page
    assert "Key to the columns" in page and page.count("<figcaption>") == 4


def test_summary_cli_and_report_write_the_same_summary(tmp_path):
    bag = make_bag(tmp_path / "bag")
    summary = make_report(bag, tmp_path / "report", quiet=True, minutes=0.75)
    proc = subprocess.run([sys.executable, "-m", "rps_session.summary", str(bag), "--minutes", "0.75",
                           "--out", str(tmp_path / "s.json"), "--trials", str(tmp_path / "t.csv")],
                          capture_output=True, text=True, timeout=60)  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    assert json.loads((tmp_path / "s.json").read_text()) == summary
    assert (tmp_path / "t.csv").read_text() == (tmp_path / "report" / "trials.csv").read_text()
    assert summary["trials"] == 4 and summary["answers_last_5min"] == 4


def test_a_person_s_session_has_no_ground_truth(tmp_path):
    summary = make_report(make_bag(tmp_path / "bag", shown=False), tmp_path / "report", quiet=True)
    assert summary["ground_truth"] == "unknown" and summary["perception_accuracy"] == "unknown"
    assert summary["errors"] == summary["errors_for_perceived"] == 1
    rows = list(csv.DictReader(open(tmp_path / "report" / "trials.csv")))
    assert [r["shown_move"] for r in rows] == [""] * 4
    assert "a person played" in (tmp_path / "report" / "report.html").read_text()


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
