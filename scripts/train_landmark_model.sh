#!/usr/bin/env bash
# Re-make the landmark front end's shipped model (models/landmark_elm.npz) and its training hands
# (models/landmark_training.npz, what `rps-train-elm --front-end landmarks --beside-shipped` adds):
# 2000 kinematic hands of each class (seed 0) and the hand landmarks of 2000 rendered frames
# (seed 7); 20 % of the rendered frames held out for the printed accuracy, then refit on all.
# No photograph is used.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$root/scripts/setup.sh"
data="${1:-$(mktemp -d)}"
models="$root/src/rps_perception/rps_perception/models"
[ -d "$data/rock" ] || "$root/.venv/bin/rps-render-hands" --out "$data" --n 2000 --seed 7
"$root/.venv/bin/rps-train-elm" --front-end landmarks --data "$data" --synthetic 2000 --seed 0 \
    --out "$models/landmark_elm.npz" --save-training-set "$models/landmark_training.npz" --quiet
