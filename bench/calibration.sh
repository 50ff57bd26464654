#!/usr/bin/env bash
# How docs/calibration.md was made (about 45 min on 2 cores; every step seeded):
#   1. the random search over the open values (tuning seeds 1000, 1001; 30-min runs);
#   2. one-at-a-time sensitivity around the chosen defaults (10 x 1 h, seeds 1000-1009);
#   3. the reported results and the two controls of the principle (10 x 1 h, unseen seeds 100-109).
# Usage: bash bench/calibration.sh [OUT_DIR]   (default runs/calibration)
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
out=${1:-runs/calibration}
bin=.venv/bin
"$bin/rps-calibrate" --sampler random --configs 500 --minutes 30 --late-window 600 --seeds 1000 1001 --sampler-seed 1 \
    --out "$out/search"
s() { "$bin/rps-sweep" --runs 10 --minutes 60 --seed 1000 --quiet "$@"; }
s --factor learner.gamma --values 0.2 0.3 0.5 0.75 --out "$out/sens/gamma"
s --factor learner.plastic_from_inhibitory --values 0 1 --out "$out/sens/plastic_inh"
s --factor learner.w_inh_to_inh --values 0 0.1 0.3 0.6 --out "$out/sens/w_ii"
s --factor learner.w_inh --values 0.035 0.07 0.14 0.2 --out "$out/sens/w_inh"
s --factor learner.w_to_inh --values 0.4 0.75 1.5 --out "$out/sens/w_to_inh"
s --factor learner.lambda_ --values 0.075 0.15 0.3 0.6 --out "$out/sens/lambda_"
s --factor learner.m_clip --values 0.5 1 2 --out "$out/sens/m_clip"
s --factor learner.trace_clip --values 0.35 0.7 1.4 --out "$out/sens/trace_clip"
s --factor protocol.input_duration --values 1.6 2.2 3.0 --out "$out/sens/input"
s --factor protocol.feedback_duration --values 1.6 2.6 3.6 --out "$out/sens/feedback"
s --factor protocol.readout_window --values 0.4 1.0 1.4 --out "$out/sens/readout"
e() { "$bin/rps-experiment" --runs 10 --minutes 60 --seed 100 --quiet "$@"; }
e --out "$out/default"
e --fixed-thresholds 0.01 -0.01 --out "$out/no_rarity"
e --delay-max 10 --out "$out/delay10"
