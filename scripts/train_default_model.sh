#!/usr/bin/env bash
# Re-make the gesture model shipped in rps_perception (models/gesture_elm.npz):
# 40000 rendered frames (seed 1) with their hand masks (regions labelled by overlap),
# 20 % held out for the printed accuracy, then refit on all.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$root/scripts/setup.sh"
data="${1:-$(mktemp -d)}"
"$root/.venv/bin/rps-render-hands" --out "$data" --n 40000 --seed 1 --masks
"$root/.venv/bin/rps-train-elm" --data "$data" --out "$root/src/rps_perception/rps_perception/models/gesture_elm.npz" \
    --seed 0 --refit-all
