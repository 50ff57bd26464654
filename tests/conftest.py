"""Test-wide environment: find the ROS message packages of the venv, keep DDS traffic local."""

import os
import sys
from pathlib import Path

_share = Path(sys.prefix) / "share" / "ament_index"
if _share.is_dir():  # ROS from the ros-jazzy-* wheels: the venv is an ament prefix
    paths = [p for p in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep) if p]
    if sys.prefix not in paths:
        os.environ["AMENT_PREFIX_PATH"] = os.pathsep.join([sys.prefix, *paths])
# tests never talk to other machines or sessions; each test's nodes share one context
os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "OFF")
# the benchmarks' research code (bench/looks: what the skin front end's looks add and what
# limits them) is tested too, though no package ships it
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "bench"))
