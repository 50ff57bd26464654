#!/usr/bin/env bash
# The skin front end's model that has seen your own hand (the landmark front end, the default for
# a camera, needs no script: rps-train-elm --front-end landmarks --data DIR --beside-shipped
# --out my_model.npz takes seconds).  The shipped skin model's training frames (40000
# rendered frames of seed 1 with their hand masks) beside the frames in DIR, an image folder
# DIR/<class>/ (rps-collect-gestures writes one; photos sorted by hand into DIR/rock/ ... do too).
#
#   bash scripts/train_with_my_photos.sh DIR [MODEL] [WEIGHT]
#
# MODEL (default my_gesture_elm.npz) is what the gesture node takes as model_path; WEIGHT (default
# 1) is how much each of your frames counts against a rendered one (rps-train-elm --weights): the
# trainer prints each folder's own held-out accuracy, which is the figure to choose it by.
# The rendered frames (about 9 minutes to render on 2 cores) and their extracted features (a 550
# MB cache, about 2.5 minutes to make) are kept in $RPS_WORK (default ~/.cache/rps) and reused,
# so a later run with more frames of your own extracts only those and fits (a few minutes).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
if [ $# -lt 1 ] || [ ! -d "$1" ]; then
    echo "usage: bash scripts/train_with_my_photos.sh DIR [MODEL] [WEIGHT]  (DIR: an image folder DIR/<class>/)" >&2
    exit 2
fi
mine="$1"
model="${2:-my_gesture_elm.npz}"
weight="${3:-1}"
work="${RPS_WORK:-$HOME/.cache/rps}"
bash "$root/scripts/setup.sh"
mkdir -p "$work"
rendered="$work/rendered-seed1-40000"
if [ ! -f "$rendered/.complete" ]; then  # the shipped model's frames (scripts/train_default_model.sh)
    "$root/.venv/bin/rps-render-hands" --out "$rendered" --n 40000 --seed 1 --masks
    touch "$rendered/.complete"
fi
"$root/.venv/bin/rps-train-elm" --data "$rendered" --data "$mine" --weights "1,$weight" --out "$model" \
    --seed 0 --refit-all --cache "$work/features.npz"
echo "model: $model   (ros2 run rps_perception gesture --ros-args -p front_end:=skin -p model_path:=$(realpath "$model"))"
echo "on photos it was not trained on: .venv/bin/rps-eval-gestures --front-end skin --data HELD_OUT --model $model --against shipped"
