"""ros2_ws/session.sh for one simulated minute: nodes up, loop running, bag and summary written."""

import json
import os
import subprocess
from pathlib import Path

import yaml

from rps_interfaces import topics

ROOT = Path(__file__).resolve().parents[1]


def test_session_script_runs_a_short_session_and_records_it(tmp_path):
    out = tmp_path / "session"
    env = {k: v for k, v in os.environ.items() if k != "ROS_AUTOMATIC_DISCOVERY_RANGE"}
    proc = subprocess.run(
        ["bash", str(ROOT / "ros2_ws" / "session.sh"), "--minutes", "1", "--seed", "4", "--out", str(out)],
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
    assert summary["trials"] >= 4 and summary["answered"] >= 1
    # no node is left behind
    left = subprocess.run(["pgrep", "-f", str(out)], capture_output=True, text=True)
    assert left.stdout.strip() == ""


def test_colcon_workspace_puts_every_executable_where_ros2_run_finds_it():
    install = ROOT / "ros2_ws" / "install"
    for pkg, exe in [("rps_learner", "learner"), ("rps_perception", "gesture"), ("rps_perception", "skin_reader"),
                     ("rps_motion", "game_driver"), ("rps_tutor_sim", "tutor"), ("rps_tutor_sim", "sim_clock"),
                     ("rps_session", "record"), ("rps_tutor_sim", "experiment")]:  # fmt: skip
        path = install / pkg / "lib" / pkg / exe
        assert path.is_file() and os.access(path, os.X_OK), f"{path} missing (colcon build in ros2_ws)"
        assert (install / pkg / "share" / pkg / "package.xml").is_file()
