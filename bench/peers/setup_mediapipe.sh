#!/usr/bin/env bash
# The MediaPipe Hands peer of bench/gesture_speed.py lives in its own venv: mediapipe 0.10.21
# (the last release with the legacy mediapipe.solutions API, models shipped in the wheel, runs
# offline) needs numpy < 2; the project pins numpy 2.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
[ -x "$here/.venv-mediapipe/bin/python" ] || python3 -m venv "$here/.venv-mediapipe"
"$here/.venv-mediapipe/bin/pip" install --quiet numpy==1.26.4 mediapipe==0.10.21 opencv-python-headless==4.10.0.84
