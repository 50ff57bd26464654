#!/usr/bin/env bash
# Create .venv/ from the pinned requirements and install the workspace packages (editable).
# Idempotent: does nothing when the venv already matches requirements.txt / constraints.txt.
# constraints.txt pins every transitive dependency (pip freeze of a working venv).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
py="${PYTHON:-python3}"
# a changed package.xml (a dependency) builds the colcon workspace again too
stamp=".venv/.rps-setup-$(cat requirements.txt constraints.txt src/*/setup.py src/*/package.xml | sha256sum | cut -c1-16)"
if [ -f "$stamp" ]; then
    exit 0
fi
echo "[setup] creating .venv and installing pinned requirements" >&2
[ -x .venv/bin/python ] || "$py" -m venv .venv
.venv/bin/python -m pip install --quiet --upgrade pip
.venv/bin/python -m pip install --quiet -r requirements.txt -c constraints.txt
for pkg in src/*/; do  # setuptools' editable-install notices go to the log, errors stop here
    .venv/bin/python -m pip install --quiet --no-deps -e "$pkg" >>.venv/setup.log 2>&1 \
        || { echo "[setup] pip install -e $pkg failed, see .venv/setup.log" >&2; exit 1; }
done
# the colcon workspace over src/ (ros2_ws/src -> ../src): executables in install/<pkg>/lib/<pkg>/
echo "[setup] colcon build --symlink-install in ros2_ws" >&2
(cd ros2_ws && AMENT_PREFIX_PATH="$root/.venv" PATH="$root/.venv/bin:$PATH" \
    ../.venv/bin/colcon --log-base log build --symlink-install >build.log 2>&1) \
    || { echo "[setup] colcon build failed, see ros2_ws/build.log" >&2; exit 1; }
# numba compiles the gesture classifier's and the learner's kernels on first use and caches them
# beside the sources: do it now (about a minute on a slow machine), not while a session starts
echo "[setup] compiling the numba kernels" >&2
AMENT_PREFIX_PATH="$root/.venv" .venv/bin/python -c '
from rps_perception.classifier import GestureClassifier
from rps_learner.network import RCHPNetwork
from rps_tutor_sim.hand_renderer import render_scene, scene_rng
classifier = GestureClassifier()  # and every kernel a frame can reach: frames of each kind
for i in range(24):
    classifier.classify(render_scene(("rock", "paper", "scissors", None)[i % 4], scene_rng(12345, i)).image)
RCHPNetwork(seed=0).advance(5)
' >>.venv/setup.log 2>&1 || { echo "[setup] compiling the kernels failed, see .venv/setup.log" >&2; exit 1; }
rm -f .venv/.rps-setup-*
touch "$stamp"
echo "[setup] done" >&2
