"""ros2_ws/session.sh for one simulated minute: nodes up, loop running, bag and summary written."""

import csv
import json
import os
import signal
import subprocess
import time
from pathlib import Path

import pytest
import yaml

from rps_common import topics

ROOT = Path(__file__).resolve().parents[2]


def _log_tails(out: Path, lines: int = 8) -> dict[str, str]:
    """The last lines of every node log of a session (what a failed assertion should show)."""
    logs = sorted((out / "logs").glob("*.log"))
    return {p.name: "\n".join(p.read_text(errors="replace").splitlines()[-lines:]) for p in logs}


def test_session_script_runs_a_short_session_and_records_it(tmp_path):
    out = tmp_path / "session"
    env = {k: v for k, v in os.environ.items() if k != "ROS_AUTOMATIC_DISCOVERY_RANGE"}
    proc = subprocess.run(
        ["bash", str(ROOT / "ros2_ws" / "session.sh"), "--minutes", "2", "--seed", "4", "--out", str(out)],
        capture_output=True, text=True, timeout=240, env=env,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    assert "all nodes up" in proc.stdout and "session over" in proc.stdout
    meta = yaml.safe_load((out / "bag" / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert meta["version"] == 9 and meta["storage_identifier"] == "mcap"
    recorded = {t["topic_metadata"]["name"]: t["message_count"] for t in meta["topics_with_message_count"]}
    for topic in (topics.CAMERA_LEFT, topics.SPEECH, topics.JOINT_STATES, topics.ROBOT_MOVE, topics.LEARNER_PATHWAYS):
        assert recorded.get(topic, 0) > 0, f"{topic} not recorded: {recorded}"
    assert (out / "report" / "report.html").is_file() and (out / "report" / "fig4a_pathways.png").is_file()
    assert (out / "learner_state.npz").is_file()  # the learner checkpointed on shutdown
    # command-line values win over the params files (--seed reaches the nodes)
    assert "seed 4, checkpoints to" in (out / "logs" / "learner.log").read_text()
    summary = json.loads((out / "summary.json").read_text())
    # 2 simulated minutes hold 8-12 trials; on a loaded 2-core machine at 10x the game driver has
    # started its first one up to 40 s late (a CI run of 1 minute once had 3 trials)
    assert summary["trials"] >= 4 and summary["answered"] >= 1, (summary, _log_tails(out))
    # the simulated tutor's ground truth is recorded and the answers are judged against it; the
    # bag's chunks are zstd and its camera is the raw stream only
    assert recorded.get(topics.TUTOR_SIM_SHOWN_MOVE, 0) >= summary["answered"]
    assert recorded.get(topics.TUTOR_SIM_JUDGEMENT, 0) >= 1
    assert topics.CAMERA_LEFT_COMPRESSED not in recorded
    assert meta["ros_distro"] == "jazzy" and meta["custom_data"]["mcap_chunk_compression"] == "zstd"
    assert summary["ground_truth"] == "simulated tutor" and isinstance(summary["perception_accuracy"], float)
    changed = summary["verdict_changed_by_perception"]
    assert abs(summary["errors"] - summary["errors_for_perceived"]) <= len(changed)
    assert f"{summary['errors']} errors against the moves shown" in proc.stdout
    # p_missing = p_wrong = 0: a touch on every answer but the last ones (their touch can come
    # after the end), of the sign of its verdict
    rows = list(csv.DictReader(open(out / "report" / "trials.csv")))
    answered = [r for r in rows if r["correct"]]
    assert summary["answered_with_touch"] >= len(answered) - 2, (summary, rows)
    for r in answered:
        if r["touches"] == "1":
            assert (float(r["feedback"]) > 0) == (r["correct"] == "True"), r
    # no node is left behind
    left = subprocess.run(["pgrep", "-f", str(out)], capture_output=True, text=True)
    assert left.stdout.strip() == ""
    _assert_nothing_stamped_before_the_first_tick(out / "bag")

    # the recording re-taught to a fresh learner with other values (session.sh --from-bag)
    params = tmp_path / "other_learner.yaml"
    params.write_text("learner:\n  ros__parameters:\n    seed: 11\n    gamma: 0.6\n")
    again = tmp_path / "again"
    proc = subprocess.run(
        ["bash", str(ROOT / "ros2_ws" / "session.sh"), "--from-bag", str(out / "bag"), "--learner-params", str(params),
         "--out", str(again)], capture_output=True, text=True, timeout=240, env=env,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    assert "seed 11, checkpoints to" in (again / "logs" / "learner.log").read_text()
    redo = yaml.safe_load((again / "bag" / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    recorded_again = {t["topic_metadata"]["name"]: t["message_count"] for t in redo["topics_with_message_count"]}
    for topic in (topics.ROBOT_MOVE, topics.TUTOR_MOVE):  # the game as it was played
        assert recorded_again.get(topic) == recorded.get(topic), (topic, recorded_again, recorded, _log_tails(again))
    resummary = json.loads((again / "summary.json").read_text())
    assert resummary["trials"] == summary["trials"] and resummary["answered"] >= 1, (resummary, summary)
    assert recorded_again.get(topics.LEARNER_PATHWAYS, 0) > 0  # the new learner's own state


def _assert_nothing_stamped_before_the_first_tick(bag: Path) -> None:
    """The start barrier: the clock ran only once every node, the recorder included, had seen it."""
    from rps_session.bag_reader import read_bag

    wanted = [topics.CLOCK, topics.ROBOT_MOVE, topics.SPEECH, topics.JOINT_STATES, topics.LEARNER_PATHWAYS,
              topics.SKIN_LEFT_FOREARM, topics.DIAGNOSTICS]  # fmt: skip
    contents = read_bag(bag, wanted)
    first_tick = min(t for t, _ in contents.messages[topics.CLOCK])
    stamps = [t for topic in wanted for t, _ in contents.messages[topic]]
    assert first_tick > 0 and min(stamps) >= first_tick, (first_tick, min(stamps))
    held = [t for topic in wanted if topic != topics.CLOCK for t, _ in contents.messages[topic] if t == first_tick]
    assert len(held) < 10, held  # not a pile of messages at one instant


def test_colcon_workspace_puts_every_executable_where_ros2_run_finds_it():
    install = ROOT / "ros2_ws" / "install"
    for pkg, exe in [("rps_learner", "learner"), ("rps_perception", "gesture"), ("rps_perception", "skin_reader"),
                     ("rps_motion", "game_driver"), ("rps_tutor_sim", "tutor"), ("rps_tutor_sim", "sim_clock"),
                     ("rps_session", "record"), ("rps_experiments", "experiment")]:  # fmt: skip
        path = install / pkg / "lib" / pkg / exe
        assert path.is_file() and os.access(path, os.X_OK), f"{path} missing (colcon build in ros2_ws)"
        assert (install / pkg / "share" / pkg / "package.xml").is_file()


def test_two_sessions_at_once_do_not_see_each_other_and_faults_reach_the_graph(tmp_path):
    """Two session.sh runs side by side, one with lossy links, the other with the td rule: each bag
    holds exactly what its own nodes said, and the lossy session's learner got fewer stimuli than
    its tutor showed."""
    from rps_session.bag_reader import read_bag

    env = {k: v for k, v in os.environ.items() if k not in ("ROS_AUTOMATIC_DISCOVERY_RANGE", "ROS_DOMAIN_ID")}
    runs = {"plain": ["--rule", "td"],
            "lossy": ["--fault", "/rps/tutor_move=0.7", "--fault", "/rps/reward=0.1,0.2,0.1"]}  # fmt: skip
    procs = {
        name: subprocess.Popen(["bash", str(ROOT / "ros2_ws" / "session.sh"), "--minutes", "1", "--speedup", "3",
                                "--seed", str(i + 7), "--out", str(tmp_path / name), *extra],
                               stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env)  # fmt: skip
        for i, (name, extra) in enumerate(runs.items())
    }
    outputs = {name: p.communicate(timeout=300)[0] for name, p in procs.items()}
    for name, p in procs.items():
        assert p.returncode == 0, outputs[name][-3000:]
    domains = {name: out.split("ROS_DOMAIN_ID=")[1].split(",")[0] for name, out in outputs.items()}
    assert domains["plain"] != domains["lossy"]
    for name in runs:
        out = tmp_path / name
        bag = read_bag(out / "bag", [topics.ANSWER, topics.ROBOT_MOVE, topics.TUTOR_MOVE])
        learner_log = (out / "logs" / "learner.log").read_text()
        driver_log = (out / "logs" / "game_driver.log").read_text()
        assert len(bag.values(topics.ANSWER)) == learner_log.count(", answer ")
        assert len(bag.values(topics.ROBOT_MOVE)) == driver_log.count(": robot plays ")
        gesture_log = (out / "logs" / "gesture.log").read_text()
        shown = gesture_log.count("tutor shows ")
        if name == "plain":
            assert len(bag.values(topics.TUTOR_MOVE)) == shown
            assert "rule td, seed 7" in learner_log and len(bag.values(topics.ANSWER)) >= 3
        else:  # the bag records what the subscribers got: the relay's output, about 30 %
            assert shown >= 4 and len(bag.values(topics.TUTOR_MOVE)) < shown
            assert "drop_rate': 0.1" in (out / "logs" / "fault_relay_1.log").read_text()
        for log in (out / "logs").glob("*.log"):  # every node stopped cleanly on SIGTERM
            assert "Traceback" not in log.read_text(), f"{log.name}:\n{log.read_text()[-1500:]}"
        _assert_nothing_stamped_before_the_first_tick(out / "bag")  # under the other session's load


@pytest.mark.parametrize("args,says", [
    (["--compression", "gzip"], "--compression gzip: expected"), (["--record-camera", "some"], "--record-camera some"),
    (["--minutes", "abc"], "--minutes 'abc': not a number"), (["--minutes", "nan"], "--minutes nan: must be in"),
    (["--speedup", "0"], "--speedup 0: must be in"), (["--speedup", "1e9"], "--speedup 1e9: must be in"),
    (["--seed", "-1"], "--seed -1: must be in"), (["--seed", "1.5"], "--seed '1.5': not an integer"),
    (["--p-missing", "2"], "--p-missing 2: must be in"), (["--delay-max", "x"], "--delay-max 'x': not a number"),
    (["--fault", "/rps/reward=abc"], "DROP 'abc': not a number"), (["--minutes"], "--minutes needs a value"),
    (["--minutes", "99999"], "-minute session needs about 1499985 MB"),  # more than this disk has
    (["--rule", "sarsa"], "--rule sarsa: expected rchp, hebbian, eh or td"),
])  # fmt: skip
def test_a_bad_option_is_refused_in_one_line_before_anything_starts(tmp_path, args, says):
    proc = subprocess.run(["bash", str(ROOT / "ros2_ws" / "session.sh"), "--out", str(tmp_path / "s"), *args],
                          capture_output=True, text=True, timeout=30)  # fmt: skip
    lines = proc.stderr.strip().splitlines()
    assert proc.returncode == 2 and len(lines) == 1 and says in lines[0], proc.stderr
    assert "Traceback" not in proc.stderr and not (tmp_path / "s").exists()


def test_a_domain_that_already_holds_a_graph_is_refused_unless_joined(tmp_path, monkeypatch):
    """An exported ROS_DOMAIN_ID with nodes on it: another session's, or anything else's."""
    from rosutil import ros_context

    domain = str(150 + os.getpid() % 50)
    monkeypatch.setenv("ROS_DOMAIN_ID", domain)
    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    with ros_context() as (ctx, ex):
        from rclpy.node import Node

        other = Node("someone_elses_node", context=ctx)
        ex.add_node(other)
        proc = subprocess.Popen(["bash", str(ROOT / "ros2_ws" / "session.sh"), "--out", str(tmp_path / "s")],
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)  # fmt: skip
        while proc.poll() is None:  # the node answers discovery while the script looks
            ex.spin_once(timeout_sec=0.05)
        other.destroy_node()
    err = proc.stderr.read()
    lines = err.strip().splitlines()
    assert proc.returncode == 2 and len(lines) == 1, err
    assert f"ROS_DOMAIN_ID={domain} already has nodes: /someone_elses_node" in lines[0] and "--join" in lines[0]
    assert not (tmp_path / "s").exists()


def test_a_session_folder_is_never_reused_and_its_logs_stay_as_they_were(tmp_path):
    logs = tmp_path / "s" / "logs"
    logs.mkdir(parents=True)
    (logs / "learner.log").write_text("the earlier session")
    proc = subprocess.run(["bash", str(ROOT / "ros2_ws" / "session.sh"), "--out", str(tmp_path / "s")],
                          capture_output=True, text=True, timeout=30)  # fmt: skip
    assert proc.returncode == 2 and "already holds a session" in proc.stderr
    assert (logs / "learner.log").read_text() == "the earlier session"


def test_a_bad_parameter_value_stops_the_session_at_once_naming_it(tmp_path):
    """A value the script does not check itself (a parameter file's) is refused by its node."""
    env = {k: v for k, v in os.environ.items() if k != "ROS_AUTOMATIC_DISCOVERY_RANGE"}
    params = tmp_path / "bad_learner.yaml"
    params.write_text("learner:\n  ros__parameters:\n    tau_c: -1.0\n")
    script = str(ROOT / "ros2_ws" / "session.sh")
    cmd = ["bash", script, "--minutes", "1", "--learner-params", str(params), "--out", str(tmp_path / "s")]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=120, env=env)
    assert proc.returncode == 1
    assert "node learner stopped early" in proc.stderr and "'tau_c'" in proc.stderr and "3600.0]" in proc.stderr
    left = subprocess.run(["pgrep", "-f", str(tmp_path)], capture_output=True, text=True)
    assert left.stdout.strip() == "", "nodes left running"


@pytest.mark.parametrize("sig,ready", [(signal.SIGTERM, True), (signal.SIGHUP, True), (signal.SIGTERM, False),
                                       (signal.SIGINT, False)])  # fmt: skip
def test_a_signal_to_the_script_alone_stops_every_process_of_the_session(tmp_path, sig, ready):
    """As timeout, CI or a process manager stops it: to session.sh only, not its process group;
    once the session runs (it ends as its end does, summary written) or while the nodes start."""
    out = tmp_path / "s"
    env = {k: v for k, v in os.environ.items() if k != "ROS_AUTOMATIC_DISCOVERY_RANGE"}
    proc = subprocess.Popen(["bash", str(ROOT / "ros2_ws" / "session.sh"), "--minutes", "5", "--out", str(out)],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env)  # fmt: skip
    try:
        deadline = time.monotonic() + 240
        started = (out / "ready") if ready else (out / "logs" / "record.log")  # the monitor starts right after
        while time.monotonic() < deadline and proc.poll() is None and not started.exists():
            time.sleep(0.1)
        assert proc.poll() is None, proc.communicate(timeout=30)[0][-2000:]
        time.sleep(2.0 if ready else 0.5)
        proc.send_signal(sig)
        output, _ = proc.communicate(timeout=90)
    finally:
        if proc.poll() is None:
            proc.kill()
    if ready:  # ended as its end does, for the minutes that ran, then 128 + the signal
        assert proc.returncode == 128 + sig and (out / "summary.json").is_file(), output[-2000:]
        ended = float(output.split("interrupted at t = ")[1].split(" s")[0])
        summary = json.loads((out / "summary.json").read_text())
        assert 0 < ended < 5 * 60 and summary["minutes"] == pytest.approx(ended / 60, abs=0.001), (ended, summary)
    else:
        assert proc.returncode == 128 + sig and not (out / "ready").exists(), (proc.returncode, output[-2000:])
    left = subprocess.run(["pgrep", "-f", str(out)], capture_output=True, text=True)
    assert left.stdout.strip() == "", f"left running: {left.stdout}"
    assert not (out / "ready").exists()


def test_a_failed_replay_ends_the_session_with_nothing_left_running(tmp_path):
    """--from-bag with a bag whose data is gone: the replay fails, the script says so, exits 1, and
    every process of the session (the monitor included) is stopped."""
    bag = tmp_path / "old" / "bag"
    bag.mkdir(parents=True)
    (bag / "metadata.yaml").write_text("rosbag2_bagfile_information:\n  version: 9\n")
    (bag / "bag.mcap").write_bytes(b"\x89MCAP0\r\n" + bytes(100))
    env = {k: v for k, v in os.environ.items() if k not in ("ROS_AUTOMATIC_DISCOVERY_RANGE", "ROS_DOMAIN_ID")}
    script = str(ROOT / "ros2_ws" / "session.sh")
    early = subprocess.run(["bash", script, "--from-bag", str(bag), "--out", str(tmp_path / "never")],
                           capture_output=True, text=True, timeout=60, env=env)  # fmt: skip
    assert early.returncode == 2 and "nothing in it can be read" in early.stderr  # its length unknown: refused
    assert not (tmp_path / "never").exists()
    (bag.parent / "summary.json").write_text('{"minutes": 1.0}')  # the length known, the replay starts
    out = tmp_path / "again"
    proc = subprocess.run(["bash", str(ROOT / "ros2_ws" / "session.sh"), "--from-bag", str(bag), "--out", str(out)],
                          capture_output=True, text=True, timeout=240, env=env)  # fmt: skip
    assert proc.returncode == 1 and "the replay failed" in proc.stderr, proc.stdout[-1500:] + proc.stderr[-1500:]
    left = subprocess.run(["pgrep", "-f", str(out)], capture_output=True, text=True)
    assert left.stdout.strip() == "", f"left running: {left.stdout}"
    assert not (out / "ready").exists() and not (out / "up").exists()


def test_in_lock_step_one_seed_gives_the_same_session_whatever_the_load(tmp_path):
    """Two --lockstep sessions of one seed side by side (each the other's load): the same trial
    table, and the same game messages and learner matrices at the same times."""
    from rps_session.bag_reader import read_raw

    env = {k: v for k, v in os.environ.items() if k not in ("ROS_AUTOMATIC_DISCOVERY_RANGE", "ROS_DOMAIN_ID")}
    procs = [subprocess.Popen(["bash", str(ROOT / "ros2_ws" / "session.sh"), "--minutes", "0.8", "--seed", "3",
                               "--lockstep", "--out", str(tmp_path / name)], stdout=subprocess.PIPE,
                              stderr=subprocess.STDOUT, text=True, env=env) for name in ("a", "b")]  # fmt: skip
    outputs = [p.communicate(timeout=400)[0] for p in procs]
    for p, printed in zip(procs, outputs, strict=True):
        assert p.returncode == 0, printed[-3000:]
    tables = [(tmp_path / n / "report" / "trials.csv").read_text() for n in ("a", "b")]
    assert tables[0] == tables[1] and len(tables[0].splitlines()) >= 3, tables
    game = (topics.ROBOT_MOVE, topics.TUTOR_MOVE, topics.ANSWER, topics.REWARD, topics.SPEECH,
            topics.LEARNER_PATHWAYS)  # fmt: skip
    bags = [read_raw(tmp_path / n / "bag")[0] for n in ("a", "b")]
    seen = [sorted((m.topic, round(m.t, 3), m.data) for m in bag if m.topic in game) for bag in bags]
    assert seen[0] == seen[1]
    assert sum(topic == topics.LEARNER_PATHWAYS for topic, _t, _data in seen[0]) >= 10
