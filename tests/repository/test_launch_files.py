"""The launch files start what session.sh starts: the same executables, packages and parameter files.

This venv has no ``ros2 launch``, so the launch files are read, not run: their node tables and
recorded camera stream against session.sh's ``start`` lines, node lists and ``config`` map.
"""

import ast
import re
from pathlib import Path

import pytest

from rps_common import topics

ROOT = Path(__file__).resolve().parents[2]
LAUNCH = ROOT / "src" / "rps_session" / "launch"
SCRIPT = (ROOT / "ros2_ws" / "session.sh").read_text()


def launch_constants(name: str) -> dict:
    """The module-level constants (NODES, SKIP_STREAM) of a launch file."""
    tree = ast.parse((LAUNCH / name).read_text())
    return {n.targets[0].id: ast.literal_eval(n.value) for n in tree.body
            if isinstance(n, ast.Assign) and n.targets[0].id.isupper()}  # fmt: skip


def script_nodes(live: bool) -> list[str]:
    """The nodes session.sh starts by default, or with --live."""
    pattern = r'--live\) live=1; nodes="([a-z_,]+)"' if live else r'^minutes=20 .* nodes="([a-z_,]+)"'
    return re.search(pattern, SCRIPT, re.M).group(1).split(",")


def script_config_package(node: str) -> str:
    """The package whose config/ holds the node's parameter file, by session.sh's ``config``."""
    body = SCRIPT[SCRIPT.index("config() {"):SCRIPT.index("params() {")]
    for names, pkg in re.findall(r"([a-z_|]+)\) pkg=([a-z_]+) ;;", body):
        if node in names.split("|"):
            return pkg
    raise AssertionError(f"session.sh's config() does not place {node}")


@pytest.mark.parametrize("launch,live", [("session.launch.py", False), ("live.launch.py", True)])
def test_a_launch_file_starts_the_scripts_nodes_with_their_parameter_files(launch, live):
    consts = launch_constants(launch)
    assert [name for name, _, _ in consts["NODES"]] == script_nodes(live)
    for name, pkg, exe in consts["NODES"]:
        assert re.search(rf"start {name} {pkg} {exe}\b", SCRIPT), f"session.sh does not start {name} as {pkg} {exe}"
        assert script_config_package(name) == pkg
        config = ROOT / "src" / pkg / "config" / f"{name}.yaml"
        assert config.is_file() or name in ("speech", "play"), f"{config} missing"
    expected = topics.CAMERA_LEFT if live else topics.CAMERA_LEFT_COMPRESSED
    assert consts["SKIP_STREAM"] == expected
    prefix = re.escape('[ -n "$live" ] && ') if live else "^"
    assert re.search(prefix + "skip_stream=" + re.escape(expected) + "$", SCRIPT, re.M)


def test_the_session_launch_holds_the_clock_behind_the_start_barrier_as_the_script_does():
    text = (LAUNCH / "session.launch.py").read_text()
    assert '"hold": True' in text and "barrier=True" in text
    assert re.search(r"start sim_clock rps_tutor_sim sim_clock .*-p hold:=true", SCRIPT)
    assert "-p clock_barrier:=$barrier" in SCRIPT
    assert '[ -z "$live" ] && [ -z "$from_bag" ] && barrier=true' in SCRIPT


def test_the_launch_files_and_the_parameter_files_are_installed():
    setup = (ROOT / "src" / "rps_session" / "setup.py").read_text()
    assert '"share/" + package_name + "/launch", glob("launch/*.launch.py")' in setup
    for pkg in ("rps_perception", "rps_learner", "rps_motion", "rps_tutor_sim"):
        setup = (ROOT / "src" / pkg / "setup.py").read_text()
        assert '"share/" + package_name + "/config", glob("config/*.yaml")' in setup
